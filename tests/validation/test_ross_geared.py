"""ROSS's own geared test case rebuilt from gearrotor elements (issue 8).

The two-shaft turbo-alternator of Rao, Shiau & Chang, "Theoretical analysis of lateral response
due to torsional excitation of geared rotors", Mechanism and Machine Theory 33 (6) (1998)
761-783, as ROSS builds it in ``ross.multi_rotor.two_shaft_rotor_example`` (its docstring) and
in the fixture of ROSS's ``tests/test_multi_rotor.py``: Timoshenko shafts (ROSS's default
Cowper shear coefficient), disks and gears with their diametral inertias, anisotropic
bearings with c = 3e3 N s/m in x and y (ROSS's ``cyy`` defaults to ``cxx``), a spur mesh of
constant stiffness 1e8 N/m along the line of action (pressure angle 22.5 deg, gears given by
their base radii 0.5086 m and 0.03567 m: their modules differ by 0.017 %), speed 0.

Reference numbers (not produced by gearrotor):

- issue 8's targets: damped frequencies 73.615, 76.699, 112.051, 112.757 rad/s (within
  0.05 %), damping ratios 0.00175, 0.00017, 0.00016, 0.00007 (within 2 %);
- ROSS 2.3.0 (ross-rotordynamics from PyPI), run locally:
  ``two_shaft_rotor_example().run_modal(speed=0, num_modes=60)``, ``.wd`` and
  ``.damping_ratio`` below; and at speed=100.0 (rad/s, driving rotor), ``.wd`` and the modes
  ``.whirl_direction()`` calls "Backward", for the gyroscopic terms of both rotors. Its first
  24 modes are the lateral-torsional ones; the next are axial (undamped, a DOF gearrotor does
  not have).

Two of issue 8's damping ratios are rounded to one digit beyond the 2 % they are to be met
with: ROSS's own values are 1.6545e-4 (not 1.7e-4, -2.7 %) and 7.263e-5 (not 7e-5, +3.8 %).
They are therefore checked against ROSS's unrounded values within 2 %, and the rounded ones
within the rounding (half a unit of their last digit).

Beam shafts carry the elements' consistent torsional mass rho I_p l / 6 [[2, 1], [1, 2]], as
ROSS's elements do: every one of the 24 lateral-torsional modes agrees with ROSS to 1e-8. With
half of each element's polar inertia lumped at its end nodes instead (gearrotor before issue 8),
the four target modes (lateral-dominated) still agree to 1e-6, but the torsion-dominated ones
are low by 1e-5 to 21 % (the highest, on the 4.24 m and 5 m elements).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import gearrotor as gr
from gearrotor.analysis.damped import complex_modes, damped_modal_analysis
from gearrotor.dynamics.assembly import assemble
from gearrotor.dynamics.linear import linearise, static_equilibrium
from gearrotor.fe.beam import TORSION, beam_model, element_mass
from gearrotor.model.checks import ModuleMismatchWarning

TARGET_WD = [73.615, 76.699, 112.051, 112.757]  # rad/s, issue 8
TARGET_ZETA = [0.00175, 0.00017, 0.00016, 0.00007]  # issue 8, rounded
#: ROSS 2.3.0, two_shaft_rotor_example().run_modal(speed=0, num_modes=60).wd[:24] (rad/s)
ROSS_WD = [73.614961, 76.699154, 112.050652, 112.756885, 150.52434, 236.889423, 319.438365, 330.092412,
           341.980378, 362.1216, 370.568001, 395.717676, 466.217636, 603.29024, 617.548049, 629.931097,
           918.954397, 997.424966, 1004.014394, 1474.368829, 1522.757581, 1625.802502, 1632.212783,
           1917.922636]  # fmt: skip
#: ROSS 2.3.0, the same run, .damping_ratio[:24]
ROSS_ZETA = [0.0017465, 0.00016545, 0.00015999, 7.263e-05, 0.0089113, 0.018916, 0.0030214, 0.0017611,
             0.010193, 0.0023085, 0.0063386, 0.021455, 0.0040003, 0.0025969, 0.0025899, 0.034114, 0.0276,
             0.0012508, 0.0013637, 0.0050787, 0.002533, 0.00023299, 0.00043908, 0.0011448]  # fmt: skip

#: ROSS 2.3.0, two_shaft_rotor_example().run_modal(speed=100.0, num_modes=60).wd[:24] (rad/s):
#: the driving rotor at 100 rad/s, the driven one at -100 * 328/23 (ROSS's G of the driven rotor
#: is scaled by -gear_ratio)
ROSS_WD_100 = [73.406357, 76.911772, 109.939655, 114.730097, 150.521600, 236.836658, 319.116644, 321.633907,
               348.779727, 362.456553, 370.992356, 396.046731, 466.222202, 596.057115, 625.265474,
               629.769430, 919.208594, 957.889185, 1048.549568, 1474.311235, 1522.535120, 1599.006634,
               1664.599909, 1917.940587]  # fmt: skip
#: The modes ROSS's .whirl_direction() calls "Backward" (every node whirls backward) in that run
ROSS_BACKWARD_100 = [2, 7, 9, 13, 17, 21]


def rao_system(shear_coefficient: str = "cowper") -> gr.System:
    """Rao et al.'s system in gearrotor elements (nodes 1-5 rotor 1, 6-9 rotor 2)."""
    steel = gr.Material(youngs_modulus=207e9, shear_modulus=79.5e9, density=7800.0)
    kw = dict(material=steel, damping_coefficient=0.0, model="fe", fe_damping="none",
              shear_coefficient=shear_coefficient)  # fmt: skip
    rotor1 = gr.Shaft("rotor1", (0.1, 4.24, 1.16, 0.3), (0.3, 0.3, 0.22, 0.22), (0.0,) * 4, **kw)
    rotor2 = gr.Shaft("rotor2", (0.3, 5.0, 0.1), (0.15,) * 3, (0.0,) * 3, **kw)
    alpha = math.radians(22.5)
    gears = (
        gr.Gear("gear1", 5, 328, None, alpha, 0.1, mass=726.4, polar_inertia=113.9, radius=0.5086,
                radius_type="base", diametral_inertia=56.95),
        gr.Gear("gear2", 6, 23, None, alpha, 0.1, mass=5.0, polar_inertia=0.004, radius=0.03567,
                radius_type="base", diametral_inertia=0.002),
    )  # fmt: skip
    disks = (gr.Disk(2, 525.7, 32.2, "generator", 16.1), gr.Disk(3, 116.04, 6.23, "disk", 3.115),
             gr.Disk(8, 7.45, 0.149, "turbine", 0.0745))  # fmt: skip
    bearings = (gr.Bearing(1, 183.9e6, 200.4e6, 3e3, 3e3), gr.Bearing(4, 183.9e6, 200.4e6, 3e3, 3e3),
                gr.Bearing(7, 10.1e6, 41.6e6, 3e3, 3e3), gr.Bearing(9, 10.1e6, 41.6e6, 3e3, 3e3))  # fmt: skip
    # ROSS's orientation_angle = 0: line of action (sin a, cos a) in (x, y), our gamma0 = 0
    mesh = gr.Mesh("gear1", "gear2", k_single=1e8, k_double=1e8, damping_ratio=0.0, backlash=0.0,
                   kinematics="linear", gamma0=0.0, name="mesh")  # fmt: skip
    drive = gr.Drive(input_node=1, input_speed=1e-6, output_node=9)  # "speed 0": no gyroscopic coupling
    return gr.System((rotor1, rotor2), gears, bearings, (mesh,), drive, disks=disks, gravity=0.0, name="rao")


def lumped_torsion(system: gr.System, M: np.ndarray, dof: np.ndarray) -> np.ndarray:
    """M with each shaft element's consistent torsional inertia replaced by the lumped one."""
    M = M.copy()
    for si, s in enumerate(system.shafts):
        first = system.shaft_first_node[si] - 1
        for j in range(s.n_nodes - 1):
            me = element_mass(s.segment_lengths[j], s.outer_diameters[j], s.inner_diameters[j], s.material,
                              beam_model(s))  # fmt: skip
            t = me[np.ix_(TORSION, TORSION)]
            idx = [dof[first + j, 2], dof[first + j + 1, 2]]
            M[np.ix_(idx, idx)] -= t - np.diag(t.sum(axis=1))
    return M


@pytest.fixture(scope="module")
def rao():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModuleMismatchWarning)
        system = rao_system().validate()
        return system, damped_modal_analysis(system).to_dataframe()


def test_module_mismatch_of_the_base_radii_is_accepted_with_a_warning():
    with pytest.warns(ModuleMismatchWarning, match="0.02%"):
        rao_system().validate()


def test_damped_frequencies_and_ratios_against_issue_8_and_ross(rao):
    _, df = rao
    wd, zeta = df.angular_frequency_rad_s.to_numpy()[:4], df.damping_ratio.to_numpy()[:4]
    np.testing.assert_allclose(wd, TARGET_WD, rtol=5e-4)
    np.testing.assert_allclose(wd, ROSS_WD[:4], rtol=5e-4)
    np.testing.assert_allclose(zeta, ROSS_ZETA[:4], rtol=0.02)
    # the issue's rounded ratios, within half a unit of their last digit
    np.testing.assert_allclose(zeta, TARGET_ZETA, atol=5e-6, rtol=0)
    assert list(df["mode"][:4]) == [2, 3, 4, 5]  # mode 1: the free rotation of the gear train


@pytest.mark.filterwarnings("ignore::gearrotor.model.checks.ModuleMismatchWarning")
def test_every_lateral_torsional_mode_agrees_and_lumped_torsion_would_not(rao):
    system, df = rao
    ross = np.array(ROSS_WD)
    # consistent torsional inertia (gearrotor's beam shafts, ROSS's element): every mode agrees
    np.testing.assert_allclose(df.angular_frequency_rad_s.to_numpy()[:24], ross, rtol=1e-8)
    np.testing.assert_allclose(df.damping_ratio.to_numpy()[:24], ROSS_ZETA, rtol=1e-3)
    asm = assemble(system)
    M, C, K = linearise(asm, static_equilibrium(asm))
    lumped = complex_modes(lumped_torsion(system, M, asm.dof), C, K, asm.held_dof)
    # lumped: the four lateral-dominated modes to 1e-6; the torsion-dominated ones low by 1e-5
    # (150.5 rad/s) to 21 % (1474 rad/s: one element over 4.24 m and 5 m)
    dev_lumped = lumped.damped_frequency[:24] / ross - 1
    assert np.max(np.abs(dev_lumped[:4])) < 1e-6
    assert 0.15 < np.max(np.abs(dev_lumped)) < 0.25


def test_shear_coefficient_choice_is_visible_in_the_ross_case():
    """Hutchinson's kappa (gearrotor's default) is larger than Cowper's (ROSS's): stiffer in shear."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModuleMismatchWarning)
        df = damped_modal_analysis(rao_system("hutchinson")).to_dataframe()
    wd = df.angular_frequency_rad_s.to_numpy()[:4]
    assert np.all(wd > np.array(ROSS_WD[:4]) * (1 + 1e-7))
    np.testing.assert_allclose(wd, TARGET_WD, rtol=5e-4)  # 7e-5 above ROSS: inside the 0.05 % still


@pytest.mark.filterwarnings("ignore::gearrotor.model.checks.ModuleMismatchWarning")
def test_gyroscopic_modes_at_100_rad_s_against_ross():
    """Two counter-rotating shafts (the driven one 14.3x faster): frequencies, ratios and whirl."""
    from dataclasses import replace

    from gearrotor.analysis.damped import whirl

    system = rao_system()
    system = replace(system, drive=replace(system.drive, input_speed=100.0)).validate()
    df = damped_modal_analysis(system).to_dataframe()
    np.testing.assert_allclose(df.angular_frequency_rad_s[:24], ROSS_WD_100, rtol=1e-8)
    asm = assemble(system)
    Mc, C, K = linearise(asm, static_equilibrium(asm))
    cm = complex_modes(Mc, C, K, asm.held_dof)
    np.testing.assert_allclose(cm.damped_frequency[:24], ROSS_WD_100, rtol=1e-8)
    # the split from rest: 73.615 -> 73.406 and 76.699 -> 76.912 rad/s, 112.05 -> 109.94, 112.76 -> 114.73
    assert cm.damped_frequency[2] < ROSS_WD[2] and cm.damped_frequency[3] > ROSS_WD[3]
    spin = [system.shaft_speeds[system.shaft_of_node(i + 1)] for i in range(system.n_nodes)]
    _, labels = whirl(cm.shapes[:, :24], Mc, asm.dof, np.array(spin), asm.tilt)
    assert all(labels[i] == "backward" for i in ROSS_BACKWARD_100)
