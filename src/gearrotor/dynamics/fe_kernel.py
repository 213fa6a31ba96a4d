"""The compiled right-hand side for systems with beam finite-element shafts.

Same signatures as :mod:`gearrotor.dynamics.kernel` (``P`` is
:meth:`~gearrotor.dynamics.fe_assembly.FEAssembly.params`: the chain's 13 entries, then the
FE arrays). The shaft forces are

    f_s = -K (q - b(phi)) - C (qd - b_dot) - phi_dot G qd,

with b the bow (displacements and slopes) turned by each node's actual angle phi_i and
phi_dot_i the node's actual speed on the rows of its DOF; the bow also puts the torques
F_x b_y - F_y b_x (summed over the displacement and slope pairs) on theta_i (-dU/dtheta,
-dR/dtheta_dot). Bearings, torques and meshes are those of the chain kernel. The accelerations
solve (M0 + eccentric couplings) qdd = f exactly: the dense inverse of the constant M0, and a
Schur complement on the rotations of the eccentric nodes (:mod:`.fe_assembly`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .kernel import record_from, support_and_mesh_forces

_PHID, _CB, _SB, _CE, _SE = 0, 6, 7, 8, 9


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def _rotated_bow(dof, tilt, bow0, i, p, c, sn):
    """DOF pair and shaft-fixed bow of node ``i`` turned by the angle (cos c, sin sn): part
    ``p`` = 0 is the displacement (x, y), 1 the slope (psi_x, psi_y)."""
    ix, iy = (dof[i, 0], dof[i, 1]) if p == 0 else (tilt[i, 0], tilt[i, 1])
    bx0 = bow0[i, 2 * p]
    by0 = bow0[i, 2 * p + 1]
    return ix, iy, c * bx0 - sn * by0, sn * bx0 + c * by0


@njit(cache=True, error_model="numpy", nogil=True)
def forces(t, q, qd, P, W, f, mo):
    """Generalized forces on every DOF (N, N m), without the inertial (centrifugal) terms."""
    node_f, dof, _, _, brg_f, brg_i, mesh_f, mesh_i, trq_f, trq_i, par_f, par_i, mesh_mode = P[:13]
    tilt, bow0, kp, kc, kv, cv, gp, gc, gv, row_node, _, grav, sv = P[13:26]
    n = node_f.shape[0]
    nd = f.shape[0]
    for r in range(nd):
        f[r] = grav[r]
        sv[r, 0] = q[r]
        sv[r, 1] = qd[r]
    for i in range(n):
        it = dof[i, 2]
        phi = node_f[i, 6] * t + 0.5 * node_f[i, 11] * t * t + q[it]
        phid = node_f[i, 6] + node_f[i, 11] * t + qd[it]
        c = math.cos(phi)
        sn = math.sin(phi)
        W[i, _PHID] = phid
        W[i, _CB] = c
        W[i, _SB] = sn
        for p in range(2):
            if bow0[i, 2 * p] != 0.0 or bow0[i, 2 * p + 1] != 0.0:
                ix, iy, bx, by = _rotated_bow(dof, tilt, bow0, i, p, c, sn)
                sv[ix, 0] -= bx
                sv[iy, 0] -= by
                sv[ix, 1] += phid * by
                sv[iy, 1] -= phid * bx
        if node_f[i, 2] != 0.0:
            W[i, _CE] = c * node_f[i, 9] - sn * node_f[i, 10]
            W[i, _SE] = sn * node_f[i, 9] + c * node_f[i, 10]
    # shaft forces (elastic, damping on the deformation; gyroscopic at the actual speed)
    for r in range(nd):
        acc = 0.0
        for k in range(kp[r], kp[r + 1]):
            col = kc[k]
            acc -= kv[k] * sv[col, 0] + cv[k] * sv[col, 1]
        sv[r, 2] = acc
        gy = 0.0
        for k in range(gp[r], gp[r + 1]):
            gy += gv[k] * qd[gc[k]]
        f[r] += acc - W[row_node[r], _PHID] * gy
    g = par_f[0]
    for i in range(n):
        it = dof[i, 2]
        c = W[i, _CB]
        sn = W[i, _SB]
        for p in range(2):
            if bow0[i, 2 * p] != 0.0 or bow0[i, 2 * p + 1] != 0.0:
                ix, iy, bx, by = _rotated_bow(dof, tilt, bow0, i, p, c, sn)
                f[it] += sv[ix, 2] * by - sv[iy, 2] * bx
        e = node_f[i, 2]
        if e != 0.0:
            f[it] -= node_f[i, 0] * g * e * W[i, _CE]
    support_and_mesh_forces(t, q, qd, P, f, mo)


@njit(cache=True, error_model="numpy", nogil=True)
def accelerations(t, qd, f, P, W, acc):
    """Solve (M0 + eccentric couplings) qdd = f + centrifugal terms (module docstring)."""
    node_f, dof = P[0], P[1]
    held = P[11][0]
    minv, sv, S, idx = P[23], P[25], P[26], P[27]
    n = node_f.shape[0]
    nd = f.shape[0]
    for r in range(nd):
        sv[r, 3] = f[r]
    ne = 0
    for i in range(n):
        e = node_f[i, 2]
        if e != 0.0:
            ix = dof[i, 0]
            iy = dof[i, 1]
            it = dof[i, 2]
            m = node_f[i, 0]
            alpha = node_f[i, 11]
            phid = W[i, _PHID]
            ca = W[i, _CE]
            sa = W[i, _SE]
            mew2 = m * e * phid * phid
            sv[ix, 3] += mew2 * ca + m * e * alpha * sa
            sv[iy, 3] += mew2 * sa - m * e * alpha * ca
            if i != held:
                sv[it, 3] -= (node_f[i, 1] + m * e * e) * alpha
                idx[ne] = i
                ne += 1
    # g = M0^-1 f'
    for r in range(nd):
        s = 0.0
        for c in range(nd):
            s += minv[r, c] * sv[c, 3]
        acc[r] = s
    if ne > 0:
        for a in range(ne):
            i = idx[a]
            mei = node_f[i, 0] * node_f[i, 2]
            xi = dof[i, 0]
            yi = dof[i, 1]
            sai = W[i, _SE]
            cai = W[i, _CE]
            S[a, ne] = sv[dof[i, 2], 3] - mei * (-sai * acc[xi] + cai * acc[yi])
            for b in range(ne):
                j = idx[b]
                mej = node_f[j, 0] * node_f[j, 2]
                xj = dof[j, 0]
                yj = dof[j, 1]
                saj = W[j, _SE]
                caj = W[j, _CE]
                v = (
                    sai * saj * minv[xi, xj]
                    - sai * caj * minv[xi, yj]
                    - cai * saj * minv[yi, xj]
                    + cai * caj * minv[yi, yj]
                )
                S[a, b] = -mei * mej * v
            S[a, a] += node_f[i, 1] + node_f[i, 0] * node_f[i, 2] ** 2
        # Gaussian elimination (S is symmetric positive definite)
        for a in range(ne):
            piv = S[a, a]
            for b in range(a + 1, ne):
                fac = S[b, a] / piv
                if fac != 0.0:
                    for c in range(a, ne + 1):
                        S[b, c] -= fac * S[a, c]
        for a in range(ne - 1, -1, -1):
            s = S[a, ne]
            for c in range(a + 1, ne):
                s -= S[a, c] * S[c, ne]
            S[a, ne] = s / S[a, a]
        for b in range(ne):
            j = idx[b]
            thdd = S[b, ne]
            me = node_f[j, 0] * node_f[j, 2]
            wx = -me * W[j, _SE] * thdd
            wy = me * W[j, _CE] * thdd
            xj = dof[j, 0]
            yj = dof[j, 1]
            for r in range(nd):
                acc[r] -= minv[r, xj] * wx + minv[r, yj] * wy
        for b in range(ne):
            acc[dof[idx[b], 2]] = S[b, ne]
    for i in range(n):
        it = dof[i, 2]
        if i == held:
            acc[it] = 0.0
        elif node_f[i, 2] == 0.0:
            acc[it] -= node_f[i, 11]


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
def record(t, y, P, W, f, mo, out_q, out_qd, out_mesh, out_brg, k, with_velocity):
    """Evaluate the state at (t, y) and write the outputs of sample ``k``."""
    nd = y.shape[0] // 2
    forces(t, y[:nd], y[nd:], P, W, f, mo)
    record_from(y, P, mo, out_q, out_qd, out_mesh, out_brg, k, with_velocity)


def evaluate_rhs(asm, t: float, y: np.ndarray) -> np.ndarray:
    """dy/dt at (t, y), from Python (allocates; for tests and tools)."""
    from .kernel import work_arrays

    y = np.ascontiguousarray(y, dtype=float)
    W, f, mo = work_arrays(asm.n_nodes, asm.n_dof, asm.mesh_i.shape[0])
    dy = np.empty_like(y)
    rhs(t, y, dy, asm.params(), W, f, mo)
    return dy
