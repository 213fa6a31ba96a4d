"""Beam finite-element shafts in the time-domain model (``Shaft.model = "fe"``, preset ``paper-fe``).

Checked against :mod:`gearrotor.fe` (the same shafts assembled on their own), against the
chain kernel (the FE kernel over chain shafts must reproduce it to round-off, which tests the
bow torques and the exact eccentricity coupling), and for the mean load of a short run.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gearrotor import config, fe
from gearrotor.dynamics import linear
from gearrotor.dynamics.assembly import assemble
from gearrotor.dynamics.kernel import evaluate_rhs
from gearrotor.dynamics.shafts import BEAM_MODELS
from gearrotor.errors import ConfigError
from gearrotor.mesh import kinematics as kin
from gearrotor.model.elements import Eccentricity
from gearrotor.model.presets import paper, preset
from gearrotor.simulation import Simulation, SimulationOptions


def _decoupled(system, beam_theory="timoshenko"):
    """``system`` with a tiny mesh stiffness and no torques: the shafts vibrate on their own."""
    m = replace(system.meshes[0], k_single=1.0, k_double=1.0)
    d = replace(system.drive, input_torque=0.0, output_torque=0.0)
    return replace(system, meshes=(m,), drive=d)


def _pinion_shaft_fe(system, theory="timoshenko"):
    """The pinion shaft assembled on its own by :mod:`gearrotor.fe`, with its gear and bearings."""
    shaft = system.shafts[0]
    m = fe.assemble_shaft(shaft, BEAM_MODELS[theory])
    gear = system.gear("pinion")
    m = fe.add_disk(m, gear.node - 1, gear.mass, gear.polar_inertia)
    for b in system.bearings:
        if b.node <= shaft.n_nodes:
            m = fe.add_bearing(m, b.node - 1, b.kx, b.ky)
    return m


def test_paper_fe_is_fe_and_chain_paper_is_not():
    a = assemble(paper())
    assert not a.has_tilts and a.n_dof == 60
    b = assemble(preset("paper-fe"))
    assert b.has_tilts and b.n_dof == 100
    # x, y adjacent (the mesh reads q[ix + 1]), slopes after theta on FE nodes
    assert np.all(b.dof[:, 1] == b.dof[:, 0] + 1) and np.all(b.tilt[:, 0] == b.dof[:, 2] + 1)


@pytest.mark.parametrize("theory", ["timoshenko", "euler-bernoulli"])
def test_natural_frequencies_match_fe_analysis(theory):
    system = _decoupled(preset("paper-fe", beam_theory=theory))
    a = assemble(system)
    f_sys = linear.natural_frequencies(a)
    modes = fe.beam_modes(_pinion_shaft_fe(system, theory), None, speed=0.0)
    f_ref = np.unique(np.round(modes.frequency[modes.lateral], 6))[:4]
    assert f_ref[0] > 100.0
    for f in f_ref:
        assert np.min(np.abs(f_sys - f)) <= 1e-6 * f, (f, f_sys[:12])


def test_first_frequency_far_below_chain():
    f_chain = linear.natural_frequencies(assemble(paper()))
    f_fe = linear.natural_frequencies(assemble(preset("paper-fe")))
    first_chain = f_chain[f_chain > 1.0][0]
    first_fe = f_fe[f_fe > 1.0][0]
    assert first_chain == pytest.approx(2376.3, rel=1e-3)  # MODEL.md section 11
    assert 250.0 < first_fe < 450.0  # B6: the chain is ~9x too stiff; the beam about 7x softer here


def test_static_deflection_under_gravity():
    system = _decoupled(preset("paper-fe"))
    a = assemble(system)
    q = linear.static_equilibrium(a)
    ref_fe = _pinion_shaft_fe(system)
    ey = np.zeros(ref_fe.n_dof)
    ey[ref_fe.dof[:, fe.UY]] = 1.0
    ref = fe.static_deflection(ref_fe, -system.gravity * (ref_fe.M @ ey))
    n = system.shafts[0].n_nodes
    y = q[a.dof[:n, 1]]
    psiy = q[a.tilt[:n, 1]]
    assert np.max(np.abs(ref[ref_fe.dof[:, fe.UY]])) > 1e-8
    np.testing.assert_allclose(y, ref[ref_fe.dof[:, fe.UY]], rtol=1e-6, atol=1e-6 * np.max(np.abs(y)))
    np.testing.assert_allclose(psiy, ref[ref_fe.dof[:, fe.PSIY]], rtol=1e-6, atol=1e-6 * np.max(np.abs(psiy)))
    np.testing.assert_allclose(q[a.dof[:n, 0]], 0.0, atol=1e-6 * np.max(np.abs(y)))


@pytest.mark.parametrize("formulation", ["balanced", "unbalanced"])
def test_general_mass_solver_over_chain_shafts_equals_the_closed_form(formulation):
    """The general mass solve (inverse of M0 and Woodbury over the eccentric couplings, as for
    beam shafts) reproduces the closed-form per-node solve of the chain model."""
    system = paper(bow={"pinion_shaft": 0.05e-3, "gear_shaft": 0.02e-3})
    system = replace(system, bows=tuple(replace(b, formulation=formulation) for b in system.bows),
                     eccentricities=(Eccentricity(node=3, value=20e-6, phase=0.7),))  # fmt: skip
    base = assemble(system)
    a = assemble(system, mass_solver="general")
    assert a.n_dof == base.n_dof == 60
    rng = np.random.default_rng(1)
    nd = base.n_dof
    y = np.concatenate([rng.normal(0, 1e-5, nd), rng.normal(0, 1e-2, nd)])
    y[base.dof[:, 2]] = rng.normal(0, 1e-4, base.n_nodes)
    y[nd + base.dof[:, 2]] = rng.normal(0, 1.0, base.n_nodes)
    for t in (0.0, 1.234e-3):
        d_chain = evaluate_rhs(base, t, y)
        d_fe = evaluate_rhs(a, t, y)
        scale = np.abs(d_chain[nd:]).max()
        np.testing.assert_allclose(d_fe, d_chain, rtol=1e-9, atol=1e-9 * scale)


def test_short_run_with_pinion_bow():
    system = preset("paper-fe", bow={"pinion_shaft": 0.03e-3})
    sim = Simulation(system, SimulationOptions(transient=0.01, duration=0.01))
    out = sim.run()
    F = out.mesh[:, 0, kin.MO_F]
    dte = out.mesh[:, 0, kin.MO_DTE]
    r_ba = system.mesh_geometry(system.meshes[0]).r_ba
    assert np.all(np.isfinite(out.q))
    assert F.mean() == pytest.approx(system.drive.input_torque / r_ba, rel=2e-3)
    assert 0.0 < np.std(dte) < 20e-6


def test_config_round_trip_and_validation():
    system = preset("paper-fe", beam_theory="euler-bernoulli", fe_damping="stiffness")
    text = config.dumps(system)
    back = config.loads(text)
    back = back[0] if isinstance(back, tuple) else back
    assert [(s.model, s.beam_theory, s.fe_damping) for s in back.shafts] == [("fe", "euler-bernoulli", "stiffness")] * 2
    chain_text = config.dumps(paper())
    assert "beam_theory" not in chain_text
    bad = replace(paper(), shafts=(replace(paper().shafts[0], model="beam"), paper().shafts[1]))
    with pytest.raises(ConfigError) as err:
        bad.validate()
    assert err.value.field == "shaft[0].model"
    with pytest.raises(ConfigError) as err:
        config.loads(text.replace('beam_theory = "euler-bernoulli"', 'beam_theory = "kirchhoff"', 1))
    assert err.value.field == "shaft[0].beam_theory"


def test_stiffness_proportional_damping_ratio():
    """beta = 2 lambda / omega_1: the shaft's first bending mode on its bearings has ratio lambda."""
    system = preset("paper-fe", fe_damping="stiffness")
    a = assemble(system)
    ref = _pinion_shaft_fe(system)
    modes = fe.beam_modes(ref, None, speed=0.0)
    w1 = 2 * np.pi * modes.frequency[modes.lateral].min()
    assert a.beta["pinion_shaft"] == pytest.approx(2 * 0.025 / w1, rel=1e-6)


def test_modal_damping_ratio_on_every_free_free_mode():
    import scipy.linalg

    system = preset("paper-fe", fe_damping="modal")
    a = assemble(system)
    n = system.shafts[0].n_nodes
    lat = np.sort(np.concatenate([a.dof[:n, 0], a.dof[:n, 1], a.tilt[:n, 0], a.tilt[:n, 1]]))
    Kl, Ml, Cl = (A.toarray()[np.ix_(lat, lat)] for A in (a.K, a.M0, a.C))
    lam, phi = scipy.linalg.eigh(Kl, Ml)
    modal = phi.T @ Cl @ phi
    w = np.sqrt(np.clip(lam, 0, None))
    elastic = lam > 1e-6 * lam.max()
    assert np.sum(~elastic) == 4  # two translations, two tilts
    np.testing.assert_allclose(np.diag(modal)[elastic], 2 * 0.025 * w[elastic], rtol=1e-6)
    assert np.abs(np.diag(modal)[~elastic]).max() < 1e-6 * np.abs(modal).max()
    # the step is set by the highest frequency, not by overdamped modes
    assert linear.largest_rate(a) < 1.1 * 2 * np.pi * linear.natural_frequencies(a)[-1]


def test_element_energies_sum_to_shaft_strain_energy():
    from gearrotor.analysis.modes import eigen, element_energies

    a = assemble(preset("paper-fe"))
    q0 = linear.static_equilibrium(a)
    M, _, K = linear.linearise(a, q0)
    _, phi, _ = eigen(M, K, a.held_dof)
    parts = element_energies(a, q0, phi[:, :12])
    shaft = parts["segment_lateral"].sum(axis=0) + parts["segment_torsional"].sum(axis=0)
    full = 0.5 * np.einsum("im,ij,jm->m", phi[:, :12], a.K.toarray(), phi[:, :12])
    np.testing.assert_allclose(shaft, full, rtol=1e-9, atol=1e-12 * full.max())


def test_mixed_chain_and_fe_shafts():
    base = paper()
    system = replace(base, shafts=(replace(base.shafts[0], model="fe"), base.shafts[1]))
    a = assemble(system)
    assert a.n_dof == 80 and np.all(a.tilt[10:] == -1) and np.all(a.tilt[:10] >= 0)
    f = linear.natural_frequencies(a)
    f_fe = linear.natural_frequencies(assemble(preset("paper-fe")))
    f_chain = linear.natural_frequencies(assemble(base))
    assert f_fe[1] < f[1] < f_chain[1]


def test_shear_and_rotary_inertia_are_switchable():
    """Timoshenko below Rayleigh and shear-beam, both below Euler-Bernoulli (first bending modes)."""
    f = {t: linear.natural_frequencies(assemble(preset("paper-fe", beam_theory=t)))[1]
         for t in ("timoshenko", "rayleigh", "shear-beam", "euler-bernoulli")}  # fmt: skip
    assert f["timoshenko"] < f["rayleigh"] < f["euler-bernoulli"]
    assert f["timoshenko"] < f["shear-beam"] < f["euler-bernoulli"]
