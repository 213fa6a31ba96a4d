"""Reduced-order models (Craig-Bampton with static shifts, docs/reduction.md) against the full
model and against independent computations done here."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
import scipy.linalg

import gearrotor as gr
from gearrotor.dynamics.assembly import assemble
from gearrotor.dynamics.kernel import evaluate_rhs, record, work_arrays
from gearrotor.dynamics.layout import NF_ALPHA, NF_OMEGA
from gearrotor.dynamics.linear import static_equilibrium
from gearrotor.dynamics.reduced_linear import reduced_equilibrium
from gearrotor.dynamics.reduction import Reduction, reduce, reduced_params
from gearrotor.errors import ConfigError
from gearrotor.results.dataset import N_MESH_RECORDED


def _bent_paper():
    """Bowed (unbalanced: the bowed nodes are eccentric) pinion and gear shafts, and an
    eccentric gear."""
    s = gr.presets.paper(bow={"pinion_shaft": 0.05e-3, "gear_shaft": 0.03e-3})
    return replace(s, eccentricities=(gr.Eccentricity(node=16, value=20e-6, phase=1.0),))


def _bow_terms(asm, basis, t, q, qd, qdd=None):
    """The bow responses, their rate and (given the full accelerations) their second
    derivative, computed here from the basis' vectors and each node's actual angle."""
    th = asm.dof[basis.gnode, 2]
    nf = asm.node_f[basis.gnode]
    phi = nf[:, NF_OMEGA] * t + 0.5 * nf[:, NF_ALPHA] * t * t + q[th]
    phid = nf[:, NF_OMEGA] + nf[:, NF_ALPHA] * t + qd[th]
    c, s = np.cos(phi), np.sin(phi)
    S = c @ basis.G1 + s @ basis.G2
    Sd = (phid * c) @ basis.G2 - (phid * s) @ basis.G1
    if qdd is None:
        return S, Sd
    phidd = nf[:, NF_ALPHA] + qdd[th]
    Sdd = (-phid**2 * c - phidd * s) @ basis.G1 + (-phid**2 * s + phidd * c) @ basis.G2
    return S, Sd, Sdd


@pytest.mark.parametrize("boundary", ["nonlinear", "forces"])
@pytest.mark.parametrize("preset", ["paper", "paper-fe"])
def test_all_modes_kept_reproduces_the_full_right_hand_side(preset, boundary):
    if preset == "paper":
        s = _bent_paper()
    else:
        s = gr.model.presets.paper_fe(bow={"pinion_shaft": 0.05e-3})
        s = replace(s, eccentricities=(gr.Eccentricity(node=16, value=20e-6, phase=1.0),))
    asm = assemble(s)
    basis = reduce(asm, Reduction(cutoff=math.inf, boundary=boundary), s)
    assert basis.n_r == asm.n_dof
    assert_reduced_rhs_is_the_full_one(asm, basis, seed=3)


def assert_reduced_rhs_is_the_full_one(asm, basis, seed: int) -> None:
    """At a random state near the equilibrium, the right-hand side of a reduced model that
    keeps every mode (T square), expanded with the bow responses computed here, equals the
    full model's (1e-9 of the largest entry)."""
    rng = np.random.default_rng(seed)
    nd, nr, t = asm.n_dof, basis.n_r, 0.0137
    q = static_equilibrium(asm) + rng.normal(scale=1e-6, size=nd)
    qd = rng.normal(scale=1e-3, size=nd)
    dyf = evaluate_rhs(asm, t, np.concatenate([q, qd]))
    S, Sd, Sdd = _bow_terms(asm, basis, t, q, qd, dyf[nd:])
    Ti = np.linalg.inv(basis.T)
    yr = np.concatenate([Ti @ (q - basis.c - S), Ti @ (qd - Sd)])
    dyr = evaluate_rhs(asm, t, yr, reduced_params(asm, basis))
    acc = basis.T @ dyr[nr:] + Sdd
    assert np.max(np.abs(acc - dyf[nd:])) <= 1e-9 * np.max(np.abs(dyf[nd:]))
    assert np.max(np.abs(basis.T @ dyr[:nr] + Sd - qd)) <= 1e-9 * np.max(np.abs(qd))


@pytest.mark.parametrize(("bow", "tol"), [(0.0, 1e-8), (0.05e-3, 1e-6)])
def test_all_modes_kept_reproduces_a_full_run(bow, tol):
    """Healthy: the reduced coordinates are an affine change of the full ones, which RK4
    commutes with (to round-off). Bowed: the turning bow response makes the change nonlinear;
    the two runs then differ by RK4's truncation error in either coordinates (x 2e-8, the
    bearing forces 2e-7 of their largest value)."""
    s = gr.presets.paper(bow={"pinion_shaft": bow} if bow else None)
    opts = gr.SimulationOptions(transient=0.0, duration=0.004, sample_dt=10e-6, solver=gr.SolverOptions(dt=10e-6))
    full = gr.simulate(s, opts)
    red = gr.simulate(s, replace(opts, reduction=Reduction(cutoff=math.inf)))
    assert red.ds.attrs["reduction_n"] == 60 and red.ds.attrs["reduction_boundary"] == "nonlinear"
    for v in ("dte", "x", "y", "theta", "bearing_fx", "bearing_fy", "mesh_force"):
        a, b = full.ds[v].values, red.ds[v].values
        assert a.shape == b.shape
        assert np.max(np.abs(a - b)) <= tol * np.max(np.abs(a)), v


def test_reduced_frequencies_converge_from_above():
    """Rayleigh-Ritz: the k-th frequency of T^T K T, T^T M T is at least the k-th of K, M;
    K here is the shaft stiffness plus the bearings and the mean mesh stiffness along the
    line of action, assembled in this test."""
    s = gr.presets.paper(bow={"pinion_shaft": 0.05e-3})
    asm = assemble(s)
    K = asm.K.toarray()
    for b in range(asm.brg_i.shape[0]):
        i = asm.brg_i[b]
        K[asm.dof[i, 0], asm.dof[i, 0]] += asm.brg_f[b, 0]
        K[asm.dof[i, 1], asm.dof[i, 1]] += asm.brg_f[b, 1]
    M = asm.M0.toarray()
    full = np.sqrt(np.clip(scipy.linalg.eigvalsh(K, M), 0, None)) / (2 * np.pi)
    previous = None
    for cutoff in (3e3, 5e3, 8e3, 12e3, 20e3):
        T = reduce(asm, Reduction(cutoff=cutoff), s).T
        red = np.sqrt(np.clip(scipy.linalg.eigvalsh(T.T @ K @ T, T.T @ M @ T), 0, None)) / (2 * np.pi)
        assert np.all(red >= full[: red.size] * (1 - 1e-9) - 1e-2)  # 1e-2 Hz: round-off of the free rotation
        if previous is not None:  # more modes: lower or equal (nested bases)
            assert np.all(red[: previous.size] <= previous * (1 + 1e-9) + 1e-2)
        previous = red
    T = reduce(asm, Reduction(), s).T
    red = np.sqrt(np.clip(scipy.linalg.eigvalsh(T.T @ K @ T, T.T @ M @ T), 0, None)) / (2 * np.pi)
    nz = full > 1.0  # the free rotation
    k = np.nonzero(nz)[0][:6]
    assert np.all(np.abs(red[k] / full[k] - 1) < 0.025)


def test_rigid_bow_is_held_exactly_and_strains_nothing():
    s = replace(gr.presets.paper(bow={"pinion_shaft": 0.05e-3}), gravity=0.0)
    asm = assemble(s)
    basis = reduce(asm, Reduction(), s)
    P = reduced_params(asm, basis)
    nd, nr = asm.n_dof, basis.n_r
    W, f, mo = work_arrays(asm.n_nodes, nd, asm.mesh_i.shape[0])
    out = (np.zeros((1, nd)), np.zeros((1, nd)), np.zeros((1, max(asm.mesh_i.shape[0], 1), N_MESH_RECORDED)),
           np.zeros((1, asm.brg_i.shape[0], 2)))  # fmt: skip
    pinion = np.nonzero(asm.node_shaft == 0)[0]
    omega = asm.node_f[pinion[0], NF_OMEGA]
    for t in (0.0, 0.0031, 0.0117):
        # the boundary DOF on the bow turned by omega t (the boundary angles are 0), no modes
        y = np.zeros(2 * nr)
        for k, d in enumerate(basis.boundary):
            i, comp = divmod(int(d), 3)
            if asm.node_shaft[i] == 0 and comp < 2:
                b0x, b0y = asm.bow0[i, 0], asm.bow0[i, 1]
                c, sn = math.cos(omega * t), math.sin(omega * t)
                y[k] = c * b0x - sn * b0y if comp == 0 else sn * b0x + c * b0y
        record(t, y, P, W, f, mo, *out, 0, True, P.red_kind)
        q = out[0][0]
        # the bow turned by each node's angle (the torque's static wind-up turns the interior ones)
        phis = omega * t + q[asm.dof[pinion, 2]]
        b = np.zeros(nd)
        for k, i in enumerate(pinion):
            b0x, b0y = asm.bow0[i, 0], asm.bow0[i, 1]
            b[asm.dof[i, 0]] = math.cos(phis[k]) * b0x - math.sin(phis[k]) * b0y
            b[asm.dof[i, 1]] = math.sin(phis[k]) * b0x + math.cos(phis[k]) * b0y
        lat = asm.dof[pinion, :2].ravel()
        assert np.max(np.abs(q[lat] - b[lat])) <= 1e-9 * np.max(np.abs(b))
        elastic = asm.K @ (q - b)  # what the shaft feels
        assert np.max(np.abs(elastic[lat])) <= 1e-9 * np.max(np.abs(asm.K @ b))


def test_reduced_equilibrium_is_the_full_one():
    s = _bent_paper()
    asm = assemble(s)
    q0 = static_equilibrium(asm)
    for boundary in ("nonlinear", "forces"):
        basis = reduce(asm, Reduction(boundary=boundary), s)
        q_r = reduced_equilibrium(asm, basis, q0)
        assert np.max(np.abs(basis.expand(q_r) - q0)) <= 1e-9 * np.max(np.abs(q0))


def test_cases_of_a_study_share_the_reduced_equilibrium():
    """The reduced equilibrium is memoised by the healthy system and the basis: a case that
    changes only the bow reuses it, and starts from the state computed from scratch."""
    from gearrotor.dynamics.reduced_linear import reduced_initial_state
    from gearrotor.simulation import _REDUCED_EQUILIBRIA, Simulation

    opts = gr.SimulationOptions(transient=0.0, duration=0.001, reduction=Reduction())
    _REDUCED_EQUILIBRIA.clear()
    a = Simulation(_bent_paper(), opts)
    y_a = a.initial_state()
    b = Simulation(gr.presets.paper(bow={"pinion_shaft": 0.03e-3, "gear_shaft": 0.01e-3}), opts)
    y_b = b.initial_state()
    assert (_REDUCED_EQUILIBRIA.misses, _REDUCED_EQUILIBRIA.hits) == (1, 1)
    for sim, y in ((a, y_a), (b, y_b)):
        fresh = reduced_initial_state(sim.assembly, sim.basis, sim.equilibrium)
        np.testing.assert_array_equal(y, fresh)
    assert not np.array_equal(y_a, y_b)  # the bow responses' projections differ
    c = Simulation(gr.presets.paper(kinematics="linear"), opts)  # another healthy system: its own
    c.initial_state()
    assert _REDUCED_EQUILIBRIA.misses == 2


def test_default_reduction_matches_the_full_model_on_the_paper_case():
    """The 0.05 mm case over one pinion revolution after 0.06 s, both sampled at 30 us: the
    full model at its 10 us step, the reduced one at its own (15 us: 80 per mesh period)."""
    s = gr.presets.paper(bow={"pinion_shaft": 0.05e-3})
    opts = gr.SimulationOptions(transient=0.06, duration=0.03, sample_dt=30e-6)
    sim = gr.Simulation(s, replace(opts, reduction=Reduction()))
    assert sim.basis.cutoff == pytest.approx(6 * s.mesh_geometry(s.meshes[0]).mesh_frequency)
    assert sim.dt == pytest.approx(15e-6)
    full = gr.simulate(s, opts)
    red = gr.simulate(s, replace(opts, reduction=Reduction()))
    assert float(full.ds.attrs["dt"]) == pytest.approx(10e-6) and float(red.ds.attrs["dt"]) == pytest.approx(15e-6)
    a, b = full.summary(), red.summary()
    assert abs(b["dte_rms"] / a["dte_rms"] - 1) < 0.005
    assert abs(b["dte_amp_fm"] / a["dte_amp_fm"] - 1) < 0.01
    assert abs(b["dte_amp_fa"] / a["dte_amp_fa"] - 1) < 0.01
    assert red.ds["x"].shape == full.ds["x"].shape  # the full node layout


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [({"cutoff": -1.0}, "reduction.cutoff"), ({"cutoff": float("nan")}, "reduction.cutoff"),
     ({"cutoff": "5 kHz"}, "reduction.cutoff"), ({"boundary": "all"}, "reduction.boundary"),
     ({"harmonics": 0.0}, "reduction.harmonics")],
)  # fmt: skip
def test_bad_reduction_names_the_field(kwargs, field):
    with pytest.raises(ConfigError) as e:
        Reduction(**kwargs)
    assert e.value.field == field


def test_bad_reduction_option():
    with pytest.raises(ConfigError) as e:
        gr.SimulationOptions(reduction="5 kHz")
    assert e.value.field == "simulation.reduction"
    with pytest.raises(ConfigError) as e:
        Reduction.parse("fast")
    assert e.value.field == "reduction"


def test_configuration_key_round_trips():
    from gearrotor.config import dumps, loads

    s = gr.presets.paper()
    for red in (None, Reduction(), Reduction(cutoff=12e3, boundary="forces"), Reduction(cutoff=math.inf)):
        _, opts = loads(dumps(s, gr.SimulationOptions(reduction=red)))
        assert opts.reduction == red
    text = dumps(s, gr.SimulationOptions())
    assert loads(text.replace("[simulation]", '[simulation]\nreduction = "auto"'))[1].reduction == Reduction()
    _, opts = loads(text.replace("[simulation]", '[simulation]\nreduction = {cutoff = "5 kHz"}'))
    assert opts.reduction == Reduction(cutoff=5000.0)
    for bad, field in (('"fast"', "simulation.reduction"), ('{cutoff = "5 m"}', "simulation.reduction.cutoff"),
                       ('{boundary = "all"}', "simulation.reduction.boundary"),
                       ('{cutoff = "-5 Hz"}', "simulation.reduction.cutoff"),
                       ('{cut = "5 kHz"}', "simulation.reduction.cut")):  # fmt: skip
        with pytest.raises(ConfigError) as e:
            loads(text.replace("[simulation]", f"[simulation]\nreduction = {bad}"))
        assert e.value.field == field, bad


def test_simulate_takes_the_reduction_by_name():
    s = gr.presets.paper(bow={"pinion_shaft": 0.05e-3})
    res = gr.simulate(s, transient=0.0, duration=0.0006, sample_dt=30e-6, reduction="auto")
    assert res.ds.attrs["reduction_n"] == 8 and res.ds.attrs["reduction_cutoff"] == pytest.approx(5000.0)
    assert "reduction_n" not in gr.simulate(s, transient=0.0, duration=0.0006, sample_dt=30e-6, reduction="none").ds.attrs
    with pytest.raises(ConfigError):
        gr.simulate(s, transient=0.0, duration=0.0006, reduction="fast")
