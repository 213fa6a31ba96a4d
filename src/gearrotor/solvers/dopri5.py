"""Adaptive Dormand-Prince 5(4) with error control, compiled, stepping onto the sample times."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the kernel cache location, before the first njit)

from ..dynamics.reduced_kernel import reduced_rhs
from ..dynamics.kernel import NO_REFCOUNT, full_rhs, record, state_ok
from ..dynamics.mesh_events import hold_stiffness, next_switch_time, release_stiffness, stiffness_record

# Dormand-Prince tableau: stage s takes y + h sum_j A[s, j] k_j; its 6th row is the 5th-order
# solution (B), whose evaluation k_7 is the first stage of the next step (FSAL); E the error weights.
A = np.zeros((7, 7))
A[1, 0] = 1 / 5
A[2, :2] = 3 / 40, 9 / 40
A[3, :3] = 44 / 45, -56 / 15, 32 / 9
A[4, :4] = 19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729
A[5, :5] = 9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656
A[6, :6] = 35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84
C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
E = np.array([71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40])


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
    return _dopri5_loop(t0, y, h, rtol, atol, sample_dt, n_samples, P, W, f, mo, out_q, out_qd, out_mesh, out_brg,
                        record_on, with_velocity, limit, hmax, stats, locate, np.empty((7, n)), np.empty(n),
                        stiffness_record(P), P.red_kind)  # fmt: skip


@njit(cache=True, error_model="numpy", nogil=True, **NO_REFCOUNT)
def _dopri5_loop(
    t0, y, h, rtol, atol, sample_dt, n_samples, P, W, f, mo, out_q, out_qd, out_mesh, out_brg,
    record_on, with_velocity, limit, hmax, stats, locate, ks, yt, used, kind,
):  # fmt: skip
    """The loop of :func:`dopri5_samples`, with its scratch ``ks`` (7, n), ``yt`` (n) and
    ``used`` (one per mesh) allocated by the caller (this function allocates nothing);
    ``kind`` is ``P.red_kind`` (the model's right-hand side chosen at compile time, see
    :func:`gearrotor.dynamics.kernel.rhs`)."""
    n = y.shape[0]
    tiny = 1e-9 * sample_dt
    fresh = True
    for k in range(n_samples):
        t = t0 + k * sample_dt
        t_end = t0 + (k + 1) * sample_dt
        if record_on:
            record(t, y, P, W, f, mo, out_q, out_qd, out_mesh, out_brg, k, with_velocity, kind)
        while t < t_end:
            hh = min(h, t_end - t, hmax)
            clamped = hh < h
            if locate:
                ts = next_switch_time(t, y, P)
                if t + tiny < ts < t + hh:
                    hh = ts - t
                    clamped = True
                if hold_stiffness(t, y, P, hh, used):  # k_1 (first same as last) had another stiffness
                    fresh = True
            for s in range(0 if fresh else 1, 7):
                for i in range(n):
                    acc = y[i]
                    for j in range(s):
                        acc += hh * A[s, j] * ks[j, i]
                    yt[i] = acc
                if kind.ndim == 2:  # a compile-time constant: one branch compiled
                    reduced_rhs(t + C[s] * hh, yt, ks[s], P, f, mo)
                else:
                    full_rhs(t + C[s] * hh, yt, ks[s], P, W, f, mo)
            stats[2] += 7 if fresh else 6
            fresh = False
            err = 0.0
            for i in range(n):
                ei = 0.0
                for j in range(7):
                    ei += E[j] * ks[j, i]
                ei *= hh
                sc = atol + rtol * max(abs(y[i]), abs(yt[i]))
                err += (ei / sc) ** 2
            err = math.sqrt(err / n)
            if err <= 1.0:
                t = t + hh if hh < t_end - t else t_end
                for i in range(n):
                    y[i] = yt[i]
                    ks[0, i] = ks[6, i]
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
