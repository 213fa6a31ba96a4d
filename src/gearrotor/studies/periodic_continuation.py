"""Pseudo-arclength continuation of periodic orbits in a scalar parameter (docs/analyses.md).

The unknowns are u = (x, p): the orbit's state at t0 (the components that shooting solves
for, :mod:`gearrotor.analysis.periodic`, divided by a fixed scale) and the parameter (divided
by the width of the range). From a converged point u_k with unit tangent tau_k the predictor
is u_k + ds tau_k; the corrector solves the periodicity residuals, the phase condition and
tau_k . (u - u_k) = ds by Gauss-Newton with a backtracking line search, with the Jacobian of
u_k (chord), refreshed at the iterate where the line search fails or every ``corrector_iter``
iterations. The tangent at a new point is the null vector of [M - I, dR/dp; phase row, 0]
(SVD), oriented along the previous one. The arclength weighs the state's unknowns by
1/sqrt(their number): a unit step is a change of the RMS scaled state by 1 or of the
parameter by the whole range. Step control: the step halves when the corrector fails; a
converged point whose tangent has turned by more than ``max_turn`` from the last one's is
refused and the step halved (a predictor that crossed onto another branch, or over a pair of
folds, converges with the tangent turned: Allgower & Georg's steplength adaptation by the
angle, *Introduction to Numerical Continuation Methods*, 1990, §6.1). After an accepted
point the step grows by 1.5 after a convergence in at most 4 costly iterations (1.2 in 5 or
6) and shrinks by 0.7 after more; the costly ones are the Newton steps, and on the
Newton-Krylov path those with the period map's products (the recycled model's quasi-Newton
steps need none, and where only they run the step is not cut for them). The growth is also
held to half ``max_turn`` over the tangent's last turn, so that the next point turns by about
half the limit; the step lies between ``ds_min`` and ``ds_max`` and is cut so that no step
changes the parameter by more than ``dp_max`` of the range.

Every point carries its Floquet multipliers and stability. Between two points
(:mod:`gearrotor.studies.bifurcations`; the result, :class:`~gearrotor.studies.branch.Branch`,
and the checkpoint file in :mod:`gearrotor.studies.branch`):

- fold (saddle-node, turning point): the parameter's tangent changes sign; located at the
  vertex of the parabola p(s) through the three points around it;
- period doubling: the number of real multipliers below -1 changes;
- Neimark-Sacker: the number of complex multipliers outside the unit circle changes;
- both located by linear interpolation in s of the modulus minus 1 of the crossing multiplier.

Branch switching at a period doubling: start the period-2 branch from
:func:`gearrotor.analysis.periodic.period_doubled_orbit` with ``periods=2``.

The parameter is whatever ``system_of(p)`` makes of it (speed, torque, bow, damping,
backlash); with the speed, the period changes along the branch and the number of RK4 steps per
period is held (the largest needed at either end of the range), so that the discrete period
map is a smooth function of the parameter.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Callable

import numpy as np

from ..analysis.periodic import (FlowMap, PeriodicOrbit, ShootingOptions, _Shooting, find_periodic_orbit,
                                 floquet_multipliers, jacobian_method, monodromy_from)  # fmt: skip
from ..errors import ConfigError, SimulationError
from . import continuation_dense as dense
from .bifurcations import LABELS, detect
from .branch import (END_REASONS, Branch, BranchStoppedWarning, BranchTurnedBackWarning, _branch, _load_checkpoint,
                     _mark_end, _save_checkpoint)  # the warnings re-exported

if TYPE_CHECKING:  # pragma: no cover
    from ..model.system import System


@dataclass(frozen=True)
class ContinuationOptions:
    """Step control of :func:`continue_orbits`.

    Parameters
    ----------
    ds, ds_min, ds_max : float
        First, smallest and largest arclength step (scaled units, -).
    dp_max : float
        Largest change of the parameter per step, as a fraction of the range (-).
    max_points : int
        Points at most.
    corrector_iter : int
        Corrector iterations before the Jacobian is refreshed, and again before the step is cut.
    tol : float
        Corrector tolerance on the scaled residuals (-).
    fd_param : float
        Central-difference step in the parameter, as a fraction of the range (-).
    shooting : ShootingOptions
        The first orbit's solution, the differencing step and the stability tolerance.
    metrics : sequence of str
        Metrics of :func:`gearrotor.results.metrics.summary` recorded at each point.
    stability_every : int
        Newton-Krylov path only: the Floquet multipliers (Arnoldi) at every n-th point, at the
        last, and at the point after a fold, where the stability changes. Points between
        carry the stability of the last checked point (their multipliers are NaN, the
        ``checked`` variable of the branch says which), and period doublings and
        Neimark-Sacker points are detected between consecutive checked points only. 1 (the
        default): at every point.
    multipliers : str
        Newton-Krylov path only: ``"recycled"`` (default), the multipliers of the recycled
        model of M made exact on its dominant eigenvectors
        (:func:`~gearrotor.analysis.floquet_recycling.recycled_multipliers`, a few products a
        point); ``"arnoldi"``, implicitly restarted Arnoldi from scratch at every point.
    recycle_tol : float
        ``"recycled"``: the largest relative part of a wanted eigenvector of the model outside
        the directions probed at the point (-).
    recycle_guard : int
        ``"recycled"``: eigenvalues converged beyond the ``krylov_multipliers`` reported (a
        multiplier rising into the reported set from below is among them).
    multiplier_restart_every : int
        ``"recycled"``: Arnoldi from scratch instead at every n-th point (0: never; it is also
        the fallback where the recycled iteration does not converge).
    max_turn : float
        Largest turn of the tangent over one step (rad): a converged point whose tangent is
        turned further from the last one's is refused and the step halved (the predictor may
        have crossed onto another branch or over a pair of folds); the next step aims at half
        of it (module docstring). 0.6 rad (34 degrees; Allgower & Georg's steplength
        adaptation uses 30).
    multiplier_check : bool
        Newton-Krylov path only: also the leading multipliers of the dense monodromy (one
        forward difference per unknown, on their own products, left out of
        ``integrated_periods``) at every checked point, as ``multiplier_check_re`` /
        ``multiplier_check_im`` of the branch.
    """

    ds: float = 0.05
    ds_min: float = 1e-5
    ds_max: float = 1.0
    dp_max: float = 0.02
    max_points: int = 400
    corrector_iter: int = 6
    tol: float = 1e-6
    fd_param: float = 1e-6
    shooting: ShootingOptions = field(default_factory=ShootingOptions)
    metrics: tuple[str, ...] = ("dte_p2p", "dte_rms", "dte_mean", "separated_fraction", "back_contact_fraction")
    stability_every: int = 1
    multipliers: str = "recycled"
    recycle_tol: float = 1e-4
    recycle_guard: int = 2
    multiplier_restart_every: int = 0
    multiplier_check: bool = False
    max_turn: float = 0.6

    def __post_init__(self):
        if self.multipliers not in ("recycled", "arnoldi"):
            raise ConfigError("continuation.multipliers", f"expected 'recycled' or 'arnoldi', got {self.multipliers!r}")
        if not (isinstance(self.recycle_tol, float) and 0 < self.recycle_tol < 1):
            raise ConfigError("continuation.recycle_tol", f"expected a number in (0, 1), got {self.recycle_tol!r}")
        for key in ("recycle_guard", "multiplier_restart_every"):
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise ConfigError(f"continuation.{key}", f"expected an integer >= 0, got {v!r}")
        if not isinstance(self.multiplier_check, bool):
            raise ConfigError("continuation.multiplier_check", f"expected true or false, got {self.multiplier_check!r}")
        v = self.stability_every
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise ConfigError("continuation.stability_every", f"expected an integer >= 1, got {v!r}")
        if isinstance(self.max_turn, bool) or not (isinstance(self.max_turn, (int, float))
                                                   and 0 < self.max_turn <= math.pi):  # fmt: skip
            raise ConfigError("continuation.max_turn", f"expected an angle in (0, pi] rad, got {self.max_turn!r}")
        for key in ("ds", "ds_min", "ds_max", "dp_max", "tol", "fd_param"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"continuation.{key}", f"expected a positive number, got {v!r}")
        if not self.ds_min <= self.ds <= self.ds_max:
            raise ConfigError("continuation.ds", "expected ds_min <= ds <= ds_max")


# ---------------------------------------------------------------------- continuation
class _Problem:
    """Residuals and Jacobians of the shooting problem along the parameter."""

    def __init__(self, system_of: Callable[[float], "System"], p0: float, p1: float, orbit: PeriodicOrbit,
                 opts: ContinuationOptions, steps: int, periods: int = 1):  # fmt: skip
        self.system_of, self.p0, self.width = system_of, p0, abs(p1 - p0)
        self.periods = int(periods)
        self.opts = opts
        self.steps = steps
        # the state's unknowns are weighted by 1 / sqrt(their number) in the arclength: a unit
        # step is then a change of the RMS scaled state by 1, or of the parameter by the range
        nfree = 2 * orbit.flow.n - len(orbit.flow.held)
        self.weight = math.sqrt(nfree * opts.shooting.segments)
        self.D = orbit.scale * self.weight
        self.t0 = orbit.t0
        self.fixed = orbit.y0.copy()
        self._flows: dict[float, FlowMap] = {}
        self._steps_dropped = 0  # RK4 steps of the period maps dropped from the cache
        self.shoot_opts = opts.shooting
        self.sh0 = self.shooting(p0)
        self.krylov = jacobian_method(opts.shooting, self.sh0.nf * opts.shooting.segments) == "krylov"
        if self.krylov and opts.shooting.saltation:
            raise ConfigError("periodic.saltation", "the saltation-corrected multipliers along a branch need the "
                              "dense path: set jacobian = 'dense' (or saltation = false)")  # fmt: skip

    @property
    def integrated_periods(self) -> float:
        """Periods integrated by the period maps of the branch so far (the machine-independent cost)."""
        return (self._steps_dropped + sum(f.integrated_steps for f in self._flows.values())) / self.steps

    def p(self, ps: float) -> float:
        return self.p0 + ps * self.width

    def flow(self, p: float) -> FlowMap:
        if p not in self._flows:
            if len(self._flows) > 6:
                self._steps_dropped += self._flows.pop(next(iter(self._flows))).integrated_steps
            sys = self.system_of(p)
            self._flows[p] = FlowMap(sys, steps=self.steps, periods=self.periods,
                                     mesh=self.shoot_opts.mesh, locate_contacts=self.shoot_opts.contacts)  # fmt: skip
        return self._flows[p]

    def shooting(self, p: float) -> _Shooting:
        return _Shooting(self.flow(p), self.t0, self.D, self.shoot_opts.segments, self.shoot_opts.fd_step, self.fixed,
                         self.shoot_opts.threads)  # fmt: skip

    def residual(self, u: np.ndarray) -> np.ndarray:
        return self.shooting(self.p(u[-1])).residual(u[:-1])

    def jacobian(self, u: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
        """[dR/dx, dR/dp] at u (p scaled), and the segment Jacobians (monodromy)."""
        sh = self.shooting(self.p(u[-1]))
        Jx, blocks = sh.jacobian(u[:-1])
        h = self.opts.fd_param
        rp = self.shooting(self.p(u[-1] + h)).residual(u[:-1])
        rm = self.shooting(self.p(u[-1] - h)).residual(u[:-1])
        return np.column_stack([Jx, (rp - rm) / (2 * h)]), blocks

    def phase(self, u: np.ndarray, ref: np.ndarray) -> tuple[np.ndarray | None, float]:
        row = self.sh0.phase_row()
        if row is None:
            return None, 0.0
        row = np.append(row, 0.0)
        return row, float(row @ (u - ref))


def continue_orbits(system_of: Callable[[float], "System"], p0: float, p1: float, *, parameter: str = "parameter",
                    options: ContinuationOptions | None = None, orbit: PeriodicOrbit | None = None,
                    y0: np.ndarray | None = None, checkpoint: str | os.PathLike | None = None,
                    periods: int = 1, progress: bool = False) -> Branch:  # fmt: skip
    """Continue the periodic orbit of ``system_of(p0)`` in the parameter until it leaves [p0, p1].

    Parameters
    ----------
    system_of : callable
        p -> System (any scalar parameter, in its SI unit).
    p0, p1 : float
        Start and end of the range. The branch starts at p0 towards p1 and is followed through
        turning points until the parameter leaves the closed range (or ``max_points``).
    parameter : str
        Name of the parameter (labels, files).
    options : ContinuationOptions
    orbit, y0 : optional
        The first orbit, or a state to start its shooting from (default: the static equilibrium
        and ``shooting.settle_periods`` periods).
    checkpoint : path, optional
        netCDF file of the branch so far, rewritten after every point; if it exists, the
        continuation resumes from its last point (same arguments expected).
    periods : int
        The orbits' period in forcing periods (2 for the branch born at a period doubling,
        started from :func:`gearrotor.analysis.periodic.period_doubled_orbit`).

    Returns
    -------
    Branch
        Its ``ds.attrs["end"]`` says how it ended (:data:`END_REASONS`).

    Warns
    -----
    BranchStoppedWarning
        It stopped inside the range (``ds_min`` or ``max_points``): :attr:`Branch.complete`
        is false.
    BranchTurnedBackWarning
        It turned back and left the range past ``p0`` (complete as a branch): the part of the
        range beyond its farthest point (``ds.attrs["unreached"]``, :meth:`Branch.end_note`)
        holds none of its points; a continuation from ``p1`` towards ``p0`` reaches the orbits
        there.
    """
    opts = options or ContinuationOptions()
    if p1 == p0:
        raise ConfigError("continuation", "the range of the parameter is empty (p0 = p1)")
    sys0 = system_of(p0)
    # steps per period: the finer of the two ends, held along the branch
    steps = 0
    for p in (p0, p1):
        f = FlowMap(system_of(p), samples_per_period=opts.shooting.samples_per_period, mesh=opts.shooting.mesh,
                    locate_contacts=opts.shooting.contacts)  # fmt: skip
        steps = max(steps, f.steps)
    if isinstance(periods, bool) or not isinstance(periods, int) or periods < 1:
        raise ConfigError("continuation.periods", f"expected an integer >= 1, got {periods!r}")
    steps = int(math.ceil(steps * periods / opts.shooting.segments) * opts.shooting.segments)
    resume = _load_checkpoint(checkpoint)
    if orbit is None and resume is None:
        # the first point's multipliers come from the continuation (multipliers(), below); the
        # models of M start from the monodromy at the start of the orbit's Newton iteration
        orbit = find_periodic_orbit(sys0, y0=y0, options=opts.shooting, multipliers=False,
                                    flow=FlowMap(sys0, steps=steps, periods=periods,
                                                 mesh=opts.shooting.mesh, locate_contacts=opts.shooting.contacts),
                                    start_monodromy=True)  # fmt: skip
    if resume is not None:
        orbit = _orbit_from(resume, system_of, steps, opts, periods)
    prob = _Problem(system_of, p0, p1, orbit, opts, steps, periods)
    sign = 1.0 if p1 > p0 else -1.0
    sh = prob.sh0
    records: list[dict] = []
    if resume is not None:
        records = resume["records"]
        u = np.append(records[-1]["x"], (records[-1]["p"] - p0) / prob.width)
        ds = float(resume["ds"])
        prev_tau = np.asarray(resume["tau"])
        s_acc = float(records[-1]["s"])
    else:
        x = orbit.y0[sh.free] / prob.D[sh.free]
        if opts.shooting.segments > 1:
            xs, yy = [x], orbit.y0
            for j in range(opts.shooting.segments - 1):
                yy = sh.flow(yy, sh.times()[j], sh.seg_steps)
                xs.append(yy[sh.free] / prob.D[sh.free])
            x = np.concatenate(xs)
        u = np.append(x, 0.0)
        ds = opts.ds
        prev_tau = None
        s_acc = 0.0
    ref = u.copy()  # phase reference: theta of the input at t0 stays at the first point's value
    if prob.krylov:  # no dense monodromy: the model of M starts at 0 and learns from the products
        from . import continuation_krylov as nk

        stats = nk.KrylovStats()
        prob.last_stable = bool(records[-1]["stable"]) if records else True
        prob.Mhat = np.zeros((sh.nf, sh.nf))
        if resume is None and orbit.start_monodromy is not None and orbit.start_monodromy.shape == prob.Mhat.shape:
            nk.seed_model(prob, orbit.start_monodromy)
        pt = nk.KrylovPoint(prob, u, stats=stats)
        prob.dRdp = pt.dRdp
        J, blocks = None, nk.multipliers(pt, opts)  # the first products teach the model
        e_p = np.zeros_like(u)
        e_p[-1] = sign
        tau = nk.tangent(prob, pt, ref, e_p if prev_tau is None else prev_tau, opts)
    else:
        J, blocks = prob.jacobian(u)
        row, _ = prob.phase(u, ref)
        tau = dense.tangent(J, row, prev_tau)
    if prev_tau is None and tau[-1] * sign < 0:
        tau = -tau
    if not records:
        records.append(_record(prob, u, blocks, s_acc, opts))
        records[-1]["tau_p"] = float(tau[-1])
        _krylov_extras(prob, records[-1], blocks is not None)
        _save_checkpoint(checkpoint, records, tau, ds, parameter, prob)
    lo, hi = min(p0, p1), max(p0, p1)
    from tqdm.auto import tqdm

    bar = tqdm(total=opts.max_points, desc=f"continue {parameter}", unit="pt", disable=not progress, leave=False)
    def left(p: float) -> str | None:
        """``"p1"`` / ``"p0"`` where ``p`` lies past the end / the start of the range, else None."""
        if lo - 1e-12 * prob.width <= p <= hi + 1e-12 * prob.width:
            return None
        return "p1" if (p - p0) * sign > 0 else "p0"

    end = left(records[-1]["p"]) or "max_points"  # why the branch ends (END_REASONS); set on resuming one that left
    refused = 0  # steps refused for the tangent's turn
    try:
        while end == "max_points" and len(records) < opts.max_points:
            dpm = opts.dp_max
            if abs(tau[-1]) * ds > dpm:
                ds_eff = dpm / abs(tau[-1])
            else:
                ds_eff = ds
            new = nk.correct(prob, u, tau, ds_eff, ref, opts, stats) if prob.krylov else dense.correct(
                prob, u, tau, ds_eff, J, ref, opts)
            if new is not None:
                try:
                    if prob.krylov:
                        u_new, pt, its, costly = new
                        tau_new = nk.tangent(prob, pt, ref, tau, opts)
                    else:
                        u_new, J_new, blocks_new, its = new
                        costly = its
                        row, _ = prob.phase(u_new, ref)
                        tau_new = dense.tangent(J_new, row, tau)
                    turn = float(np.arccos(np.clip(tau @ tau_new, -1.0, 1.0)))
                    if turn > opts.max_turn and ds_eff / 2 >= opts.ds_min:
                        # the tangent turned too far for one step (the predictor may have crossed
                        # to another branch, or over a pair of folds): refused, the step halved
                        refused += 1
                        new = None
                    elif prob.krylov:
                        check = (len(records) % opts.stability_every == 0 or tau_new[-1] * tau[-1] < 0
                                 or not (lo <= pt.p <= hi))  # fmt: skip
                        J_new, blocks_new = None, nk.multipliers(pt, opts, len(records)) if check else None
                except (SimulationError, ConfigError):
                    new = None
            if new is None:  # the corrector failed, or the point was refused: half the step again
                ds = ds_eff / 2
                if ds < opts.ds_min:
                    end = "ds_min"
                    break
                continue
            s_acc += float(np.linalg.norm(u_new - u))
            u, J, blocks, tau = u_new, J_new, blocks_new, tau_new
            records.append(_record(prob, u, blocks, s_acc, opts))
            records[-1]["tau_p"] = float(tau[-1])
            records[-1]["turn"] = turn
            _krylov_extras(prob, records[-1], blocks is not None)
            bar.update(1)
            ds = min(ds_eff * _growth(costly, turn, opts), opts.ds_max)
            ds = max(ds, opts.ds_min)
            _save_checkpoint(checkpoint, records, tau, ds, parameter, prob)
            if left(records[-1]["p"]):
                end = left(records[-1]["p"])
                break
    finally:
        bar.close()
    prob.last = (np.asarray(tau), float(ds))
    branch = _branch(records, parameter, opts, prob)
    _mark_end(branch, end, parameter, p0, p1, opts)
    first = 0.0 if resume is not None or orbit.flow in prob._flows.values() else orbit.flow.integrated_steps / steps
    branch.ds.attrs["integrated_periods"] = prob.integrated_periods + first - getattr(prob, "check_periods", 0.0)
    branch.ds.attrs["jacobian"] = "krylov" if prob.krylov else "dense"
    branch.ds.attrs["refused_steps"] = refused
    if prob.krylov:  # the largest Rayleigh-Ritz residual of the kept multipliers along the branch
        branch.ds.attrs["stability_periods"] = float(getattr(prob, "stability_periods", 0))
        branch.ds.attrs["multipliers"] = opts.multipliers
    return branch


def _growth(costly: int, turn: float, opts: ContinuationOptions) -> float:
    """Factor of the next step after a converged one (module docstring): by the corrector's
    costly iterations (``costly``: Newton steps, or on the Newton-Krylov path its steps with
    the period map's products, the model's quasi-Newton steps being free), at most 1.5, and by
    the tangent's turn ``turn`` (rad), so that the next turns by about half ``max_turn``; not
    below 0.5."""
    grow = 1.5 if costly <= 4 else (1.2 if costly <= 6 else 0.7)
    return max(min(grow, 0.5 * opts.max_turn / max(turn, 1e-12)), 0.5)


def _krylov_extras(prob: _Problem, record: dict, checked: bool) -> None:
    """The Newton-Krylov point's multiplier diagnostics: the recycled residual bound and,
    with ``multiplier_check``, the multipliers of the point's dense monodromy."""
    if not prob.krylov or not checked:
        return
    record["mu_residual"] = float(getattr(prob, "multiplier_residual", math.nan))
    if getattr(prob, "check_mu", None) is not None:
        record["mu_check"] = np.asarray(prob.check_mu, dtype=complex)


def _record(prob: _Problem, u: np.ndarray, blocks, s: float, opts: ContinuationOptions) -> dict:
    """The record of point u; ``blocks`` the segment Jacobians (dense) or the (nontrivial,
    trivial) multipliers (Newton-Krylov)."""
    p = prob.p(u[-1])
    sh = prob.shooting(p)
    y = sh.full(u[: sh.nf])
    if prob.krylov and blocks is None:  # stability not checked here: carried from the last point
        summ = PeriodicOrbit(y, prob.t0, sh.flow.period, np.empty(0, complex), np.empty(0, complex), np.empty((0, 0)),
                             prob.D / prob.weight, 0.0, 0, sh.flow, opts.shooting.mesh, opts.shooting.min_samples,
                             opts.shooting.stability_tol)  # fmt: skip
        stable = prob.last_stable
        return {"p": p, "s": s, "x": u[:-1].copy(), "y0": y, "mu": np.empty(0, complex), "stable": stable,
                "rho": math.nan, "norm": summ.orbit_norm(), "period": sh.flow.period, "checked": False,
                "metrics": {k: float(v) for k, v in summ.summary().items() if k in opts.metrics}, "tau_p": math.nan}
    if prob.krylov:
        M = np.empty((0, 0))
        mu, triv = blocks
    else:
        M = monodromy_from(blocks)
        mu, triv = floquet_multipliers(M, sh.flow, y, prob.t0, prob.D, sh.free)
    orbit = PeriodicOrbit(y, prob.t0, sh.flow.period, mu, triv, M, prob.D / prob.weight, 0.0, 0, sh.flow,
                          opts.shooting.mesh,
                          opts.shooting.min_samples, opts.shooting.stability_tol)  # fmt: skip
    if opts.shooting.saltation and not prob.krylov:  # the contact changes' jumps (docs/analyses.md)
        from ..analysis.saltation import saltation_monodromy

        Ms, _ = saltation_monodromy(orbit, opts.shooting.fd_step)
        mu, triv = floquet_multipliers(Ms, sh.flow, y, prob.t0, orbit.scale, sh.free)
        orbit = replace(orbit, multipliers=mu, trivial=triv, monodromy=Ms)
    summ = orbit.summary()
    prob.last_stable = orbit.stable
    return {"p": p, "s": s, "x": u[:-1].copy(), "y0": y, "mu": mu, "stable": orbit.stable, "checked": True,
            "rho": orbit.spectral_radius, "norm": orbit.orbit_norm(), "period": sh.flow.period,
            "metrics": {k: float(summ[k]) for k in opts.metrics}, "tau_p": math.nan}  # fmt: skip


def _orbit_from(resume, system_of, steps, opts, periods) -> PeriodicOrbit:
    """A stand-in first orbit for a resumed branch (its state, scale and t0)."""
    r0 = resume["records"][0]
    sys = system_of(r0["p"])
    flow = FlowMap(sys, steps=steps, periods=periods, mesh=opts.shooting.mesh,
                   locate_contacts=opts.shooting.contacts)  # fmt: skip
    return PeriodicOrbit(np.asarray(r0["y0"]), resume["t0"], flow.period, r0["mu"], np.empty(0), np.empty((0, 0)),
                         resume["scale"], 0.0, 0, flow)  # fmt: skip


__all__ = ["ContinuationOptions", "Branch", "continue_orbits", "detect", "LABELS", "BranchStoppedWarning",
           "BranchTurnedBackWarning", "END_REASONS"]
