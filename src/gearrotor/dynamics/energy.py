"""Kinetic and potential energy of a state (MODEL.md section 4), for conservation checks.

Plain NumPy over the :class:`~gearrotor.dynamics.assembly.Assembly` arrays, vectorised over
samples; only the mesh spring goes through the compiled mesh kinematics
(:func:`gearrotor.dynamics.linear.mesh_outputs`), one call per sample.
"""

from __future__ import annotations

import numpy as np

from ..mesh.kinematics import MO_B, MO_CONTACT, MO_DTE, MO_K
from .assembly import NF_CHI, NF_E, NF_J, NF_M, NF_OMEGA, NF_PSI, NF_RHO, PF_G, Assembly
from .linear import mesh_outputs


def energy(asm: Assembly, t, q, qd) -> tuple[np.ndarray | float, np.ndarray | float]:
    """Kinetic energy T and potential energy U (J) of the system at time(s) ``t`` and state(s).

    Parameters
    ----------
    asm : Assembly
        The assembled system.
    t : float or (n_samples,) array
        Time (s); it fixes the absolute angles phi_i = omega_i t + theta_i.
    q : (n_dof,) or (n_samples, n_dof) array
        Displacements (m) and rotation deviations (rad), layout ``asm.dof``.
    qd : array like ``q``
        Velocities (m/s, rad/s).

    Returns
    -------
    T, U : float or (n_samples,) array
        Kinetic and potential energy (J); floats for a single state.

    Notes
    -----
    T = sum_i 1/2 [m_i |r_dot_i|^2 + J_i phi_dot_i^2], with the mass centre
    r_i = u_i + e_i e(phi_i + chi_i) and phi_dot_i = omega_i + theta_dot_i.

    U = sum_seg 1/2 [k |w_k - w_j|^2 + k_theta (theta_k - theta_j)^2]
    + sum_brg 1/2 (k_x x^2 + k_y y^2) + sum_mesh 1/2 k_m (delta -/+ b)^2 (drive / back flank
    contact only) + sum_i m_i g y_masscentre_i, with w_i = u_i - rho_i e(phi_i + psi_i).

    The work of the applied torques and of a ``speed`` drive law is not included: T + U is
    conserved only with zero torques, a free (``torque``/``motor`` with zero torque) drive,
    no damping and a mesh stiffness that does not change with the mesh position.
    """
    q = np.asarray(q, dtype=float)
    qd = np.asarray(qd, dtype=float)
    single = q.ndim == 1
    q2 = np.atleast_2d(q)
    qd2 = np.atleast_2d(qd)
    if qd2.shape != q2.shape:
        raise ValueError(f"q and qd must have the same shape, got {q.shape} and {qd.shape}")
    ns = q2.shape[0]
    tt = np.broadcast_to(np.asarray(t, dtype=float), (ns,))

    if asm.is_fe:
        raise NotImplementedError("energy() covers the chain shaft model only; the system has fe shafts")
    nf = asm.node_f
    m, J, e, chi = nf[:, NF_M], nf[:, NF_J], nf[:, NF_E], nf[:, NF_CHI]
    rho, psi, om = nf[:, NF_RHO], nf[:, NF_PSI], nf[:, NF_OMEGA]
    ix, iy, it = asm.dof[:, 0], asm.dof[:, 1], asm.dof[:, 2]
    x, y, th = q2[:, ix], q2[:, iy], q2[:, it]
    xd, yd, thd = qd2[:, ix], qd2[:, iy], qd2[:, it]

    phi = om[None, :] * tt[:, None] + th
    phid = om[None, :] + thd
    # kinetic energy of the mass centres and of the rotation
    a = phi + chi[None, :]
    rdx = xd - e * phid * np.sin(a)
    rdy = yd + e * phid * np.cos(a)
    T = 0.5 * np.sum(m * (rdx**2 + rdy**2) + J * phid**2, axis=1)

    # shaft segments act on the elastic centreline w = u - bow
    ab = phi + psi[None, :]
    wx = x - rho * np.cos(ab)
    wy = y - rho * np.sin(ab)
    j, k = asm.seg_i[:, 0], asm.seg_i[:, 1]
    kl, kt = asm.seg_f[:, 0], asm.seg_f[:, 1]
    lateral = kl * ((wx[:, k] - wx[:, j]) ** 2 + (wy[:, k] - wy[:, j]) ** 2)
    U = 0.5 * np.sum(lateral + kt * (th[:, k] - th[:, j]) ** 2, axis=1)
    # bearings act on the geometric centre u
    if asm.brg_i.shape[0]:
        bi = asm.brg_i
        U = U + 0.5 * np.sum(asm.brg_f[:, 0] * x[:, bi] ** 2 + asm.brg_f[:, 1] * y[:, bi] ** 2, axis=1)
    # gravity on the mass centres
    g = float(asm.par_f[PF_G])
    if g != 0.0:
        U = U + g * np.sum(m * (y + e * np.sin(a)), axis=1)
    # mesh springs, through the compiled kinematics
    if asm.mesh_i.shape[0]:
        Um = np.zeros(ns)
        for s in range(ns):
            mo = mesh_outputs(asm, float(tt[s]), q2[s], qd2[s])
            c = mo[:, MO_CONTACT]
            gap = np.where(c > 0, mo[:, MO_DTE] - mo[:, MO_B], mo[:, MO_DTE] + mo[:, MO_B])
            Um[s] = 0.5 * np.sum(np.where(c != 0, mo[:, MO_K] * gap**2, 0.0))
        U = U + Um
    if single:
        return float(T[0]), float(U[0])
    return T, U


__all__ = ["energy"]
