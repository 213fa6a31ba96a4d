"""Time-step convergence check: run with the step and with half of it, compare metrics."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence

from ..model.system import System
from ..simulation import Simulation, SimulationOptions


@dataclass(frozen=True)
class ConvergenceReport:
    """Metrics at step ``dt`` and ``dt / 2`` and their relative changes."""

    dt: float
    metrics: dict[str, float]
    metrics_half: dict[str, float]

    @property
    def relative_change(self) -> dict[str, float]:
        """|m(dt/2) - m(dt)| / |m(dt/2)| for each metric."""
        return {
            k: abs(self.metrics_half[k] - self.metrics[k]) / abs(self.metrics_half[k]) if self.metrics_half[k] else 0.0
            for k in self.metrics
        }

    def converged(self, tolerance: float = 2e-3, metric: str = "dte_rms") -> bool:
        """True if ``metric`` changes by less than ``tolerance`` (relative) when the step is halved."""
        return self.relative_change[metric] < tolerance


def convergence_check(
    system: System,
    options: SimulationOptions | None = None,
    metrics: Sequence[str] = ("dte_rms", "dte_p2p", "dte_mean", "dte_amp_fm"),
    mesh: int = 0,
) -> ConvergenceReport:
    """Simulate ``system`` at its RK4 step (default or given) and at half of it.

    Returns a :class:`ConvergenceReport`; ``report.converged()`` applies the project's
    criterion (DTE RMS changes by < 0.2 %).
    """
    from ..results.result import Result

    options = options or SimulationOptions()
    if options.solver.method != "rk4":
        options = replace(options, solver=replace(options.solver, method="rk4", dt=None))
    sim = Simulation(system, options)
    dt = sim.dt
    res = Result.from_run(sim, sim.run()).summary(mesh)
    half = Simulation(system, replace(options, solver=replace(options.solver, dt=dt / 2)))
    half._q0 = sim.equilibrium
    res_half = Result.from_run(half, half.run()).summary(mesh)
    return ConvergenceReport(dt, {k: res[k] for k in metrics}, {k: res_half[k] for k in metrics})
