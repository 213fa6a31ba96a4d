"""Classical fixed-step fourth-order Runge-Kutta, compiled, with sampled output.

The rectangular mesh stiffness jumps twice per mesh period. A step that straddles a jump
loses RK4's order (its error is O(dt^2) per jump). With ``locate=True`` the step is split at
the predicted switch time (from the current angle and speed of gear a) and the stiffness is
held at the value of each part while RK4 integrates it, so the jumps cost no accuracy; a step
without a switch is an ordinary RK4 step.

The four stages run in one loop with a single (inlined) call of the right-hand side.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the kernel cache location, before the first njit)

from ..dynamics.kernel import (
    hold_stiffness, next_switch_time, record_from, release_stiffness, rhs, state_ok, stiffness_record,
)  # fmt: skip

#: Stage nodes c_s and the weight of the previous stage in its input, a_s (classical RK4).
C = np.array([0.0, 0.5, 0.5, 1.0])
WEIGHTS = np.array([1.0, 2.0, 2.0, 1.0]) / 6.0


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
    ks = np.empty((4, n))
    yt = np.empty(n)
    used = stiffness_record(P)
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
                for s in range(4):
                    if s == 0:
                        for i in range(n):
                            yt[i] = y[i]
                    else:
                        a = C[s] * h
                        for i in range(n):
                            yt[i] = y[i] + a * ks[s - 1, i]
                    rhs(t + C[s] * h, yt, ks[s], P, W, f, mo)
                    if s == 0 and first and j == 0 and record_on:
                        record_from(y, P, mo, out_q, out_qd, out_mesh, out_brg, k, with_velocity)
                stats[2] += 4
                for i in range(n):
                    y[i] += h * (WEIGHTS[0] * ks[0, i] + WEIGHTS[1] * ks[1, i] + WEIGHTS[2] * ks[2, i]
                                 + WEIGHTS[3] * ks[3, i])  # fmt: skip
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
