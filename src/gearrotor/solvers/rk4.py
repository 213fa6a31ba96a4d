"""Classical fixed-step fourth-order Runge-Kutta, compiled, with sampled output."""

from __future__ import annotations

import numpy as np
from numba import njit

from ..dynamics.kernel import record, rhs


@njit(cache=True)
def state_ok(y, dof, limit):
    """False if any DOF is not finite or a translation exceeds ``limit`` (m)."""
    for i in range(y.shape[0]):
        if not np.isfinite(y[i]):
            return False
    for i in range(dof.shape[0]):
        if abs(y[dof[i, 0]]) > limit or abs(y[dof[i, 1]]) > limit:
            return False
    return True


@njit(cache=True)
def rk4_samples(t0, y, dt, nsub, n_samples, P, W, f, mo, out_q, out_qd, out_mesh, out_brg, record_on, with_velocity, limit):
    """Advance ``y`` in place by ``n_samples * nsub`` steps of ``dt``.

    Sample k is recorded at t0 + k nsub dt (before its steps) when ``record_on``. Returns -1 on
    success, or the index of the sample after which the state became invalid.
    """
    n = y.shape[0]
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    yt = np.empty(n)
    dof = P[1]
    h2 = 0.5 * dt
    h6 = dt / 6.0
    for k in range(n_samples):
        tk = t0 + k * nsub * dt
        if record_on:
            record(tk, y, P, W, f, mo, out_q, out_qd, out_mesh, out_brg, k, with_velocity)
        for j in range(nsub):
            t = tk + j * dt
            rhs(t, y, k1, P, W, f, mo)
            for i in range(n):
                yt[i] = y[i] + h2 * k1[i]
            rhs(t + h2, yt, k2, P, W, f, mo)
            for i in range(n):
                yt[i] = y[i] + h2 * k2[i]
            rhs(t + h2, yt, k3, P, W, f, mo)
            for i in range(n):
                yt[i] = y[i] + dt * k3[i]
            rhs(t + dt, yt, k4, P, W, f, mo)
            for i in range(n):
                y[i] += h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
        if not state_ok(y, dof, limit):
            return k
    return -1
