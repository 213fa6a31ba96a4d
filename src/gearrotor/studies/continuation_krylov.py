"""The Newton-Krylov predictor-corrector of :func:`~gearrotor.studies.continue_orbits`.

With ``shooting.jacobian = "krylov"`` (or ``"auto"`` on a large state, see
:class:`~gearrotor.analysis.ShootingOptions`) no monodromy matrix is formed
(:mod:`gearrotor.analysis.krylov`, docs/analyses.md):

- at a point u = (x, p) the period map's products M v are forward differences along v (one
  period integration each, the base end state being the residual's own integration), and the
  parameter derivative dR/dp is one forward difference in p (``fd_param`` of the range);
- corrector (:func:`correct`): on [R(x, p); tau . (u - u_pred); phase], quasi-Newton steps
  on the recycled model of the bordered Jacobian [M - I, dR/dp, c; tau^T, 0; b^T, 0] (c the
  unfolding column of the phase, b the phase row; Broyden-updated), and where such a step
  does not cut the residual to :data:`QUASI_NEWTON_ACCEPT` of its value a Newton-Krylov
  step: that system with the period map's
  products by GMRES, the dense corrector's line search;
- tangent: [M - I, dR/dp, c; b^T, 0; tau_prev^T, 0] t = (0, 0, 1), normalised, by GMRES
  (preconditioned by the model) with the point's own dR/dp (one difference in p);
- multipliers: the ``krylov_multipliers`` largest at the converged points where stability is
  checked (``stability_every``): from the recycled model, made exact on its dominant
  eigenvectors by a few products (:mod:`gearrotor.analysis.floquet_recycling`, the default
  ``multipliers = "recycled"``), or by Arnoldi from scratch (``"arnoldi"``);
- the products of every solve update a dense approximation of M (it starts as the dense M at
  the start of the first orbit's Newton iteration, :func:`seed_model`, or of the first point
  where the branch is resumed or given its first orbit; multi-secant updates; ARPACK's
  products are left out,
  :func:`~gearrotor.analysis.krylov.secant_update`) that preconditions GMRES: the spectrum of
  a short period has no gap (at 20 000 rpm on the paper preset the 21st multiplier by
  modulus is 0.83, the 41st 0.70), so unpreconditioned GMRES needs tens of products per
  solve (about 440 periods a point were measured on the benchmark without the model).

Folds come from the sign of the tangent's parameter component, period doubling and
Neimark-Sacker from the Arnoldi multipliers, as in the dense path.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import lu_factor, lu_solve

from ..analysis.krylov import (KrylovStats, PeriodMapOperator, arnoldi_multipliers, bordered_step, secant_update,
                               unfolding_column)  # fmt: skip
from ..errors import ConfigError, SimulationError


class KrylovPoint:
    """What the Newton-Krylov steps need at u: the shooting problem, the end state, the
    residual, dR/dp and the period-map operator."""

    def __init__(self, prob, u: np.ndarray, end: np.ndarray | None = None, stats: KrylovStats | None = None):
        so = prob.opts.shooting
        self.prob = prob
        self.u = np.asarray(u, dtype=float)
        self.p = prob.p(self.u[-1])
        self.sh = prob.shooting(self.p)
        x = self.u[:-1]
        self.x = x
        if end is None:
            end = self.sh.segment(x, 0)
        self.end = end
        self.r = end - x
        h = prob.opts.fd_param
        self.dRdp = (prob.shooting(prob.p(self.u[-1] + h)).residual(x) - self.r) / h
        self.op = PeriodMapOperator(self.sh, x, end, so.fd_step, stats=stats)
        self.c = unfolding_column(self.sh, self.sh.full(x))
        #: the products (u, M u) taken at this point so far (the recycled multipliers reuse them)
        self.pairs: list[tuple[np.ndarray, np.ndarray]] = []

    def solve(self, r, rows, rhs_rows, opts) -> np.ndarray:
        """The bordered step (module docstring); rows over (dx, dp)."""
        so = opts.shooting
        cols = [] if self.c is None else [self.c]
        try:
            return bordered_step(self.op, r, rows, rhs_rows, cols, [self.dRdp], so.krylov_tol, so.krylov_maxiter,
                                 self.prob.Mhat)  # fmt: skip
        finally:
            self.recycle()

    def recycle(self) -> None:
        """Update the problem's approximation of M with this point's products (secant pairs)."""
        self.prob.Mhat = secant_update(self.prob.Mhat, self.op.log)
        self.keep_products()

    def keep_products(self) -> None:
        """Move the products taken since the last call into :attr:`pairs` (no model learns them)."""
        self.pairs.extend(self.op.log)
        self.op.log.clear()


def model_matrix(prob, c: np.ndarray | None, dRdp: np.ndarray, rows: list[np.ndarray]) -> np.ndarray:
    """The bordered matrix [Mhat - I, dR/dp, c; rows] of the recycled model (square)."""
    n = prob.Mhat.shape[0]
    cols = [dRdp] + ([] if c is None else [c])
    N = n + len(cols)
    A = np.zeros((N, N))
    A[:n, :n] = prob.Mhat - np.eye(n)
    for i, col in enumerate(cols):
        A[:n, n + i] = col
    for i, row in enumerate(rows):
        A[n + i, : n + 1] = row
    return A


def tangent(prob, pt: KrylovPoint, ref: np.ndarray, previous: np.ndarray, opts) -> np.ndarray:
    """The unit tangent at ``pt``, on the side of ``previous`` (module docstring), by GMRES on
    the period map's products (preconditioned by the recycled model): the sign of its
    parameter component marks the folds, so it is not taken from the model alone."""
    row, _ = prob.phase(pt.u, ref)
    rows = ([row] if row is not None else []) + [previous]
    rhs = ([0.0] if row is not None else []) + [-1.0]
    t = pt.solve(np.zeros_like(pt.r), rows, rhs, opts)
    t = t / np.linalg.norm(t)
    return -t if t @ previous < 0 else t


#: The factor by which a quasi-Newton step of the corrector must cut the largest residual to be
#: kept (else a Newton-Krylov step is taken). One costs a period, a Newton-Krylov step about
#: ten, and the Broyden-updated model's next steps are faster: on the frequency-response
#: benchmark's ranges (gearrotor.benchmarks.periodic) 0.8 took 110-120 periods off each
#: against 0.5 (749 -> 630 on the default range's corrector), 0.9 and 0.95 less, with the same
#: points, folds and sweep differences.
QUASI_NEWTON_ACCEPT = 0.8


def correct(prob, u: np.ndarray, tau: np.ndarray, ds: float, ref: np.ndarray, opts, stats: KrylovStats):
    """Corrector from u + ds tau; returns (u, KrylovPoint, iterations, Newton-Krylov steps
    among them) or None.

    Each iteration first tries the quasi-Newton step of the recycled model (the bordered
    system with Mhat and the last dR/dp, solved densely, no product), kept if it cuts the
    largest residual to :data:`QUASI_NEWTON_ACCEPT` of its value, the model then
    Broyden-updated; else a Newton-Krylov step by GMRES on
    the period map's products (preconditioned by the model) with the dense corrector's line
    search. A converged point more than 1.5 ``dp_max`` of the range away in the parameter is
    refused (the corrector's hyperplane may meet a strongly curved branch far from the
    predictor): the step is then cut, so the branch keeps the spacing asked.
    """
    up = u + ds * tau
    w = prob.weight

    def evaluate(v):
        if np.linalg.norm(v - u) > 3.0 * ds + 1e-12:
            return None, None, math.inf  # the corrector wandered off
        try:
            sh = prob.shooting(prob.p(v[-1]))
            end = sh.segment(v[:-1], 0)
        except (SimulationError, ConfigError):
            return None, None, math.inf
        row, ph = prob.phase(v, ref)
        b = np.concatenate([end - v[:-1], [tau @ (v - up)] + ([ph] if row is not None else [])])
        if not np.all(np.isfinite(b)):
            return None, None, math.inf
        return b, end, float(np.max(np.abs(b))) * w

    v = up.copy()
    b, end, merit = evaluate(v)
    if b is None:
        return None
    row, _ = prob.phase(up, ref)
    rows = [tau] + ([row] if row is not None else [])
    nf = u.size - 1
    c = unfolding_column(prob.shooting(prob.p(v[-1])), prob.shooting(prob.p(v[-1])).full(v[:-1]))
    costly = 0  # Newton-Krylov steps (the quasi-Newton ones need no product)
    for its in range(1, 2 * opts.corrector_iter + 1):
        # a quasi-Newton step on the recycled model (no product), Broyden-updated
        dv = lu_solve(lu_factor(model_matrix(prob, c, prob.dRdp, rows)), -b)[: u.size]
        bn, en, mn = evaluate(v + dv)
        if bn is not None and mn < QUASI_NEWTON_ACCEPT * merit:
            broyden(prob, dv, bn[:nf] - b[:nf])
            v, b, end, merit = v + dv, bn, en, mn
        else:  # a Newton-Krylov step (GMRES preconditioned by the model)
            costly += 1
            try:
                pt = KrylovPoint(prob, v, end, stats)
                prob.dRdp = pt.dRdp
                dv = pt.solve(b[:nf], rows, list(b[nf:]), opts)
            except (SimulationError, ConfigError):
                return None
            lam, accepted = 1.0, False
            while lam >= 1.0 / 16:
                bn, en, mn = evaluate(v + lam * dv)
                if bn is not None and mn < (1.0 - 1e-4 * lam) * merit:
                    accepted = True
                    break
                lam *= 0.5
            if not accepted:
                return None
            v, b, end, merit = v + lam * dv, bn, en, mn
        if merit <= opts.tol:
            if abs(v[-1] - u[-1]) > 1.5 * opts.dp_max:
                return None  # landed too far along the parameter: the step is cut, the spacing kept
            try:
                pt = KrylovPoint(prob, v, end, stats)
            except (SimulationError, ConfigError):
                return None
            prob.dRdp = pt.dRdp
            return v, pt, its, costly
    return None


def broyden(prob, dv: np.ndarray, dr: np.ndarray) -> None:
    """Broyden's update of the model [Mhat - I, dR/dp] with a step dv (over x and p) and the
    change dr of the periodicity residual it made."""
    G = np.column_stack([prob.Mhat - np.eye(prob.Mhat.shape[0]), prob.dRdp])
    G += np.outer(dr - G @ dv, dv) / float(dv @ dv)
    prob.Mhat = G[:, :-1] + np.eye(prob.Mhat.shape[0])
    prob.dRdp = G[:, -1].copy()


#: Relative accuracy asked of ARPACK for the multipliers along a branch (about 4e-6 found on
#: the paper preset at 20 000 rpm against the dense monodromy, inside the stability
#: tolerance 1e-5; ``arnoldi_multipliers``' own default 1e-8 costs about twice the products).
ARNOLDI_TOL = 1e-5


def seed_model(prob, M: np.ndarray) -> None:
    """Start both models of M from ``M``, the dense monodromy near the first point (the orbit's
    Newton start, :func:`~gearrotor.analysis.find_periodic_orbit` with ``start_monodromy``):
    the corrector's, and the spectral model of the recycled multipliers, which their probes
    then make exact on the dominant eigenvectors at the first point (about 10 products instead
    of a second dense monodromy there)."""
    prob.Mhat = np.array(M, dtype=float)
    prob.Mspec = prob.Mhat.copy()
    prob.Mspec_eigen = None  # no eigenpairs of it yet (recycled_multipliers' start)
    prob.model_exact = True


def multipliers(pt: KrylovPoint, opts, index: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(nontrivial, trivial) leading Floquet multipliers at ``pt``, the point number ``index``
    of the branch.

    Both models of M start from a dense M by forward differences (fewer products than
    Arnoldi from scratch needs on the paper preset's spectrum without a gap): the one at the
    start of the first orbit's Newton iteration (:func:`seed_model`), else, at the first point,
    that point's (n products). ``opts.multipliers = "recycled"`` (default): at every point, the
    first included, by
    :func:`~gearrotor.analysis.floquet_recycling.recycled_multipliers` on the model; where that
    does not converge, and at every ``multiplier_restart_every``-th point, by Arnoldi from
    scratch. ``"arnoldi"``: by
    :func:`~gearrotor.analysis.krylov.arnoldi_multipliers` (to :data:`ARNOLDI_TOL`, from the
    uniform start vector: started from the last point's leading eigenvector, ARPACK missed a
    leading pair of the clustered spectrum) at every point; its products update neither
    model. The period integrations are added to ``prob.stability_periods``; with
    ``opts.multiplier_check`` the leading multipliers of the point's dense monodromy (one
    forward difference per unknown, on products of their own, not counted and not recycled)
    are left in ``prob.check_mu``: an Arnoldi from scratch was not a safe reference, since on
    the clustered spectrum it can miss a pair (to 1e-10, it missed the fourth pair at one
    point of the frequency-response benchmark, :mod:`gearrotor.benchmarks.periodic`, where
    the recycled multipliers and the dense monodromy agreed).
    """
    from .._blas import one_blas_thread

    with one_blas_thread():  # small dense algebra: a BLAS thread per core is slower (40x measured)
        return _multipliers(pt, opts, index)


def _multipliers(pt: KrylovPoint, opts, index: int) -> tuple[np.ndarray, np.ndarray]:
    from ..analysis.floquet_recycling import recycled_multipliers

    prob, so = pt.prob, opts.shooting
    k = so.krylov_multipliers
    y = pt.sh.full(pt.x)
    before = pt.op.stats.products
    every = opts.multiplier_restart_every
    method = opts.multipliers
    if method == "recycled" and every and index % every == 0 and index > 0:
        method = "arnoldi"
    residual, done = math.nan, False
    if not getattr(prob, "model_exact", False):  # no seed: the first point's M itself, column by column
        seed_model(prob, pt.op.dense())
        pt.keep_products()
    if method == "recycled":
        # the spectral model: updated only with its own products at converged points, not
        # with the tangent's GMRES products there (nearly dependent, each with the noise of a
        # difference, they slowed its iteration: 1430 -> 1091 periods on the benchmark of
        # gearrotor.benchmarks.periodic); the eigenpairs of the model that the last point's
        # check left are followed from there
        mu, triv, Mh, info = recycled_multipliers(pt.op, y, k, prob.Mspec, [], opts.recycle_tol, opts.recycle_guard,
                                                  start=getattr(prob, "Mspec_eigen", None))  # fmt: skip
        # the probes (exact products at the orbit, on the dominant eigenvectors) teach the
        # corrector's model prob.Mhat too (ARPACK's, below, do not): 873 -> 749 periods of the
        # corrector on the benchmark, the multipliers' unchanged (the branch's points then
        # depend on stability_every, within the corrector's tolerance)
        pt.recycle()
        prob.Mspec_eigen = info.tracked
        if info.converged:
            prob.Mspec, residual, done = Mh, info.residual, True
    if not done:
        mu, triv = arnoldi_multipliers(pt.op, y, k, ARNOLDI_TOL)
        pt.keep_products()
        # neither model learns ARPACK's products: fitted to them (many, nearly dependent, each
        # with the noise of a difference) the spectral model went wrong off their span (the next
        # point's recycled multipliers off by 7e-5, the Meissner pair), and the corrector's, as
        # GMRES's preconditioner, made the tangents stall at residuals of 1e-2 to 1e-1: with
        # multipliers = "arnoldi" the benchmark's branch stopped at ds_min at 19 655 rpm, and
        # without them it covers the range (40 points, the folds of the recycled branch)
    prob.stability_periods = getattr(prob, "stability_periods", 0) + pt.op.stats.products - before
    prob.multiplier_residual = residual
    prob.check_mu = None
    if opts.multiplier_check:
        from ..analysis.periodic import floquet_multipliers

        start = prob.integrated_periods
        ref = PeriodMapOperator(pt.sh, pt.x, pt.end, so.fd_step, stats=KrylovStats())
        prob.check_mu = floquet_multipliers(ref.dense(), pt.sh.flow, y, prob.t0, prob.D, pt.sh.free)[0][:k]
        prob.check_periods = getattr(prob, "check_periods", 0.0) + prob.integrated_periods - start
    return mu, triv


__all__ = ["KrylovPoint", "tangent", "correct", "multipliers"]
