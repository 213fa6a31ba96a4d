"""What to simulate and how: the options of a run, below the configuration and the engine."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .errors import ConfigError
from .dynamics.reduction import Reduction
from .solvers.base import SolverOptions


@dataclass(frozen=True)
class SimulationOptions:
    """What to simulate and how.

    Parameters
    ----------
    transient : float
        Time simulated and discarded before recording (s).
    duration : float
        Recorded steady-state time (s).
    sample_dt : float
        Output interval (s). The default, 10 us (100 kHz, 120 samples per mesh period of the
        paper preset, above 3 times its highest natural frequency), keeps the DTE peak-to-peak
        within 0.1 % of a 2.5 us sampling; 20 us misses the peaks of the healthy case by 9 %.
    solver : SolverOptions
        Integrator and its step or tolerances.
    with_velocity : bool
        Also record the velocities of every DOF.
    reduction : Reduction or None
        Integrate a reduced-order model of the linear structure (Craig-Bampton,
        :class:`~gearrotor.dynamics.reduction.Reduction`, docs/reduction.md) instead of the
        full one; the results keep the full node layout. ``None``: the full model.
    """

    transient: float = 0.2
    duration: float = 0.36
    sample_dt: float = 10e-6
    solver: SolverOptions = field(default_factory=SolverOptions)
    with_velocity: bool = False
    reduction: Reduction | None = None

    def __post_init__(self):
        for key in ("transient",):
            v = getattr(self, key)
            if not (math.isfinite(v) and v >= 0):
                raise ConfigError(f"simulation.{key}", f"must be a time >= 0 in s, got {v!r}")
        for key in ("duration", "sample_dt"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"simulation.{key}", f"must be a positive time in s, got {v!r}")
        if self.reduction is not None and not isinstance(self.reduction, Reduction):
            raise ConfigError("simulation.reduction", f"expected a Reduction or None, got {self.reduction!r}")
        if self.sample_dt > self.duration:
            raise ConfigError("simulation.sample_dt", "the output interval is longer than the recorded duration")

    @property
    def n_samples(self) -> int:
        """Number of recorded samples."""
        return int(round(self.duration / self.sample_dt))


__all__ = ["Reduction", "SimulationOptions", "SolverOptions"]
