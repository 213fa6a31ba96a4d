"""Classical fixed-step fourth-order Runge-Kutta, compiled, with sampled output.

The rectangular mesh stiffness jumps twice per mesh period. A step that straddles a jump
loses RK4's order (its error is O(dt^2) per jump). With ``locate=True`` the step is split at
the predicted switch time (from the current angle and speed of gear a) and the stiffness is
held at the value of each part while RK4 integrates it, so the jumps cost no accuracy; a step
without a switch is an ordinary RK4 step.

The mesh's contact changes (the drive flank engaging or leaving, the back flank likewise,
docs/model.md §5) are state events: their damper force c_m (delta_dot -+ b_dot) jumps there.
Stepped over, a jump that falls between two stage times of a step moves with the initial
state, so the discrete flow map is discontinuous (by about 1e-3 of the state scale at one
point of the paper preset in contact loss, against differences of 1e-5 next to it), which a
Newton iteration on the period map cannot converge through. With ``contacts=True`` the
flanks in contact are held over each (part-)step at those of its start, the gaps delta - b
and delta + b of every mesh are evaluated at its end, and where one has crossed zero the step
is repeated to the crossing found by regula falsi (Illinois) on the RK4 step's length, to
``contact_tol`` in the gap; the flank's contact then changes and the step goes on from there.
The flow map is then continuous, and smooth between the orbits whose contact sequence changes
(grazing), with the damper's jump in its derivative (the saltation) included.

The four stages run in one loop with a single (inlined) call of the right-hand side.

The step need not divide the output interval: a step may also span several samples
(``nper`` of them), which are then taken from the continuous extension of RK4 (dense output
of order 3, Hairer, Norsett & Wanner, *Solving ODEs I*, II.6),

    y(t + theta h) = y + h [b1 k1 + b2 (k2 + k3) + b4 k4],
    b1 = theta - 3 theta^2 / 2 + 2 theta^3 / 3,  b2 = theta^2 - 2 theta^3 / 3,
    b4 = -theta^2 / 2 + 2 theta^3 / 3,

and recorded from a force evaluation at the interpolated state (with the stiffness held for
the (part-)step that holds the sample). The step is then chosen by the accuracy of the
response alone, not by the sampling that resolves its peaks.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the kernel cache location, before the first njit)

from ..dynamics.reduced_kernel import reduced_rhs
from ..dynamics.kernel import NO_REFCOUNT, full_rhs, record, record_from, state_ok
from ..dynamics.mesh_events import (contact_event, contact_gaps, hold_contacts, hold_stiffness, next_switch_time,
                                    release_contacts, release_stiffness, stiffness_record)  # fmt: skip

#: Stage nodes c_s and the weight of the previous stage in its input, a_s (classical RK4).
C = np.array([0.0, 0.5, 0.5, 1.0])
WEIGHTS = np.array([1.0, 2.0, 2.0, 1.0]) / 6.0


@njit(cache=True, error_model="numpy", nogil=True)
def rk4_samples(t0, y, dt, nsub, nper, n_samples, P, W, f, mo, out_q, out_qd, out_mesh, out_brg, record_on,
                with_velocity, limit, locate, stats, contacts=False, contact_tol=0.0):  # fmt: skip
    """Advance ``y`` in place over ``n_samples`` output intervals.

    Either ``nsub`` steps of ``dt`` per sample (``nper == 1``; the output interval is
    ``nsub * dt``), or ``nper`` samples per step (``nsub == 1``; the interval is ``dt / nper``,
    a last step shortened to end on the last sample). Sample k is at t0 + k times the
    interval, recorded when ``record_on``: from the first evaluation of the step that starts on
    it, otherwise from the dense output. ``stats`` (int64[3]) accumulates steps, split steps
    and RHS evaluations (those of the samples not counted). Returns -1 on success, or the index
    of the sample after which the state became invalid. With ``contacts`` the contact changes
    are located too (module docstring), to ``contact_tol`` (m) in the gap.
    """
    n = y.shape[0]
    nm = P.rows.mesh_i.shape[0]
    return _rk4_loop(t0, y, dt, nsub, nper, n_samples, P, W, f, mo, out_q, out_qd, out_mesh, out_brg, record_on,
                     with_velocity, limit, locate, stats, np.empty((4, n)), np.empty(n), np.empty(n),
                     stiffness_record(P), contacts, contact_tol, np.empty((nm, 2)), np.empty((nm, 2)),
                     P.red_kind)  # fmt: skip


@njit(cache=True, error_model="numpy", nogil=True, **NO_REFCOUNT)
def _rk4_loop(t0, y, dt, nsub, nper, n_samples, P, W, f, mo, out_q, out_qd, out_mesh, out_brg, record_on,
              with_velocity, limit, locate, stats, ks, yt, y0, used, contacts, contact_tol, gs, ge, kind):  # fmt: skip
    """The loop of :func:`rk4_samples`, with its scratch ``ks`` (4, n), ``yt``, ``y0`` (n),
    ``used`` (one per mesh) and ``gs``, ``ge`` (the contact gaps at the start and the end of a
    (part-)step, (n_meshes, 2)) allocated by the caller (this function allocates nothing);
    ``kind`` is ``P.red_kind``, whose number of dimensions selects the model's right-hand side
    at compile time (:func:`gearrotor.dynamics.kernel.rhs`)."""
    n = y.shape[0]
    tiny = 1e-9 * dt
    if nper == 1:
        n_steps = n_samples
        sdt = nsub * dt
    else:
        n_steps = (n_samples + nper - 1) // nper
        sdt = dt / nper
    t_final = t0 + n_samples * sdt
    if contacts:
        contact_gaps(t0, y, P, mo, gs)
        hold_contacts(P, gs)
    for k in range(n_steps):
        tk = t0 + k * nsub * dt if nper == 1 else t0 + k * dt
        for j in range(nsub):
            t = tk + j * dt
            t_end = t + dt
            if nper > 1 and k == n_steps - 1:
                t_end = t_final
            first = True
            while True:
                h = t_end - t
                if locate:
                    ts = next_switch_time(t, y, P)
                    if t + tiny < ts < t_end - tiny:
                        h = ts - t
                    hold_stiffness(t, y, P, h, used)
                if nper > 1 or contacts:
                    for i in range(n):
                        y0[i] = y[i]
                ev = -1  # the contact change located in this (part-)step: 2 mesh + flank
                lo, hi, glo, ghi, side = 0.0, h, 0.0, 0.0, 0
                trial = 0
                while True:  # one RK4 step; with contacts, again to a contact change inside it
                    for s in range(4):
                        if s == 0:
                            for i in range(n):
                                yt[i] = y[i]
                        else:
                            a = C[s] * h
                            for i in range(n):
                                yt[i] = y[i] + a * ks[s - 1, i]
                        if kind.ndim == 2:  # a compile-time constant: one branch compiled
                            reduced_rhs(t + C[s] * h, yt, ks[s], P, f, mo)
                        else:
                            full_rhs(t + C[s] * h, yt, ks[s], P, W, f, mo)
                        if s == 0 and first and j == 0 and record_on and trial == 0:
                            record_from(y, P, mo, out_q, out_qd, out_mesh, out_brg, k * nper, with_velocity)
                    stats[2] += 4
                    for i in range(n):
                        y[i] += h * (WEIGHTS[0] * ks[0, i] + WEIGHTS[1] * ks[1, i] + WEIGHTS[2] * ks[2, i]
                                     + WEIGHTS[3] * ks[3, i])  # fmt: skip
                    if not contacts:
                        break
                    contact_gaps(t + h, y, P, mo, ge)
                    if ev < 0:
                        ev = contact_event(P, gs, ge, contact_tol)
                        if ev < 0:
                            break
                        glo, ghi = gs[ev // 2, ev % 2], ge[ev // 2, ev % 2]
                        if glo * ghi >= 0.0:  # already past it at the start (another change came first)
                            P.contact_mode[ev // 2] ^= 1 << (ev % 2)
                            ev = -1
                            h = hi
                            for i in range(n):
                                y[i] = y0[i]
                            trial += 1
                            continue
                    else:
                        g = ge[ev // 2, ev % 2]
                        if abs(g) <= contact_tol:
                            break
                        if (g > 0.0) == (glo > 0.0):  # regula falsi, Illinois: halve the stale end's value
                            lo, glo = h, g
                            if side == 1:
                                ghi *= 0.5
                            side = 1
                        else:
                            hi, ghi = h, g
                            if side == -1:
                                glo *= 0.5
                            side = -1
                        if hi - lo <= 1e-14 * dt or trial > 60:  # at the round-off of g
                            break
                    h = lo + (hi - lo) * glo / (glo - ghi)
                    for i in range(n):
                        y[i] = y0[i]
                    trial += 1
                if contacts:
                    for m in range(gs.shape[0]):
                        gs[m, 0] = ge[m, 0]
                        gs[m, 1] = ge[m, 1]
                if nper > 1 and record_on:
                    # samples strictly inside this (part-)step, from its continuous extension
                    for m in range(1, nper):
                        ks_idx = k * nper + m
                        if ks_idx >= n_samples:
                            break
                        tm = t0 + ks_idx * sdt
                        if tm < t - tiny or tm >= t + h - tiny:  # in another part of the step
                            continue
                        th = (tm - t) / h
                        b1 = th * (1.0 - th * (1.5 - th * (2.0 / 3.0)))
                        b2 = th * th * (1.0 - th * (2.0 / 3.0))
                        b4 = th * th * (th * (2.0 / 3.0) - 0.5)
                        for i in range(n):
                            yt[i] = y0[i] + h * (b1 * ks[0, i] + b2 * (ks[1, i] + ks[2, i]) + b4 * ks[3, i])
                        record(tm, yt, P, W, f, mo, out_q, out_qd, out_mesh, out_brg, ks_idx, with_velocity, kind)
                if ev >= 0:  # the flank's contact changes at t + h (after the samples before it)
                    P.contact_mode[ev // 2] ^= 1 << (ev % 2)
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
            if contacts:
                release_contacts(P)
            return k * nper
    if contacts:
        release_contacts(P)
    return -1
