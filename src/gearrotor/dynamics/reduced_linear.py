"""The reduced model at rest: its static equilibrium, start state, linearisation and fastest rate.

The counterpart for a reduced basis (:mod:`gearrotor.dynamics.reduction`, docs/reduction.md)
of :mod:`gearrotor.dynamics.linear` for the full model: docs/model.md §8 in the reduced
coordinates q = T q_r + c (+ the turning bow responses).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .layout import PI_HELD
from .reduction import ReducedBasis


def reduced_equilibrium(asm, basis: ReducedBasis, q_full: np.ndarray, tol: float = 1e-11, max_iter: int = 30):
    """The static equilibrium of the reduced model (docs/model.md §8 in the reduced coordinates).

    Newton's method on T^T f(T q_r) = 0 (the healthy system, mean mesh stiffness, drive
    contact) from the M-projection of the full equilibrium ``q_full``; the held DOF stays at
    zero and the free rotation, if any, takes the minimum-norm update. Returns q_r.
    """
    from .linear import force_function, jacobian

    a = asm.healthy().static()
    T = basis.T
    M = asm.M0.toarray()
    q_r = basis.project(q_full, M)
    free = np.arange(basis.n_r)
    held = int(asm.par_i[PI_HELD])
    if held >= 0:
        h = basis.reduced_index(int(asm.dof[held, 2]))
        q_r[h] = 0.0
        free = free[free != h]
    force = force_function(a)
    zero = np.zeros(asm.n_dof)
    for _ in range(max_iter):
        q = T @ q_r + basis.c
        r = T.T @ force(0.0, q, zero)
        J = T.T @ jacobian(a, q, zero) @ T
        dq = np.linalg.lstsq(J[np.ix_(free, free)], -r[free], rcond=1e-13)[0]
        q_r[free] += dq
        if np.max(np.abs(T[:, free] @ dq)) <= tol * max(np.max(np.abs(T @ q_r + basis.c)), 1e-12):
            break
    else:
        from ..errors import SimulationError

        raise SimulationError("the static equilibrium of the reduced model did not converge")
    if held < 0 and asm.trq_i.shape[0]:
        # the free rotation: the input node's angle as in the full equilibrium (docs/model.md §8)
        _, sv, vt = np.linalg.svd(J)
        r = vt[-1]
        it = int(asm.dof[int(asm.trq_i[0]), 2])
        tr = T[it] @ r
        if sv[-1] <= 1e-9 * sv[0] and abs(tr) > 0:
            q_r += r * (q_full[it] - (T[it] @ q_r + basis.c[it])) / tr
    return q_r


def reduced_initial_state(asm, basis: ReducedBasis, q_full: np.ndarray, q_r: np.ndarray | None = None) -> np.ndarray:
    """The reduced state [q_r, qd_r] at t = 0 closest to the full model's start [q_full, 0]
    (the healthy static equilibrium at rest, the bowed shafts not yet deflected): the
    reduced equilibrium (``q_r`` if given, else :func:`reduced_equilibrium`) less the
    M-projections of the bow responses at the nodes' angles at t = 0 and of their rate at the
    nominal speeds."""
    n = basis.n_r
    y0 = np.zeros(2 * n)
    y0[:n] = reduced_equilibrium(asm, basis, q_full) if q_r is None else q_r
    if basis.gnode.size:
        from .layout import NF_OMEGA

        T = basis.T
        M = asm.M0.toarray()
        phi = q_full[asm.dof[basis.gnode, 2]]
        w = asm.node_f[basis.gnode, NF_OMEGA]
        S = np.cos(phi) @ basis.G1 + np.sin(phi) @ basis.G2
        Sd = (w * np.cos(phi)) @ basis.G2 - (w * np.sin(phi)) @ basis.G1
        A = T.T @ M @ T
        y0[:n] -= np.linalg.solve(A, T.T @ (M @ S))
        y0[n:] -= np.linalg.solve(A, T.T @ (M @ Sd))
        held = int(asm.par_i[PI_HELD])
        if held >= 0:
            h = basis.reduced_index(int(asm.dof[held, 2]))
            y0[h] = y0[n + h] = 0.0
    return y0


def reduced_linear(asm, basis: ReducedBasis, q_full: np.ndarray):
    """The reduced linearised healthy system (M_r, C_r, K_r) = T^T (M, C, K) T at the full equilibrium,
    without the held DOF; and the kept reduced indices."""
    from .linear import linearise

    M, C, K = linearise(asm, q_full)
    T = basis.T
    keep = np.arange(basis.n_r)
    held = int(asm.par_i[PI_HELD])
    if held >= 0:
        keep = keep[keep != basis.reduced_index(int(asm.dof[held, 2]))]
    Tk = T[:, keep]
    return Tk.T @ M @ Tk, Tk.T @ C @ Tk, Tk.T @ K @ Tk


def reduced_largest_rate(asm, basis: ReducedBasis, q_full: np.ndarray) -> float:
    """Largest |lambda| (1/s) of the reduced linearised first-order system (sets its default step)."""
    from .._blas import one_blas_thread
    from .linear import state_matrix

    A = state_matrix(*reduced_linear(asm, basis, q_full))
    with one_blas_thread():  # small dense problem: see gearrotor._blas
        return float(np.max(np.abs(scipy.linalg.eigvals(A))))


__all__ = ["reduced_equilibrium", "reduced_initial_state", "reduced_linear", "reduced_largest_rate"]
