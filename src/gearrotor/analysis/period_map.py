"""The forcing period of a system and its period map, the flow over that period by the
compiled integrator (docs/analyses.md, "Periodic orbits, their continuation and
stability").

- :func:`forcing_period`: the least common multiple of the mesh periods and of the
  revolutions of the shafts that carry a bow or an eccentricity (one mesh period for a
  healthy pair, one pinion revolution with a pinion bow, the hunting period with bows on
  both).
- :class:`FlowMap`: the flow over whole numbers of RK4 steps, the same compiled RK4 as a
  time-domain run (:class:`~gearrotor.simulation.Simulation`) with the same step and the
  stiffness switches (and, by default, the contact changes) located the same way, so that
  its fixed point is the steady state a long run with that step settles on. Its structure
  (held and pinned components, trivial multipliers, the time-shift generator) is what the
  shooting of :mod:`gearrotor.analysis.shooting` and the Floquet multipliers of
  :mod:`gearrotor.analysis.periodic` build on.
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ConfigError

if TYPE_CHECKING:  # pragma: no cover
    from ..model.system import System


# ---------------------------------------------------------------------- period
def _lcm_fractions(values: list[Fraction]) -> Fraction:
    num, den = values[0].numerator, values[0].denominator
    for v in values[1:]:
        num = num * v.numerator // math.gcd(num, v.numerator)
        den = math.gcd(den, v.denominator)
    return Fraction(num, den)


def forcing_period(system: "System", max_denominator: int = 100000, assembly=None) -> float:
    """The period (s) of the forcing of ``system`` at its nominal speeds.

    The least common multiple of every mesh period (stiffness and static transmission error
    repeat once per tooth; P mesh periods for a mesh with tooth faults or tooth-wise errors,
    docs/model.md §5) and of the revolution of every shaft with a bow or an eccentricity
    (they turn with it). All are rational multiples of the input revolution (tooth ratios).

    Parameters
    ----------
    system : System
        The system.
    max_denominator : int
        Largest denominator of the rational speed ratios.
    assembly : Assembly, optional
        ``assemble(system)`` if already built.

    Returns
    -------
    float
        The forcing period (s).
    """
    from ..dynamics.assembly import assemble
    from ..dynamics.layout import NF_E, NF_OMEGA, NF_RHO

    d = system.drive
    if d.speed_ramp != 0.0:
        raise ConfigError("drive.speed_ramp", "a periodic steady state needs a constant nominal speed (no ramp)")
    w_in = abs(float(d.input_speed))
    if not w_in > 0:
        raise ConfigError("drive.input_speed", "a periodic steady state needs a positive input speed")
    t_in = 2 * math.pi / w_in
    from ..mesh.layout import MF_NREV, MF_PREV

    asm = assemble(system) if assembly is None else assembly
    parts: list[Fraction] = []
    for k, m in enumerate(system.meshes):
        fm = system.mesh_geometry(m).mesh_frequency
        cycles = int(asm.mesh_f[k, MF_PREV]) if asm.mesh_f[k, MF_NREV] > 0 else 1
        parts.append(Fraction(cycles / fm / t_in).limit_denominator(max_denominator))
    nf = asm.node_f
    for w in np.unique(np.abs(nf[(nf[:, NF_RHO] != 0) | (nf[:, NF_E] != 0), NF_OMEGA])):
        parts.append(Fraction(w_in / float(w)).limit_denominator(max_denominator))
    if not parts:
        return t_in
    return float(_lcm_fractions(parts)) * t_in


# ---------------------------------------------------------------------- the period map
class FlowMap:
    """The flow of ``system`` over whole numbers of RK4 steps, by the compiled integrator.

    Parameters
    ----------
    system : System
        The model (constant speed).
    period : float, optional
        The period T (s); default ``periods`` times :func:`forcing_period`.
    steps : int, optional
        RK4 steps per period. Default: the step of a time-domain run of ``system`` sampled at
        ``samples_per_period`` samples per mesh period (as :class:`~gearrotor.studies.SweepOptions`
        makes it), so that the fixed point is the steady state of that run.
    samples_per_period : int
        See ``steps``.
    mesh : int
        The mesh whose period sets that sampling.
    locate_switches : bool
        Locate the stiffness switches (as the time-domain default).
    locate_contacts : bool
        Locate the contact changes too (:class:`~gearrotor.solvers.base.SolverOptions`): the
        map is then continuous in the state (:attr:`ShootingOptions.locate_contacts`). False
        for the stepped-over map that the saltation correction expects.
    periods : int
        Forcing periods in the default ``period``.
    """

    def __init__(self, system: "System", period: float | None = None, steps: int | None = None,
                 samples_per_period: int = 64, mesh: int = 0, locate_switches: bool = True,
                 locate_contacts: bool = True, periods: int = 1):  # fmt: skip
        from ..dynamics.assembly import assemble
        from ..simulation import Simulation
        from ..studies.continuation import mesh_period
        from ..options import SimulationOptions
        from ..solvers.base import SolverOptions

        self.system = system.validate()
        asm = assemble(system)  # once: the period's, the reference step's and the simulations'
        self.assembly = asm
        self.period = float(period) if period is not None else periods * forcing_period(system, assembly=asm)
        self.mesh = mesh
        self.locate = locate_switches
        self.contacts = bool(locate_contacts)
        if steps is None:
            tm = mesh_period(system, mesh) if system.meshes else self.period
            ref = Simulation(system, SimulationOptions(transient=0.0, duration=tm, sample_dt=tm / samples_per_period,
                                                       solver=SolverOptions(locate_switches=locate_switches)),
                             assembly=asm)  # fmt: skip
            steps = max(1, int(round(self.period / ref.dt)))
        self.steps = int(steps)
        self.dt = self.period / self.steps
        self._sims: dict[tuple[int, int], Simulation] = {}
        #: RK4 steps integrated by this map so far (:meth:`__call__` and :meth:`sample_raw`):
        #: the machine-independent cost, ``integrated_steps / steps`` periods
        self.integrated_steps = 0
        self.sim = self._simulation(self.steps, 0)
        self.n = self.assembly.n_dof

    def _simulation(self, steps: int, per_step: int):
        """A simulation over ``steps`` steps, sampled ``per_step`` times per step (with the
        velocities), or once at the start (``per_step = 0``)."""
        from ..simulation import Simulation
        from ..options import SimulationOptions
        from ..solvers.base import SolverOptions

        key = (steps, per_step)
        if key not in self._sims:
            dur = steps * self.dt
            opts = SimulationOptions(transient=0.0, duration=dur, sample_dt=self.dt / per_step if per_step else dur,
                                     solver=SolverOptions(dt=self.dt, locate_switches=self.locate,
                                                          locate_contacts=self.contacts),
                                     with_velocity=per_step > 0)  # fmt: skip
            sim = Simulation(self.system, opts, assembly=self.assembly)
            if self._sims:
                sim._q0 = next(iter(self._sims.values()))._q0
            self._sims[key] = sim
        return self._sims[key]

    def __call__(self, y0: np.ndarray, t0: float = 0.0, steps: int | None = None) -> np.ndarray:
        """The state after ``steps`` steps (default one period) from ``y0`` at ``t0`` (s)."""
        n = self.steps if steps is None else int(steps)
        sim = self._simulation(n, 0)
        self.integrated_steps += n
        return sim.run(y0=y0, t0=t0).y_end

    def sample(self, y0: np.ndarray, t0: float = 0.0, min_samples: int = 256, periods: int = 1):
        """Integrate ``periods`` periods from ``y0`` at ``t0``, sampled at least ``min_samples``
        times per period (a whole number per step); returns the :class:`~gearrotor.results.Result`."""
        from ..results.result import Result

        sim, out = self.sample_raw(y0, t0, min_samples, periods)
        return Result.from_run(sim, out)

    def sample_raw(self, y0: np.ndarray, t0: float = 0.0, min_samples: int = 256, periods: int = 1):
        """As :meth:`sample`, the (simulation, raw :class:`~gearrotor.simulation.RunOutput`)."""
        per = max(1, math.ceil(min_samples / self.steps))
        sim = self._simulation(self.steps * periods, per)
        self.integrated_steps += self.steps * periods
        return sim, sim.run(y0=y0, t0=t0)

    def initial_state(self) -> np.ndarray:
        """The static equilibrium with zero vibration velocity (the start of a time-domain run)."""
        return self.sim.initial_state()

    # ------------------------------------------------------------------ structure
    @property
    def law(self) -> str:
        return self.system.drive.law

    @property
    def held(self) -> list[int]:
        """State components held by the ``speed`` law (theta and its rate at the input)."""
        h = self.assembly.held_dof
        return [] if h < 0 else [h, self.n + h]

    @property
    def phase_index(self) -> int:
        """State component pinned by the phase condition (theta of the input node), or -1."""
        if self.assembly.held_dof >= 0:
            return -1
        node = int(self.system.drive.input_node) - 1
        return int(self.assembly.dof[node, 2])

    @property
    def n_trivial(self) -> int:
        """Number of Floquet multipliers that are 1 by symmetry (phase; phase and mean speed)."""
        return {"speed": 0, "motor": 1, "torque": 2}.get(self.law, 0)

    def rigid_rotation(self) -> np.ndarray:
        """The nominal speed of every node on its theta (rad/s), zero elsewhere, length 2n."""
        from ..dynamics.layout import NF_OMEGA

        r = np.zeros(2 * self.n)
        r[self.assembly.dof[:, 2]] = self.assembly.node_f[:, NF_OMEGA]
        return r

    def time_shift_generator(self, y: np.ndarray, t: float) -> np.ndarray:
        """d/ds of the orbit shifted in time by s, y(t + s) with theta - omega s, at (t, y):
        dy/dt + [omega; 0]; the eigenvector of the trivial multiplier (SI per second)."""
        from ..dynamics.kernel import evaluate_rhs

        return evaluate_rhs(self.assembly, t, y) + self.rigid_rotation()


__all__ = ["forcing_period", "FlowMap"]
