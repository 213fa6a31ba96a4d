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
    assert rep.dt == pytest.approx(10e-6)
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


@pytest.mark.slow
def test_locating_the_stiffness_switches_restores_the_order():
    """Healthy case (its switches fall on one phase of the step grid): located at 5 us is closer
    to a converged run than stepped over at 1.25 us."""
    system = gr.presets.paper()
    opts = dict(transient=0.05, duration=0.06, sample_dt=5e-6)
    conv = gr.simulate(system, gr.SimulationOptions(**opts, solver=gr.SolverOptions(dt=0.625e-6))).summary()
    located = gr.simulate(system, gr.SimulationOptions(**opts, solver=gr.SolverOptions(dt=5e-6))).summary()
    stepped = gr.simulate(system, gr.SimulationOptions(**opts, solver=gr.SolverOptions(dt=1.25e-6, locate_switches=False))).summary()
    for key in ("dte_rms", "dte_amp_fm"):
        err_located = abs(located[key] / conv[key] - 1)
        err_stepped = abs(stepped[key] / conv[key] - 1)
        assert err_located < 1e-4, key
        assert err_located < err_stepped, key
