"""Checks of the optional element keys of issue 8 and of the modules of meshing gears.

Kept apart from :func:`gearrotor.model.system.System.validate` (which calls them) so that each
module stays short; the errors name their configuration field.
"""

from __future__ import annotations

import math
import warnings

from ..errors import ConfigError
from .elements import RADIUS_TYPES, SHEAR_COEFFICIENTS, TORSION_MASSES, Gear

#: Relative module difference of two meshing gears accepted (with a :class:`ModuleMismatchWarning`);
#: ROSS's ``Mesh`` warns beyond the same 5 % (ross/gear_element.py, ``math.isclose(..., rel_tol=0.05)``).
MODULE_TOLERANCE = 0.05


class ModuleMismatchWarning(UserWarning):
    """Two meshing gears whose modules differ slightly (within :data:`MODULE_TOLERANCE`)."""


def check_modules(ga: Gear, gb: Gear, p: str) -> None:
    """Refuse two meshing gears whose modules differ by more than :data:`MODULE_TOLERANCE`; warn
    (:class:`ModuleMismatchWarning`) when they differ at all (e.g. gears given by base radii)."""
    if not math.isclose(ga.module, gb.module, rel_tol=MODULE_TOLERANCE):
        raise ConfigError(p, f"gears {ga.name!r} and {gb.name!r} have different modules ({ga.module:.6g} m, "
                          f"{gb.module:.6g} m); a mesh expects equal modules "
                          f"(within {MODULE_TOLERANCE:.0%}, as ROSS)")  # fmt: skip
    if not math.isclose(ga.module, gb.module, rel_tol=1e-9):
        warnings.warn(f"{p}: gears {ga.name!r} and {gb.name!r} have slightly different modules ({ga.module:.6g} m, "
                      f"{gb.module:.6g} m, {abs(ga.module / gb.module - 1):.2%}); the mesh uses each gear's own "
                      "base radius and gear a's base pitch", ModuleMismatchWarning, stacklevel=4)  # fmt: skip


def _nonnegative(v, field_: str, what: str, positive: bool = False) -> None:
    ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
    if not (ok and (v > 0 if positive else v >= 0)):
        raise ConfigError(field_, f"must be {what}, got {v!r}")


def check_options(shafts, gears, disks) -> None:
    """Field-named checks of the optional keys: ``Shaft.shear_coefficient``, ``Gear.radius``
    (as ``pitch_radius``/``base_radius``), ``radius_type``, ``diametral_inertia`` of gears and disks."""
    for i, s in enumerate(shafts):
        k, f = s.shear_coefficient, f"shaft[{i}].shear_coefficient"
        if isinstance(k, str) and k not in SHEAR_COEFFICIENTS:
            raise ConfigError(f, f"unknown value {k!r}; expected one of {list(SHEAR_COEFFICIENTS)} or a number > 0")
        if not isinstance(k, str):
            _nonnegative(k, f, f"one of {list(SHEAR_COEFFICIENTS)} or a number > 0", positive=True)
        if s.torsion_mass not in TORSION_MASSES:
            raise ConfigError(f"shaft[{i}].torsion_mass",
                              f"unknown value {s.torsion_mass!r}; expected one of {list(TORSION_MASSES)}")  # fmt: skip
    for i, g in enumerate(gears):
        if g.radius is not None:
            if g.radius_type not in RADIUS_TYPES:
                raise ConfigError(f"gear[{i}].radius_type",
                                  f"unknown value {g.radius_type!r}; expected one of {list(RADIUS_TYPES)}")  # fmt: skip
            _nonnegative(g.radius, f"gear[{i}].{g.radius_type}_radius", "a positive radius in m", positive=True)
    for kind, items in (("gear", gears), ("disk", disks)):
        for i, e in enumerate(items):
            if e.diametral_inertia is not None:
                _nonnegative(e.diametral_inertia, f"{kind}[{i}].diametral_inertia", "an inertia >= 0 in kg m^2")


__all__ = ["MODULE_TOLERANCE", "ModuleMismatchWarning", "check_modules", "check_options"]
