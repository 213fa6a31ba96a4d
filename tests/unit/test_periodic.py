"""Periodic orbits by shooting (gearrotor.analysis.periodic), against independent answers.

- A linear system (backlash 0, constant mesh stiffness, ``linear`` kinematics, the input held
  by the ``speed`` law, gravity off, a harmonic static transmission error): the orbit equals
  the analytical forced response q = K^-1 h0 + Re[(K - w^2 M + i w C)^-1 (hc - i hs) e^(i w t)]
  of the linearised system (M, C, K from ``linearise``; h the forcing of the static TE, fitted
  on the compiled forces at the equilibrium, which are exactly harmonic here), and its Floquet
  multipliers equal exp(lambda T) of the eigenvalues of [0 I; -M^-1 K  -M^-1 C] (to the
  integrator's error) and R(lambda dt)^N, R RK4's stability polynomial, to the differencing error.
- The Kahraman-Singh oscillator (B5): a converged orbit is a fixed point of the period map,
  equals the end of a long time integration, and has B5's amplitude.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import gearrotor as gr
from gearrotor.analysis.periodic import FlowMap, ShootingOptions, find_periodic_orbit, forcing_period
from gearrotor.dynamics.linear import force_function, linearise
from gearrotor.errors import ConfigError
from gearrotor.mesh.kinematics import MO_DTE
from tests.unit.study_systems import B0, ks_speed, ks_system, small_pair

STEPS = 256


def linear_pair() -> gr.System:
    """The light gear pair of ``small_pair`` made exactly linear (see the module docstring)."""
    shafts = (gr.Shaft.uniform("pinion_shaft", 3, 0.2, 0.02), gr.Shaft.uniform("gear_shaft", 3, 0.2, 0.02))
    a0 = math.radians(20.0)
    gears = (gr.Gear("pinion", 2, 25, 2e-3, a0, 20e-3, mass=0.3083, polar_inertia=0.96e-4),
             gr.Gear("gear", 5, 30, 2e-3, a0, 20e-3, mass=0.4439, polar_inertia=2.0e-4))  # fmt: skip
    bearings = tuple(gr.Bearing(n, 6.56e8, 6.56e8, 1.8e3, 1.8e3) for n in (1, 3, 4, 6))
    mesh = gr.Mesh("pinion", "gear", k_single=3e8, k_double=3e8, damping_ratio=0.07, backlash=0.0,
                   kinematics="linear", static_te=((2e-6, 0.3),), name="mesh")  # fmt: skip
    drive = gr.Drive(input_node=2, input_speed=gr.rpm(2000.0), input_torque=20.0, output_node=5, law="speed")
    return gr.System(shafts, gears, bearings, (mesh,), drive, gravity=0.0, name="linear pair").validate()


@pytest.fixture(scope="module")
def linear():
    s = linear_pair()
    flow = FlowMap(s, steps=STEPS)
    orbit = find_periodic_orbit(s, flow=flow, options=ShootingOptions(settle_periods=5))
    asm = flow.assembly
    n, h = asm.n_dof, asm.held_dof
    keep = np.array([i for i in range(n) if i != h])
    M, C, K = (X[np.ix_(keep, keep)] for X in linearise(asm))
    return s, flow, orbit, keep, M, C, K


def test_forcing_period():
    s = small_pair()
    tm = 1.0 / s.mesh_geometry(s.meshes[0]).mesh_frequency
    assert forcing_period(s) == pytest.approx(tm, rel=1e-12)  # healthy: one mesh period
    assert forcing_period(small_pair(bow=20e-6)) == pytest.approx(25 * tm, rel=1e-12)  # pinion bow: one revolution


def test_linear_orbit_equals_analytical_forced_response(linear):
    s, flow, orbit, keep, M, C, K = linear
    asm = flow.assembly
    n = asm.n_dof
    T = flow.period
    w = 2 * np.pi / T
    q_eq = flow.initial_state()[:n]
    force = force_function(asm)
    ts = np.arange(32) * T / 32
    H = np.array([force(t, q_eq, np.zeros(n)) for t in ts])[:, keep]
    B = np.column_stack([np.ones_like(ts), np.cos(w * ts), np.sin(w * ts)])
    (h0, hc, hs), *_ = np.linalg.lstsq(B, H, rcond=None)
    assert np.max(np.abs(B @ np.vstack([h0, hc, hs]) - H)) <= 1e-12 * np.max(np.abs(H))  # exactly harmonic
    qbar = np.linalg.solve(K, h0)
    Qc = np.linalg.solve(K - w**2 * M + 1j * w * C, hc - 1j * hs)
    _, out = flow.sample_raw(orbit.y0, 0.0, min_samples=STEPS)  # the samples on the steps
    qa = q_eq[keep] + qbar + np.real(Qc[None, :] * np.exp(1j * w * out.time[:, None]))
    qs = out.q[:, keep]
    lateral = np.isin(keep, asm.dof[:, :2].ravel())
    for group in (lateral, ~lateral):
        err = np.max(np.abs(qs[:, group] - qa[:, group])) / np.max(np.ptp(qa[:, group], axis=0))
        assert err <= 1e-6, err
    assert orbit.residual <= 1e-9


def test_linear_floquet_multipliers_are_exp_lambda_T(linear):
    s, flow, orbit, keep, M, C, K = linear
    m = len(keep)
    A = np.zeros((2 * m, 2 * m))
    A[:m, m:] = np.eye(m)
    A[m:, :m] = -np.linalg.solve(M, K)
    A[m:, m:] = -np.linalg.solve(M, C)
    lam = np.linalg.eigvals(A)
    exact = np.exp(lam * flow.period)
    z = lam * flow.dt
    rk4 = (1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24) ** flow.steps
    assert orbit.multipliers.size == 2 * m and orbit.trivial.size == 0  # speed law: no free rotation
    for k in np.nonzero(np.abs(exact) > 1e-2)[0]:
        got = orbit.multipliers[np.argmin(np.abs(orbit.multipliers - exact[k]))]
        assert abs(got - rk4[k]) <= 1e-6, (exact[k], got)
        assert abs(got - exact[k]) <= 1e-3, (exact[k], got)  # RK4 at 256 steps per period
    assert orbit.stable and orbit.spectral_radius == pytest.approx(np.max(np.abs(exact)), rel=1e-6)


# ---------------------------------------------------------------------- Kahraman-Singh
@pytest.fixture(scope="module")
def ks_lower():
    s = ks_system(ks_speed(0.65))
    return s, find_periodic_orbit(s, options=ShootingOptions(settle_periods=50))


def test_orbit_is_a_fixed_point_and_the_time_domain_steady_state(ks_lower):
    s, orbit = ks_lower
    y1 = orbit.flow(orbit.y0, orbit.t0)
    assert np.max(np.abs((y1 - orbit.y0) / orbit.scale)) <= 1e-8
    # a long time integration from the static equilibrium ends on it (400 periods, the B5 settle)
    y = orbit.flow(orbit.flow.initial_state(), 0.0, orbit.flow.steps * 400)
    dte = lambda yy: orbit.flow.sample_raw(yy, 0.0, 64)[1].mesh[:, 0, MO_DTE]  # noqa: E731
    d_orbit, d_time = dte(orbit.y0), dte(y)
    assert np.max(np.abs(d_orbit - d_time)) <= 1e-4 * np.ptp(d_orbit)
    X = orbit.summary()["dte_p2p"] / 2 / B0
    assert X == pytest.approx(0.0727, rel=2e-3)  # B5's linear branch
    assert orbit.stable
    # the phase is free under the motor law: one trivial multiplier, 1 to the differencing error
    assert orbit.trivial.size == 1 and abs(orbit.trivial[0] - 1) <= 1e-5


def test_shooting_rejects_bad_segments():
    s = ks_system(ks_speed(0.65))
    flow = FlowMap(s)
    with pytest.raises(ConfigError):
        find_periodic_orbit(s, flow=flow, options=ShootingOptions(segments=flow.steps + 1, settle_periods=0))


def test_multiple_shooting_gives_the_same_orbit(ks_lower):
    s, orbit = ks_lower
    o2 = find_periodic_orbit(s, y0=orbit.y0, flow=orbit.flow, scale=orbit.scale,
                             options=ShootingOptions(segments=4, settle_periods=0))  # fmt: skip
    assert np.max(np.abs((o2.y0 - orbit.y0) / orbit.scale)) <= 1e-6
    np.testing.assert_allclose(np.abs(o2.multipliers[:6]), np.abs(orbit.multipliers[:6]), atol=1e-6)


def test_threaded_jacobian_is_the_same(ks_lower):
    s, orbit = ks_lower
    from gearrotor.analysis.periodic import _Shooting

    one = _Shooting(orbit.flow, 0.0, orbit.scale, 1, 1e-6, orbit.y0)
    two = _Shooting(orbit.flow, 0.0, orbit.scale, 1, 1e-6, orbit.y0, threads=2)
    x = orbit.y0[one.free] / orbit.scale[one.free]
    np.testing.assert_array_equal(one.jacobian(x)[0], two.jacobian(x)[0])
