"""Torsional inertia of beam shafts and mesh refinement (issue 8).

Reference values are those of the same system with every element split in four
(:func:`gearrotor.model.refine.refine`), and closed forms of a free-free rod.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
import scipy.linalg

import gearrotor as gr
from gearrotor.dynamics.assembly import assemble
from gearrotor.dynamics.linear import linearise, static_equilibrium
from gearrotor.model.refine import refine


def torsion_frequencies(system: gr.System, n: int = 8) -> np.ndarray:
    """The lowest ``n`` elastic modes whose kinetic energy is mostly torsional (Hz)."""
    a = assemble(system)
    M, _, K = linearise(a, static_equilibrium(a))
    keep = np.array([i for i in range(a.n_dof) if i != a.held_dof])
    Mk, Kk = M[np.ix_(keep, keep)], K[np.ix_(keep, keep)]
    lam, V = scipy.linalg.eigh(0.5 * (Kk + Kk.T), Mk)
    th = np.isin(keep, a.dof[:, 2])
    frac = np.einsum("im,ij,jm->m", V[th], Mk[np.ix_(th, th)], V[th])
    f = np.sqrt(np.clip(lam, 0, None)) / (2 * math.pi)
    return f[(frac > 0.5) & (f > 1.0)][:n]


@pytest.fixture(scope="module")
def paper_fe_torsion():
    s = gr.presets.preset("paper-fe", kinematics="linear")
    mixed = replace(s, shafts=tuple(replace(sh, torsion_mass="mixed") for sh in s.shafts))
    return {"consistent": torsion_frequencies(s), "mixed": torsion_frequencies(mixed),
            "fine": torsion_frequencies(refine(s, 4))}  # fmt: skip


def test_consistent_torsion_of_paper_fe_against_four_times_finer_elements(paper_fe_torsion):
    f, fine = paper_fe_torsion["consistent"], paper_fe_torsion["fine"]
    # consistent mass converges from above: the two lowest (4.8, 5.0 kHz) within 0.5 %
    assert np.all(f > fine)
    np.testing.assert_allclose(f[:2], fine[:2], rtol=5e-3)


def test_mixed_torsion_of_paper_fe_against_four_times_finer_elements(paper_fe_torsion):
    f, fine = paper_fe_torsion["mixed"], paper_fe_torsion["fine"]
    # the average of lumped and consistent: the six lowest (up to 14.5 kHz) within 0.5 %
    np.testing.assert_allclose(f[:6], fine[:6], rtol=5e-3)
    assert np.max(np.abs(f[:6] / fine[:6] - 1)) < np.max(np.abs(paper_fe_torsion["consistent"][:6] / fine[:6] - 1))


@pytest.mark.parametrize("torsion_mass, order", [("consistent", 2), ("lumped", 2), ("mixed", 4)])
def test_free_free_rod_converges_at_the_order_of_its_mass(torsion_mass, order):
    """Torsion of a free-free rod: f_k = k c / (2 L), c = sqrt(G / rho); the error falls as h^order."""
    mat = gr.Material(2.06e11, 7.92e10, 7850.0)
    L, d = 1.0, 0.05
    exact = math.sqrt(mat.shear_modulus / mat.density) / (2 * L)
    errs = []
    for n_el in (8, 16):
        shaft = gr.Shaft.uniform("rod", n_el + 1, L, d, material=mat, damping_coefficient=0.0, model="fe",
                                 fe_damping="none", torsion_mass=torsion_mass)  # fmt: skip
        a = assemble(gr.System((shaft,), (), (gr.Bearing(1, 1e9, 1e9), gr.Bearing(n_el + 1, 1e9, 1e9)), (),
                               gr.Drive(input_node=1, input_speed=1e-6), gravity=0.0))  # fmt: skip
        th = a.dof[:, 2]
        lam = scipy.linalg.eigh(a.K.toarray()[np.ix_(th, th)], a.M0.toarray()[np.ix_(th, th)], eigvals_only=True)
        f1 = math.sqrt(lam[1]) / (2 * math.pi)  # lam[0]: the free rotation
        errs.append(abs(f1 / exact - 1))
    assert errs[0] / errs[1] == pytest.approx(2**order, rel=0.1)


def test_refine_keeps_every_part_in_place():
    s = gr.presets.paper(bow={"pinion_shaft": 0.03e-3})
    r = refine(s, 3)
    assert r.n_nodes == 2 * (9 * 3 + 1)
    for old, new in zip(s.gears, r.gears):
        si = s.shaft_of_node(old.node)
        z_old = s.shafts[si].node_positions[old.node - s.shaft_first_node[si]]
        z_new = r.shafts[si].node_positions[new.node - r.shaft_first_node[si]]
        assert z_new == pytest.approx(z_old, abs=1e-15)
    assert [b.node for b in r.bearings] == [4, 28, 32, 56]
    assert (r.drive.input_node, r.drive.output_node) == (1, 29)
    # the chain's static state and speeds do not depend on the numbering
    assert r.shaft_speeds == s.shaft_speeds
    with pytest.raises(gr.ConfigError, match="factor"):
        refine(s, 0)
