"""Matrix-free Newton-Krylov shooting and Arnoldi Floquet multipliers (docs/analyses.md).

The dense path of :mod:`gearrotor.analysis.periodic` builds the monodromy matrix M column by
column, 2 x (number of unknowns) period integrations per Jacobian. Here M is only applied:

- Jacobian-vector product: M v = (P(x + h v) - P(x)) / h for a unit vector v in the scaled
  coordinates of the shooting unknowns, P the period map; one period integration per
  product, since P(x) is the residual's own integration (forward difference; ``central``
  takes (P(x + h v) - P(x - h v)) / 2h, two integrations, error O(h^2) instead of O(h)).
- Newton step: the bordered square system [M - I, c; b^T, 0] (dx, sigma) = -(r, phase) by
  GMRES (no preconditioner: the structure is strongly damped, most multipliers are near 0 and
  M - I is close to -I). Under the ``motor`` and ``torque`` laws the phase row b pins theta of
  the input node, and the unfolding column c makes the system square and regular: c is the
  time-shift generator (``motor``: a simple multiplier 1, the generator lies outside the range
  of M - I) or the rigid speed direction (``torque``: a Jordan block at 1, the generator is in
  the range, the speed direction is not); sigma vanishes at the orbit. Under ``speed`` there
  is neither.
- Floquet multipliers: the ``k`` largest eigenvalues of M with the phase multiplier deflated
  (the operator (I - g g^T) M (I - g g^T), g the unit time-shift generator, whose eigenvalues
  are those of U^T M U of the dense path and a 0) by implicitly restarted Arnoldi
  (:func:`scipy.sparse.linalg.eigs`); under ``torque`` the one of the mean speed is then
  taken out as in :func:`~gearrotor.analysis.periodic.floquet_multipliers`.

Limits: single shooting only (``segments = 1``); the multipliers are the ``k`` largest only
(those that decide stability when they are the ones near the unit circle, which holds for a
damped structure); the products are finite differences of the located period map and share
the dense path's limits at contact changes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError, SimulationError


@dataclass
class KrylovStats:
    """Counts of one Newton-Krylov solve: period integrations, GMRES iterations, products."""

    periods: int = 0
    products: int = 0
    gmres_iterations: int = 0


class PeriodMapOperator:
    """Products M v of the monodromy matrix of a single-shooting problem at x, matrix-free.

    Parameters
    ----------
    sh : _Shooting
        The shooting problem (scaled free components; one segment).
    x : ndarray
        The scaled free state at which M is taken.
    end : ndarray, optional
        ``sh.segment(x, 0)`` if already integrated (the forward difference reuses it).
    h : float
        Difference step along a unit vector (scaled, -).
    central : bool
        Central differences (two integrations per product) instead of forward (one).
    stats : KrylovStats, optional
        Counts integrations and products.
    """

    def __init__(self, sh, x: np.ndarray, end: np.ndarray | None = None, h: float = 1e-6, central: bool = False,
                 stats: KrylovStats | None = None):  # fmt: skip
        if sh.m != 1:
            raise ConfigError("periodic.segments", "the Newton-Krylov shooting (jacobian = 'krylov') is single "
                              f"shooting: expected segments = 1, got {sh.m}")  # fmt: skip
        self.sh, self.x, self.h, self.central = sh, np.asarray(x, dtype=float), float(h), bool(central)
        self.stats = stats if stats is not None else KrylovStats()
        if end is None and not central:
            end = self._seg(self.x)
        self.end = end
        self.n = self.x.size
        #: every product as (unit direction, M times it): the secant pairs a recycled
        #: approximation of M is updated with (:func:`secant_update`)
        self.log: list[tuple[np.ndarray, np.ndarray]] = []

    def dense(self) -> np.ndarray:
        """M itself, column by column: one product per unit vector (n products, each logged)."""
        return np.column_stack([self.matvec(e) for e in np.eye(self.n)])

    def _seg(self, x):
        self.stats.periods += 1
        return self.sh.segment(x, 0)

    def matvec(self, v: np.ndarray) -> np.ndarray:
        """M v (scaled, -)."""
        v = np.asarray(v, dtype=float).ravel()
        nv = float(np.linalg.norm(v))
        if nv == 0.0:
            return np.zeros_like(v)
        u = v / nv
        self.stats.products += 1
        if self.central:
            d = (self._seg(self.x + self.h * u) - self._seg(self.x - self.h * u)) / (2 * self.h)
        else:
            d = (self._seg(self.x + self.h * u) - self.end) / self.h
        self.log.append((u, d))
        return nv * d


def unfolding_column(sh, y: np.ndarray) -> np.ndarray | None:
    """The column c of the bordered Newton system (module docstring), unit length, or None."""
    flow, D, free = sh.flow, sh.D, sh.free
    law = flow.law
    if sh.pin < 0 or law not in ("motor", "torque"):
        return None
    if law == "motor":
        c = (flow.time_shift_generator(y, sh.t0) / D)[free]
    else:
        w = np.zeros(2 * flow.n)
        w[flow.n:] = flow.rigid_rotation()[: flow.n]
        c = (w / D)[free]
    return c / np.linalg.norm(c)


#: Relative residual up to which a GMRES solve that stagnated above its tolerance is still
#: used as an inexact Newton step (the products are finite differences with a noise floor,
#: about the machine precision times the state over the step, relative; the Newton iteration
#: measures its progress on the true residual).
GMRES_ACCEPT = 1e-2


def gmres_solve(matvec, n: int, rhs: np.ndarray, rtol: float, maxiter: int, stats: KrylovStats,
                psolve=None) -> np.ndarray:  # fmt: skip
    """x with A x = rhs by GMRES (no restart within ``maxiter`` iterations), A given by ``matvec``.

    Stops at the relative residual ``rtol`` (GMRES's own estimate). Where it stagnates above
    it (the noise floor of the differenced products), the last iterate is used if its
    relative residual is at most :data:`GMRES_ACCEPT`; otherwise :class:`SimulationError`.
    ``psolve`` is an approximate inverse of A (a preconditioner) applied to a vector.
    """
    from scipy.sparse.linalg import LinearOperator, gmres

    A = LinearOperator((n, n), matvec=matvec, dtype=float)
    hist: list[float] = []
    nb = float(np.linalg.norm(rhs))
    if nb == 0.0:
        return np.zeros(n)
    P = None if psolve is None else LinearOperator((n, n), matvec=psolve, dtype=float)
    x, info = gmres(A, rhs, rtol=rtol, atol=0.0, restart=maxiter, maxiter=1, callback=hist.append,
                    callback_type="pr_norm", M=P)  # fmt: skip
    stats.gmres_iterations += len(hist)
    reached = hist[-1] if hist else math.inf
    if not np.all(np.isfinite(x)) or (info != 0 and not reached <= GMRES_ACCEPT):
        raise SimulationError(f"GMRES reached the relative residual {reached:.2g} in {len(hist)} iterations (asked "
                              f"{rtol:g}): raise krylov_maxiter or use jacobian = 'dense'")  # fmt: skip
    return x


def bordered_step(op: PeriodMapOperator, r: np.ndarray, rows: list[np.ndarray], rhs_rows: list[float],
                  cols: list[np.ndarray], extra: list[np.ndarray] | None, rtol: float, maxiter: int,
                  Mhat: np.ndarray | None = None) -> np.ndarray:  # fmt: skip
    """Solve [M - I, E, C; R, 0, 0] z = -[r; rhs_rows] for z = (dx, de, sigma) by GMRES.

    ``extra`` are further columns E of the top block (as dR/dp of continuation); ``rows`` the
    border rows R (each over dx and de), ``cols`` the unfolding columns C (top block only).
    ``Mhat``: an approximation of M (a recycled one, :func:`secant_update`); the same bordered
    matrix with it, LU-factorised, preconditions GMRES. Returns z without sigma.
    """
    n = op.n
    E = [np.asarray(e, dtype=float) for e in (extra or [])]
    ne, nc = len(E), len(cols)
    N = n + ne + nc
    if len(rows) != ne + nc:
        raise ValueError("the bordered system must be square")

    def mv(z):
        z = np.asarray(z, dtype=float).ravel()
        dx = z[:n]
        top = op.matvec(dx) - dx
        for i, e in enumerate(E):
            top = top + z[n + i] * e
        for i, c in enumerate(cols):
            top = top + z[n + ne + i] * c
        bottom = [float(row @ z[: n + ne]) for row in rows]
        return np.concatenate([top, bottom])

    rhs = -np.concatenate([r, np.asarray(rhs_rows, dtype=float)])
    psolve = None
    if Mhat is not None:
        from scipy.linalg import lu_factor, lu_solve

        A = np.zeros((N, N))
        A[:n, :n] = Mhat - np.eye(n)
        for i, e in enumerate(E):
            A[:n, n + i] = e
        for i, c in enumerate(cols):
            A[:n, n + ne + i] = c
        for i, row in enumerate(rows):
            A[n + i, : n + ne] = row
        lu = lu_factor(A)

        def _precondition(v):
            return lu_solve(lu, np.asarray(v, dtype=float).ravel())

        psolve = _precondition
    z = gmres_solve(mv, N, rhs, rtol, maxiter, op.stats, psolve)
    return z[: n + ne]


def secant_update(Mhat: np.ndarray, pairs: list[tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
    """The least-change update of ``Mhat`` that maps every direction u of ``pairs`` onto its
    product M u: Mhat + (W - Mhat U) U^+ (U, W the pairs as columns; a multi-secant Broyden
    update, exact on their span, unchanged on its orthogonal complement)."""
    if not pairs:
        return Mhat
    pairs = pairs[-Mhat.shape[0]:]  # the latest ones, at most the dimension
    U = np.column_stack([p[0] for p in pairs])
    W = np.column_stack([p[1] for p in pairs])
    # pinv drops the directions of U's span that are numerically dependent
    return Mhat + (W - Mhat @ U) @ np.linalg.pinv(U, rcond=1e-10)


def newton_krylov(sh, X: np.ndarray, tol: float, max_iter: int, stall_tol: float, h: float, gmres_rtol: float,
                  maxiter: int, central: bool = False, stats: KrylovStats | None = None,
                  Mhat: np.ndarray | None = None, end: np.ndarray | None = None):  # fmt: skip
    """Newton on the periodicity residual and the phase condition, the steps by GMRES on the
    bordered system (module docstring), with the dense path's backtracking and convergence
    tests (:func:`gearrotor.analysis.shooting.newton`). ``Mhat``, an approximation of M (e.g.
    the monodromy at the start), preconditions every GMRES solve (:func:`bordered_step`);
    ``end``: the period map at X if already integrated.

    Returns (X, end, residual, iterations, stats): ``end`` the period map at X (scaled).
    """
    from .shooting import backtrack

    stats = stats if stats is not None else KrylovStats()
    row = sh.phase_row()
    target = X[row.astype(bool)].copy() if row is not None else None

    def evaluate(Z):
        stats.periods += 1
        end = sh.segment(Z, 0)
        return end, end - Z

    if end is None:
        end, r = evaluate(X)
    else:
        r = end - X
    for it in range(max_iter + 1):
        if not np.all(np.isfinite(r)):
            raise SimulationError("shooting diverged (a non-finite state)")
        err = float(np.max(np.abs(r)))
        if err <= tol:
            return X, end, err, it, stats
        if it == max_iter:
            break
        op = PeriodMapOperator(sh, X, None if central else end, h, central, stats)
        c = unfolding_column(sh, sh.full(X))
        rows, rr, cols = [], [], []
        if row is not None and c is not None:
            rows, rr, cols = [row], [float(X[row.astype(bool)][0] - target[0])], [c]
        dX = bordered_step(op, r, rows, rr, cols, None, gmres_rtol, maxiter, Mhat)
        Xn, en_, rn, enorm = backtrack(X, dX, err, evaluate)  # the dense path's line search
        if enorm > 0.9 * err and err <= stall_tol:
            return X, end, err, it, stats
        X, end, r = Xn, en_, rn
    raise SimulationError(f"Newton-Krylov shooting did not converge in {max_iter} iterations (residual {err:.3g} of "
                          "the state scale): start closer to the orbit (more settle_periods)")  # fmt: skip


#: Eigenvalues asked of ARPACK beyond the multipliers reported. On a clustered spectrum (the
#: period of one mesh period: the leading moduli of the paper preset in contact loss lie within
#: 0.007 of each other) the restarted iteration's k-th Ritz value can settle on the wrong one of
#: two close eigenvalues: asked for exactly the 8 reported, ARPACK to 1e-10 gave
#: -0.1364 +- 0.9654i (modulus 0.9750) as the fourth pair at a point where the dense monodromy's
#: fourth is -0.8937 +- 0.3926i (0.9761); the guard keeps the reported ones inside the
#: converged set, as the recycled multipliers' ``recycle_guard`` does.
ARNOLDI_GUARD = 2


def arnoldi_multipliers(op: PeriodMapOperator, y: np.ndarray, k: int, tol: float = 1e-8,
                        v0: np.ndarray | None = None, guard: int = ARNOLDI_GUARD):  # fmt: skip
    """(nontrivial, trivial) leading Floquet multipliers of the orbit through ``y`` (full state,
    SI) from products of ``op`` (M at its x), by implicitly restarted Arnoldi (module docstring).

    ``k`` nontrivial multipliers at most, by decreasing modulus; ``tol`` the relative accuracy
    asked of ARPACK; ``v0`` its start vector (default uniform; a neighbouring orbit's leading
    eigenvector saves products); ``guard`` eigenvalues asked of ARPACK beyond the ``k`` reported
    (:data:`ARNOLDI_GUARD`). The real part of the leading eigenvector is left in
    ``op.leading``.
    """
    from scipy.sparse.linalg import ArpackNoConvergence, LinearOperator, eigs

    sh = op.sh
    flow, n = sh.flow, op.n
    n_tr = flow.n_trivial if sh.pin >= 0 else 0
    g = None
    if n_tr:
        g = (flow.time_shift_generator(y, sh.t0) / sh.D)[sh.free]
        g = g / np.linalg.norm(g)

    def proj(v):
        return v if g is None else v - g * (g @ v)

    def mv(v):
        v = np.asarray(v, dtype=float).ravel()
        return proj(op.matvec(proj(v)))

    kk = min(k + max(n_tr - 1, 0) + max(int(guard), 0), n - 2)
    A = LinearOperator((n, n), matvec=mv, dtype=float)
    v0 = proj(np.ones(n) / math.sqrt(n) if v0 is None or len(v0) != n else np.asarray(v0, dtype=float))
    try:
        mu, vec = eigs(A, k=kk, which="LM", tol=tol, v0=v0, maxiter=max(50, 10 * n))
    except ArpackNoConvergence as e:  # pragma: no cover - reported, not hidden
        raise SimulationError(f"Arnoldi did not converge for the leading {kk} Floquet multipliers: {e}") from e
    trivial = []
    if g is not None:
        trivial.append(complex(g @ op.matvec(g)))
    if n_tr >= 2:
        w = np.zeros(2 * flow.n)
        w[flow.n:] = flow.rigid_rotation()[: flow.n]
        w = proj((w / sh.D)[sh.free])
        w /= np.linalg.norm(w)
        overlap = np.abs(w.conj() @ vec) / np.linalg.norm(vec, axis=0)
        j = int(np.argmax(overlap - 10.0 * (np.abs(mu - 1.0) > 0.05)))
        trivial.append(complex(mu[j]))
        mu, vec = np.delete(mu, j), np.delete(vec, j, axis=1)
    order = np.argsort(-np.abs(mu), kind="stable")
    op.leading = np.real(vec[:, order[0]]) if order.size else None
    mu = np.asarray(mu, dtype=complex)[order]
    return mu[:k], np.asarray(trivial, dtype=complex)


__all__ = ["KrylovStats", "PeriodMapOperator", "newton_krylov", "arnoldi_multipliers", "ARNOLDI_GUARD",
           "bordered_step", "unfolding_column", "gmres_solve", "GMRES_ACCEPT", "secant_update"]
