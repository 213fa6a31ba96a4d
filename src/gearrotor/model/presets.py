"""Cited parameter sets.

``paper``: the system of "Dynamic analysis of gear rotor system considering shaft bending"
with its Table 1 reconstructed in docs/model.md §11 (gear pair and bearings from Chen & Shao
2011 and Meng et al. 2020; rectangular mesh stiffness from the potential-energy method on
this pair; shafts chosen). Node numbering as in the paper: 1-10 pinion shaft, 11-20 gear
shaft; pinion at node 6, gear at node 16; bearings at 2, 10, 12, 20; input torque at node 1,
load at node 11.

``paper-fe``: the same system with beam finite-element shafts (:func:`paper_fe`).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Callable

from ..errors import ConfigError
from .elements import Bearing, Bow, Drive, Gear, Material, Mesh, Shaft, rpm
from .system import System

#: The bow cases of the paper's study (docs/model.md §11): name -> {shaft: rho6 (m)}.
PAPER_CASES: dict[str, dict[str, float]] = {
    "healthy": {},
    "pinion-0.01mm": {"pinion_shaft": 0.01e-3},
    "pinion-0.03mm": {"pinion_shaft": 0.03e-3},
    "pinion-0.05mm": {"pinion_shaft": 0.05e-3},
    "both-0.01mm": {"pinion_shaft": 0.01e-3, "gear_shaft": 0.01e-3},
}

#: Output interval of the paper study (s): 5 us, to resolve the DTE peaks as the reference's
#: 2.5 us does (peak-to-peak within 0.1 %), with half its file size (the step stays the
#: default one: the samples between steps come from the dense output). The default of
#: :func:`gearrotor.studies.run_paper_study` and of ``gearrotor paper --sample-dt``, here so
#: that the command line reads it without importing the engine.
PAPER_SAMPLE_DT = 5e-6


def paper(kinematics: str = "involute", bow: dict[str, float] | None = None) -> System:
    """The paper's 20-node, 60-DOF gear rotor system (docs/model.md §11).

    Parameters
    ----------
    kinematics : str
        Mesh kinematics, ``"involute"`` (default), ``"paper"`` or ``"linear"``.
    bow : dict, optional
        Bow radius at mid-span (m) per shaft name (``"pinion_shaft"``, ``"gear_shaft"``);
        ``balanced``, ``single-bend``, phase 0, as in the paper.
    """
    steel = Material(youngs_modulus=2.06e11, shear_modulus=7.92e10, density=7850.0)
    shafts = (
        Shaft.uniform("pinion_shaft", 10, 0.30, 0.020, material=steel, damping_coefficient=0.025),
        Shaft.uniform("gear_shaft", 10, 0.30, 0.020, material=steel, damping_coefficient=0.025),
    )
    alpha0 = math.radians(20.0)
    gears = (
        Gear("pinion", 6, 25, 2e-3, alpha0, 20e-3, mass=0.3083, polar_inertia=0.96e-4),
        Gear("gear", 16, 30, 2e-3, alpha0, 20e-3, mass=0.4439, polar_inertia=2.0e-4),
    )
    bearings = tuple(Bearing(n, 6.56e8, 6.56e8, 1.8e3, 1.8e3) for n in (2, 10, 12, 20))
    meshes = (
        Mesh("pinion", "gear", k_single=2.43e8, k_double=4.27e8, damping_ratio=0.07, backlash=40e-6,
             kinematics=kinematics, contact_ratio=None, gamma0=0.0, mesh_phase=0.0, name="mesh"),
    )  # fmt: skip
    drive = Drive(input_node=1, input_speed=rpm(2000.0), input_torque=50.0, output_node=11, output_torque=None, law="torque")
    bows = tuple(Bow(shaft=name, magnitude=rho, phase=0.0, shape="single-bend") for name, rho in (bow or {}).items() if rho > 0)
    return System(shafts, gears, bearings, meshes, drive, bows=bows, gravity=9.81, name="paper")


def paper_fe(kinematics: str = "involute", bow: dict[str, float] | None = None,
             beam_theory: str = "timoshenko", fe_damping: str = "modal") -> System:  # fmt: skip
    """The paper's system with beam finite-element shafts (``Shaft.model = "fe"``).

    As :func:`paper` (docs/model.md §11: same nodes, gears, bearings at nodes 2, 10, 12, 20,
    mesh, drive and bow cases), but each shaft is 9 beam elements (5 DOF per node, 100 DOF in
    all) instead of the 12EI/l^3 chain, which is about 9x too stiff in bending (docs/model.md
    §12, B6); shaft damping ratio lambda = 0.025 on every bending mode of each shaft
    (``"modal"``): stiffness-proportional damping tuned to the first mode would overdamp the
    100 kHz element modes and force a 0.2 us RK4 step for no physical gain
    (:mod:`gearrotor.dynamics.shafts`).

    Parameters
    ----------
    kinematics, bow
        As for :func:`paper`.
    beam_theory : str
        ``"timoshenko"`` (default) or ``"euler-bernoulli"``.
    fe_damping : str
        ``"modal"`` (default: the same ratio on every bending mode), ``"stiffness"``
        (beta K with beta = 2 lambda / omega_1; about 12x smaller RK4 steps) or ``"none"`` (:attr:`gearrotor.model.elements.Shaft.fe_damping`).
    """
    base = paper(kinematics, bow)
    shafts = tuple(replace(s, model="fe", beam_theory=beam_theory, fe_damping=fe_damping) for s in base.shafts)
    return replace(base, shafts=shafts, name="paper-fe")


#: Presets by name.
PRESETS: dict[str, Callable[..., System]] = {"paper": paper, "paper-fe": paper_fe}


def preset(name: str, **kwargs) -> System:
    """The preset system ``name`` (see :data:`PRESETS`)."""
    try:
        return PRESETS[name](**kwargs)
    except KeyError:
        raise ConfigError("preset", f"unknown preset {name!r}; expected one of {sorted(PRESETS)}") from None
