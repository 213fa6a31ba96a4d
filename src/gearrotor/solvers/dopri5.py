"""Adaptive Dormand-Prince 5(4) with error control, compiled, stepping onto the sample times."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..dynamics.kernel import hold_stiffness, next_switch_time, record, release_stiffness, rhs, state_ok

# Dormand-Prince tableau
A21 = 1 / 5
A31, A32 = 3 / 40, 9 / 40
A41, A42, A43 = 44 / 45, -56 / 15, 32 / 9
A51, A52, A53, A54 = 19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729
A61, A62, A63, A64, A65 = 9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656
B1, B3, B4, B5, B6 = 35 / 384, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84
E1, E3, E4, E5, E6, E7 = 71 / 57600, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40
C2, C3, C4, C5 = 1 / 5, 3 / 10, 4 / 5, 8 / 9


@njit(cache=True, error_model="numpy", nogil=True)
def dopri5_samples(
    t0, y, h, rtol, atol, sample_dt, n_samples, P, W, f, mo, out_q, out_qd, out_mesh, out_brg,
    record_on, with_velocity, limit, hmax, stats, locate,
):  # fmt: skip
    """Advance ``y`` in place over ``n_samples * sample_dt``, recording at the sample times.

    ``h`` is the first trial step (s); ``stats`` (int64[3]) accumulates accepted steps,
    rejected steps and RHS evaluations. With ``locate`` a step ends at the next predicted
    stiffness switch and holds each mesh's stiffness over the step (see :mod:`.rk4`). Returns
    (status, last step): status -1 on success, else the sample index where the state became
    invalid or the step size underflowed.
    """
    n = y.shape[0]
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    k5 = np.empty(n)
    k6 = np.empty(n)
    k7 = np.empty(n)
    yt = np.empty(n)
    yn = np.empty(n)
    used = np.full(P.mesh_i.shape[0], -2, dtype=np.int64)
    tiny = 1e-9 * sample_dt
    fresh = True
    for k in range(n_samples):
        t = t0 + k * sample_dt
        t_end = t0 + (k + 1) * sample_dt
        if record_on:
            record(t, y, P, W, f, mo, out_q, out_qd, out_mesh, out_brg, k, with_velocity)
        if fresh:
            rhs(t, y, k1, P, W, f, mo)
            stats[2] += 1
            fresh = False
        while t < t_end:
            hh = min(h, t_end - t, hmax)
            clamped = hh < h
            if locate:
                ts = next_switch_time(t, y, P)
                if t + tiny < ts < t + hh:
                    hh = ts - t
                    clamped = True
                if hold_stiffness(t, y, P, hh, used):  # k1 (first same as last) was evaluated with another stiffness
                    rhs(t, y, k1, P, W, f, mo)
                    stats[2] += 1
            for i in range(n):
                yt[i] = y[i] + hh * A21 * k1[i]
            rhs(t + C2 * hh, yt, k2, P, W, f, mo)
            for i in range(n):
                yt[i] = y[i] + hh * (A31 * k1[i] + A32 * k2[i])
            rhs(t + C3 * hh, yt, k3, P, W, f, mo)
            for i in range(n):
                yt[i] = y[i] + hh * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i])
            rhs(t + C4 * hh, yt, k4, P, W, f, mo)
            for i in range(n):
                yt[i] = y[i] + hh * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i])
            rhs(t + C5 * hh, yt, k5, P, W, f, mo)
            for i in range(n):
                yt[i] = y[i] + hh * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i])
            rhs(t + hh, yt, k6, P, W, f, mo)
            for i in range(n):
                yn[i] = y[i] + hh * (B1 * k1[i] + B3 * k3[i] + B4 * k4[i] + B5 * k5[i] + B6 * k6[i])
            rhs(t + hh, yn, k7, P, W, f, mo)
            stats[2] += 6
            err = 0.0
            for i in range(n):
                ei = hh * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i])
                sc = atol + rtol * max(abs(y[i]), abs(yn[i]))
                err += (ei / sc) ** 2
            err = math.sqrt(err / n)
            if err <= 1.0:
                t = t + hh if hh < t_end - t else t_end
                for i in range(n):
                    y[i] = yn[i]
                    k1[i] = k7[i]
                stats[0] += 1
                fac = 5.0 if err == 0.0 else min(5.0, max(0.2, 0.9 * err**-0.2))
                hnew = hh * fac
                h = max(h, hnew) if clamped else hnew
            else:
                stats[1] += 1
                fac = 0.2 if not np.isfinite(err) else max(0.2, 0.9 * err**-0.25)
                h = hh * fac
                if h < 1e-15:
                    return k, h
        if not state_ok(y, P, limit):
            release_stiffness(P)
            return k, h
    release_stiffness(P)
    return -1, h
