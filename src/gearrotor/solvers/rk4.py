"""Classical fixed-step fourth-order Runge-Kutta, compiled, with sampled output.

The rectangular mesh stiffness jumps twice per mesh period. A step that straddles a jump
loses RK4's order (its error is O(dt^2) per jump). With ``locate=True`` the step is split at
the predicted switch time (from the current angle and speed of gear a) and the stiffness is
held at the value of each part while RK4 integrates it, so the jumps cost no accuracy; a step
without a switch is an ordinary RK4 step.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..dynamics.kernel import hold_stiffness, next_switch_time, record_from, release_stiffness, rhs, state_ok


@njit(cache=True, error_model="numpy", nogil=True)
def _rk4(t, y, h, P, W, f, mo, k1, k2, k3, k4, yt):
    """One RK4 step of length h from (t, y), k1 = f(t, y) already evaluated; y updated in place."""
    n = y.shape[0]
    h2 = 0.5 * h
    for i in range(n):
        yt[i] = y[i] + h2 * k1[i]
    rhs(t + h2, yt, k2, P, W, f, mo)
    for i in range(n):
        yt[i] = y[i] + h2 * k2[i]
    rhs(t + h2, yt, k3, P, W, f, mo)
    for i in range(n):
        yt[i] = y[i] + h * k3[i]
    rhs(t + h, yt, k4, P, W, f, mo)
    h6 = h / 6.0
    for i in range(n):
        y[i] += h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])


@njit(cache=True, error_model="numpy", nogil=True)
def rk4_samples(t0, y, dt, nsub, n_samples, P, W, f, mo, out_q, out_qd, out_mesh, out_brg, record_on,
                with_velocity, limit, locate, stats):  # fmt: skip
    """Advance ``y`` in place by ``n_samples * nsub`` steps of ``dt``.

    Sample k is recorded at t0 + k nsub dt (before its steps) when ``record_on``, from the
    first evaluation of its step. ``stats`` (int64[3]) accumulates steps, split steps and RHS
    evaluations. Returns -1 on success, or the index of the sample after which the state
    became invalid.
    """
    n = y.shape[0]
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    yt = np.empty(n)
    used = np.zeros(P.mesh_i.shape[0], dtype=np.int64)
    tiny = 1e-9 * dt
    for k in range(n_samples):
        tk = t0 + k * nsub * dt
        for j in range(nsub):
            t = tk + j * dt
            t_end = t + dt
            first = True
            while True:
                h = t_end - t
                if locate:
                    ts = next_switch_time(t, y, P)
                    if t + tiny < ts < t_end - tiny:
                        h = ts - t
                    hold_stiffness(t, y, P, h, used)
                rhs(t, y, k1, P, W, f, mo)
                stats[2] += 4
                if first and j == 0 and record_on:
                    record_from(y, P, mo, out_q, out_qd, out_mesh, out_brg, k, with_velocity)
                _rk4(t, y, h, P, W, f, mo, k1, k2, k3, k4, yt)
                if h < t_end - t:
                    t = t + h
                    first = False
                    stats[1] += 1
                else:
                    break
            stats[0] += 1
        if locate:
            release_stiffness(P)
        if not state_ok(y, P, limit):
            return k
    return -1
