"""Floquet multipliers along a branch from a recycled model of the monodromy (docs/analyses.md).

The Newton-Krylov continuation (:mod:`gearrotor.studies.continuation_krylov`) keeps a dense
model ``Mhat`` of the monodromy matrix M, exact on the span of the products M u it has seen
(multi-secant updates, :func:`~gearrotor.analysis.krylov.secant_update`). From one point to
the next M changes by O(step), so the model's dominant eigenvectors are those of M up to that
change. :func:`recycled_multipliers` makes them exact by a model-based subspace iteration
(an inexact Newton-Picard: the dominant part probed, the rest left to the model):

1. the span S of the directions whose products are known at this point (those the tangent's
   GMRES computed, and the unit time-shift generator g, probed once: its product gives the
   phase multiplier and makes the model exact on g);
2. the ``want`` dominant eigenvectors z of the deflated model (I - g g^T) Mhat (I - g g^T)
   (``want`` = the multipliers asked + the mean speed's under ``torque`` + ``guard``);
3. where a z has a part outside S of relative size above ``tol``, those parts (real and
   imaginary, orthonormalised) are probed: one product each, the model updated on the
   enlarged S, and back to 2.

The eigenvectors of step 2 come from a dense eigendecomposition of the model where nothing
better is known; between probes (the model changed on the probed directions only) and from
one point to the next (the last point's eigenpairs, ``start``) they are followed by inverse
iteration (:func:`refine_eigen`, the ``want`` ones and :data:`WATCH` more), and where those
have converged a dense eigendecomposition checks them: the iteration ends on a dense one, as
if every step had been dense (on the benchmark of :mod:`gearrotor.benchmarks.periodic`: 47
dense decompositions and 278 followed instead of 279 dense, the eigen-algebra 2.0 s against
3.5 s of wall time).

At convergence every wanted z lies in S within ``tol``; on S the model *is* M (up to the
noise of the differenced products), so (mu, z) is an eigenpair of M with the residual
||(M - Mhat) z_out|| <= ``tol`` times the model's error off S (measured on the last probed
directions; reported as ``residual``). The ``guard`` eigenvalues beyond the reported ones are
converged too: a multiplier that rises from below into the reported set between two points
is one of them (or below all of them, i.e. smaller than the guard's modulus). Where the
iteration does not converge in ``max_products`` products the caller falls back to Arnoldi.

Limits: the model's eigenvalues off the probed subspace are those of an older M (stale); a
multiplier that rises from below the guard set faster than the guard set moves is not seen
until it enters it. The ``krylov_restart_every`` option of the continuation checks that with
a from-scratch Arnoldi.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .krylov import PeriodMapOperator, secant_update

#: The part outside the probed span up to which the eigenvectors of the guard and of the mean
#: speed's multiplier (a Jordan block at 1 under ``torque``, ill-conditioned) are taken as
#: converged (-): their multipliers are then known to about this times the model's error,
#: enough to rank them against the reported ones.
GUARD_TOL = 1e-2


@dataclass
class RecycleInfo:
    """What one :func:`recycled_multipliers` did: products, iterations, convergence."""

    products: int = 0
    iterations: int = 0
    distance: float = math.inf  # largest relative part of a wanted eigenvector outside the probed span
    residual: float = math.inf  # its bound on the Ritz residual ||M z - mu z|| (scaled, -)
    converged: bool = False
    guard: np.ndarray | None = None  # the guard's multipliers, beyond the reported ones
    #: the model's eigenpairs (mu, Z) of the last dense check, the next call's ``start``
    tracked: tuple[np.ndarray, np.ndarray] | None = None


def trivial_directions(sh, y: np.ndarray) -> tuple[np.ndarray | None, np.ndarray | None]:
    """(g, w): the unit time-shift generator (None under the ``speed`` law) and the unit rigid
    speed direction with g projected out (None unless there are two trivial multipliers), in
    the scaled free unknowns of ``sh`` at the orbit through ``y`` (full state, SI)."""
    flow = sh.flow
    n_tr = flow.n_trivial if sh.pin >= 0 else 0
    if not n_tr:
        return None, None
    g = (flow.time_shift_generator(y, sh.t0) / sh.D)[sh.free]
    g = g / np.linalg.norm(g)
    if n_tr < 2:
        return g, None
    w = np.zeros(2 * flow.n)
    w[flow.n:] = flow.rigid_rotation()[: flow.n]
    w = (w / sh.D)[sh.free]
    w = w - g * (g @ w)
    return g, w / np.linalg.norm(w)


def split_speed_multiplier(mu: np.ndarray, vec: np.ndarray, w: np.ndarray | None):
    """(mu, vec, trivial) with the mean speed's multiplier (the eigenvector most along w among
    those within 0.05 of 1) taken out, as :func:`~gearrotor.analysis.krylov.arnoldi_multipliers`
    does; ``trivial`` is [] where w is None."""
    j = _speed_index(mu, vec, w)
    if j < 0:
        return mu, vec, []
    return np.delete(mu, j), np.delete(vec, j, axis=1), [complex(mu[j])]


def _real_basis(Z: np.ndarray) -> np.ndarray:
    """Real and imaginary parts of the columns of Z (the imaginary ones where not negligible)."""
    cols = [Z.real]
    im = Z.imag
    keep = np.linalg.norm(im, axis=0) > 1e-12 * np.linalg.norm(Z, axis=0)
    if keep.any():
        cols.append(im[:, keep])
    return np.column_stack(cols)


def _orthonormal(A: np.ndarray, Q: np.ndarray | None, drop: float) -> np.ndarray:
    """An orthonormal basis of the part of span(A) orthogonal to the columns of Q (Q
    orthonormal), columns of relative size below ``drop`` left out (two Gram-Schmidt passes)."""
    out = []
    base = [] if Q is None or Q.shape[1] == 0 else [Q]
    for a in A.T:
        na = float(np.linalg.norm(a))
        if na == 0.0:
            continue
        v = a / na
        for _ in range(2):
            for B in base + ([np.column_stack(out)] if out else []):
                v = v - B @ (B.T @ v)
        nv = float(np.linalg.norm(v))
        if nv > drop:
            out.append(v / nv)
    return np.column_stack(out) if out else np.zeros((A.shape[0], 0))


def dominant_eigen(A: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``count`` eigenvalues of largest modulus of the dense ``A`` and their unit
    eigenvectors (columns), by decreasing modulus."""
    mu, vec = np.linalg.eig(A)
    order = np.argsort(-np.abs(mu), kind="stable")[:count]
    vec = vec[:, order]
    return mu[order], vec / np.linalg.norm(vec, axis=0)


#: Eigenpairs of the model followed beyond the wanted ones between the dense checks of
#: :func:`recycled_multipliers` (-).
WATCH = 2

#: Relative residual ||A z - mu z|| / ||A||_1 to which :func:`refine_eigen` takes an
#: eigenpair of the model as converged (-).
REFINE_TOL = 1e-9


def refine_eigen(A: np.ndarray, mu: np.ndarray, Z: np.ndarray, cols, max_factorisations: int = 3,
                 max_solves: int = 6):  # fmt: skip
    """The eigenpairs ``cols`` of (mu, Z), eigenpairs of a nearby matrix, made eigenpairs of
    ``A`` by inverse iteration: A - sigma I factorised at the old eigenvalue, up to
    ``max_solves`` solves, then sigma moved to the Rayleigh quotient and factorised again (up to
    ``max_factorisations``); a complex pair's partner column (the conjugate eigenvalue) follows
    as the conjugate. Returns the new (mu, Z) by decreasing modulus, or None where one did not
    converge to :data:`REFINE_TOL` or two columns met on one eigenvector.

    Used between the probes of :func:`recycled_multipliers`, where the model changes on a few
    directions only: cheaper than the dense eigendecomposition it replaces there (whose final
    check stays dense).
    """
    from scipy.linalg.lapack import get_lapack_funcs

    mu, Z = mu.astype(complex), Z.astype(complex)
    n = A.shape[0]
    tol = REFINE_TOL * (float(np.linalg.norm(A, 1)) or 1.0)
    old = mu.copy()
    done: set[int] = set()
    diag = np.arange(n) * (n + 1)  # the diagonal of an n x n array, flat
    Ac = A.astype(complex)  # a real matrix times a complex vector: numpy casts the matrix each time
    lapack = {dt: get_lapack_funcs(("getrf", "getrs"), (M,)) for dt, M in (("real", A), ("complex", Ac))}
    for j in cols:
        if j in done:
            continue
        real = old[j].imag == 0.0
        m = old[j].real if real else old[j]
        z = Z[:, j].real.copy() if real else Z[:, j].copy()
        z = z / np.linalg.norm(z)
        Aj = A if real else Ac
        ok = float(np.linalg.norm(Aj @ z - m * z)) <= tol
        getrf, getrs = lapack["real" if real else "complex"]
        for _ in range(max_factorisations if not ok else 0):
            B = Aj.copy()
            B.flat[diag] -= m
            lu, piv, info = getrf(B, overwrite_a=True)
            if info < 0:
                return None
            for _ in range(max_solves):
                z, info = getrs(lu, piv, z)
                nz = float(np.linalg.norm(z))
                if info != 0 or not np.isfinite(nz) or nz == 0.0:
                    return None
                z = z / nz
                Az = Aj @ z
                m = (z @ Az) if real else z.conj() @ Az
                if float(np.linalg.norm(Az - m * z)) <= tol:
                    ok = True
                    break
            if ok:
                break
        if not ok:
            return None
        mu[j], Z[:, j] = m, z
        done.add(j)
        if not real:  # the conjugate pair
            partner = [i for i in range(mu.size) if i != j and abs(old[i] - np.conj(old[j])) <= 1e-12 * abs(old[j])]
            if partner:
                mu[partner[0]], Z[:, partner[0]] = np.conj(m), np.conj(z)
                done.add(partner[0])
    for a in sorted(done):  # two columns on one eigenvector: the dense decomposition decides
        for b in range(mu.size):
            if b != a and abs(mu[a] - mu[b]) <= 1e-8 * abs(mu[a]) and abs(Z[:, a].conj() @ Z[:, b]) > 0.99:
                return None
    order = np.argsort(-np.abs(mu), kind="stable")
    return mu[order], Z[:, order]


def recycled_multipliers(op: PeriodMapOperator, y: np.ndarray, k: int, Mhat: np.ndarray,
                         pairs: list[tuple[np.ndarray, np.ndarray]] = (), tol: float = 1e-4, guard: int = 2,
                         max_products: int | None = None,
                         start: tuple[np.ndarray, np.ndarray] | None = None):  # fmt: skip
    """The ``k`` leading nontrivial Floquet multipliers at ``op``'s point from the recycled model
    ``Mhat`` of M (module docstring).

    Parameters
    ----------
    op : PeriodMapOperator
        Products of M at the converged point (scaled unknowns).
    y : ndarray
        The orbit's full state at t0 (SI).
    k : int
        Nontrivial multipliers wanted, by decreasing modulus.
    Mhat : ndarray
        The model of M (scaled, -); not modified.
    pairs : list of (u, M u)
        Products already known at this point (unit u), e.g. those of the tangent's GMRES.
    tol : float
        Largest relative part of a wanted eigenvector outside the probed span (-).
    guard : int
        Converged eigenvalues beyond the ``k`` reported (the guard against a multiplier
        entering the reported set from below).
    max_products : int, optional
        Products at most (default: the number of unknowns).
    start : (ndarray, ndarray), optional
        The eigenpairs of ``Mhat`` that the last call left (``info.tracked``), followed
        (:func:`refine_eigen`) instead of a first dense decomposition.

    Returns
    -------
    (mu, trivial, Mhat, info)
        ``mu`` the ``k`` multipliers (complex, by decreasing modulus; the guard ones are in
        ``info.guard``), ``trivial`` the phase's and the mean speed's (as
        :func:`~gearrotor.analysis.krylov.arnoldi_multipliers`), the updated model (exact on
        every direction probed here) and a :class:`RecycleInfo`.
    """
    n = op.n
    sh = op.sh
    info = RecycleInfo()
    max_products = n if max_products is None else int(max_products)
    g, w = trivial_directions(sh, y)
    pairs = list(pairs)
    if g is not None:  # the phase multiplier, and the model exact on g
        pairs.append((g, op.matvec(g)))
        info.products += 1
    U = np.column_stack([p[0] for p in pairs]) if pairs else np.zeros((n, 0))
    Q = _orthonormal(U, None, 1e-8)
    Mh = secant_update(Mhat, pairs)
    want = min(k + (1 if w is not None else 0) + guard, n - 2)
    P = np.eye(n) if g is None else np.eye(n) - np.outer(g, g)
    model_error = 1.0  # ||(M - Mhat) d|| of the last probed unit directions d, at most
    # each iteration's eigenpairs of the model: dense, or followed from the last ones (the
    # model changed on the probed directions only); WATCH more than wanted are followed, so
    # that one rising into the wanted set is seen there and not only by the dense check
    tracked = min(want + WATCH, n - 1)
    dense = start is None or start[0].size != tracked
    if not dense:
        mu_t, Z_t = start
    A = P @ Mh @ P  # the deflated model, formed again only where Mh changes (below)
    while True:
        info.iterations += 1
        if not dense:
            ref = refine_eigen(A, mu_t, Z_t, range(mu_t.size))
            dense = ref is None
            if not dense:
                mu_t, Z_t = ref
        if dense:
            mu_t, Z_t = dominant_eigen(A, tracked)
        mu, Z = mu_t[:want], Z_t[:, :want]
        out = Z - Q @ (Q.T @ Z)
        if g is not None:
            out = out - np.outer(g, g @ out)
        dist = np.linalg.norm(out, axis=0)
        # the reported ones to tol, the mean speed's (a Jordan block under torque) and the guard to GUARD_TOL
        limit = np.full(dist.size, GUARD_TOL)
        speed = _speed_index(mu, Z, w)
        nontrivial = [j for j in range(dist.size) if j != speed]
        limit[nontrivial[:k]] = tol
        info.distance = float(np.max(dist[nontrivial[:k]])) if k else 0.0
        if np.all(dist <= limit):
            if dense:
                info.converged = True
                info.tracked = (mu_t, Z_t)
                break
            dense = True  # converged on the followed eigenvectors: checked on the dense model
            continue
        D = _orthonormal(_real_basis(out[:, dist > limit]), Q if g is None else np.column_stack([Q, g]),
                         1e-3 * tol)  # fmt: skip
        if D.shape[1] == 0 or info.products + D.shape[1] > max_products:
            break
        # the next model differs on D only: its eigenvectors are followed from these (all of them:
        # on a clustered spectrum a small change turns the converged ones too)
        dense = False
        new = [(d, op.matvec(d)) for d in D.T]
        info.products += len(new)
        model_error = max(float(np.linalg.norm(Md - Mh @ d)) for d, Md in new)
        pairs.extend(new)
        Q = np.column_stack([Q, D])
        Mh = secant_update(Mh, pairs)
        A = P @ Mh @ P
    info.residual = info.distance * model_error
    mu, Z, trivial = split_speed_multiplier(mu, Z, w)
    order = np.argsort(-np.abs(mu), kind="stable")
    mu = np.asarray(mu, dtype=complex)[order]
    if g is not None:
        trivial = [complex(g @ (Mh @ g))] + trivial  # the model is exact on g: g^T M g
    info.guard = mu[k:]
    op.leading = np.real(Z[:, order[0]]) if order.size else None
    return mu[:k], np.asarray(trivial, dtype=complex), Mh, info


def _speed_index(mu: np.ndarray, Z: np.ndarray, w: np.ndarray | None) -> int:
    """The column of Z that :func:`split_speed_multiplier` takes as the mean speed's (-1: none)."""
    if w is None or mu.size == 0:
        return -1
    overlap = np.abs(w.conj() @ Z) / np.linalg.norm(Z, axis=0)
    return int(np.argmax(overlap - 10.0 * (np.abs(mu - 1.0) > 0.05)))


__all__ = ["recycled_multipliers", "RecycleInfo", "trivial_directions", "split_speed_multiplier", "dominant_eigen",
           "refine_eigen"]
