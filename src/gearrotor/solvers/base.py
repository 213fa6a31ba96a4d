"""The solver interface and the default time step.

A solver advances the state over a whole number of output samples and writes the outputs. It
runs in compiled code; the Python loop around it only splits the run into chunks (for the
progress bar and for the divergence check).
"""

from __future__ import annotations

import math
from dataclasses import dataclass


from ..errors import ConfigError

SOLVERS = ("rk4", "dopri5")


@dataclass(frozen=True)
class SolverOptions:
    """How to integrate.

    Parameters
    ----------
    method : str
        ``"rk4"`` (fixed step, the default) or ``"dopri5"`` (adaptive Dormand-Prince 5(4)).
    dt : float or None
        Fixed step for ``rk4`` (s); ``None`` derives it from the model, see :func:`default_time_step`.
    rtol, atol : float
        Tolerances of ``dopri5``.
    locate_switches : bool
        End steps at the mesh-stiffness switches instead of stepping over them (keeps RK4's
        order across the jumps; see :mod:`gearrotor.solvers.rk4`).
    locate_contacts : bool
        ``rk4`` only: also end steps at the contact changes of the meshes (drive flank,
        separated, back flank), located in the step by regula falsi, so that the mesh damper's
        force jump falls between steps: the discrete flow is then continuous in the initial
        state (the periodic-orbit solvers' default, :class:`~gearrotor.analysis.ShootingOptions`);
        off by default in the time domain, whose validated results step over them.
    """

    method: str = "rk4"
    dt: float | None = None
    rtol: float = 1e-7
    atol: float = 1e-12
    locate_switches: bool = True
    locate_contacts: bool = False

    def __post_init__(self):
        if self.method not in SOLVERS:
            raise ConfigError("simulation.solver", f"unknown solver {self.method!r}; expected one of {SOLVERS}")
        if self.dt is not None and not (math.isfinite(self.dt) and self.dt > 0):
            raise ConfigError("simulation.dt", f"must be a positive time step in s or 'auto', got {self.dt!r}")
        for key in ("rtol", "atol"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"simulation.{key}", f"must be a positive number, got {v!r}")
        for key in ("locate_switches", "locate_contacts"):
            if not isinstance(getattr(self, key), bool):
                raise ConfigError(f"simulation.{key}", f"expected true or false, got {getattr(self, key)!r}")
        if self.locate_contacts and self.method != "rk4":
            raise ConfigError("simulation.locate_contacts", f"the contact changes are located by the rk4 solver only, "
                              f"not by {self.method!r}: set solver = 'rk4' or locate_contacts = false")  # fmt: skip


#: Steps per period of the fastest mode (RK4: omega dt = 2 pi / N), with the stiffness
#: switches located, and without.
STEPS_PER_FASTEST_PERIOD = 3
STEPS_PER_FASTEST_PERIOD_UNLOCATED = 24
#: Steps per mesh period at least.
STEPS_PER_MESH_PERIOD = 100


def default_time_step(f_max: float, mesh_frequency: float, sample_dt: float, located: bool = True) -> float:
    """The RK4 step (s) that converges the paper cases, on the grid of the output interval.

    ``f_max`` (Hz) is the fastest rate of the linearised system over 2 pi: its highest natural
    frequency unless a stiff damper is faster. With the stiffness switches located (the
    default) the step is chosen by the accuracy of the response, not by the stability of the
    stiffest shaft mode: dt = min(1 / (3 f_max), 1 / (100 f_m)), then rounded down to divide the
    output interval ``sample_dt`` or, when it is longer than ``sample_dt``, to a whole number
    of output intervals (the samples inside a step come from RK4's dense output, see
    :mod:`gearrotor.solvers.rk4`). RK4 is then at most at 75 % of its stability limit
    (omega_max dt <= 2.09 of 2.78) and damps only the fastest, unresolved modes (for the paper
    preset the 30 kHz lateral mode of the 12EI/l^3 chain, which benchmark B6 of
    docs/validation.md shows to be an artefact of the chain anyway). For the paper preset
    (f_max = 29.96 kHz, f_m = 833 Hz) this gives 10 us for any output interval of 10 us or a
    divisor of it; against a run at 0.3125 us the DTE RMS moves by 0.003 % (healthy) and
    0.0008 % (0.05 mm bow), the peak-to-peak by 0.13 % and 0.04 %, A(f_m) by 0.002 % and
    0.004 % (docs/validation.md, "Time step").
    Without location the jumps cost RK4 its order and dt = min(1 / (24 f_max), ...) (1.25 us,
    the reference's step) is needed for the healthy case, whose switches fall on the same phase
    of the step grid every mesh period (at 2.5 us its A(f_m) moves by 0.13 %).
    """
    n = STEPS_PER_FASTEST_PERIOD if located else STEPS_PER_FASTEST_PERIOD_UNLOCATED
    target = 1.0 / (n * f_max) if f_max > 0 else math.inf
    if mesh_frequency > 0:
        target = min(target, 1.0 / (STEPS_PER_MESH_PERIOD * mesh_frequency))
    return on_sample_grid(target, sample_dt)


def on_sample_grid(target: float, sample_dt: float) -> float:
    """The largest step (s) at most ``target`` that divides ``sample_dt`` or is a whole
    number of ``sample_dt`` (``sample_dt`` itself for an infinite target)."""
    if not math.isfinite(target):
        return sample_dt
    if target >= sample_dt:
        return sample_dt * max(1, math.floor(target / sample_dt * (1 + 1e-12)))
    nsub = max(1, math.ceil(sample_dt / target * (1 - 1e-12)))
    return sample_dt / nsub


def step_grid(dt: float, sample_dt: float) -> tuple[int, int]:
    """(steps per output interval, output intervals per step) of an RK4 step ``dt``.

    One of the two is 1: ``sample_dt`` must be a whole multiple of ``dt``, or ``dt`` a whole
    multiple of ``sample_dt`` (the samples inside a step then come from the dense output).
    """
    n = round(sample_dt / dt)
    if n >= 1 and abs(n * dt - sample_dt) <= 1e-9 * sample_dt:
        return int(n), 1
    n = round(dt / sample_dt)
    if n >= 1 and abs(n * sample_dt - dt) <= 1e-9 * dt:
        return 1, int(n)
    raise ConfigError("simulation.dt", f"the output interval {sample_dt:.6g} s must be a whole multiple of dt = {dt:.6g} s, "
                      "or dt a whole multiple of the output interval")  # fmt: skip
