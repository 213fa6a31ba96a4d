"""Time simulation: static start, transient, sampled steady state (docs/model.md §8).

The one-line happy path is :func:`simulate`; :class:`Simulation` exposes the steps (assembly,
equilibrium, step size, integration) for users who need them.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from .dynamics.assembly import Assembly, assemble
from .dynamics.linear import largest_rate, natural_frequencies, static_equilibrium
from ._memo import Memo
from .errors import ConfigError, SimulationError
from .model.system import System
from .results.dataset import N_MESH_RECORDED
from .options import SimulationOptions
from .solvers.base import default_time_step, step_grid
from .dynamics.kernel import work_arrays
from .dynamics.layout import NF_E, NF_RHO


#: Equilibria and largest rates of recently simulated healthy systems (the cases of a study
#: that change only bow, eccentricity, phase or speed share them).
_EQUILIBRIA = Memo(8)
_RATES = Memo(8)
_REDUCED_EQUILIBRIA = Memo(8)


def _healthy(system: System, with_speed: bool) -> System:
    """The key of what the healthy linearisation depends on: ``system`` without bow,
    eccentricity and name, and (``with_speed=False``) with only the sign of the input speed."""
    d = system.drive
    if not with_speed:
        d = replace(d, input_speed=math.copysign(1.0, d.input_speed), speed_ramp=0.0)
    return replace(system, bows=(), eccentricities=(), name="", drive=d)


#: Simulated time per call of the compiled solver (s): the granularity of the progress bar and
#: of a store's writes; each call costs the dispatch of its arguments (about 0.3 ms).
CHUNK_S = 0.02


def chunk_samples(sample_dt: float, nper: int = 1) -> int:
    """Samples per call of the compiled solver: about :data:`CHUNK_S`, a whole number of steps
    (``nper`` samples per step), so that the step grid does not depend on the chunks."""
    return nper * max(1, int(round(CHUNK_S / (sample_dt * nper))))


@dataclass
class RunOutput:
    """Raw arrays of a run (SI), before they become a :class:`~gearrotor.results.Result`."""

    time: np.ndarray
    q: np.ndarray | None
    qd: np.ndarray | None
    mesh: np.ndarray | None
    bearing: np.ndarray | None
    y_end: np.ndarray
    dt: float | None
    stats: dict


class Simulation:
    """A system prepared for time integration.

    Parameters
    ----------
    system : System
        The model (validated on construction).
    options : SimulationOptions
        Times, sampling and solver.
    assembly : Assembly, optional
        ``assemble(system)`` if already built (a period map builds one for all its runs).
    """

    def __init__(self, system: System, options: SimulationOptions | None = None, assembly: Assembly | None = None):
        self.system = system.validate()
        self.options = options or SimulationOptions()
        self._check_speed(0.0)
        #: ``assemble(system)``, or the one given (built already for this system)
        self.assembly: Assembly = assemble(system) if assembly is None else assembly
        self._basis = None
        self._q0: np.ndarray | None = None
        self._frequencies: np.ndarray | None = None
        self._rate: float | None = None
        self._kernel_data = None  # (assembly, basis, KernelData) of the last kernel_data()
        self._limit = None  # (assembly, equilibrium, divergence_limit)

    # ------------------------------------------------------------------ set-up
    def _check_speed(self, t0: float) -> None:
        """A run-down must keep the nominal speed above zero until the end of the run."""
        d = self.system.drive
        t_end = t0 + self.options.transient + self.options.duration
        if d.speed_ramp < 0 and d.input_speed + d.speed_ramp * t_end <= 0:
            raise ConfigError(
                "drive.speed_ramp",
                f"the nominal input speed would reach zero at t = {-d.input_speed / d.speed_ramp:.4g} s, before the end "
                f"of the run ({t_end:.4g} s): expected a run-down that stays above zero speed",
            )

    @property
    def equilibrium(self) -> np.ndarray:
        """Static equilibrium displacements (docs/model.md §8).

        It is that of the healthy system, whatever the speed (only its sign orients the
        torques): cases that change only the bow, the eccentricity or the speed reuse it.
        """
        if self._q0 is None:
            key = _healthy(self.system, with_speed=False)
            self._q0 = _EQUILIBRIA.get(key, lambda: static_equilibrium(self.assembly)).copy()
        return self._q0

    @property
    def basis(self):
        """The reduced basis (:class:`~gearrotor.dynamics.reduction.ReducedBasis`) when
        ``options.reduction`` is set, else None."""
        if self.options.reduction is not None and self._basis is None:
            from .dynamics.reduction import reduce

            self._basis = reduce(self.assembly, self.options.reduction, self.system)
        return self._basis

    def kernel_data(self):
        """The compiled kernel's data: the full model's, or the reduced one's (docs/reduction.md).

        Built once per assembly and basis; every call returns it with fresh mutable parts
        (:func:`~gearrotor.dynamics.kernel.fresh_scratch`), as a new build would: a period map
        runs one simulation thousands of times (0.17 ms a build on the ``paper`` preset).
        """
        from .dynamics.kernel import fresh_scratch

        key = (self.assembly, self.basis)
        cached = self._kernel_data
        if cached is None or cached[0] is not key[0] or cached[1] is not key[1]:
            if self.basis is None:
                P = self.assembly.params()
            else:
                from .dynamics.reduction import reduced_params

                P = reduced_params(self.assembly, self.basis)
            self._kernel_data = cached = (key[0], key[1], P)
        return fresh_scratch(cached[2])

    @property
    def natural_frequencies(self) -> np.ndarray:
        """Natural frequencies of the linearised healthy system (Hz)."""
        if self._frequencies is None:
            self._frequencies = natural_frequencies(self.assembly, self.equilibrium)
        return self._frequencies

    @property
    def largest_rate(self) -> float:
        """Largest abs(eigenvalue) of the linearised healthy system (1/s); sets the default step."""
        if self._rate is None:
            if self.basis is not None:
                from .dynamics.reduced_linear import reduced_largest_rate

                # the reduced linearised system of the healthy one, as the full model's rate below
                b = self.basis
                key = (_healthy(self.system, with_speed=True), self.options.reduction, b.n_modes, b.boundary.tobytes())
                self._rate = _RATES.get(key, lambda: reduced_largest_rate(self.assembly, self.basis, self.equilibrium))
            else:
                key = _healthy(self.system, with_speed=True)
                self._rate = _RATES.get(key, lambda: largest_rate(self.assembly, self.equilibrium))
        return self._rate

    @property
    def dt(self) -> float:
        """The fixed time step used by ``rk4`` (s)."""
        if self.options.solver.dt is not None:
            step_grid(self.options.solver.dt, self.options.sample_dt)
            return self.options.solver.dt
        fm = max((self.system.mesh_geometry(m).mesh_frequency for m in self.system.meshes), default=0.0)
        if self.basis is not None:
            from .dynamics.reduction import reduced_time_step

            return reduced_time_step(self.largest_rate / (2 * math.pi), fm, self.options.sample_dt)
        return default_time_step(self.largest_rate / (2 * math.pi), fm, self.options.sample_dt,
                                 self.options.solver.locate_switches)  # fmt: skip

    def initial_state(self) -> np.ndarray:
        """State [q, qd] at t = 0: the healthy static equilibrium, zero vibration velocity
        (of a reduced model: [q_r, qd_r], the closest to that, docs/reduction.md)."""
        if self.basis is not None:
            from .dynamics.reduced_linear import reduced_equilibrium, reduced_initial_state

            # the reduced equilibrium is that of the healthy system in this basis: cases that
            # change only the bow, the eccentricity or the speed (with the same basis) reuse it
            b = self.basis
            key = (_healthy(self.system, with_speed=False), b.T.tobytes(), b.c.tobytes())
            q_r = _REDUCED_EQUILIBRIA.get(key, lambda: reduced_equilibrium(self.assembly, b, self.equilibrium))
            return reduced_initial_state(self.assembly, b, self.equilibrium, q_r.copy())
        n = self.assembly.n_dof
        y0 = np.zeros(2 * n)
        y0[:n] = self.equilibrium
        return y0

    # ------------------------------------------------------------------ run
    def run(self, progress: Callable[[float], None] | None = None, y0: np.ndarray | None = None, t0: float = 0.0,
            sink=None) -> RunOutput:  # fmt: skip
        """Integrate: discard ``transient``, then record ``duration``.

        ``progress`` is called with the simulated time advanced since the last call (s).
        ``sink`` (e.g. a :class:`~gearrotor.results.store.NetCDFStore`) receives each chunk of
        samples through ``sink.write(time, q, qd, mesh, bearing)``; the run then keeps only
        one chunk in memory and returns no sample arrays.
        """
        from .solvers.dopri5 import dopri5_samples
        from .solvers.rk4 import rk4_samples

        opt = self.options
        self._check_speed(t0)
        asm = self.assembly
        P = self.kernel_data()
        nd, nm, nb = asm.n_dof, asm.mesh_i.shape[0], asm.brg_i.shape[0]
        y = (self.initial_state() if y0 is None else np.array(y0, dtype=float)).copy()
        W, f, mo = work_arrays(asm.n_nodes, nd, nm)
        limit = self.divergence_limit
        method = opt.solver.method
        dt = self.dt if method == "rk4" else None
        nsub, nper = step_grid(dt, opt.sample_dt) if dt else (0, 1)
        stats = np.zeros(3, dtype=np.int64)
        h = [dt or opt.sample_dt / 4]
        kernel_s = [0.0]  # wall time inside the compiled integrator
        # the contact changes located to this gap (m): 1e-15 of the largest backlash (or of 10 µm),
        # near the round-off of delta, so that the finite differences of a period map (a step of
        # 1e-6 of the state's scale) see the event's motion and not the location's tolerance
        contact_tol = 1e-15 * max([abs(m.backlash) for m in self.system.meshes] + [1e-5])

        n_rec = opt.n_samples
        n_tr = int(round(opt.transient / opt.sample_dt))
        chunk = chunk_samples(opt.sample_dt, nper)
        n_buf = min(chunk, n_rec) if sink is not None else n_rec
        out_q = np.empty((n_buf, nd))
        out_qd = np.empty((n_buf, nd)) if opt.with_velocity else np.empty((0, nd))
        out_mesh = np.empty((n_buf, max(nm, 1), N_MESH_RECORDED))
        n_bc = 3 if asm.has_axial else 2  # bearing loads x, y (and z on shafts with helical gears)
        out_brg = np.empty((n_buf, nb, n_bc))
        dummy = (np.empty((1, nd)), np.empty((1, nd)), np.empty((1, max(nm, 1), N_MESH_RECORDED)),
                 np.empty((1, nb, n_bc)))  # fmt: skip

        def advance(t_start, k0, count, record_on):
            if sink is not None:
                k0 = 0
            if record_on:
                bufs = (out_q[k0 : k0 + count], out_qd[k0 : k0 + count] if opt.with_velocity else dummy[1],
                        out_mesh[k0 : k0 + count], out_brg[k0 : k0 + count])  # fmt: skip
            else:
                bufs = dummy
            locate = opt.solver.locate_switches
            t_kernel = _time.perf_counter()
            if method == "rk4":
                status = rk4_samples(t_start, y, dt, nsub, nper, count, P, W, f, mo, *bufs, record_on, opt.with_velocity,
                                     limit, locate, stats, opt.solver.locate_contacts,
                                     contact_tol)  # fmt: skip
            else:
                status, h[0] = dopri5_samples(
                    t_start, y, h[0], opt.solver.rtol, opt.solver.atol, opt.sample_dt, count, P, W, f, mo, *bufs,
                    record_on, opt.with_velocity, limit, opt.sample_dt, stats, locate,
                )  # fmt: skip
            kernel_s[0] += _time.perf_counter() - t_kernel
            if status >= 0:
                t_fail = t_start + (status + 1) * opt.sample_dt
                raise SimulationError(self._divergence_message(t_fail, dt))

        t = t0
        for phase_samples, record_on in ((n_tr, False), (n_rec, True)):
            k = 0
            while k < phase_samples:
                count = min(chunk, phase_samples - k)
                advance(t, k, count, record_on)
                if record_on and sink is not None:
                    times = t0 + (n_tr + k + np.arange(count)) * opt.sample_dt
                    sink.write(times, out_q[:count], out_qd[:count] if opt.with_velocity else None,
                               out_mesh[:count, :nm], out_brg[:count])  # fmt: skip
                t = t + count * opt.sample_dt
                k += count
                if progress is not None:
                    progress(count * opt.sample_dt)
        time = t0 + (n_tr + np.arange(n_rec)) * opt.sample_dt
        st = {"method": method, "kernel_s": kernel_s[0]}
        if self.basis is not None:
            b = self.basis
            st.update(reduction_boundary=b.kind, reduction_cutoff=b.cutoff, reduction_n=b.n_r)
        if method == "rk4":
            st.update(dt=dt, steps=int(stats[0]), split_steps=int(stats[1]), rhs_evaluations=int(stats[2]))
        else:
            st.update(steps=int(stats[0]), rejected=int(stats[1]), rhs_evaluations=int(stats[2]))
        if sink is not None:
            return RunOutput(time, None, None, None, None, y.copy(), dt, st)
        return RunOutput(time, out_q, out_qd if opt.with_velocity else None, out_mesh[:, :nm], out_brg, y.copy(), dt, st)

    @property
    def divergence_limit(self) -> float:
        """Displacement (m) beyond which a run counts as diverged.

        A tenth of the thinnest shaft's diameter beyond what the response is bounded by: the
        bow and eccentricity (the geometric centre follows a balanced bow, the mass centre an
        unbalanced one; the start-up transient can double them) and the static deflection.
        """
        if self._limit is not None and self._limit[0] is self.assembly and self._limit[1] is self.equilibrium:
            return self._limit[2]
        nf = self.assembly.node_f
        offsets = float(np.max(np.abs(nf[:, NF_RHO])) + np.max(nf[:, NF_E])) if nf.size else 0.0
        q0 = self.equilibrium
        static = float(np.max(np.abs(q0[self.assembly.dof[:, :2]]))) if q0.size else 0.0
        d_min = min(min(s.outer_diameters) for s in self.system.shafts)
        limit = 0.1 * d_min + 4.0 * (offsets + static)
        self._limit = (self.assembly, self.equilibrium, limit)
        return limit

    def _divergence_message(self, t_fail: float, dt: float | None) -> str:
        where = (f"the run diverged at t = {t_fail:.6g} s (NaN or a displacement beyond {self.divergence_limit:.3g} m: "
                 "a tenth of the shaft diameter beyond the bow, eccentricity and static deflection)")  # fmt: skip
        if dt is not None:
            rate = self.largest_rate
            stab = 2.78 / rate if rate > 0 else math.inf
            if dt > 0.8 * stab:
                return (f"{where}: the time step dt = {dt:.3g} s is too large for the fastest mode of the system "
                        f"({rate / (2 * math.pi):.4g} Hz; RK4 is stable up to about {stab:.3g} s); leave "
                        "simulation.dt at 'auto' or reduce it")  # fmt: skip
        return (f"{where}: the configuration is probably unstable (check the bearing support, the torques, the "
                "damping and the mesh parameters), or the time step is too large (try simulation.dt smaller, or "
                "solver = 'dopri5')")  # fmt: skip


def simulate(system: System, options: SimulationOptions | None = None, *, progress: bool = False,
             store: str | None = None, force: bool = False, max_time: float | None = None, echo=None,
             **kwargs):  # fmt: skip
    """Simulate ``system`` and return its steady-state :class:`~gearrotor.results.Result`.

    Parameters
    ----------
    system : System
        The model, e.g. ``gearrotor.presets.paper()``.
    options : SimulationOptions, optional
        Times, sampling and solver; keyword arguments (``transient``, ``duration``,
        ``sample_dt``, ``with_velocity``, ``solver``, ``reduction``) override its fields;
        ``reduction`` may be a :class:`~gearrotor.dynamics.reduction.Reduction`, ``"auto"``
        (the default reduction) or ``"none"``.
    progress : bool
        Show a progress bar (tqdm).
    store : path-like, optional
        Stream the samples to this netCDF file as they are computed (memory stays bounded
        whatever the duration) and return a lazily loaded result over it.
    force, max_time, echo
        The cost estimate (:func:`gearrotor.estimate.check`): a run estimated above
        ``max_time`` (s, default 4 h) is refused unless ``force``; ``echo`` is called with
        the :class:`~gearrotor.estimate.Estimate`. After the run, a mean speed that left its nominal value
        (:mod:`gearrotor.results.drift`) is written to the result's attributes and warned about.
    """
    from .results.result import Result

    options = options or SimulationOptions()
    if kwargs:
        if isinstance(kwargs.get("reduction"), str):
            from .dynamics.reduction import Reduction

            kwargs["reduction"] = Reduction.parse(kwargs["reduction"])
        unknown = set(kwargs) - {"transient", "duration", "sample_dt", "with_velocity", "solver", "reduction"}
        if unknown:
            raise TypeError(f"simulate() got unexpected keyword arguments {sorted(unknown)}")
        options = replace(options, **kwargs)
    from .estimate import check, check_counts

    check_counts(options)  # before any set-up
    sim = Simulation(system, options)
    check(sim, store=store, force=force, max_time=max_time, echo=echo)
    sink = None
    try:
        if store is not None:
            from .results.store import NetCDFStore

            sink = NetCDFStore(store, sim)  # removes its temporary file itself if interrupted while created
        if progress:
            from tqdm.auto import tqdm

            total = options.transient + options.duration
            with tqdm(total=round(total, 6), unit="s sim", desc=system.name or "simulate", leave=False,
                      bar_format="{l_bar}{bar}| {n:.3f}/{total:.3f} s [{elapsed}<{remaining}]") as bar:  # fmt: skip
                out = sim.run(progress=lambda dt: bar.update(dt), sink=sink)
        else:
            out = sim.run(sink=sink)
    except BaseException:
        if sink is not None:
            sink.abort()
        raise
    from .results.drift import mark_drift

    if sink is not None:
        sink.close(out.stats, drift=True)
        return mark_drift(Result.load(store, lazy=True))
    return mark_drift(Result.from_run(sim, out))
