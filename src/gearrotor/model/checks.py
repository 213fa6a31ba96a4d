"""Consistency checks of a :class:`~gearrotor.model.system.System` that join several parts.

:meth:`System.validate` runs them after the checks of each part. Each raises
:class:`~gearrotor.errors.ConfigError` naming the field: a torque-law drive whose explicit
load torque does not balance the input (the train would run away and still report a "steady
state"), a bow whose values, phases or node the chosen shape would ignore, and the stiffness
models that need the gear pair. See docs/reliability.md.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ConfigError
from ..mesh.stiffness import PotentialEnergy, StiffnessModel
from .elements import Mesh

if TYPE_CHECKING:  # pragma: no cover
    from .system import System

#: Relative tolerance of the torque balance of a ``torque``-law drive.
BALANCE_RTOL = 1e-6


def balanced_output_torque(sys: "System") -> float:
    """The load torque that balances the input torque through the gear ratio (N m)."""
    d = sys.drive
    w_in = sys.shaft_speeds[sys.shaft_of_node(d.input_node)]
    w_out = sys.shaft_speeds[sys.shaft_of_node(d.output_node)]
    return d.input_torque * abs(w_in / w_out)


def check_consistency(sys: "System") -> None:
    """The checks across parts (after each part's own checks); raise :class:`ConfigError`."""
    _check_torque_balance(sys)
    for i, bw in enumerate(sys.bows):
        p = f"bow[{i}]"
        if bw.shape != "custom":
            for key in ("values", "phases"):
                if getattr(bw, key):
                    raise ConfigError(f"{p}.{key}", f"is used by shape = 'custom' only; this bow has shape = "
                                                    f"{bw.shape!r}, which would ignore it: expected shape = 'custom' "
                                                    f"or no {key}")  # fmt: skip
        if bw.shape != "kink" and bw.node is not None:
            raise ConfigError(f"{p}.node", f"is used by shape = 'kink' only; this bow has shape = {bw.shape!r}, "
                                           "which would ignore it: expected shape = 'kink' or no node")  # fmt: skip


def _check_torque_balance(sys: "System") -> None:
    d = sys.drive
    if d.law != "torque" or d.output_node is None or d.output_torque is None:
        return
    balanced = balanced_output_torque(sys)
    if math.isclose(d.output_torque, balanced, rel_tol=BALANCE_RTOL, abs_tol=1e-12):
        return
    ratio = balanced / d.input_torque if d.input_torque else math.nan
    raise ConfigError(
        "drive.output_torque",
        f"{d.output_torque:.6g} N m does not balance drive.input_torque = {d.input_torque:.6g} N m through the gear "
        f"ratio {ratio:.6g}: with law = 'torque' the train would accelerate (no steady state at the nominal speed); "
        f'expected output_torque = "auto" (balances: {balanced:.6g} N m), or law = "motor" or "speed"',
    )


def validate_stiffness(sys: "System", m: Mesh, p: str) -> None:
    """A mesh with a stiffness model other than the default rectangular wave."""
    model = m.stiffness
    if not isinstance(model, StiffnessModel):
        raise ConfigError(f"{p}.stiffness", f"expected a model of gearrotor.mesh.stiffness, got {model!r}")
    for key in ("k_single", "k_double"):
        if getattr(m, key) is not None:
            raise ConfigError(
                f"{p}.{key}",
                f"belongs to the rectangular stiffness model; the mesh has stiffness = {model.name!r}: "
                f"expected {key} = None",
            )
    model.check(p)


def validate_stiffness_curve(sys: "System", m: Mesh, p: str) -> None:
    """The checks of a stiffness model that need the gear pair (after the mesh's own checks)."""
    model = m.stiffness
    if isinstance(model, PotentialEnergy) and m.contact_ratio is not None:
        raise ConfigError(
            f"{p}.contact_ratio",
            'the potential-energy model takes the path of contact from the gear geometry: expected "auto"',
        )
    check = getattr(model, "check_geometry", None)
    if check is not None:
        check(sys.pair_geometry(m), p)
    curve = sys.mesh_stiffness(m)
    if not np.all(np.isfinite(curve.k)) or not curve.min() > 0:
        raise ConfigError(f"{p}.stiffness", f"the {model.name} model gives a stiffness down to {curve.min():.4g} N/m: "
                          "expected a positive stiffness over the whole cycle")  # fmt: skip


