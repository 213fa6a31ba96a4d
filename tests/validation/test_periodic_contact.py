"""Floquet multipliers across contact loss: the stepped-over RK4 map, with and without the
saltation correction, against a located reference.

The compiled RK4 locates the rectangular stiffness switches (the mesh position reaching
eps - 1 or 1, predicted from the pinion's angle and speed) but steps over the contact changes
(drive flank -> separated -> drive flank, and the back flank): the discrete period map is only
piecewise smooth there, and the shooting's finite-difference monodromy is the derivative of
that map, which sees the field of one side at each RK4 stage. With mesh damping the field
jumps at a contact change (the damper's force c delta' acts on one side only) and the flow's
monodromy carries a saltation matrix S = I + (f+ - f-) grad(g)^T / (dg/dt), g = delta -/+ b;
:mod:`gearrotor.analysis.saltation` inserts them (``saltation_multipliers``). Without mesh
damping the force is continuous there and S = I.

The reference monodromy is the central difference of the period map integrated by an adaptive
Dormand-Prince 8(5,3) (scipy ``DOP853``, rtol 1e-10) on the compiled right-hand side: its step
control shrinks the steps onto every discontinuity (contact changes and stiffness switches),
so it resolves them, and the jumps, to its tolerance. Three orbits that lose contact:

1. B5 (the Kahraman-Singh oscillator, ``tests.unit.study_systems.ks_system``, undamped mesh,
   S = I) at Omega = 0.80 on its upper branch (separated 55 % of the period). The mesh pair of
   multipliers (modulus 0.68; the other multipliers belong to the light stubs) is off by
   1.1e-2 at the default step (128 steps per period), and by 7.9e-4 with 16 times the steps
   (4e-3 at 4 times, 2e-4 at 64 times: first order, erratic, as the contact change moves
   among the RK4 stages): the plain finite differences converge. The test asks
   2e-2 and 2e-3, and five times closer at the finer step.
2. The light gear pair (``small_pair``, damped mesh, xi = 0.07, 18 DOF with lateral motion)
   with a 3 um static transmission error at 16 500 rpm (separated 56 % of the period, stable):
   the plain finite-difference multipliers (of modulus above 0.02, 34 of them) are off by up to
   8.5e-2 at the default step and still 5.8e-2 at 16 times the steps: they converge, but not
   to the flow's (the jump is missing; S - I has entries up to 0.08 in the scaled state);
   with the saltation matrices they are off by 2.5e-2 and 6.3e-4, first order in the step.
   The test asks: plain above 3e-2 at both steps, corrected below 4e-2 and 3e-3.

3. The paper preset as the periodic benchmark runs it (3 um static TE, 20 000 rpm, separated
   41 %, ``torque`` law): the phase's trivial multiplier, exactly 1 for the flow, is 1 + 3.8e-4
   from the plain differences and 1 + 1.4e-5 with the saltation matrices.

The periodic solvers locate the contact changes by default (``FlowMap(...,
locate_contacts=True)``, :mod:`gearrotor.solvers.rk4`): their plain differences are then the
derivative of a continuous map that carries the jumps itself. The last tests check that map
against a sharper DOP853 reference (rtol 1e-11, central differences over 1e-4): within 7.9e-5
for B5 and 1.5e-6 for the damped pair at the default step, and the paper preset's phase
multiplier 1 within 4e-8.

(B5 with a damped mesh does not tell them apart: for a single degree of freedom the saltation
matrices of the entry into and the exit from a contact phase with a damper leave the
multipliers unchanged.) About 30 s.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gearrotor.analysis.periodic import FlowMap, ShootingOptions, find_periodic_orbit
from gearrotor.analysis.saltation import saltation_multipliers
from gearrotor.dynamics.kernel import evaluate_rhs
from tests.unit.study_systems import ks_speed, ks_system, small_pair

DENSE = ShootingOptions(settle_periods=0, jacobian="dense")


def reference_multipliers(orbit, h: float = 1e-6, rtol: float = 1e-10) -> np.ndarray:
    """Eigenvalues of the central differences over ``h`` (scaled, free components) of the period
    map by DOP853 at ``rtol`` (atol 1e-2 rtol of the scale) on the compiled right-hand side, at
    ``orbit``'s state."""
    from scipy.integrate import solve_ivp

    flow, y0, scale = orbit.flow, orbit.y0, orbit.scale
    asm = flow.assembly
    P = asm.params()
    free = np.array([i for i in range(2 * flow.n) if i not in flow.held])

    def period_map(y):
        r = solve_ivp(lambda t, z: evaluate_rhs(asm, t, z, P), (orbit.t0, orbit.t0 + flow.period), y,
                      method="DOP853", rtol=rtol, atol=1e-2 * rtol * scale)  # fmt: skip
        assert r.success
        return r.y[:, -1]

    M = np.empty((free.size, free.size))
    for c, k in enumerate(free):
        e = np.zeros(y0.size)
        e[k] = h * scale[k]
        M[:, c] = ((period_map(y0 + e) - period_map(y0 - e)) / (2 * h) / scale)[free]
    return np.linalg.eigvals(M)


def orbits(s, factors, settle, located: bool = False):
    """The orbits of ``s`` at the default RK4 step and at ``factors`` times the steps, on the
    stepped-over map (the subject of this module's first tests) or the located one."""
    base = FlowMap(s, locate_contacts=located)
    out = {1: find_periodic_orbit(s, flow=base, options=replace(DENSE, settle_periods=settle))}
    for f in factors:
        out[f] = find_periodic_orbit(s, y0=out[1].y0, flow=FlowMap(s, steps=f * base.steps, locate_contacts=located),
                                     options=DENSE)  # fmt: skip
    return base.steps, out


def worst(ours: np.ndarray, ref: np.ndarray) -> float:
    """Largest distance from a reference multiplier to the nearest of ``ours``."""
    return max(float(np.min(np.abs(ours - m))) for m in ref)


# ---------------------------------------------------------------------- B5: S = I
@pytest.fixture(scope="module")
def b5():
    steps, o = orbits(ks_system(ks_speed(0.80)), (16,), settle=300)
    return steps, o, reference_multipliers(o[16])


def test_b5_plain_differences_converge_to_the_located_reference(b5):
    steps, o, mu_ref = b5
    assert steps == 128
    for orbit in o.values():
        assert 0.4 < orbit.summary()["separated_fraction"] < 0.7
    # the mesh pair: the leading complex pair that is not one of the stubs' (those do not see
    # the mesh and are the same everywhere, near 0.99 +/- 0.11i and -0.37 +/- 0.85i)
    stubs = np.array([0.99384 + 0.11084j, -0.3677 + 0.84767j])
    cand = [m for m in mu_ref if m.imag > 1e-6 and np.min(np.abs(stubs - m)) > 1e-3]
    ref = max(cand, key=abs)
    assert 0.6 < abs(ref) < 0.75
    err = {f: float(np.min(np.abs(orbit.multipliers - ref))) for f, orbit in o.items()}
    assert err[1] <= 2e-2 and err[16] <= 2e-3 and err[16] <= err[1] / 5, err
    for m in stubs:
        assert abs(mu_ref[np.argmin(np.abs(mu_ref - m))] - m) <= 1e-4


def test_b5_saltation_is_the_identity(b5):
    _, o, _ = b5
    mu, _, crossings = saltation_multipliers(o[1])
    assert {(c.before, c.after) for c in crossings} == {(1, 0), (0, 1)}
    D = o[1].scale
    for c in crossings:  # no mesh damping: the field is continuous at the contact change
        S = c.saltation * (1.0 / D)[:, None] * D[None, :]  # scaled as the monodromy
        np.testing.assert_allclose(S, np.eye(S.shape[0]), rtol=0, atol=1e-5)
    assert worst(mu, o[1].multipliers[np.abs(o[1].multipliers) > 0.02]) <= 1e-6


# ---------------------------------------------------------------------- a damped mesh: S != I
def damped_pair():
    s = small_pair(speed_rpm=16500.0)
    return replace(s, meshes=(replace(s.meshes[0], static_te=((3e-6, 0.0),)),)).validate()


@pytest.fixture(scope="module")
def pair():
    _, o = orbits(damped_pair(), (16,), settle=200)
    mu_ref = reference_multipliers(o[16])
    return o, mu_ref[np.abs(mu_ref) > 0.02]


def test_damped_mesh_needs_the_saltation(pair):
    o, ref = pair
    for orbit in o.values():
        summ = orbit.summary()
        assert orbit.stable and 0.4 < summ["separated_fraction"] < 0.7 and summ["back_contact_fraction"] == 0.0
    plain = {f: worst(orbit.multipliers, ref) for f, orbit in o.items()}
    corrected = {}
    for f, orbit in o.items():
        mu, _, crossings = saltation_multipliers(orbit)
        assert [(c.before, c.after) for c in crossings] in ([(0, 1), (1, 0)], [(1, 0), (0, 1)])
        corrected[f] = worst(mu, ref)
    assert plain[1] > 3e-2 and plain[16] > 3e-2, plain  # converged, to the wrong monodromy
    assert corrected[1] <= 4e-2 and corrected[16] <= 3e-3, corrected


# ---------------------------------------------------------------------- the paper preset
def test_paper_preset_phase_multiplier_is_one_with_the_saltation():
    """The flow's monodromy maps the time-shift generator onto itself (multiplier exactly 1).

    The benchmark's system (``gearrotor.benchmarks.periodic``: the paper preset with a 3 um
    static transmission error, 50 N m, ``torque`` law) at 20 000 rpm, separated 41 % of the
    mesh period: the phase's trivial multiplier of the plain finite-difference monodromy is
    1 + 3.8e-4, with the saltation matrices 1 + 1.4e-5 (the test asks above 1e-4 and below
    5e-5). The four leading multipliers (modulus 0.98) move by 2e-4 at most: the stability of
    the benchmark's branch does not change.
    """
    from gearrotor.benchmarks.periodic import system_at
    from gearrotor.model.elements import rpm

    s = system_at(rpm(20000.0)).validate()
    orbit = find_periodic_orbit(s, options=ShootingOptions(settle_periods=400, jacobian="dense", locate_contacts=False))
    assert 0.3 < orbit.summary()["separated_fraction"] < 0.5
    mu, trivial, crossings = saltation_multipliers(orbit)
    assert len(crossings) == 2 and trivial.size == 2 and orbit.trivial.size == 2
    assert abs(orbit.trivial[0] - 1.0) > 1e-4
    assert abs(trivial[0] - 1.0) < 5e-5
    np.testing.assert_allclose(mu[:4], orbit.multipliers[:4], rtol=0, atol=1e-3)


# ---------------------------------------------------------------------- the located map
def sharp_reference_multipliers(orbit) -> np.ndarray:
    """:func:`reference_multipliers` sharper: DOP853 at rtol 1e-11 and central differences over
    1e-4 of the scale (the differences' noise rtol / h 1e-7 instead of 1e-4). At rtol 1e-10
    over 1e-6 the reference's own multipliers moved by up to 1.4e-3 between orbits 1e-8 apart
    (its step control changes with the state): enough for the stepped-over map's 1e-2 above,
    too coarse for the located map's. These agree within 1e-7 with rtol 1e-12 and with a step
    of 1e-5."""
    return reference_multipliers(orbit, h=1e-4, rtol=1e-11)


@pytest.mark.parametrize("case", ["b5", "damped pair"])
def test_located_contacts_give_the_reference_multipliers_at_the_default_step(case):
    """With the contact changes located in the period integrations (``FlowMap(...,
    locate_contacts=True)``, the periodic solvers' default) the plain finite differences are
    the derivative of a continuous map that carries the damper's jumps itself. At the default
    step (128 per period) every multiplier above 0.02 in modulus is within 7.9e-5 of the sharp
    DOP853 reference for B5 (the stepped-over map: its mesh pair 1.1e-2 off, and 7.9e-4 at
    16 times the steps) and within 1.5e-6 for the damped pair (stepped over 8.5e-2, with the
    saltation matrices 2.5e-2); at 4 times the steps the located multipliers move by less than
    1e-6. The test asks 2e-4 and 1e-5."""
    system, settle, bound = (ks_system(ks_speed(0.80)), 300, 2e-4) if case == "b5" else (damped_pair(), 200, 1e-5)
    steps, o = orbits(system, (), settle=settle, located=True)
    assert steps == 128 and o[1].flow.contacts
    assert 0.4 < o[1].summary()["separated_fraction"] < 0.7
    ref = sharp_reference_multipliers(o[1])
    err = worst(o[1].multipliers, ref[np.abs(ref) > 0.02])
    assert err <= bound, err


def test_located_contacts_keep_the_paper_preset_phase_multiplier_at_one():
    """The paper preset of the periodic benchmark at 20 000 rpm (as above): on the located map
    the phase's trivial multiplier is 1 - 4e-8 (stepped over 1 + 3.8e-4, with the saltation
    matrices 1 + 1.5e-5) and the four leading multipliers are within 4.5e-5 of the
    saltation-corrected ones (the test asks 1e-6 and 1e-4)."""
    from gearrotor.benchmarks.periodic import system_at
    from gearrotor.model.elements import rpm

    s = system_at(rpm(20000.0)).validate()
    located = find_periodic_orbit(s, options=ShootingOptions(settle_periods=400, jacobian="dense"))
    stepped = find_periodic_orbit(s, options=ShootingOptions(settle_periods=400, jacobian="dense",
                                                             locate_contacts=False))  # fmt: skip
    assert located.flow.contacts and not stepped.flow.contacts
    assert 0.3 < located.summary()["separated_fraction"] < 0.5
    mu, trivial, _ = saltation_multipliers(stepped)
    assert located.trivial.size == 2 and abs(located.trivial[0] - 1.0) < 1e-6
    np.testing.assert_allclose(located.multipliers[:4], mu[:4], rtol=0, atol=1e-4)
