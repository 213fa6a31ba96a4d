"""Drive laws (MODEL.md section 6): torque, motor, speed."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import gearrotor as gr
from gearrotor.results.metrics import mean_speed

BOW = {"pinion_shaft": 0.05e-3}
OPTS = gr.SimulationOptions(transient=0.1, duration=0.06)


def _with_drive(**kw):
    s = gr.presets.paper(bow=BOW)
    return replace(s, drive=replace(s.drive, **kw))


def test_speed_law_holds_the_input_angle():
    r = gr.simulate(_with_drive(law="speed"), OPTS)
    assert np.all(r.ds["theta"].sel(node=1).values == 0.0)
    assert mean_speed(r.ds, 1) == pytest.approx(gr.rpm(2000), abs=1e-12)
    # the rest of the train still vibrates
    assert r.summary()["dte_rms"] > 1e-6


def test_motor_law_damps_the_rigid_body_speed_offset():
    """Under 'torque' the bow leaves a speed offset (REFERENCE.md: +0.565 rad/s); a motor slope removes it."""
    torque = gr.simulate(_with_drive(law="torque"), OPTS).summary()["speed_offset_a"]
    motor = gr.simulate(_with_drive(law="motor", motor_slope=0.1), OPTS).summary()["speed_offset_a"]
    assert torque == pytest.approx(0.565, abs=0.02)
    assert abs(motor) < 0.05 * abs(torque)


def test_input_torque_sets_the_mean_mesh_force():
    for t_in in (20.0, 50.0):
        s = replace(_with_drive(input_torque=t_in, output_torque=None))
        r = gr.simulate(s, OPTS)
        r_ba = s.gear("pinion").base_radius
        assert float(r.ds["mesh_force"].mean()) == pytest.approx(t_in / r_ba, rel=5e-3)


def test_default_step_follows_a_stiff_motor_damper():
    """A large motor slope on the light input node is a fast real eigenvalue: the step shrinks, the run stays stable."""
    sim = gr.Simulation(_with_drive(law="motor", motor_slope=5.0), gr.SimulationOptions(transient=0.0, duration=0.002))
    rate = 5.0 / sim.assembly.node_f[0, 1]  # c_d / J of node 1, 1/s
    assert sim.largest_rate == pytest.approx(rate, rel=0.05)
    assert sim.dt * sim.largest_rate < 2.78  # inside RK4's stability region
    sim.run()


def test_a_nominal_speed_ramp_is_only_a_change_of_coordinates_under_the_torque_law():
    """phi = omega t + alpha t^2/2 + theta: with free (torque-driven) rotation the physical motion
    must not depend on the ramp chosen for the nominal angle (this checks the alpha terms of the
    equations of motion, eccentricity couplings included)."""
    base = gr.presets.paper(bow={"pinion_shaft": 0.05e-3, "gear_shaft": 0.03e-3})
    base = replace(base, eccentricities=(gr.Eccentricity(16, 30e-6, 0.5), gr.Eccentricity(3, 20e-6, 2.0)))
    opts = gr.SimulationOptions(transient=0.0, duration=0.02, sample_dt=5e-6)
    plain = gr.simulate(base, opts).ds
    ramp = 400.0  # rad/s^2
    ramped = gr.simulate(replace(base, drive=replace(base.drive, speed_ramp=ramp)), opts).ds
    t = plain["time"].values
    phi_plain = plain["nominal_speed"].values * t[:, None] + plain["theta"].values
    phi_ramped = (ramped["nominal_speed"].values * t[:, None] + 0.5 * ramped["nominal_acceleration"].values * t[:, None] ** 2
                  + ramped["theta"].values)  # fmt: skip
    np.testing.assert_allclose(phi_ramped, phi_plain, rtol=0, atol=1e-9)
    np.testing.assert_allclose(ramped["dte"].values, plain["dte"].values, rtol=0, atol=1e-10)
    np.testing.assert_allclose(ramped["x"].values, plain["x"].values, rtol=0, atol=1e-11)


def test_speed_law_follows_the_ramp():
    s = gr.presets.paper()
    ramp = -gr.rpm(1000) / 0.1  # 2000 -> 1000 rpm over 0.1 s
    sim = replace(s, drive=replace(s.drive, law="speed", speed_ramp=ramp))
    r = gr.simulate(sim, gr.SimulationOptions(transient=0.0, duration=0.1, sample_dt=10e-6)).ds
    t = r["time"].values
    assert np.all(r["theta"].sel(node=1).values == 0.0)
    # the mesh position advances at z_a omega(t) / 2 pi: count the mesh cycles
    s_pos = np.unwrap(r["mesh_position"].isel(mesh=0).values * 2 * np.pi) / (2 * np.pi)
    expected = 25 * (gr.rpm(2000) * t[-1] + 0.5 * ramp * t[-1] ** 2) / (2 * np.pi)
    assert s_pos[-1] - s_pos[0] == pytest.approx(expected, rel=1e-3)
    with pytest.raises(gr.ConfigError, match="speed_ramp"):
        gr.simulate(sim, gr.SimulationOptions(transient=0.0, duration=0.3))


def test_static_transmission_error_appears_in_the_rotational_te():
    """Quasi-static, constant mesh stiffness: delta - b = F/k is constant, so TE = const + e_s(s),
    the constant being the TE of the same gears without e_s."""
    s = gr.presets.paper()
    m = replace(s.meshes[0], k_single=3.6e8, k_double=3.6e8, static_te=((2e-6, 0.3), (0.5e-6, -1.0)))
    slow = replace(s, meshes=(m,), drive=replace(s.drive, law="speed", input_speed=gr.rpm(10)), gravity=0.0)
    r = gr.simulate(slow, gr.SimulationOptions(transient=0.0, duration=0.06, sample_dt=1e-4)).ds
    s_pos = r["mesh_position"].isel(mesh=0).values
    e_s = 2e-6 * np.cos(2 * np.pi * s_pos + 0.3) + 0.5e-6 * np.cos(4 * np.pi * s_pos - 1.0)
    te = r["te"].isel(mesh=0).values
    resid = te - e_s
    assert np.ptp(resid[100:]) < 0.01 * np.ptp(e_s)
    plain = gr.simulate(replace(slow, meshes=(replace(m, static_te=()),)),
                        gr.SimulationOptions(transient=0.0, duration=0.06, sample_dt=1e-4)).ds  # fmt: skip
    assert np.mean(resid[100:]) == pytest.approx(float(plain["te"].isel(mesh=0)[100:].mean()), rel=1e-3)


def test_motor_and_load_inertias_set_the_torsional_boundary_conditions():
    """Rotor inertias at the input and output nodes: with a huge motor inertia the input end is
    effectively held, so the torsional modes approach those of the `speed` law; the inertias are
    added to the nodes and round-trip through the config."""
    from gearrotor.config import dumps, loads
    from gearrotor.dynamics.assembly import NF_J, assemble

    s = gr.presets.paper()
    rig = replace(s, drive=replace(s.drive, input_inertia=1e3, output_inertia=2e-3))
    a0, a1 = assemble(s), assemble(rig)
    assert a1.node_f[0, NF_J] - a0.node_f[0, NF_J] == pytest.approx(1e3)
    assert a1.node_f[10, NF_J] - a0.node_f[10, NF_J] == pytest.approx(2e-3)
    held = replace(s, drive=replace(s.drive, law="speed", output_inertia=2e-3))
    f_rig = gr.Simulation(rig).natural_frequencies
    f_held = gr.Simulation(held).natural_frequencies
    # torque law with a 1000 kg m^2 motor: rigid mode near 0, the rest as with the input held
    np.testing.assert_allclose(f_rig[1:8], f_held[:7], rtol=1e-4)
    assert loads(dumps(rig))[0] == rig


def test_tabulated_static_te_matches_the_same_harmonics():
    """A static TE given as a table of one harmonic gives the TE of the harmonic form (to the
    table's interpolation error), and both round-trip through the config."""
    from gearrotor.config import dumps, loads

    s = gr.presets.paper()
    base = replace(s, drive=replace(s.drive, law="speed", input_speed=gr.rpm(30)), gravity=0.0)
    m0 = replace(s.meshes[0], k_single=3.6e8, k_double=3.6e8)
    harm = replace(base, meshes=(replace(m0, static_te=((3e-6, 0.4),)),))
    opts = gr.SimulationOptions(transient=0.005, duration=0.03, sample_dt=5e-5)
    te_h = gr.simulate(harm, opts).ds["te"].values

    def tabulated(n):
        q = np.linspace(0.0, 1.0, n, endpoint=False)
        return replace(base, meshes=(replace(m0, static_te_table=tuple(zip(q, 3e-6 * np.cos(2 * np.pi * q + 0.4)))),))

    err = {n: np.max(np.abs(gr.simulate(tabulated(n), opts).ds["te"].values - te_h)) for n in (64, 256)}
    # linear interpolation error of a cosine falls as 1/n^2 (table resampled on 256 points)
    assert err[256] < 1e-3 * 3e-6
    assert err[64] / err[256] > 8
    tab = tabulated(64)
    assert loads(dumps(tab))[0] == tab
    with pytest.raises(gr.ConfigError, match="static_te_table_s"):
        replace(base, meshes=(replace(m0, static_te_table=((0.5, 1e-6), (0.2, 0.0))),)).validate()
