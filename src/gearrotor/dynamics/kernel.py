"""The compiled right-hand side: one kernel for every shaft model.

``P`` is a :class:`KernelData` (named arrays, :meth:`gearrotor.dynamics.assembly.Assembly.params`);
``W`` a work array of shape (n_nodes, :data:`N_WORK`) and ``f`` one of length n_dof, both owned
by the caller, so that the kernel allocates nothing.

Generalized forces (docs/model.md §4–6, docs/model.md)::

    f = g - K (q - b(phi)) - C (qd - b_dot) - phi_dot G qd + bearings + torques + meshes,

with g the gravity load, b the bow (displacements and, on beam shafts, slopes) turned by each
node's actual angle phi_i, phi_dot_i the node's actual speed on the rows of its DOF; the bow
also puts the torques F_x b_y - F_y b_x (summed over the displacement and slope pairs) on
theta_i (-dU/dtheta, -dR/dtheta_dot), and gravity -m_i g e_i cos(phi_i + chi_i) on an
eccentric node.

Accelerations: the mass matrix is the constant healthy M0 plus, at each eccentric node, the
exact couplings of docs/model.md §7 (m e on x-theta and y-theta, m e^2 on theta). Where M0 is
diagonal per node (the chain model) each node's 3x3 system is solved in closed form; otherwise
(beam shafts) with the constant inverse of M0 (sparse, block by block) and the
Sherman-Morrison-Woodbury identity over the rank-2 couplings of the eccentric nodes, a dense
system of twice their number.

Compilation (docs/performance.md, "Compile time"): numba inlining (``inline="always"``) re-types
every inlined copy, and its cost grows faster than the size of the function it builds, so
inlining is kept to the hot path, and each compiled version holds only its own model's code:

- the integrators' loops inline the right-hand side of their model, :func:`full_rhs` (with the
  forces, :data:`_forces_inlined`) or the reduced model's
  (:func:`gearrotor.dynamics.reduced_kernel.reduced_rhs`). They choose between them on their own
  argument ``kind`` (``P.red_kind``): numba makes the number of dimensions of an array
  argument a constant before it inlines and types, and prunes the other branch; a branch on
  ``P.red_kind.ndim``, a member of an argument, is typed on both sides. :func:`rhs` (from
  Python) and :func:`record` switch the same way;
- the mass solver (:func:`gearrotor.dynamics.mass.accelerations`) is chosen at compile time
  from the types of ``P`` by an overload (an overload that chose the full model's branch the
  same way, inlined, made the compilation of ``rhs`` five times slower);
- the evaluation of one mesh (:func:`gearrotor.mesh.kinematics.mesh_eval`) and the
  rolling-element bearings (:func:`gearrotor.dynamics.local.rolling_bearing_forces`) are
  called, not inlined, with their own few arrays: each is compiled once, in 1-2 s, and shared
  by every kernel version, where its inlined copies took most of a version's two minutes. A call of
  a compiled function with ``P`` itself would pass its hundred arrays flattened, about 700
  words, per call (0.35 µs per right-hand side of ``paper``), and count their references
  where reference counting is on;
- :func:`record` and the static equilibrium call the one compiled :func:`forces`; a reduced
  model's right-hand side (:mod:`gearrotor.dynamics.reduced_kernel`) never forms the full
  forces.

The integrators see the meshes only through :mod:`gearrotor.dynamics.mesh_events` (the
stiffness switches and the contact changes, and the modes they hold in ``P``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .forces import ForceRows

from .. import _jit  # noqa: F401  (the kernel cache location, before the first njit)
from ..mesh.kinematics import N_MO
from .layout import (_BOW, _C, _CE, _PHID, _S, _SE, BZ_C, BZ_DOF, BZ_K, N_WORK, NF_ALPHA, NF_CCHI, NF_E, NF_M,
                     NF_OMEGA, NF_SCHI, PF_G, RBI_BRG)
from .local import mesh_forces, rolling_bearing_forces, turn
from .mass import accelerations
from .reduced_kernel import ReducedKernel, boundary_forces, reduced_rhs


class KernelData(NamedTuple):
    """Everything the kernel reads, by name (SI). Built by ``Assembly.params()``.

    Node rows ``node_f`` (columns ``NF_*``), the DOF map ``dof`` (x, y, theta) and ``tilt``
    (psi_x, psi_y; -1 where the shaft model has none), the bow ``bow0`` (bx, by, bpsix, bpsiy
    at shaft angle 0) and the ``bowed`` nodes; the shaft matrices as two-DOF springs with
    dampers (``spr_i``: DOF a, b; ``spr_f``: k, c) and the rest in CSR form (K and C on one
    pattern ``kp, kc`` with values ``kv, cv``; G as ``gp, gc, gv``), ``row_node`` the node of
    each DOF, ``grav`` the gravity load, ``acc_nom`` = M0 times the nominal accelerations;
    the inverse of the constrained M0 in CSR (``mp, mc, mv``) and, for the eccentric nodes
    ``ecc``, the block ``mee`` of M0^-1 at their DOF; the force elements
    and global parameters ``rows`` (:class:`~gearrotor.dynamics.forces.ForceRows`); and the
    mutable per-mesh stiffness modes ``mesh_mode`` and contact modes ``contact_mode`` (both
    held by an integrator that locates the switches, else automatic) and scratch arrays
    ``sv``, ``cap``.
    ``mass_kind`` is an empty array whose number of dimensions selects the mass solver at
    compile time (1: per node in closed form, 2: general), so that each compiled version of
    the kernel holds only its own solver.

    ``red_kind`` selects the same way between the full model (1 dimension; the ``red_*``
    arrays are empty) and a reduced one (2 dimensions, :mod:`gearrotor.dynamics.reduction`):
    the state is then y = [q_r, qd_r] and the right-hand side is
    :func:`gearrotor.dynamics.reduced_kernel.reduced_rhs`, on the constant arrays ``rk``
    (:class:`~gearrotor.dynamics.reduced_kernel.ReducedKernel`; empty for the full model). The
    outputs are the expansion q = T q_r + c + sum_k (cos phi_k G1_k + sin phi_k G2_k) by the
    transpose ``red_Tt`` (n_r, n_dof) of the basis T into the scratch ``red_q``,
    ``red_qd``, with the constant static shift ``red_c`` and, per bowed node ``red_gnode[k]``
    turned by its actual angle phi_k, the interior static response to its bow ``red_G1``,
    ``red_G2`` (on the rows ``red_grange``); ``red_Z1``, ``red_Z2`` are M_r^-1 T^T M0 G1, G2
    (the inertia of the turning bow response), ``red_gw`` scratch per bowed node;
    ``red_dof`` holds the reduced indices of x, y, theta of the boundary nodes (-1
    elsewhere); ``red_Minv`` is (T^T M0 T)^-1 (the held DOF's row and column zero); ``ecc`` the
    eccentric nodes.

    ``rb_out`` (n_rolling, 2) receives the load (N) of each rolling-element bearing at the last
    evaluation (:func:`rolling_bearing_forces`), which the bearing-load output reads.
    """

    node_f: np.ndarray
    dof: np.ndarray
    tilt: np.ndarray
    bow0: np.ndarray
    bowed: np.ndarray
    spr_i: np.ndarray
    spr_f: np.ndarray
    kp: np.ndarray
    kc: np.ndarray
    kv: np.ndarray
    cv: np.ndarray
    gp: np.ndarray
    gc: np.ndarray
    gv: np.ndarray
    row_node: np.ndarray
    grav: np.ndarray
    acc_nom: np.ndarray
    mp: np.ndarray
    mc: np.ndarray
    mv: np.ndarray
    ecc: np.ndarray
    mee: np.ndarray
    rows: ForceRows
    mesh_mode: np.ndarray
    contact_mode: np.ndarray
    sv: np.ndarray
    cap: np.ndarray
    mass_kind: np.ndarray
    red_kind: np.ndarray
    red_Tt: np.ndarray
    red_q: np.ndarray
    red_qd: np.ndarray
    red_dof: np.ndarray
    red_c: np.ndarray
    red_gnode: np.ndarray
    red_G1: np.ndarray
    red_G2: np.ndarray
    red_Z1: np.ndarray
    red_Z2: np.ndarray
    red_gw: np.ndarray
    red_Minv: np.ndarray
    red_grange: np.ndarray
    rb_out: np.ndarray
    rk: ReducedKernel


#: Compile options of the integrators' loops: no reference counting of arrays (numba's
#: ``_nrt=False``). The kernel data is one named tuple of about a hundred arrays that every
#: inlined force function receives; numba's reference-count pruning does not remove the
#: increments and decrements of its members in functions with branches and loops, and those
#: atomic operations cost more than the physics: 1.68 µs against 0.74 µs per right-hand side
#: of the ``paper`` preset, identical results (docs/performance.md). A loop compiled so
#: allocates nothing; its caller passes the scratch arrays.
NO_REFCOUNT = {"_nrt": False}

@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def support_and_mesh_forces(t, q, qd, P, f, mo):
    """Add the bearing, torque and mesh forces to ``f`` (they read x, y, theta of the nodes; a
    helical mesh also the axial DOF and the tilts of its gears, :func:`apply_mesh_force`)."""
    dof = P.dof
    rows = P.rows
    brg_f, brg_i, trq_f, trq_i = rows.brg_f, rows.brg_i, rows.trq_f, rows.trq_i
    for b in range(brg_i.shape[0]):
        i = brg_i[b]
        ix = dof[i, 0]
        iy = dof[i, 1]
        f[ix] -= brg_f[b, 0] * q[ix] + brg_f[b, 2] * qd[ix]
        f[iy] -= brg_f[b, 1] * q[iy] + brg_f[b, 3] * qd[iy]
    if rows.rb_i.shape[0] > 0:
        rolling_bearing_forces(t, q, rows.rb_f, rows.rb_i, P.node_f, P.rb_out, f, dof)
    for k in range(trq_i.shape[0]):
        it = dof[trq_i[k], 2]
        f[it] += trq_f[k, 0] - trq_f[k, 1] * qd[it]
    mesh_forces(t, q, qd, P, f, mo, dof)


@njit(cache=True, error_model="numpy", nogil=True)
def forces(t, q, qd, P, W, f, mo):
    """Generalized forces on every DOF (N, N m), without the inertial (centrifugal) terms.

    ``mo`` is an (n_meshes, N_MO) array that receives the mesh outputs; ``W`` keeps, per node,
    the actual speed and the cos/sin of the actual and eccentricity angles, which
    :func:`accelerations` reuses.
    """
    node_f, dof, tilt, bow0, bowed = P.node_f, P.dof, P.tilt, P.bow0, P.bowed
    grav, row_node, sv = P.grav, P.row_node, P.sv
    n = node_f.shape[0]
    nd = f.shape[0]
    for r in range(nd):
        f[r] = grav[r]
        sv[r, 0] = q[r]
        sv[r, 1] = qd[r]
        sv[r, 2] = 0.0
    g = P.rows.par_f[PF_G]
    # cos/sin of phi_i are carried from node to node: along a shaft phi_i - phi_(i-1) is the
    # twist of one segment (well below 0.01 rad), so the rotation by it is a short Taylor
    # series exact to round-off (local.turn); a fresh sin/cos whenever the step is larger.
    c = 1.0
    sn = 0.0
    phi_prev = math.inf
    for i in range(n):
        it = dof[i, 2]
        phi = node_f[i, NF_OMEGA] * t + 0.5 * node_f[i, NF_ALPHA] * t * t + q[it]
        c, sn = turn(c, sn, phi, phi_prev)
        phi_prev = phi
        W[i, _PHID] = node_f[i, NF_OMEGA] + node_f[i, NF_ALPHA] * t + qd[it]
        W[i, _C] = c
        W[i, _S] = sn
        e = node_f[i, NF_E]
        if e != 0.0:
            ce = c * node_f[i, NF_CCHI] - sn * node_f[i, NF_SCHI]
            W[i, _CE] = ce
            W[i, _SE] = sn * node_f[i, NF_CCHI] + c * node_f[i, NF_SCHI]
            f[it] -= node_f[i, NF_M] * g * e * ce
    # the shaft acts on the elastic deformation q - b(phi) and its rate
    for a in range(bowed.shape[0]):
        i = bowed[a]
        phid = W[i, _PHID]
        c = W[i, _C]
        sn = W[i, _S]
        for p in range(2):
            ix = dof[i, 0] if p == 0 else tilt[i, 0]
            if ix >= 0:
                iy = dof[i, 1] if p == 0 else tilt[i, 1]
                bx = c * bow0[i, 2 * p] - sn * bow0[i, 2 * p + 1]
                by = sn * bow0[i, 2 * p] + c * bow0[i, 2 * p + 1]
                W[i, _BOW + 2 * p] = bx
                W[i, _BOW + 2 * p + 1] = by
                sv[ix, 0] -= bx
                sv[iy, 0] -= by
                sv[ix, 1] += phid * by
                sv[iy, 1] -= phid * bx
    spr_i, spr_f = P.spr_i, P.spr_f
    for s in range(spr_i.shape[0]):
        a = spr_i[s, 0]
        b = spr_i[s, 1]
        fs = spr_f[s, 0] * (sv[b, 0] - sv[a, 0]) + spr_f[s, 1] * (sv[b, 1] - sv[a, 1])
        sv[a, 2] += fs
        sv[b, 2] -= fs
    kp, kc, kv, cv, gp, gc, gv = P.kp, P.kc, P.kv, P.cv, P.gp, P.gc, P.gv
    if kv.shape[0] > 0 or gv.shape[0] > 0:
        for r in range(nd):
            acc = sv[r, 2]
            for k in range(kp[r], kp[r + 1]):
                col = kc[k]
                acc -= kv[k] * sv[col, 0] + cv[k] * sv[col, 1]
            sv[r, 2] = acc
            if gp[r + 1] > gp[r]:  # gyroscopic moments at the node's actual speed
                gy = 0.0
                for k in range(gp[r], gp[r + 1]):
                    gy += gv[k] * qd[gc[k]]
                f[r] -= W[row_node[r], _PHID] * gy
    for r in range(nd):
        f[r] += sv[r, 2]
    # the bow turns with theta: -dU/dtheta and -dR/dtheta_dot
    for a in range(bowed.shape[0]):
        i = bowed[a]
        it = dof[i, 2]
        for p in range(2):
            ix = dof[i, 0] if p == 0 else tilt[i, 0]
            if ix >= 0:
                iy = dof[i, 1] if p == 0 else tilt[i, 1]
                f[it] += sv[ix, 2] * W[i, _BOW + 2 * p + 1] - sv[iy, 2] * W[i, _BOW + 2 * p]
    support_and_mesh_forces(t, q, qd, P, f, mo)


#: :func:`forces` inlined where it is called (numba IR), for the integrators' hot path: there a call
#: of the compiled :func:`forces` would count the references of every array of ``P`` twice per
#: evaluation. Elsewhere (:func:`record` of the full model, the static equilibrium) the one
#: compiled :func:`forces` is called, so that each compiled version holds a single copy.
_forces_inlined = njit(cache=True, inline="always", error_model="numpy", nogil=True)(forces.py_func)


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def _expand_state(t, y, P):
    """The full state of the reduced one into ``P.red_q``, ``P.red_qd`` (see :class:`KernelData`).

    The products with T are axpy loops over the contiguous rows of T^T. The bow responses
    have no theta rows, so each node's angle is that of T q_r + c.
    """
    nr = y.shape[0] // 2
    q = P.red_q
    qd = P.red_qd
    Tt = P.red_Tt
    c0 = P.red_c
    n = q.shape[0]
    for i in range(n):
        q[i] = c0[i]
        qd[i] = 0.0
    for j in range(nr):
        a = y[j]
        b = y[nr + j]
        row = Tt[j]
        for i in range(n):
            q[i] += a * row[i]
            qd[i] += b * row[i]
    gnode, nf, dof, gw = P.red_gnode, P.node_f, P.dof, P.red_gw
    for k in range(gnode.shape[0]):
        nn = gnode[k]
        it = dof[nn, 2]
        phi = nf[nn, NF_OMEGA] * t + 0.5 * nf[nn, NF_ALPHA] * t * t + q[it]
        phid = nf[nn, NF_OMEGA] + nf[nn, NF_ALPHA] * t + qd[it]
        c = math.cos(phi)
        sn = math.sin(phi)
        gw[k, 0] = c
        gw[k, 1] = sn
        gw[k, 2] = phid
        g1 = P.red_G1[k]
        g2 = P.red_G2[k]
        for i in range(P.red_grange[k, 0], P.red_grange[k, 1]):
            q[i] += c * g1[i] + sn * g2[i]
            qd[i] += phid * (c * g2[i] - sn * g1[i])


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def full_rhs(t, y, dy, P, W, f, mo):
    """dy/dt of the full model's first-order state y = [q, qd]."""
    nd = y.shape[0] // 2
    q = y[:nd]
    qd = y[nd:]
    _forces_inlined(t, q, qd, P, W, f, mo)
    for i in range(nd):
        dy[i] = qd[i]
    accelerations(t, qd, f, P, W, dy[nd:])


@njit(cache=True, error_model="numpy", nogil=True)
def rhs(t, y, dy, P, W, f, mo, kind):
    """dy/dt of the first-order state y = [q, qd] (reduced model: y = [q_r, qd_r],
    :func:`gearrotor.dynamics.reduced_kernel.reduced_rhs`, with ``f`` its scratch).

    ``kind`` is ``P.red_kind``, passed on its own: numba makes the number of dimensions of an
    array *argument* a constant before it inlines and types (its ``RewriteSemanticConstants``
    and ``DeadBranchPrune`` passes), so that each compiled version holds only its own model's
    branch; a branch on ``P.red_kind.ndim`` (a member of an argument) is typed on both sides.
    The integrators' loops hold the same switch on their own ``kind`` argument, with the
    branch's right-hand side inlined.
    """
    if kind.ndim == 2:
        reduced_rhs(t, y, dy, P, f, mo)
    else:
        full_rhs(t, y, dy, P, W, f, mo)


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def _record_state(q, qd, P, mo, out_q, out_qd, out_mesh, out_brg, k, with_velocity):
    nd = q.shape[0]
    for i in range(nd):
        out_q[k, i] = q[i]
    if with_velocity:
        for i in range(nd):
            out_qd[k, i] = qd[i]
    for m in range(P.rows.mesh_i.shape[0]):
        for j in range(out_mesh.shape[2]):
            out_mesh[k, m, j] = mo[m, j]
    for b in range(P.rows.brg_i.shape[0]):
        ix = P.dof[P.rows.brg_i[b], 0]
        iy = P.dof[P.rows.brg_i[b], 1]
        out_brg[k, b, 0] = P.rows.brg_f[b, 0] * q[ix] + P.rows.brg_f[b, 2] * qd[ix]
        out_brg[k, b, 1] = P.rows.brg_f[b, 1] * q[iy] + P.rows.brg_f[b, 3] * qd[iy]
        if out_brg.shape[2] > 2:  # the axial load kz z + cz z' (NaN without an axial DOF)
            iz = int(P.rows.brg_z[b, BZ_DOF])
            if iz >= 0:
                out_brg[k, b, 2] = P.rows.brg_z[b, BZ_K] * q[iz] + P.rows.brg_z[b, BZ_C] * qd[iz]
            else:
                out_brg[k, b, 2] = math.nan
    for r in range(P.rows.rb_i.shape[0]):  # the Hertz load of the evaluation at this state
        b = P.rows.rb_i[r, RBI_BRG]
        out_brg[k, b, 0] += P.rb_out[r, 0]
        out_brg[k, b, 1] += P.rb_out[r, 1]


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def record_from(y, P, mo, out_q, out_qd, out_mesh, out_brg, k, with_velocity):
    """Write sample ``k`` from the state and the mesh outputs ``mo`` of an evaluation at that state.

    A reduced model writes the expansion of ``y`` at the time of that evaluation: the outputs
    always have the full layout.
    """
    if P.red_kind.ndim == 2:
        _expand_state(P.rk.t_last[0], y, P)
        _record_state(P.red_q, P.red_qd, P, mo, out_q, out_qd, out_mesh, out_brg, k, with_velocity)
    else:
        nd = y.shape[0] // 2
        _record_state(y[:nd], y[nd:], P, mo, out_q, out_qd, out_mesh, out_brg, k, with_velocity)


@njit(cache=True, error_model="numpy", nogil=True)
def record(t, y, P, W, f, mo, out_q, out_qd, out_mesh, out_brg, k, with_velocity, kind):
    """Evaluate the state at (t, y) and write the outputs of sample ``k`` (a reduced model: its
    expansion, with the meshes and rolling-element bearings evaluated on the reduced state).
    ``kind`` is ``P.red_kind`` (only the model's branch is compiled, see :func:`rhs`)."""
    if kind.ndim == 2:
        _expand_state(t, y, P)
        boundary_forces(t, y, P, f, mo)
        _record_state(P.red_q, P.red_qd, P, mo, out_q, out_qd, out_mesh, out_brg, k, with_velocity)
    else:
        nd = y.shape[0] // 2
        forces(t, y[:nd], y[nd:], P, W, f, mo)
        _record_state(y[:nd], y[nd:], P, mo, out_q, out_qd, out_mesh, out_brg, k, with_velocity)


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def state_ok(y, P, limit):
    """False if any DOF is not finite or a translation exceeds ``limit`` (m)."""
    for i in range(y.shape[0]):
        if not np.isfinite(y[i]):
            return False
    if P.red_kind.ndim == 2:  # without the turning bow response (bounded by the bow)
        qr = P.red_q
        n = qr.shape[0]
        for i in range(n):
            qr[i] = P.red_c[i]
        for j in range(P.red_Tt.shape[0]):
            a = y[j]
            row = P.red_Tt[j]
            for i in range(n):
                qr[i] += a * row[i]
        for i in range(P.dof.shape[0]):
            if abs(qr[P.dof[i, 0]]) > limit or abs(qr[P.dof[i, 1]]) > limit:
                return False
        return True
    for i in range(P.dof.shape[0]):
        if abs(y[P.dof[i, 0]]) > limit or abs(y[P.dof[i, 1]]) > limit:
            return False
    return True


#: The fields of :class:`KernelData` that a run writes (the per-mesh stiffness and contact
#: modes, which start at "auto", and the scratch), and those of its reduced model's
#: :class:`~gearrotor.dynamics.reduced_kernel.ReducedKernel`: :func:`fresh_scratch` copies them.
MUTABLE = ("mesh_mode", "contact_mode", "sv", "cap", "red_q", "red_qd", "red_gw", "rb_out")
REDUCED_MUTABLE = ("x", "ang", "U", "Y", "S", "z", "t_last")


def fresh_scratch(P: KernelData) -> KernelData:
    """``P`` with its own copy of every field a run writes (:data:`MUTABLE`), the constant
    arrays shared: a kernel data built once serves many runs, concurrent ones included (the
    threads of multiple shooting), as a new ``Assembly.params()`` each would."""
    rk = P.rk._replace(**{k: getattr(P.rk, k).copy() for k in REDUCED_MUTABLE})
    return P._replace(rk=rk, **{k: getattr(P, k).copy() for k in MUTABLE})


def work_arrays(n_nodes: int, n_dof: int, n_meshes: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Allocate the kernel's work arrays (W, f, mo)."""
    return np.zeros((n_nodes, N_WORK)), np.zeros(n_dof), np.zeros((max(n_meshes, 1), N_MO))


def evaluate_rhs(asm, t: float, y: np.ndarray, P: KernelData | None = None) -> np.ndarray:
    """dy/dt of the compiled right-hand side at (t, y), from Python (allocates; for tests and tools).

    ``P``: the kernel data (default ``asm.params()``; a reduced model's for its reduced state).
    """
    y = np.ascontiguousarray(y, dtype=float)
    W, f, mo = work_arrays(asm.n_nodes, asm.n_dof, asm.mesh_i.shape[0])
    dy = np.empty_like(y)
    P = asm.params() if P is None else P
    rhs(t, y, dy, P, W, f, mo, P.red_kind)
    return dy
