"""Periodic steady states by shooting, and their Floquet multipliers (docs/analyses.md).

A periodic steady state of a system under periodic forcing is a fixed point of its period map
y(t0) -> y(t0 + T), the flow over the forcing period T of the state y = [q, qd] (rotation
*deviations* theta from the nominal angle, docs/model.md §2). The map is integrated by the
same compiled RK4 as a time-domain run (:class:`~gearrotor.simulation.Simulation`), with the
same step and the stiffness switches located the same way: its fixed point is the steady state
that a long time integration with that step settles on, to the tolerance of the Newton
iteration.

- Period (:func:`forcing_period`): the least common multiple of the mesh periods and of the
  revolutions of the shafts that carry a bow or an eccentricity (one mesh period for a healthy
  pair, one pinion revolution with a pinion bow, the hunting period with bows on both).
- Newton (Gauss-Newton, least squares) on the periodicity condition y(t0 + T) = y(t0), single
  or multiple shooting over ``segments`` arcs, with the Jacobian (the monodromy matrix) by
  central differences of the integrated map, component by component, on scaled coordinates.
- Free rotation: with the ``torque`` and ``motor`` drive laws every force depends on the
  actual angles and speeds only, so the flow commutes with a shift of time, and the orbit's
  phase is free (a Floquet multiplier exactly 1, eigenvector the time-shift generator
  v = dy/dt + [omega; 0]). A phase condition pins theta of the input node at t0; the
  least-squares Newton then has a unique solution. Under ``torque`` the mean speed is free too
  (balanced torques): periodicity over the *nominal* period selects the orbit at the nominal
  mean speed (a second multiplier 1, a Jordan block). Under ``speed`` the input's theta and
  speed are held and left out of the unknowns.
- Floquet multipliers: the eigenvalues of the monodromy matrix with the trivial ones (the
  phase, and under ``torque`` the mean speed) deflated exactly.

Contact changes: the period integrations locate the stiffness switches and, by default
(:attr:`ShootingOptions.locate_contacts`), the contact changes (drive flank, separated, back
flank; :mod:`gearrotor.solvers.rk4`): the period map is then continuous and its differences
carry the damper's force jump (on B5 and a damped pair at the default step, the multipliers
within 7.9e-5 and 1.5e-6 of a DOP853 reference). Stepped over (``locate_contacts=False``),
the map is only piecewise continuous and the finite-difference monodromy is that of the
discrete map: with an undamped mesh first order in the step (on B5 at its default step about
1e-2 in the mesh's multipliers); with a damped mesh it misses the jump of the damper's force
at the contact change at any step, which
:func:`gearrotor.analysis.saltation.saltation_multipliers` puts back
(tests/validation/test_periodic_contact.py, docs/analyses.md "Limits").
At a grazing orbit (a contact that just touches) the map is only once differentiable and the
monodromy matrix is that of one side. Speed ramps are refused (no
periodic forcing).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from fractions import Fraction
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ConfigError, SimulationError

if TYPE_CHECKING:  # pragma: no cover
    import xarray as xr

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


# ---------------------------------------------------------------------- options and result
@dataclass(frozen=True)
class ShootingOptions:
    """How :func:`find_periodic_orbit` solves for a periodic orbit.

    Parameters
    ----------
    segments : int
        Shooting arcs over the period (1: single shooting); must divide the steps per period.
    tol : float
        Convergence: largest periodicity residual, in units of each component's scale (-).
    max_iter : int
        Newton iterations at most.
    fd_step : float
        Central-difference step, relative to each component's scale (-).
    settle_periods : int
        Periods integrated from the start state before the Newton iteration (the start guess).
    samples_per_period : int
        Sets the RK4 step as a time-domain run so sampled (:class:`FlowMap`).
    min_samples : int
        Samples per period of the orbit's record (its metrics).
    mesh : int
        The mesh whose metrics :meth:`PeriodicOrbit.summary` gives.
    stability_tol : float
        A multiplier counts as outside the unit circle above 1 + ``stability_tol`` (-).
    threads : int
        Threads for the columns of the finite-difference Jacobian (the integrator runs
        without the GIL); 1 by default.
    jacobian : str
        ``"dense"``: the monodromy matrix column by column (central differences, 2 x the
        unknowns period integrations), all multipliers. ``"krylov"``: matrix-free
        Newton-Krylov (:mod:`gearrotor.analysis.krylov`: one integration per product, GMRES,
        single shooting only) and the ``krylov_multipliers`` largest multipliers by Arnoldi.
        ``"auto"`` (default): ``"krylov"`` from :data:`KRYLOV_FROM` unknowns on (the paper
        preset's 120) with one segment, ``"dense"`` below (B5's 24: there the dense Jacobian
        is cheap and gives every multiplier).
    krylov_tol : float
        Relative residual at which GMRES stops (-).
    krylov_maxiter : int
        GMRES iterations (products) at most per linear solve.
    krylov_multipliers : int
        Floquet multipliers computed by Arnoldi (the largest in modulus).
    saltation : bool
        Give the orbit's monodromy and multipliers with the saltation matrices of the mesh's
        contact changes (:func:`gearrotor.analysis.saltation.saltation_monodromy`: one more
        dense monodromy, 2 x the unknowns period integrations, on the dense path). Needed for
        the multipliers of a *damped* mesh that changes contact, which the differences of
        the stepped-over map miss (docs/analyses.md, "Limits"); off by default. On the
        Newton-Krylov path of :func:`find_periodic_orbit` the corrected monodromy is only
        applied (:class:`~gearrotor.analysis.saltation.SaltationOperator`, one period
        integration per product) and its ``krylov_multipliers`` largest found by Arnoldi.
    locate_contacts : bool or None
        Locate the mesh's contact changes in the period integrations
        (:class:`~gearrotor.solvers.base.SolverOptions`, :mod:`gearrotor.solvers.rk4`): the
        period map is then continuous in the state and its differences carry the damper's
        force jump (the saltation) themselves. Stepped over, the jumps make the map
        discontinuous where a contact change crosses a stage time of a step, and Newton's
        iterations and the continuation stall there (docs/analyses.md, "Limits"). ``None``
        (default): located, unless ``saltation`` (which corrects the differences of the
        stepped-over map instead; both together are refused).
    stall_tol : float
        Also converged where the residual stops decreasing below this (-): the floor left by
        the kinks of the discrete map (contact changes stepped over, ``locate_contacts=False``)
        or by the slow drift of
        a free mean speed (``torque`` law, whose orbit is periodic only to that drift).
    """

    segments: int = 1
    tol: float = 1e-9
    max_iter: int = 25
    fd_step: float = 1e-6
    settle_periods: int = 20
    samples_per_period: int = 64
    min_samples: int = 256
    mesh: int = 0
    stability_tol: float = 1e-5
    stall_tol: float = 1e-6
    threads: int = 1
    jacobian: str = "auto"
    krylov_tol: float = 1e-5
    krylov_maxiter: int = 80
    krylov_multipliers: int = 8
    saltation: bool = False
    locate_contacts: bool | None = None

    def __post_init__(self):
        if not isinstance(self.saltation, bool):
            raise ConfigError("periodic.saltation", f"expected true or false, got {self.saltation!r}")
        if self.locate_contacts is not None and not isinstance(self.locate_contacts, bool):
            raise ConfigError("periodic.locate_contacts", f"expected true, false or None, got {self.locate_contacts!r}")
        if self.locate_contacts and self.saltation:
            raise ConfigError("periodic.locate_contacts", "the located contact changes already carry the damper's "
                              "jump that saltation adds to the stepped-over map: set one of them to false")  # fmt: skip
        if self.jacobian not in ("auto", "dense", "krylov"):
            raise ConfigError("periodic.jacobian", f"expected 'auto', 'dense' or 'krylov', got {self.jacobian!r}")
        if not (math.isfinite(self.krylov_tol) and 0 < self.krylov_tol < 1):
            raise ConfigError("periodic.krylov_tol", f"expected a number in (0, 1), got {self.krylov_tol!r}")
        for key in ("segments", "max_iter", "samples_per_period", "min_samples", "threads", "krylov_maxiter",
                    "krylov_multipliers"):
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ConfigError(f"periodic.{key}", f"expected an integer >= 1, got {v!r}")
        if not (isinstance(self.settle_periods, int) and self.settle_periods >= 0):
            raise ConfigError("periodic.settle_periods", f"expected an integer >= 0, got {self.settle_periods!r}")
        for key in ("tol", "fd_step"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"periodic.{key}", f"expected a positive number, got {v!r}")

    @property
    def contacts(self) -> bool:
        """Whether the period integrations locate the contact changes (``locate_contacts``
        resolved)."""
        return (not self.saltation) if self.locate_contacts is None else self.locate_contacts


@dataclass
class PeriodicOrbit:
    """A periodic steady state: its state at t0, period, monodromy and Floquet multipliers.

    Attributes
    ----------
    y0 : ndarray
        State [q, qd] at ``t0`` (SI: m, rad, m/s, rad/s; theta as deviations).
    t0, period : float
        Start time and period (s).
    multipliers : ndarray
        Nontrivial Floquet multipliers (complex), by decreasing modulus (the
        ``krylov_multipliers`` largest from the Newton-Krylov path).
    trivial : ndarray
        The multipliers deflated as trivial (phase, mean speed): 1 within the differencing error.
    monodromy : ndarray
        The monodromy matrix on the unknown components, in scaled coordinates (-); empty
        (0 x 0) from the Newton-Krylov path, which never forms it.
    start_monodromy : ndarray or None
        Newton-Krylov path with ``start_monodromy=True`` (:func:`find_periodic_orbit`): the
        monodromy matrix at the state the Newton iteration started from (scaled as
        ``monodromy``, one forward difference per unknown), which preconditioned its steps;
        else None.
    scale : ndarray
        The scale of every state component (SI).
    residual : float
        Final periodicity residual (scaled, -); ``iterations`` the Newton iterations.
    flow : FlowMap
        The period map it is a fixed point of.
    """

    y0: np.ndarray
    t0: float
    period: float
    multipliers: np.ndarray
    trivial: np.ndarray
    monodromy: np.ndarray
    scale: np.ndarray
    residual: float
    iterations: int
    flow: FlowMap
    mesh: int = 0
    min_samples: int = 256
    stability_tol: float = 1e-5
    start_monodromy: np.ndarray | None = field(default=None, repr=False)
    _result: object = field(default=None, repr=False)
    _raw: tuple | None = field(default=None, repr=False)  # (samples per step, simulation, RunOutput)

    @property
    def stable(self) -> bool:
        """Whether every nontrivial multiplier has a modulus below 1 + ``stability_tol``
        (undamped modes sit on the unit circle; the differencing error is about 1e-7)."""
        return bool(self.multipliers.size == 0 or np.max(np.abs(self.multipliers)) < 1.0 + self.stability_tol)

    @property
    def spectral_radius(self) -> float:
        """Largest modulus of the nontrivial multipliers (-)."""
        return float(np.max(np.abs(self.multipliers))) if self.multipliers.size else 0.0

    def result(self):
        """The orbit over one period as a :class:`~gearrotor.results.Result` (one more integration)."""
        if self._result is None:
            from ..results.result import Result

            self._result = Result.from_run(*self._sampled(self.min_samples))
        return self._result

    def _sampled(self, min_samples: int):
        """(simulation, RunOutput) of the orbit over one period, sampled at least ``min_samples``
        times per period: integrated once for :meth:`result` and :meth:`orbit_norm` where both
        ask the same samples per step (a whole number, ``FlowMap.sample_raw``)."""
        per = max(1, math.ceil(min_samples / self.flow.steps))
        if self._raw is None or self._raw[0] != per:
            self._raw = (per, *self.flow.sample_raw(self.y0, self.t0, min_samples))
        return self._raw[1:]

    @property
    def ds(self) -> "xr.Dataset":
        return self.result().ds

    def summary(self, mesh: int | None = None) -> dict[str, float]:
        """The metrics of a time-domain result (:func:`gearrotor.results.metrics.summary`) over
        one period of the orbit, for mesh number ``mesh``."""
        from ..results.metrics import summary

        return summary(self.ds, self.mesh if mesh is None else mesh)

    def orbit_norm(self) -> float:
        """RMS over the period of the scaled deviation of the state from its mean (-)."""
        _, out = self._sampled(64)
        y = np.hstack([out.q, out.qd]) / self.scale
        return float(np.sqrt(np.mean(np.sum((y - y.mean(0)) ** 2, axis=1))))


# ---------------------------------------------------------------------- Newton
def state_scale(flow: FlowMap, y0: np.ndarray, t0: float) -> np.ndarray:
    """A scale (SI) per state component: its peak-to-peak over one period from ``y0``, at least
    the physical scale of its kind: L (the largest peak-to-peak of a DTE over the period, at
    least 1 nm) for displacements, L / r_b (r_b the largest base radius) for rotations, L / l
    (l the shortest shaft) for tilts, and those times the mesh frequency (rad/s) for the rates.

    Tolerances and differencing steps are relative to it: a component that hardly moves (a
    support 10^4 times stiffer than the mesh) is solved to the accuracy of the mesh's motion,
    not of its own, so that the small kinks of the discrete period map where a contact change
    crosses an RK4 stage (where the contact changes are stepped over) stay below the tolerance.
    """
    from ..mesh.kinematics import MO_DTE

    _, out = flow.sample_raw(y0, t0, min_samples=64)
    n = flow.n
    asm = flow.assembly
    sys = flow.system
    ptp = np.concatenate([np.ptp(out.q, axis=0), np.ptp(out.qd, axis=0)])
    L = max(float(np.max(np.ptp(out.mesh[:, :, MO_DTE], axis=0))) if out.mesh.size else 0.0, 1e-9)
    rb = max((float(g.base_radius) for g in sys.gears), default=0.05)
    length = min((float(np.sum(sh.segment_lengths)) for sh in sys.shafts), default=0.1)
    wm = 2 * math.pi * max((sys.mesh_geometry(m).mesh_frequency for m in sys.meshes), default=1.0 / flow.period)
    floors = [(asm.dof[:, :2].ravel(), L), (asm.dof[:, 2], L / rb)]
    if asm.tilt.size and np.any(asm.tilt >= 0):
        floors.append((asm.tilt[asm.tilt >= 0].ravel(), L / max(length, 1e-3)))
    s = np.zeros(2 * n)
    for idx, floor in floors:
        idx = np.asarray(idx, dtype=int)
        s[idx] = np.maximum(ptp[idx], floor)
        s[idx + n] = np.maximum(ptp[idx + n], floor * wm)
    return s


class _Shooting:
    """Residual and Jacobian of (multiple) shooting on the free, scaled components."""

    def __init__(self, flow: FlowMap, t0: float, scale: np.ndarray, segments: int, fd_step: float,
                 fixed: np.ndarray, threads: int = 1):  # fmt: skip
        if flow.steps % segments:
            raise ConfigError("periodic.segments",
                              f"{segments} segments do not divide the {flow.steps} steps per period")
        self.flow, self.t0, self.D, self.m, self.h = flow, t0, scale, segments, fd_step
        self.N = 2 * flow.n
        held = flow.held
        self.free = np.array([i for i in range(self.N) if i not in held])
        self.fixed = fixed.copy()  # the full state's held components come from here
        self.seg_steps = flow.steps // segments
        self.pin = flow.phase_index
        self.nf = self.free.size
        self.threads = max(1, int(threads))

    def full(self, x: np.ndarray) -> np.ndarray:
        y = self.fixed.copy()
        y[self.free] = x * self.D[self.free]
        return y

    def times(self) -> list[float]:
        return [self.t0 + j * self.seg_steps * self.flow.dt for j in range(self.m)]

    def segment(self, x: np.ndarray, j: int) -> np.ndarray:
        """Scaled free end state of segment j from scaled free start x."""
        y = self.flow(self.full(x), self.times()[j], self.seg_steps)
        return y[self.free] / self.D[self.free]

    def residual(self, X: np.ndarray) -> np.ndarray:
        """Periodicity (and continuity) residuals, scaled; X holds the m segment starts."""
        xs = X.reshape(self.m, self.nf)
        r = [self.segment(xs[j], j) - xs[(j + 1) % self.m] for j in range(self.m)]
        return np.concatenate(r)

    def segment_jacobian(self, x: np.ndarray, j: int) -> np.ndarray:
        """Central differences, column by column (in ``threads`` threads: the compiled
        integrator releases the GIL; the columns are the same whatever the number)."""
        def column(k):
            xp, xm = x.copy(), x.copy()
            xp[k] += self.h
            xm[k] -= self.h
            return (self.segment(xp, j) - self.segment(xm, j)) / (2 * self.h)

        J = np.empty((self.nf, self.nf))
        if self.threads > 1:
            from concurrent.futures import ThreadPoolExecutor

            self.flow._simulation(self.seg_steps, 0)  # built before the threads share it
            with ThreadPoolExecutor(self.threads) as pool:
                for k, col in enumerate(pool.map(column, range(self.nf))):
                    J[:, k] = col
        else:
            for k in range(self.nf):
                J[:, k] = column(k)
        return J

    def jacobian(self, X: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
        xs = X.reshape(self.m, self.nf)
        blocks = [self.segment_jacobian(xs[j], j) for j in range(self.m)]
        nf, m = self.nf, self.m
        J = np.zeros((m * nf, m * nf))
        for j in range(m):
            J[j * nf:(j + 1) * nf, j * nf:(j + 1) * nf] = blocks[j]
            jj = (j + 1) % m
            J[j * nf:(j + 1) * nf, jj * nf:(jj + 1) * nf] -= np.eye(nf)
        return J, blocks

    def phase_row(self) -> np.ndarray | None:
        """The row of the phase condition (theta of the input node at t0 fixed), or None."""
        if self.pin < 0:
            return None
        row = np.zeros(self.m * self.nf)
        row[int(np.nonzero(self.free == self.pin)[0][0])] = 1.0
        return row


def monodromy_from(blocks: list[np.ndarray]) -> np.ndarray:
    """The monodromy matrix: the product of the segment Jacobians, last segment first."""
    M = blocks[0]
    for B in blocks[1:]:
        M = B @ M
    return M


def floquet_multipliers(M: np.ndarray, flow: FlowMap, y0: np.ndarray, t0: float, scale: np.ndarray,
                        free: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """(nontrivial, trivial) Floquet multipliers of the monodromy matrix ``M`` (scaled, on the
    ``free`` components) of an orbit through ``y0`` at ``t0``.

    The trivial multiplier of the phase (``torque`` and ``motor`` laws) is deflated exactly
    along the time-shift generator (:meth:`FlowMap.time_shift_generator`): in a basis of it
    and its orthogonal complement U, M is block triangular and the others are the eigenvalues
    of U^T M U. Under ``torque`` the multiplier of the mean speed, whose eigenvector is
    closest to the rigid speed direction, is then taken out too.

    Parameters
    ----------
    M : numpy.ndarray
        Monodromy matrix of the scaled free components (-).
    flow : FlowMap
        The period map of the orbit.
    y0 : numpy.ndarray
        State on the orbit at ``t0`` (SI: m, rad, m/s, rad/s).
    t0 : float
        Time of the section (s).
    scale : numpy.ndarray
        Scale of every state component (its SI unit), by which ``M`` is scaled.
    free : numpy.ndarray, optional
        Indices of the free components (default all).

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        The nontrivial and the trivial multipliers (complex, -).
    """
    n_tr = flow.n_trivial
    if free is None:
        free = np.arange(2 * flow.n)
    if n_tr == 0:
        mu = np.linalg.eigvals(M)
        return _sorted(mu), np.empty(0, dtype=complex)
    v = (flow.time_shift_generator(y0, t0) / scale)[free]
    v = v / np.linalg.norm(v)
    Q, _ = np.linalg.qr(np.column_stack([v, np.eye(len(v))]))
    U = Q[:, 1:len(v)]
    M1 = U.T @ M @ U
    trivial = [complex(v @ M @ v)]
    mu, vec = np.linalg.eig(M1)
    if n_tr >= 2:
        w = np.zeros(2 * flow.n)
        w[flow.n:] = flow.rigid_rotation()[: flow.n]
        w = (w / scale)[free]
        w1 = U.T @ w
        w1 /= np.linalg.norm(w1)
        overlap = np.abs(w1.conj() @ vec) / np.linalg.norm(vec, axis=0)
        k = int(np.argmax(overlap - 10.0 * (np.abs(mu - 1.0) > 0.05)))
        trivial.append(complex(mu[k]))
        mu = np.delete(mu, k)
    return _sorted(mu), np.asarray(trivial)


def _sorted(mu: np.ndarray) -> np.ndarray:
    return np.asarray(mu, dtype=complex)[np.argsort(-np.abs(mu), kind="stable")]


#: Unknowns from which ``jacobian = "auto"`` picks the Newton-Krylov path.
KRYLOV_FROM = 100


def jacobian_method(options: ShootingOptions, n_unknowns: int) -> str:
    """``"dense"`` or ``"krylov"``: ``options.jacobian``, with ``"auto"`` resolved (see
    :class:`ShootingOptions`)."""
    if options.jacobian != "auto":
        if options.jacobian == "krylov" and options.segments != 1:
            raise ConfigError("periodic.segments", "the Newton-Krylov shooting (jacobian = 'krylov') is single "
                              f"shooting: expected segments = 1, got {options.segments}")  # fmt: skip
        return options.jacobian
    return "krylov" if options.segments == 1 and n_unknowns >= KRYLOV_FROM else "dense"


def _gauss_newton_step(J: np.ndarray, r: np.ndarray) -> np.ndarray:
    return np.linalg.lstsq(J, -r, rcond=None)[0]


def find_periodic_orbit(system: "System", *, period: float | None = None, y0: np.ndarray | None = None,
                        t0: float = 0.0, options: ShootingOptions | None = None, flow: FlowMap | None = None,
                        scale: np.ndarray | None = None, multipliers: bool = True,
                        start_monodromy: bool = False) -> PeriodicOrbit:  # fmt: skip
    """The periodic steady state of ``system`` by shooting (module docstring).

    Parameters
    ----------
    system : System
        The model, at constant speed.
    period : float, optional
        The period T (s); default ``periods`` times :func:`forcing_period`.
    y0 : ndarray, optional
        A start state at ``t0``; default the static equilibrium, then ``settle_periods``
        periods of time integration.
    t0 : float
        The time (s) at which the orbit's state is solved for (0: the nominal angles are 0).
    options : ShootingOptions
        Tolerances, segments, step.
    flow, scale
        A prepared :class:`FlowMap` and state scale (SI) to reuse.
    multipliers : bool
        Newton-Krylov path only: False leaves the Floquet multipliers out (empty; no Arnoldi
        run), for a caller that computes them itself (the continuation's first point).
    start_monodromy : bool
        Newton-Krylov path only: form the monodromy matrix at the start state (one forward
        difference per unknown), precondition every Newton step's GMRES with it, and keep it
        as ``orbit.start_monodromy``: the continuation's first model of M, which its
        recycled multipliers make exact at the orbit with a few products (docs/analyses.md).

    Returns
    -------
    PeriodicOrbit
    """
    opt = options or ShootingOptions()
    flow = flow or FlowMap(system, period, samples_per_period=opt.samples_per_period, mesh=opt.mesh,
                           locate_contacts=opt.contacts)  # fmt: skip
    if opt.saltation:
        from .saltation import check_stepped_over

        check_stepped_over(flow)
    y = flow.initial_state() if y0 is None else np.array(y0, dtype=float)
    if y0 is None and opt.settle_periods:
        y = flow(y, t0, flow.steps * opt.settle_periods)
        # the forcing repeats after whole periods: the state reached stands for the phase at t0
    D = state_scale(flow, y, t0) if scale is None else scale
    sh = _Shooting(flow, t0, D, opt.segments, opt.fd_step, y, opt.threads)
    x0 = y[sh.free] / D[sh.free]
    if opt.segments > 1:  # the segment starts from one integration
        xs, yy = [x0], y
        for j in range(opt.segments - 1):
            yy = flow(yy, sh.times()[j], sh.seg_steps)
            xs.append(yy[sh.free] / D[sh.free])
        X = np.concatenate(xs)
    else:
        X = x0
    if jacobian_method(opt, sh.nf) == "krylov":
        from .krylov import PeriodMapOperator, arnoldi_multipliers, newton_krylov

        M0 = end = None
        if start_monodromy:
            op0 = PeriodMapOperator(sh, X, None, opt.fd_step)
            M0, end = op0.dense(), op0.end
        X, end, res, it, _ = newton_krylov(sh, X, opt.tol, opt.max_iter, opt.stall_tol, opt.fd_step, opt.krylov_tol,
                                           opt.krylov_maxiter, Mhat=M0, end=end)  # fmt: skip
        yfull = sh.full(X)
        mu, triv = np.empty(0, complex), np.empty(0, complex)
        if multipliers:
            if opt.saltation:  # matrix-free too: Arnoldi on the products of the corrected monodromy
                from .saltation import SaltationOperator

                op = SaltationOperator(sh, X, opt.fd_step)
            else:
                op = PeriodMapOperator(sh, X, end, opt.fd_step)
            mu, triv = arnoldi_multipliers(op, yfull, opt.krylov_multipliers)
        return PeriodicOrbit(yfull, t0, flow.period, mu, triv, np.empty((0, 0)), D, res, it, flow, opt.mesh,
                             opt.min_samples, opt.stability_tol, M0)  # fmt: skip
    X, J, blocks, res, it = newton(sh, X, opt.tol, opt.max_iter, opt.stall_tol)
    yfull = sh.full(X[: sh.nf])
    M = monodromy_from(blocks)
    mu, triv = floquet_multipliers(M, flow, yfull, t0, D, sh.free)
    orbit = PeriodicOrbit(yfull, t0, flow.period, mu, triv, M, D, res, it, flow, opt.mesh, opt.min_samples,
                          opt.stability_tol)
    return _with_saltation(orbit, opt) if opt.saltation else orbit


def _with_saltation(orbit: PeriodicOrbit, opt: ShootingOptions) -> PeriodicOrbit:
    """``orbit`` with the monodromy and multipliers of :mod:`gearrotor.analysis.saltation`."""
    from .saltation import saltation_monodromy

    M, _ = saltation_monodromy(orbit, opt.fd_step)
    free = np.array([i for i in range(2 * orbit.flow.n) if i not in orbit.flow.held])
    mu, triv = floquet_multipliers(M, orbit.flow, orbit.y0, orbit.t0, orbit.scale, free)
    return replace(orbit, multipliers=mu, trivial=triv, monodromy=M)


def backtrack(X: np.ndarray, dX: np.ndarray, err: float, evaluate):
    """Backtracking on the largest residual along the Newton step ``dX`` from ``X``.

    The step is halved (at most six times, not below 0.1) until the residual falls below
    ``err`` (a failed integration counts as an infinite residual). ``evaluate(Z)`` returns
    (whatever goes with the residual, the residual). Returns (Z, that, residual, its largest
    component, inf if not finite) at the step taken.
    """
    lam = 1.0
    for _ in range(6):
        Xn = X + lam * dX
        try:
            extra, rn = evaluate(Xn)
        except SimulationError:
            extra, rn = None, np.array([np.inf])
        if np.all(np.isfinite(rn)) and np.max(np.abs(rn)) < err * (1 - 1e-4 * lam) or lam < 0.1:
            break
        lam *= 0.5
    return Xn, extra, rn, (float(np.max(np.abs(rn))) if np.all(np.isfinite(rn)) else math.inf)


def newton(sh: _Shooting, X: np.ndarray, tol: float, max_iter: int, stall_tol: float = 1e-6):
    """Gauss-Newton on the shooting residuals and the phase condition; returns
    (X, J, blocks, residual, iterations) with J and blocks at the returned X.

    Converged when the largest scaled residual is at most ``tol``, or when it stalls (a step
    that reduces it by less than a tenth) at most ``stall_tol``: the floor that the kinks of
    the discrete map, or the slow drift of a free mean speed (``torque`` law), leave.
    """
    row = sh.phase_row()
    target = X[row.astype(bool)].copy() if row is not None else None
    r = sh.residual(X)
    for it in range(max_iter + 1):
        if not np.all(np.isfinite(r)):
            raise SimulationError("shooting diverged (a non-finite state)")
        err = float(np.max(np.abs(r)))
        J, blocks = sh.jacobian(X)
        if err <= tol:
            return X, J, blocks, err, it
        if it == max_iter:
            break
        if row is not None:
            A = np.vstack([J, row])
            b = np.concatenate([r, X[row.astype(bool)] - target])
        else:
            A, b = J, r
        dX = _gauss_newton_step(A, b)
        Xn, _, rn, en = backtrack(X, dX, err, lambda Z: (None, sh.residual(Z)))
        if en > 0.9 * err and err <= stall_tol:
            return X, J, blocks, err, it  # stalled at the floor
        X, r = Xn, rn
    raise SimulationError(f"shooting did not converge in {max_iter} Newton iterations (residual {err:.3g} of the "
                          "state scale): start closer to the orbit (more settle_periods) or use more segments")  # fmt: skip


def period_doubled_orbit(orbit: PeriodicOrbit, *, amplitude: float = 0.05, settle_periods: int = 100,
                         options: ShootingOptions | None = None) -> PeriodicOrbit:  # fmt: skip
    """Branch switching at a period doubling: the orbit of twice ``orbit``'s period nearby.

    ``orbit`` is a period-1 orbit just past a period doubling (a real multiplier below -1,
    e.g. a branch point past a ``period_doubling`` label). The start is ``orbit``'s state
    moved by ``amplitude`` (scaled, -) along the eigenvector of that multiplier, integrated
    ``settle_periods`` periods (past a supercritical doubling the period-2 orbit attracts
    there), then solved by shooting over 2T. Raises :class:`SimulationError` if it converges
    back onto the period-1 orbit.
    """
    opt = options or ShootingOptions()
    flow = orbit.flow
    if orbit.monodromy.size == 0:
        raise ConfigError("periodic.jacobian", "branch switching needs the orbit's monodromy matrix: solve it with "
                          "jacobian = 'dense'")  # fmt: skip
    mu, vec = np.linalg.eig(orbit.monodromy)
    real = np.abs(mu.imag) <= 1e-6 * np.abs(mu)
    cand = np.nonzero(real & (mu.real < -1.0))[0]
    if cand.size == 0:
        raise ConfigError("orbit", "the orbit has no real Floquet multiplier below -1 (not past a period doubling)")
    k = cand[np.argmax(np.abs(mu[cand]))]
    sh = _Shooting(flow, orbit.t0, orbit.scale, 1, opt.fd_step, orbit.y0)
    v = np.real(vec[:, k])
    v /= np.max(np.abs(v))
    y = sh.full(orbit.y0[sh.free] / orbit.scale[sh.free] + amplitude * v)
    if settle_periods:
        y = flow(y, orbit.t0, flow.steps * 2 * (settle_periods // 2 + settle_periods % 2))
    flow2 = FlowMap(flow.system, 2 * flow.period, steps=2 * flow.steps, mesh=flow.mesh,
                    locate_switches=flow.locate, locate_contacts=flow.contacts)  # fmt: skip
    out = find_periodic_orbit(flow.system, y0=y, t0=orbit.t0, flow=flow2, scale=orbit.scale,
                              options=replace(opt, settle_periods=0))  # fmt: skip
    half = flow(out.y0, out.t0)
    if np.max(np.abs((half - out.y0) / out.scale)) <= 1e3 * opt.tol:
        raise SimulationError("the period-2 shooting converged onto the period-1 orbit: start further past the "
                              "period doubling or with a larger amplitude")  # fmt: skip
    return out


__all__ = ["period_doubled_orbit", "forcing_period", "jacobian_method", "KRYLOV_FROM",
           "FlowMap", "ShootingOptions", "PeriodicOrbit", "find_periodic_orbit",
           "floquet_multipliers", "state_scale", "monodromy_from"]  # fmt: skip
