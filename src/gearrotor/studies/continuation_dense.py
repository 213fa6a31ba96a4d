"""The dense predictor-corrector of :func:`~gearrotor.studies.continue_orbits` (``shooting.jacobian
= "dense"``): the Jacobian [M - I, dR/dp] formed by finite differences (the monodromy of
:mod:`gearrotor.analysis.periodic` and a central difference in p), the tangent as its null vector
with the phase row (SVD), and the Gauss-Newton corrector with a chord Jacobian and a
backtracking line search. The Newton-Krylov counterpart is
:mod:`gearrotor.studies.continuation_krylov`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ConfigError, SimulationError

if TYPE_CHECKING:  # pragma: no cover
    from .periodic_continuation import ContinuationOptions, _Problem


def tangent(J: np.ndarray, row: np.ndarray | None, previous: np.ndarray | None) -> np.ndarray:
    """The unit null vector of [J; row] (J = [dR/dx, dR/dp], ``row`` the phase row or None), on
    the side of ``previous``."""
    A = J if row is None else np.vstack([J, row])
    _, _, vt = np.linalg.svd(A, full_matrices=True)
    t = vt[-1]
    if previous is not None and t @ previous < 0:
        t = -t
    return t / np.linalg.norm(t)


def correct(prob: "_Problem", u: np.ndarray, tau: np.ndarray, ds: float, J: np.ndarray, ref: np.ndarray,
             opts: "ContinuationOptions"):  # fmt: skip
    """Corrector from u + ds tau; returns (u, J, blocks, iterations) or None.

    Gauss-Newton with the Jacobian of u (chord) and a backtracking line search on the largest
    residual; where the line search fails the Jacobian is refreshed at the iterate (once per
    ``corrector_iter`` iterations). The discrete period map is only piecewise smooth where a
    contact change moves from one RK4 stage to another, and plain Newton can cycle there.
    """
    up = u + ds * tau
    w = prob.weight

    def evaluate(v):
        if np.linalg.norm(v - u) > 3.0 * ds + 1e-12:
            return None, math.inf  # the corrector wandered off
        try:
            r = prob.residual(v)
        except (SimulationError, ConfigError):  # diverged, or a parameter out of the model's range
            return None, math.inf
        row, ph = prob.phase(v, ref)
        extra = [tau @ (v - up)] + ([ph] if row is not None else [])
        b = np.concatenate([r, extra])
        if not np.all(np.isfinite(b)):
            return None, math.inf
        return b, float(np.max(np.abs(b))) * w

    row, _ = prob.phase(up, ref)
    v = up.copy()
    b, merit = evaluate(v)
    if b is None:
        return None
    Jc, fresh_at = J, -1
    for its in range(1, 2 * opts.corrector_iter + 1):
        A = np.vstack([Jc, tau[None, :]] + ([row[None, :]] if row is not None else []))
        dv = np.linalg.lstsq(A, -b, rcond=None)[0]
        lam, accepted = 1.0, False
        while lam >= 1.0 / 16:
            bn, mn = evaluate(v + lam * dv)
            if bn is not None and mn < (1.0 - 1e-4 * lam) * merit:
                accepted = True
                break
            lam *= 0.5
        if not accepted:
            if fresh_at == its - 1:
                return None
            try:
                Jc, _ = prob.jacobian(v)
            except (SimulationError, ConfigError):
                return None
            fresh_at = its
            continue
        v, b, merit = v + lam * dv, bn, mn
        if merit <= opts.tol and lam == 1.0 and np.max(np.abs(dv)) * w <= 1e3 * opts.tol:
            try:
                Jn, blocks = prob.jacobian(v)
            except (SimulationError, ConfigError):
                return None
            return v, Jn, blocks, its
        if its % opts.corrector_iter == 0 and fresh_at < its - 1:
            try:
                Jc, _ = prob.jacobian(v)
            except (SimulationError, ConfigError):
                return None
            fresh_at = its
    return None


__all__ = ["tangent", "correct"]
