"""The default time step converges the paper cases (DTE RMS changes < 0.2 % when halved)."""

from __future__ import annotations

import pytest

import gearrotor as gr
from gearrotor.solvers.convergence import convergence_check


@pytest.mark.slow
@pytest.mark.parametrize("bow", [{}, {"pinion_shaft": 0.05e-3}], ids=["healthy", "pinion-0.05mm"])
def test_default_step_is_converged(bow):
    opts = gr.SimulationOptions(transient=0.1, duration=0.12)
    rep = convergence_check(gr.presets.paper(bow=bow), opts)
    assert rep.dt == pytest.approx(1.25e-6)
    assert rep.converged(2e-3)
    assert rep.relative_change["dte_p2p"] < 1e-2
    assert rep.relative_change["dte_amp_fm"] < 1e-3


@pytest.mark.slow
def test_adaptive_solver_agrees_with_rk4():
    system = gr.presets.paper(bow={"pinion_shaft": 0.03e-3})
    base = gr.SimulationOptions(transient=0.05, duration=0.03)
    rk4 = gr.simulate(system, base).summary()
    dp = gr.simulate(system, gr.SimulationOptions(transient=0.05, duration=0.03, solver=gr.SolverOptions("dopri5", rtol=1e-8))).summary()
    for key in ("dte_rms", "dte_mean", "dte_amp_fm"):
        assert dp[key] == pytest.approx(rk4[key], rel=2e-3), key


def test_too_large_step_stops_with_a_clear_error():
    opts = gr.SimulationOptions(transient=0.0, duration=0.01, sample_dt=2e-5, solver=gr.SolverOptions(dt=2e-5))
    with pytest.raises(gr.SimulationError, match="time step .* too large"):
        gr.simulate(gr.presets.paper(), opts)
