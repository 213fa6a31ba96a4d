"""The compiled kernel against independent computations done here by hand."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import gearrotor as gr
from gearrotor.dynamics.assembly import NF_CHI, NF_E, NF_J, NF_M, NF_OMEGA, NF_PSI, NF_RHO, assemble
from gearrotor.dynamics.kernel import accelerations, forces, work_arrays
from gearrotor.dynamics.linear import generalized_forces, mesh_outputs, static_equilibrium
from gearrotor.mesh import kinematics as mk


def _bent_paper():
    s = gr.presets.paper(bow={"pinion_shaft": 0.05e-3, "gear_shaft": 0.03e-3})
    return replace(s, eccentricities=(gr.Eccentricity(node=16, value=20e-6, phase=1.0),))


def _random_state(asm, rng, scale=1e-5):
    q = rng.normal(scale=scale, size=asm.n_dof)
    qd = rng.normal(scale=scale * 100, size=asm.n_dof)
    return q, qd


def test_closed_form_mass_inverse_matches_a_3x3_solve():
    asm = assemble(_bent_paper())
    rng = np.random.default_rng(1)
    q, qd = _random_state(asm, rng)
    t = 0.0123
    W, f, mo = work_arrays(asm.n_nodes, asm.n_dof, 1)
    P = asm.params()
    forces(t, q, qd, P, W, f, mo)
    acc = np.empty(asm.n_dof)
    accelerations(t, qd, f, P, W, acc)
    for i in range(asm.n_nodes):
        m, J, e, chi = asm.node_f[i, [NF_M, NF_J, NF_E, NF_CHI]]
        ix, iy, it = asm.dof[i]
        phid = asm.node_f[i, NF_OMEGA] + qd[it]
        a = asm.node_f[i, NF_OMEGA] * t + q[it] + chi
        M = np.array([[m, 0, -m * e * math.sin(a)], [0, m, m * e * math.cos(a)],
                      [-m * e * math.sin(a), m * e * math.cos(a), J + m * e * e]])  # fmt: skip
        rhs = np.array([f[ix] + m * e * phid**2 * math.cos(a), f[iy] + m * e * phid**2 * math.sin(a), f[it]])
        np.testing.assert_allclose(acc[[ix, iy, it]], np.linalg.solve(M, rhs), rtol=1e-9, atol=1e-9)


def _shaft_potential(asm, t, q):
    """U of the segments and bearings (MODEL.md section 4), written out here independently."""
    phi = asm.node_f[:, NF_OMEGA] * t + q[asm.dof[:, 2]]
    a = phi + asm.node_f[:, NF_PSI]
    rho = asm.node_f[:, NF_RHO]
    wx = q[asm.dof[:, 0]] - rho * np.cos(a)
    wy = q[asm.dof[:, 1]] - rho * np.sin(a)
    U = 0.0
    for (j, k), (kl, kt, _, _) in zip(asm.seg_i, asm.seg_f):
        U += 0.5 * kl * ((wx[k] - wx[j]) ** 2 + (wy[k] - wy[j]) ** 2) + 0.5 * kt * (q[asm.dof[k, 2]] - q[asm.dof[j, 2]]) ** 2
    for i, (kx, ky, _, _) in zip(asm.brg_i, asm.brg_f):
        U += 0.5 * (kx * q[asm.dof[i, 0]] ** 2 + ky * q[asm.dof[i, 1]] ** 2)
    return U


def test_shaft_forces_are_minus_the_gradient_of_the_potential():
    """Elastic forces, bow torques included, against -dU/dq by central differences."""
    paper = gr.presets.paper()
    system = gr.System(
        shafts=(replace(paper.shafts[0], damping_coefficient=0.0),), gears=(), bearings=paper.bearings[:2], meshes=(),
        drive=gr.Drive(input_node=1, input_speed=paper.drive.input_speed), disks=(gr.Disk(6, 0.3, 1e-4),),
        bows=(gr.Bow("pinion_shaft", 0.05e-3, phase=0.7, shape="double-bend"),),
        eccentricities=(gr.Eccentricity(6, 20e-6, 1.0),), gravity=0.0,
    )  # fmt: skip
    asm = assemble(system)
    rng = np.random.default_rng(2)
    q, _ = _random_state(asm, rng)
    t = 0.004
    f = generalized_forces(asm, t, q, np.zeros(asm.n_dof))
    # no torques, no gravity, no damping -> f = -dU/dq
    grad = np.empty(asm.n_dof)
    for j in range(asm.n_dof):
        h = 1e-9 if j % 3 != 2 else 1e-7
        qp, qm = q.copy(), q.copy()
        qp[j] += h
        qm[j] -= h
        grad[j] = (_shaft_potential(asm, t, qp) - _shaft_potential(asm, t, qm)) / (2 * h)
    np.testing.assert_allclose(f, -grad, rtol=1e-5, atol=1e-6 * np.abs(f).max())


def test_gear_train_speeds_torques_and_static_mesh_forces():
    """Three shafts, two meshes: speeds from the ratios, mean loads balance, F = T / r_b."""
    a20 = math.radians(20)
    shafts = tuple(gr.Shaft.uniform(n, 5, 0.2, 0.025) for n in ("in", "mid", "out"))
    gears = (gr.Gear("g1", 3, 20, 2e-3, a20, 20e-3, 0.3, 1e-4), gr.Gear("g2", 8, 40, 2e-3, a20, 20e-3, 0.8, 6e-4),
             gr.Gear("g3", 9, 18, 2e-3, a20, 20e-3, 0.25, 0.8e-4), gr.Gear("g4", 13, 36, 2e-3, a20, 20e-3, 0.7, 5e-4))  # fmt: skip
    bearings = tuple(gr.Bearing(n, 5e8, 5e8, 1e3, 1e3) for n in (1, 5, 6, 10, 11, 15))
    meshes = (gr.Mesh("g1", "g2", 2.4e8, 4.2e8, name="m1"), gr.Mesh("g3", "g4", 2.4e8, 4.2e8, gamma0=math.radians(30), name="m2"))
    drive = gr.Drive(input_node=1, input_speed=gr.rpm(1500), input_torque=40.0, output_node=15)
    system = gr.System(shafts, gears, bearings, meshes, drive, gravity=9.81)
    w = system.shaft_speeds
    assert w[1] == pytest.approx(-w[0] * 20 / 40) and w[2] == pytest.approx(-w[1] * 18 / 36)
    assert system.output_torque == pytest.approx(40.0 * 2 * 2)
    asm = assemble(system)
    q0 = static_equilibrium(asm)
    mo = mesh_outputs(asm.healthy().static(), 0.0, q0, np.zeros(asm.n_dof))
    g1, g3 = gears[0], gears[2]
    assert mo[0, mk.MO_F] == pytest.approx(40.0 / g1.base_radius, rel=1e-9)
    assert mo[1, mk.MO_F] == pytest.approx(40.0 * 2 / g3.base_radius, rel=1e-9)
    # and the dynamic run stays in contact and carries the load on average
    r = gr.simulate(system, transient=0.02, duration=0.02)
    assert np.all(r.ds["contact"].values == 1)
    assert r.ds["mesh_force"].isel(mesh=1).mean() == pytest.approx(80.0 / g3.base_radius, rel=0.02)


@pytest.mark.parametrize("table", [False, True])
def test_static_equilibrium_has_no_damping_force_and_no_speed(table):
    """docs/model.md §8: nothing moves in the static equilibrium. With a static transmission
    error (first harmonic, or a table) turning at the nominal speed, the mesh damping force of
    its rate once entered it (a shift of 1e-4 of the solution between 2000 and 18 000 rpm, and
    a study's later cases, sharing the memoised equilibrium of the first, depended on which
    speed came first): the equilibrium must be that of an undamped mesh, at any speed."""
    def system(speed_rpm, damping):
        s = gr.presets.paper()
        te = {"static_te_table": tuple((i / 8, 3e-6 * math.cos(2 * math.pi * i / 8)) for i in range(8))} if table \
            else {"static_te": ((3e-6, 0.4),)}  # fmt: skip
        mesh = replace(s.meshes[0], damping_ratio=damping, **te)
        return replace(s, meshes=(mesh,), drive=replace(s.drive, input_speed=gr.rpm(speed_rpm)))

    slow = static_equilibrium(assemble(system(2000.0, 0.07)))
    fast = static_equilibrium(assemble(system(18000.0, 0.07)))
    undamped = static_equilibrium(assemble(system(18000.0, 0.0)))
    np.testing.assert_array_equal(slow, fast)
    np.testing.assert_allclose(fast, undamped, rtol=1e-12, atol=1e-15)
    plain = gr.presets.paper()  # and the static error does move it: the test sees it
    assert np.max(np.abs(fast - static_equilibrium(assemble(replace(plain, drive=replace(plain.drive,
                                                                 input_speed=gr.rpm(18000.0))))))) > 1e-9
