"""The saltation matrices of gearrotor.analysis.saltation against their closed form.

The Kahraman-Singh oscillator of B5 (``tests.unit.study_systems.ks_system``) at Omega = 0.8,
with a mesh damping ratio xi = 0.05, loses and regains contact on the drive flank once per
period (and, forced harder at a lower load, on the back flank too). With ``linear``
kinematics delta = grad . q - e_s(s), grad = (n0 on the pinion's x, y; -n0 on the gear's;
sigma r_ba, sigma r_bb on their rotations), n0 = (sin alpha0, sigma cos alpha0) the line of
action (centre line along x), s = sigma z_a phi_a / 2 pi the mesh position (phi_a the
pinion's actual angle), e_s = A cos(2 pi s + phase); the mesh force F = k (delta - b) +
c delta' acts as -F grad. At delta = b only the damper's part is left, so the field jumps by
M^-1 grad c delta', and the crossing rate is delta' too (at delta = -b on the back flank,
F = k (delta + b) + c delta', the same):

    S = I +/- c [[0, 0], [M^-1 grad normal^T, 0]]   (+ leaving a flank, - coming onto it),

independent of the crossing's speed; normal = grad delta = grad plus A sigma z_a
sin(2 pi s + phase) on the pinion's rotation, and c = 2 xi sqrt(k m_e), m_e = J_a J_b /
(J_a r_bb^2 + J_b r_ba^2) (the torsional equivalent mass, ``study_systems.M_E``).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from gearrotor.analysis.periodic import FlowMap, ShootingOptions, find_periodic_orbit
from gearrotor.analysis.saltation import contact_crossings, saltation_multipliers
from gearrotor.dynamics.linear import mass_matrix, mesh_outputs
from gearrotor.mesh.layout import MF_SIGMA, MO_S
from tests.unit.study_systems import ALPHA0, K_MESH, M_E, R_BA, R_BB, Z_A, ks_speed, ks_system

XI = 0.05


def ks_damped(Omega: float = 0.8, forcing: float = 1.0, torque: float = 1.0):
    """B5's oscillator with the mesh damping ``XI``, its static TE ``forcing`` times and its
    input torque ``torque`` times B5's."""
    s = ks_system(ks_speed(Omega))
    m = s.meshes[0]
    (a, ph), = m.static_te
    return replace(s, meshes=(replace(m, damping_ratio=XI, static_te=((forcing * a, ph),)),),
                   drive=replace(s.drive, input_torque=torque * s.drive.input_torque)).validate()  # fmt: skip


def _orbit(s):
    return find_periodic_orbit(s, flow=FlowMap(s, locate_contacts=False),
                               options=ShootingOptions(settle_periods=300, jacobian="dense"))  # fmt: skip


@pytest.fixture(scope="module")
def orbit():
    return _orbit(ks_damped())


#: B5 (drive flank only) and, forced five times harder at 0.3 of the load, at Omega = 0.6
#: (an unstable orbit on both flanks: back contact 27 % of the period)
CASES = {"drive flank": ({}, [(0, 1), (1, 0)]),
         "both flanks": ({"Omega": 0.6, "forcing": 5.0, "torque": 0.3}, [(-1, 0), (0, -1), (0, 1), (1, 0)])}


@pytest.mark.parametrize("case", list(CASES))
def test_saltation_matrices_equal_the_closed_form(case, orbit):
    kwargs, changes = CASES[case]
    if kwargs:
        orbit = _orbit(ks_damped(**kwargs))
    flow = orbit.flow
    asm = flow.assembly
    n = flow.n
    sigma = float(asm.mesh_f[0, MF_SIGMA])
    n0 = np.array([math.sin(ALPHA0), sigma * math.cos(ALPHA0)])
    grad = np.zeros(n)
    dof = asm.dof  # rows: node index (0-based) -> x, y, theta DOF
    pinion, gear = 0, 2  # nodes 1 and 3
    grad[dof[pinion, :2]] = n0
    grad[dof[gear, :2]] = -n0
    grad[dof[pinion, 2]] = sigma * R_BA
    grad[dof[gear, 2]] = sigma * R_BB
    c = 2 * XI * math.sqrt(K_MESH * M_E)
    (amp, phase), = flow.system.meshes[0].static_te
    crossings = contact_crossings(flow, orbit.y0, orbit.t0)
    assert sorted((cr.before, cr.after) for cr in crossings) == changes
    for cr in crossings:
        # the surface's normal also has e_s(s)'s slope in the pinion's angle, s the mesh position
        s_c = mesh_outputs(asm, cr.time, cr.state[:n], cr.state[n:])[0, MO_S]
        normal = grad.copy()
        normal[dof[pinion, 2]] += amp * sigma * Z_A * math.sin(2 * math.pi * s_c + phase)
        block = c * np.linalg.solve(mass_matrix(asm), np.outer(grad, normal))
        s = 1.0 if cr.before != 0 else -1.0  # leaving a flank, or coming onto one
        expected = np.eye(2 * n)
        expected[n:, :n] += s * block
        S = cr.saltation
        np.testing.assert_allclose(S[:n], expected[:n], rtol=0, atol=1e-9)  # displacements continue
        np.testing.assert_allclose(S[n:, n:], np.eye(n), rtol=0, atol=1e-6)  # (-)
        # the velocity jump per displacement (1/s): 3.2e3 at most (the pinion's rotation)
        np.testing.assert_allclose(S[n:, :n], s * block, rtol=0, atol=1e-5 * np.max(np.abs(block)))
        assert 0.0 <= (cr.time - orbit.t0) / flow.dt - cr.step <= 1.0  # located inside its step


def test_saltation_multipliers_keep_the_trivial_one(orbit):
    mu, trivial, _ = saltation_multipliers(orbit)
    assert trivial.size == 1 and abs(trivial[0] - 1.0) <= 1e-5  # the phase (motor law)
    assert mu.size == orbit.multipliers.size


# ---------------------------------------------------------------------- the option
def damped_pair(speed_rpm: float = 16500.0):
    """The light gear pair (damped mesh) with a 3 um static TE: separates 56 % of the period
    (tests/validation/test_periodic_contact.py)."""
    from tests.unit.study_systems import small_pair

    s = small_pair(speed_rpm=speed_rpm)
    return replace(s, meshes=(replace(s.meshes[0], static_te=((3e-6, 0.0),)),)).validate()


def test_the_saltation_option_of_the_shooting_and_the_continuation():
    import gearrotor as gr
    from gearrotor.errors import ConfigError
    from gearrotor.studies.periodic_continuation import ContinuationOptions, continue_orbits

    with pytest.raises(ConfigError, match="periodic.saltation"):
        ShootingOptions(saltation="yes")
    s = damped_pair()
    plain = find_periodic_orbit(s, options=ShootingOptions(settle_periods=200, jacobian="dense", locate_contacts=False))
    mu_s, _, crossings = saltation_multipliers(plain)
    assert len(crossings) == 2
    shoot = ShootingOptions(settle_periods=0, jacobian="dense", saltation=True)
    corrected = find_periodic_orbit(s, y0=plain.y0, flow=plain.flow, options=shoot)
    np.testing.assert_allclose(corrected.multipliers, mu_s, rtol=0, atol=1e-6)
    assert np.max(np.abs(corrected.multipliers - plain.multipliers)) > 1e-2  # the jumps matter here
    # along a branch: the records carry the corrected multipliers
    from gearrotor.studies import BranchStoppedWarning

    with pytest.warns(BranchStoppedWarning, match="max_points = 2"):  # two points are enough here
        branch = continue_orbits(lambda rpm: damped_pair(rpm), 16500.0, 16520.0, orbit=corrected, parameter="rpm",
                                 options=ContinuationOptions(max_points=2, shooting=shoot))  # fmt: skip
    mu0 = branch.ds["multiplier_re"].values[0] + 1j * branch.ds["multiplier_im"].values[0]
    mu0 = mu0[np.isfinite(mu0)]
    assert max(np.min(np.abs(mu0 - m)) for m in mu_s[np.abs(mu_s) > 0.02]) <= 1e-5
    with pytest.raises(ConfigError, match="periodic.saltation"):
        continue_orbits(lambda rpm: damped_pair(rpm), 16500.0, 16520.0, orbit=plain, parameter="rpm",
                        options=ContinuationOptions(max_points=2, shooting=gr.analysis.ShootingOptions(
                            settle_periods=0, jacobian="krylov", saltation=True)))  # fmt: skip
