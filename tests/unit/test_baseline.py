"""The SciPy baseline of the benchmark (gearrotor.benchmarks.baseline) against the compiled kernel."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import gearrotor as gr
from gearrotor.benchmarks.baseline import BaselineModel, simulate_baseline
from gearrotor.dynamics.assembly import assemble
from gearrotor.dynamics.kernel import evaluate_rhs
from gearrotor.dynamics.linear import mesh_outputs
from gearrotor.mesh import kinematics as mk


def _system(kinematics="involute", **drive):
    s = gr.presets.paper(kinematics=kinematics, bow={"pinion_shaft": 0.05e-3, "gear_shaft": 0.03e-3})
    s = replace(s, eccentricities=(gr.Eccentricity(node=16, value=20e-6, phase=1.0),))
    if drive:
        s = replace(s, drive=replace(s.drive, **drive))
    assert s.gravity > 0
    return s


def _random_state(model, rng, contact):
    """A random state (x, y ~ 1e-5 m, theta ~ 1e-3 rad, rates ~ 1e-2) with delta put in a region."""
    n = model.ndof
    q = rng.normal(scale=1e-5, size=n)
    q[2::3] = rng.normal(scale=1e-3, size=model.n)
    qd = rng.normal(scale=1e-2, size=n)
    t = rng.uniform(0.0, 0.01)
    ms = model.meshes[0]
    out = model.mesh_force(ms, t, q, qd)
    # delta is linear in theta_a (slope sigma r_ba): move it to the wanted region
    target = {1: out["b"] + 8e-6, 0: 0.3 * out["b"], -1: -out["b"] - 8e-6}[contact]
    q[3 * ms.node_a + 2] += (target - out["delta"]) / (ms.sigma * ms.r_ba)
    y = np.concatenate((q, qd))
    assert model.mesh_outputs(t, y)[0]["contact"] == contact
    return t, y


def _assert_same(model, asm, t, y):
    ref = evaluate_rhs(asm, t, y)
    got = model.rhs(t, y)
    nd = model.ndof
    np.testing.assert_array_equal(got[:nd], ref[:nd])
    acc, acc_ref = got[nd:], ref[nd:]
    for block in (slice(0, nd, 3), slice(1, nd, 3), slice(2, nd, 3)):  # x, y, theta accelerations
        r = acc_ref[block]
        np.testing.assert_allclose(acc[block], r, rtol=1e-9, atol=1e-11 * np.abs(r).max())


@pytest.mark.parametrize("contact", [1, 0, -1], ids=["drive", "separated", "back"])
def test_rhs_matches_the_compiled_kernel(contact):
    system = _system()
    asm = assemble(system)
    model = BaselineModel(system)
    rng = np.random.default_rng(100 + contact)
    for _ in range(6):
        t, y = _random_state(model, rng, contact)
        _assert_same(model, asm, t, y)
        # the mesh quantities too
        mo = mesh_outputs(asm, t, y[: model.ndof], y[model.ndof :])[0]
        out = model.mesh_outputs(t, y)[0]
        for key, col in (("delta", mk.MO_DTE), ("b", mk.MO_B), ("F", mk.MO_F), ("k", mk.MO_K), ("delta_dot", mk.MO_DTED)):
            assert out[key] == pytest.approx(mo[col], rel=1e-9, abs=1e-15)
        assert out["contact"] == mo[mk.MO_CONTACT]


def test_rhs_matches_in_both_stiffness_regions():
    system = _system()
    asm = assemble(system)
    model = BaselineModel(asm)
    rng = np.random.default_rng(7)
    seen = set()
    for _ in range(12):
        t, y = _random_state(model, rng, 1)
        seen.add(model.mesh_outputs(t, y)[0]["k"])
        _assert_same(model, asm, t, y)
    assert seen == {model.meshes[0].k_single, model.meshes[0].k_double}


@pytest.mark.parametrize(
    "kinematics, drive",
    [("paper", {}), ("linear", {}), ("involute", {"law": "motor", "motor_slope": 0.1}), ("involute", {"law": "speed"})],
)
def test_rhs_matches_for_other_kinematics_and_drive_laws(kinematics, drive):
    system = _system(kinematics, **drive)
    asm = assemble(system)
    model = BaselineModel(asm)
    rng = np.random.default_rng(3)
    for contact in (1, 0, -1):
        t, y = _random_state(model, rng, contact)
        _assert_same(model, asm, t, y)


def test_static_flag_matches():
    asm = assemble(_system()).static()
    model = BaselineModel(asm)
    rng = np.random.default_rng(5)
    t, y = _random_state(BaselineModel(assemble(_system())), rng, -1)  # delta < -b: drive contact imposed
    assert model.mesh_outputs(t, y)[0]["contact"] == 1
    _assert_same(model, asm, t, y)


def test_short_run_agrees_with_rk4():
    """2 ms from the static equilibrium: DOP853 on the baseline against gearrotor's RK4 on the DTE."""
    system = _system()
    span, dt_s = 2e-3, 2.5e-5
    sim = gr.Simulation(system, gr.SimulationOptions(transient=0.0, duration=span, sample_dt=dt_s))
    y0 = sim.initial_state()
    ref = sim.run()
    t, y, stats = simulate_baseline(system, (0.0, span - dt_s), y0, dt_s)
    np.testing.assert_allclose(t, ref.time, rtol=0, atol=1e-15)
    assert stats["rhs_evaluations"] > 0 and stats["wall_time"] > 0
    model = BaselineModel(system)
    delta = np.array([model.mesh_outputs(tk, yk)[0]["delta"] for tk, yk in zip(t, y)])
    delta_ref = ref.mesh[:, 0, mk.MO_DTE]
    assert np.all(ref.mesh[:, 0, mk.MO_CONTACT] == 1)
    # against the size of the DTE and of its swing over the run (the bow's transient); the difference
    # (~5e-9 m) is RK4's error at its default step: a DOP853 run at rtol 1e-10 sits 3e-11 m from this one
    err = np.abs(delta - delta_ref).max()
    assert err < 1e-3 * np.abs(delta_ref).max()
    assert err < 1e-3 * np.ptp(delta_ref)
