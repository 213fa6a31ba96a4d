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

Layout: the period and the period map are in :mod:`gearrotor.analysis.period_map`
(:func:`forcing_period`, :class:`FlowMap`), the shooting problem, its options and the
Gauss-Newton iteration in :mod:`gearrotor.analysis.shooting`; this module holds the orbit
(:class:`PeriodicOrbit`), its Floquet multipliers and the solvers (:func:`find_periodic_orbit`,
:func:`period_doubled_orbit`), and re-exports the names of the other two.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ConfigError, SimulationError
# the period map and the shooting problem, re-exported where they were defined before
from .period_map import FlowMap, forcing_period
from .shooting import KRYLOV_FROM, ShootingOptions, _Shooting, jacobian_method, monodromy_from, newton, state_scale

if TYPE_CHECKING:  # pragma: no cover
    import xarray as xr

    from ..model.system import System


# ---------------------------------------------------------------------- the result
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


# ---------------------------------------------------------------------- Floquet multipliers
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


# ---------------------------------------------------------------------- the solver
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
