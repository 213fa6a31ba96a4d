"""The compiled right-hand side: generalized forces and the closed-form mass inverse.

MODEL.md sections 4, 6 and 7. ``P`` is :meth:`Assembly.params`; ``W`` a work array of shape
(n_nodes, 8) and ``f`` one of length n_dof, both owned by the caller, so that the kernel
allocates nothing.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..mesh.kinematics import MI_NODE_A, MI_NODE_B, MF_RBA, MF_RBB, MF_SIGMA, MO_F, MO_NX, MO_NY, N_MO, mesh_eval

# work columns
_WX, _WY, _WDX, _WDY, _FLX, _FLY, _CB, _SB, _CE, _SE = range(10)
N_WORK = 10


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def support_and_mesh_forces(t, q, qd, P, f, mo):
    """Add the bearing, torque and mesh forces to ``f``: the part of the generalized forces
    that reads only the x, y, theta DOF of the nodes, whatever the shaft model (the beam
    kernel's parameter tuple starts with the same 13 entries)."""
    node_f, dof, _, _, brg_f, brg_i, mesh_f, mesh_i, trq_f, trq_i, _, par_i, mesh_mode = P[:13]
    # bearings
    for b in range(brg_i.shape[0]):
        i = brg_i[b]
        ix = dof[i, 0]
        iy = dof[i, 1]
        f[ix] -= brg_f[b, 0] * q[ix] + brg_f[b, 2] * qd[ix]
        f[iy] -= brg_f[b, 1] * q[iy] + brg_f[b, 3] * qd[iy]
    # torques
    for k in range(trq_i.shape[0]):
        it = dof[trq_i[k], 2]
        f[it] += trq_f[k, 0] - trq_f[k, 1] * qd[it]
    # meshes
    static_mode = par_i[1]
    for k in range(mesh_i.shape[0]):
        mesh_eval(mesh_f[k], mesh_i[k], t, q, qd, node_f, dof, static_mode, mesh_mode[k], mo[k])
        F = mo[k, MO_F]
        if F != 0.0:
            na = mesh_i[k, MI_NODE_A]
            nb = mesh_i[k, MI_NODE_B]
            fx = F * mo[k, MO_NX]
            fy = F * mo[k, MO_NY]
            f[dof[na, 0]] -= fx
            f[dof[na, 1]] -= fy
            f[dof[nb, 0]] += fx
            f[dof[nb, 1]] += fy
            sf = mesh_f[k, MF_SIGMA] * F
            f[dof[na, 2]] -= sf * mesh_f[k, MF_RBA]
            f[dof[nb, 2]] -= sf * mesh_f[k, MF_RBB]


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def forces(t, q, qd, P, W, f, mo):
    """Generalized forces on every DOF (N, N m), without the inertial (centrifugal) terms.

    Elastic and damping forces of the segments acting on the elastic deformation w = u - bow,
    bearings, gravity on the mass centres, torques and the mesh forces. ``mo`` is a
    (n_meshes, N_MO) array that receives the mesh outputs; ``W`` keeps, per node, the
    deformation, the shaft force and the cos/sin of the bow and eccentricity angles, which
    :func:`accelerations` reuses (one sin/cos pair per shaft and evaluation).
    """
    node_f, dof, seg_f, seg_i, brg_f, brg_i, mesh_f, mesh_i, trq_f, trq_i, par_f, par_i, mesh_mode = P
    n = node_f.shape[0]
    for i in range(f.shape[0]):
        f[i] = 0.0
    # elastic centreline w_i = u_i - rho_i e(phi_i + psi_i) and its rate; angles of the offsets.
    # cos/sin of phi_i are carried from node to node: along a shaft phi_i - phi_(i-1) is the
    # twist of one segment (well below 0.01 rad), so the rotation by it is a short Taylor
    # series exact to round-off; a fresh sin/cos is taken whenever the step is larger.
    c = 1.0
    sn = 0.0
    phi_prev = math.inf
    for i in range(n):
        ix = dof[i, 0]
        iy = dof[i, 1]
        it = dof[i, 2]
        rho = node_f[i, 4]
        e = node_f[i, 2]
        W[i, _FLX] = 0.0
        W[i, _FLY] = 0.0
        W[i, _WX] = q[ix]
        W[i, _WY] = q[iy]
        W[i, _WDX] = qd[ix]
        W[i, _WDY] = qd[iy]
        phi = node_f[i, 6] * t + 0.5 * node_f[i, 11] * t * t + q[it]
        x = phi - phi_prev
        if abs(x) < 0.01:
            x2 = x * x
            sx = x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0)))
            cx = 1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0 * (1.0 - x2 / 56.0)))
            c, sn = c * cx - sn * sx, sn * cx + c * sx
        else:
            c = math.cos(phi)
            sn = math.sin(phi)
        phi_prev = phi
        if rho != 0.0:
            phid = node_f[i, 6] + node_f[i, 11] * t + qd[it]
            ca = c * node_f[i, 7] - sn * node_f[i, 8]
            sa = sn * node_f[i, 7] + c * node_f[i, 8]
            W[i, _CB] = ca
            W[i, _SB] = sa
            W[i, _WX] -= rho * ca
            W[i, _WY] -= rho * sa
            W[i, _WDX] += rho * phid * sa
            W[i, _WDY] -= rho * phid * ca
        if e != 0.0:
            W[i, _CE] = c * node_f[i, 9] - sn * node_f[i, 10]
            W[i, _SE] = sn * node_f[i, 9] + c * node_f[i, 10]
    # shaft segments
    for s in range(seg_i.shape[0]):
        j = seg_i[s, 0]
        k = seg_i[s, 1]
        kl = seg_f[s, 0]
        cl = seg_f[s, 2]
        fx = kl * (W[k, _WX] - W[j, _WX]) + cl * (W[k, _WDX] - W[j, _WDX])
        fy = kl * (W[k, _WY] - W[j, _WY]) + cl * (W[k, _WDY] - W[j, _WDY])
        W[k, _FLX] -= fx
        W[k, _FLY] -= fy
        W[j, _FLX] += fx
        W[j, _FLY] += fy
        tj = dof[j, 2]
        tk = dof[k, 2]
        tq = seg_f[s, 1] * (q[tk] - q[tj]) + seg_f[s, 3] * (qd[tk] - qd[tj])
        f[tk] -= tq
        f[tj] += tq
    g = par_f[0]
    for i in range(n):
        ix = dof[i, 0]
        iy = dof[i, 1]
        it = dof[i, 2]
        flx = W[i, _FLX]
        fly = W[i, _FLY]
        f[ix] += flx
        f[iy] += fly
        rho = node_f[i, 4]
        if rho != 0.0:  # the bow turns with theta: -dU/dtheta and -dR/dtheta_dot
            f[it] += rho * (flx * W[i, _SB] - fly * W[i, _CB])
        m = node_f[i, 0]
        f[iy] -= m * g
        e = node_f[i, 2]
        if e != 0.0:
            f[it] -= m * g * e * W[i, _CE]
    support_and_mesh_forces(t, q, qd, P, f, mo)


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def accelerations(t, qd, f, P, W, acc):
    """Solve the per-node 3x3 mass matrices in closed form (MODEL.md section 7).

    Uses the eccentricity angles that :func:`forces` left in ``W`` for the same state. With a
    nominal angular acceleration alpha (a speed ramp) phi'' = alpha + theta'', which moves
    (J + m e^2) alpha to the right-hand side of the rotation and m e alpha (sin a, -cos a) to
    the lateral ones.
    """
    node_f, dof = P[0], P[1]
    held = P[11][0]
    n = node_f.shape[0]
    for i in range(n):
        ix = dof[i, 0]
        iy = dof[i, 1]
        it = dof[i, 2]
        m = node_f[i, 0]
        J = node_f[i, 1]
        e = node_f[i, 2]
        alpha = node_f[i, 11]
        if e != 0.0:
            phid = node_f[i, 6] + alpha * t + qd[it]
            ca = W[i, _CE]
            sa = W[i, _SE]
            mew2 = m * e * phid * phid
            fxp = f[ix] + mew2 * ca + m * e * alpha * sa
            fyp = f[iy] + mew2 * sa - m * e * alpha * ca
            fth = f[it] - (J + m * e * e) * alpha
            thdd = 0.0 if i == held else (fth + e * (sa * fxp - ca * fyp)) / J
            acc[ix] = (fxp + m * e * sa * thdd) / m
            acc[iy] = (fyp - m * e * ca * thdd) / m
            acc[it] = thdd
        else:
            acc[ix] = f[ix] / m
            acc[iy] = f[iy] / m
            acc[it] = 0.0 if i == held else f[it] / J - alpha


@njit(cache=True, error_model="numpy", nogil=True)
def rhs(t, y, dy, P, W, f, mo):
    """dy/dt of the first-order state y = [q, qd]."""
    nd = y.shape[0] // 2
    q = y[:nd]
    qd = y[nd:]
    forces(t, q, qd, P, W, f, mo)
    for i in range(nd):
        dy[i] = qd[i]
    accelerations(t, qd, f, P, W, dy[nd:])


@njit(cache=True, error_model="numpy", nogil=True)
def record_from(y, P, mo, out_q, out_qd, out_mesh, out_brg, k, with_velocity):
    """Write sample ``k`` from the state and the mesh outputs ``mo`` of an evaluation at that state."""
    nd = y.shape[0] // 2
    for i in range(nd):
        out_q[k, i] = y[i]
    if with_velocity:
        for i in range(nd):
            out_qd[k, i] = y[nd + i]
    for m in range(P[7].shape[0]):
        for j in range(out_mesh.shape[2]):
            out_mesh[k, m, j] = mo[m, j]
    brg_f, brg_i, dof = P[4], P[5], P[1]
    for b in range(brg_i.shape[0]):
        ix = dof[brg_i[b], 0]
        iy = dof[brg_i[b], 1]
        out_brg[k, b, 0] = brg_f[b, 0] * y[ix] + brg_f[b, 2] * y[nd + ix]
        out_brg[k, b, 1] = brg_f[b, 1] * y[iy] + brg_f[b, 3] * y[nd + iy]


@njit(cache=True, error_model="numpy", nogil=True)
def record(t, y, P, W, f, mo, out_q, out_qd, out_mesh, out_brg, k, with_velocity):
    """Evaluate the state at (t, y) and write the outputs of sample ``k``."""
    nd = y.shape[0] // 2
    forces(t, y[:nd], y[nd:], P, W, f, mo)
    record_from(y, P, mo, out_q, out_qd, out_mesh, out_brg, k, with_velocity)


def work_arrays(n_nodes: int, n_dof: int, n_meshes: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Allocate the kernel's work arrays (W, f, mo)."""
    return np.zeros((n_nodes, N_WORK)), np.zeros(n_dof), np.zeros((max(n_meshes, 1), N_MO))


def evaluate_rhs(asm, t: float, y: np.ndarray) -> np.ndarray:
    """dy/dt of the compiled right-hand side at (t, y), from Python (allocates; for tests and tools)."""
    y = np.ascontiguousarray(y, dtype=float)
    W, f, mo = work_arrays(asm.n_nodes, asm.n_dof, asm.mesh_i.shape[0])
    dy = np.empty_like(y)
    rhs(t, y, dy, asm.params(), W, f, mo)
    return dy
