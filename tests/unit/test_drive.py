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
