"""Saltation corrections of the finite-difference monodromy at the mesh's contact changes.

This module corrects the period map that steps over the contact changes of a mesh (``FlowMap(...,
locate_contacts=False)``; the periodic solvers locate them by default, whose differences then
carry the jumps themselves: docs/analyses.md "Limits"). The compiled RK4 then steps over the
changes (drive flank, separated, back flank: the dynamic transmission error delta crossing +b
or -b), so the derivative of the
discrete period map, which the shooting's finite differences measure, sees the vector field
of one side at each stage and not the jump of the field at the crossing. With mesh damping
the field does jump there (the damper's force c delta' acts on one side only), and the
monodromy of the flow carries, at every crossing of g(t, y) = 0 (g = delta - b or delta + b),
the saltation matrix (Filippov; Leine & Nijmeijer, *Dynamics and Bifurcations of Non-Smooth
Mechanical Systems*, 2004, ch. 3)

    S = I + (f+ - f-) (grad_y g)^T / (grad_y g . f- + dg/dt),

f- and f+ the vector fields before and after. Without mesh damping the force is continuous
at the crossing and S = I.

:func:`saltation_monodromy` finds the contact changes along an orbit (the steps in which the
contact state of a mesh changes), locates each inside its step (cubic Hermite interpolation of
the state, root of g), computes S there, and rebuilds the monodromy as the product of the
finite-difference Jacobians of the discrete map over the arcs between those steps with the
saltation matrices between them (applied at the end of the crossing's step: an O(dt) shift,
the order of the stepped-over map's own error). Checked against a located reference in
``tests/validation/test_periodic_contact.py`` (docs/analyses.md, "Limits"). :class:`SaltationOperator`
applies the same product matrix-free (the Newton-Krylov path; checked against the dense one
and the reference in ``tests/validation/test_periodic_saltation_krylov.py``).

A change from one flank to the other within one RK4 step is corrected for its first edge
only; the contacts of rolling-element bearings are not corrected.

The stiffness switches get none: the integrator locates them, the split point is a smooth
function of the state, and the map's differences carry their jump to first order in the step
(docs/analyses.md, "Limits").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from .periodic import FlowMap, PeriodicOrbit, floquet_multipliers


@dataclass(frozen=True)
class ContactCrossing:
    """A contact change of mesh ``mesh`` along an orbit.

    Attributes
    ----------
    mesh : int
        Mesh index.
    step : int
        The RK4 step (from the orbit's t0) in which it happens.
    time : float
        Located time (s).
    before, after : int
        Contact state before and after (1 drive flank, 0 separated, -1 back flank).
    saltation : numpy.ndarray
        The saltation matrix on the full state [q, qd] (SI).
    state : numpy.ndarray
        The located state [q, qd] on the contact surface (SI).
    """

    mesh: int
    step: int
    time: float
    before: int
    after: int
    saltation: np.ndarray
    state: np.ndarray


def _hermite(y0, y1, f0, f1, dt, th):
    h00 = 2 * th**3 - 3 * th**2 + 1
    h10 = th**3 - 2 * th**2 + th
    h01 = -2 * th**3 + 3 * th**2
    h11 = th**3 - th**2
    return h00 * y0 + h10 * dt * f0 + h01 * y1 + h11 * dt * f1


def check_stepped_over(flow: FlowMap) -> None:
    """Refuse a flow that locates the contact changes (its differences carry the saltation
    already: corrected again, the damper's jumps would count twice)."""
    if flow.contacts:
        raise ConfigError("periodic.saltation", "the saltation corrects the map that steps over the contact "
                          "changes, but this one locates them (its differences carry the jumps already): build "
                          "it with FlowMap(..., locate_contacts=False), or leave saltation off")  # fmt: skip


def contact_crossings(flow: FlowMap, y0: np.ndarray, t0: float = 0.0) -> list[ContactCrossing]:
    """The contact changes of every mesh over one period, located and with their saltation matrices.

    Parameters
    ----------
    flow : FlowMap
        The period map (its RK4 step is the one the changes are found in).
    y0 : numpy.ndarray
        State [q, qd] at ``t0`` (SI: m, rad, m/s, rad/s), usually a periodic orbit's.
    t0 : float
        Start time (s).

    Returns
    -------
    list of ContactCrossing
        In time order (module docstring).
    """
    check_stepped_over(flow)
    from scipy.optimize import brentq

    from ..dynamics.kernel import evaluate_rhs
    from ..dynamics.linear import evaluator
    from ..mesh.layout import MO_B, MO_CONTACT, MO_DTE

    asm = flow.assembly
    P = asm.params()
    n = flow.n
    ev = evaluator(asm)
    _, out = flow.sample_raw(y0, t0, min_samples=flow.steps)  # one sample per step start
    if out.q.shape[0] != flow.steps:
        raise ValueError("expected one sample per RK4 step")
    ys = np.vstack([np.hstack([out.q, out.qd]), out.y_end[None, :]])
    ts = t0 + np.arange(flow.steps + 1) * flow.dt
    contact = np.empty((flow.steps + 1, out.mesh.shape[1]))
    contact[:-1] = out.mesh[:, :, MO_CONTACT]
    contact[-1] = ev(ts[-1], ys[-1, :n], ys[-1, n:])[1][:, MO_CONTACT]

    def g_of(t, y, k, edge):
        mo = ev(t, y[:n], y[n:])[1][k]
        return mo[MO_DTE] - edge * mo[MO_B]

    found: list[ContactCrossing] = []
    for k in range(contact.shape[1]):
        for j in np.nonzero(contact[1:, k] != contact[:-1, k])[0]:
            a, b = int(round(contact[j, k])), int(round(contact[j + 1, k]))
            if a == -b:  # from one flank to the other within one step: two edges; the first
                edge, b = float(a), 0
            else:  # the drive flank's edge delta = +b, the back flank's -b
                edge = 1.0 if 1 in (a, b) else -1.0
            y_a, y_b = ys[j], ys[j + 1]
            f_a, f_b = evaluate_rhs(asm, ts[j], y_a, P), evaluate_rhs(asm, ts[j + 1], y_b, P)

            def g_th(th):
                return g_of(ts[j] + th * flow.dt, _hermite(y_a, y_b, f_a, f_b, flow.dt, th), k, edge)

            ga, gb = g_th(0.0), g_th(1.0)
            th = brentq(g_th, 0.0, 1.0, xtol=1e-14) if ga * gb < 0 else (0.0 if abs(ga) < abs(gb) else 1.0)
            tc = ts[j] + th * flow.dt
            yc = _hermite(y_a, y_b, f_a, f_b, flow.dt, th)
            S = saltation_matrix(asm, P, ev, tc, yc, k, edge, a, flow.dt)
            found.append(ContactCrossing(k, int(j), float(tc), a, b, S, yc))
    return sorted(found, key=lambda c: c.time)


def saltation_matrix(asm, P, ev, t: float, y: np.ndarray, k: int, edge: float, before: int, dt: float) -> np.ndarray:
    """The saltation matrix S (module docstring) at a state on a contact surface of a mesh.

    Parameters
    ----------
    asm : Assembly
        The assembled system; ``P`` its kernel data, ``ev`` its force evaluator
        (:func:`gearrotor.dynamics.linear.evaluator`).
    t : float
        Time (s).
    y : numpy.ndarray
        State [q, qd] on the surface g = delta - ``edge`` b = 0 of mesh ``k`` (SI).
    k : int
        Mesh index.
    edge : float
        1: the drive flank's edge (delta = b); -1: the back flank's (delta = -b).
    before : int
        Contact state on the side the orbit comes from (1, 0 or -1).
    dt : float
        Time scale of the difference in t (s): the RK4 step.

    Returns
    -------
    numpy.ndarray
        S on the full state (SI; 2n x 2n).
    """
    from ..dynamics.kernel import evaluate_rhs
    from ..mesh.layout import MO_B, MO_DTE

    n = asm.n_dof

    def g(tt, yy):
        mo = ev(tt, yy[:n], yy[n:])[1][k]
        return mo[MO_DTE] - edge * mo[MO_B]

    grad = np.zeros(2 * n)
    scale = max(float(np.max(np.abs(y[:n]))), 1e-6)
    for i in range(n):  # g depends on the displacements only
        e = np.zeros(2 * n)
        hq = 1e-7 * scale
        e[i] = hq
        grad[i] = (g(t, y + e) - g(t, y - e)) / (2 * hq)
    ht = 1e-4 * dt
    dgdt = (g(t + ht, y) - g(t - ht, y)) / (2 * ht)
    # the fields of both sides at the surface: from small steps off it along grad g
    u = grad / float(grad @ grad)
    eta = 1e-9 * max(abs(float(ev(t, y[:n], y[n:])[1][k][MO_B])), 1e-9)
    # g > 0 beyond the drive flank's edge (+b, contact) and g < 0 beyond the back flank's (-b)
    s_before = 1.0 if (before == 1 or (before == 0 and edge < 0)) else -1.0
    def side(sgn):  # the field of one side extrapolated onto the surface (linear, from 1 and 2 eta)
        return 2 * evaluate_rhs(asm, t, y + sgn * eta * u, P) - evaluate_rhs(asm, t, y + 2 * sgn * eta * u, P)

    f_minus, f_plus = side(s_before), side(-s_before)
    rate = float(grad @ f_minus) + dgdt
    return np.eye(2 * n) + np.outer(f_plus - f_minus, grad) / rate


def saltation_monodromy(orbit: PeriodicOrbit, fd_step: float = 1e-6):
    """The finite-difference monodromy of ``orbit`` with the saltation matrices of its contact changes.

    Costs 2 x (unknowns) period integrations, as the dense monodromy (module docstring).

    Parameters
    ----------
    orbit : PeriodicOrbit
        A converged orbit (:func:`gearrotor.analysis.find_periodic_orbit`, either path).
    fd_step : float
        Central-difference step, relative to each component's scale (-).

    Returns
    -------
    (numpy.ndarray, list of ContactCrossing)
        M on the scaled free components, as :attr:`PeriodicOrbit.monodromy` (-), and the
        contact changes.
    """
    flow, D, t0 = orbit.flow, orbit.scale, orbit.t0
    held = flow.held
    free = np.array([i for i in range(2 * flow.n) if i not in held])
    crossings = contact_crossings(flow, orbit.y0, t0)
    bounds = sorted({c.step + 1 for c in crossings if c.step + 1 < flow.steps})
    edges = [0] + bounds + [flow.steps]
    # the orbit's state at every arc start
    starts = [orbit.y0]
    y = orbit.y0
    for a, b in zip(edges[:-2], edges[1:-1]):
        y = flow(y, t0 + a * flow.dt, b - a)
        starts.append(y)
    Df = D[free]
    M = np.eye(free.size)
    for i, (a, b) in enumerate(zip(edges[:-1], edges[1:])):
        ya, ta = starts[i], t0 + a * flow.dt
        B = np.empty((free.size, free.size))
        for c, idx in enumerate(free):
            e = np.zeros(2 * flow.n)
            e[idx] = fd_step * D[idx]
            B[:, c] = (flow(ya + e, ta, b - a) - flow(ya - e, ta, b - a))[free] / (2 * fd_step) / Df
        M = B @ M
        for cr in crossings:
            if cr.step + 1 == b:
                S = cr.saltation[np.ix_(free, free)] * (1.0 / Df)[:, None] * Df[None, :]
                M = S @ M
    return M, crossings


def saltation_multipliers(orbit: PeriodicOrbit, fd_step: float = 1e-6):
    """Floquet multipliers of ``orbit`` with the saltation matrices of its contact changes.

    Parameters
    ----------
    orbit : PeriodicOrbit
        A converged orbit.
    fd_step : float
        Central-difference step, relative to each component's scale (-).

    Returns
    -------
    (numpy.ndarray, numpy.ndarray, list of ContactCrossing)
        The nontrivial multipliers (by decreasing modulus) and the trivial ones (complex, -), as
        :attr:`PeriodicOrbit.multipliers` and :attr:`PeriodicOrbit.trivial`, and the contact
        changes.
    """
    M, crossings = saltation_monodromy(orbit, fd_step)
    free = np.array([i for i in range(2 * orbit.flow.n) if i not in orbit.flow.held])
    mu, triv = floquet_multipliers(M, orbit.flow, orbit.y0, orbit.t0, orbit.scale, free)
    return mu, triv, crossings


class SaltationOperator:
    """Products M_s v of the saltation-corrected monodromy of a single-shooting problem, matrix-free.

    M_s = B_m S_(m-1) B_(m-1) ... S_1 B_1, as :func:`saltation_monodromy` builds it densely: the
    B_i the Jacobians of the discrete map over the arcs between the contact changes' steps, the
    S_i the saltation matrices; here each B_i is applied by a forward difference along the
    (renormalised) vector carried so far, from the orbit's own state at the arc start, so one
    product integrates one period in arcs (as a plain product of
    :class:`~gearrotor.analysis.krylov.PeriodMapOperator` does in one piece). The interface is
    that operator's (``sh``, ``n``, ``matvec``, ``stats``), so that
    :func:`~gearrotor.analysis.krylov.arnoldi_multipliers` takes it.

    Parameters
    ----------
    sh : _Shooting
        The shooting problem (scaled free components, one segment).
    x : ndarray
        The scaled free state of the orbit at ``sh.t0``.
    h : float
        Difference step along a unit vector (scaled, -).
    stats : KrylovStats, optional
        Counts the products (a period integration each).
    """

    def __init__(self, sh, x: np.ndarray, h: float = 1e-6, stats=None):
        from .krylov import KrylovStats

        if sh.m != 1:
            from ..errors import ConfigError

            raise ConfigError("periodic.segments", f"the matrix-free saltation product is single shooting: expected "
                              f"segments = 1, got {sh.m}")  # fmt: skip
        self.sh, self.h = sh, float(h)
        self.stats = stats if stats is not None else KrylovStats()
        self.x = np.asarray(x, dtype=float)
        self.n = self.x.size
        self.log: list = []
        flow, t0 = sh.flow, sh.t0
        y = sh.full(self.x)
        self.crossings = contact_crossings(flow, y, t0)
        bounds = sorted({c.step + 1 for c in self.crossings if c.step + 1 < flow.steps})
        self.edges = [0] + bounds + [flow.steps]
        self.free = np.asarray(sh.free)
        self.Df = sh.D[self.free]
        self.starts, self.ends = [], []
        for a, b in zip(self.edges[:-1], self.edges[1:]):
            self.starts.append(y)
            y = flow(y, t0 + a * flow.dt, b - a)
            self.ends.append(y)
        # the saltation matrices on the scaled free components, by the step they end
        self.jumps: dict[int, list[np.ndarray]] = {}
        for cr in self.crossings:
            S = cr.saltation[np.ix_(self.free, self.free)] * (1.0 / self.Df)[:, None] * self.Df[None, :]
            self.jumps.setdefault(cr.step + 1, []).append(S)

    def matvec(self, v: np.ndarray) -> np.ndarray:
        """M_s v (scaled, -)."""
        flow, t0 = self.sh.flow, self.sh.t0
        w = np.asarray(v, dtype=float).ravel().copy()
        self.stats.products += 1
        self.stats.periods += 1
        for i, (a, b) in enumerate(zip(self.edges[:-1], self.edges[1:])):
            nw = float(np.linalg.norm(w))
            if nw == 0.0:
                return np.zeros(self.n)
            e = np.zeros_like(self.starts[i])
            e[self.free] = self.h * (w / nw) * self.Df
            w = nw * (flow(self.starts[i] + e, t0 + a * flow.dt, b - a) - self.ends[i])[self.free] / (self.h * self.Df)
            for S in self.jumps.get(b, []):
                w = S @ w
        return w


__all__ = ["ContactCrossing", "contact_crossings", "saltation_matrix", "saltation_monodromy", "saltation_multipliers",
           "SaltationOperator"]
