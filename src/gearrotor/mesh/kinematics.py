"""Compiled mesh kinematics and contact force (MODEL.md section 5).

One function, :func:`mesh_eval`, evaluates a mesh for the current state: dynamic transmission
error, backlash, contact state, stiffness and the force with its line of action. The three
kinematics are selected by an integer code (:data:`KINEMATICS_CODE`). The parameters of a mesh
are packed in a float row (indices ``MF_*``) and an int row (``MI_*``) by
:mod:`gearrotor.dynamics.assembly`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

KINEMATICS_CODE = {"involute": 0, "paper": 1, "linear": 2}

# float parameters of a mesh
MF_RBA, MF_RBB, MF_L0, MF_GAMMA0, MF_ALPHA0, MF_B0, MF_ZA, MF_EPS = 0, 1, 2, 3, 4, 5, 6, 7
MF_KS, MF_KD, MF_CS, MF_CD, MF_S0, MF_SIGMA, MF_R, MF_INV0, MF_KMEAN, MF_CMEAN = range(8, 18)
N_MF = 18
# int parameters of a mesh
MI_NODE_A, MI_NODE_B, MI_KIN = 0, 1, 2
N_MI = 3

# outputs of mesh_eval
MO_DTE, MO_TE, MO_B, MO_F, MO_K, MO_CONTACT, MO_L, MO_ALPHA, MO_S, MO_NX, MO_NY, MO_DTED = range(12)
N_MO = 12


@njit(cache=True, inline="always")
def _inv(x):
    return math.tan(x) - x


@njit(cache=True)
def mesh_eval(mf, mi, t, q, qd, node_omega, dof, static_mode, out):
    """Evaluate one mesh; write the quantities ``MO_*`` into ``out``.

    Parameters
    ----------
    mf, mi : 1-D arrays
        Float and int parameters of the mesh.
    t : float
        Time (s).
    q, qd : 1-D arrays
        Displacements and velocities of all DOF (m, rad; m/s, rad/s).
    node_omega : 1-D array
        Nominal speed of each node's shaft (rad/s).
    dof : 2-D int array
        (node, 3) map to the x, y, theta DOF indices.
    static_mode : int
        1: mean stiffness and drive-flank contact imposed (static equilibrium, linearisation).
    out : 1-D array
        Output row of length ``N_MO``.
    """
    na = mi[MI_NODE_A]
    nb = mi[MI_NODE_B]
    kin = mi[MI_KIN]
    r_ba = mf[MF_RBA]
    r_bb = mf[MF_RBB]
    R = mf[MF_R]
    sigma = mf[MF_SIGMA]
    g0 = mf[MF_GAMMA0]
    cg = math.cos(g0)
    sg = math.sin(g0)

    ia = dof[na, 0]
    ib = dof[nb, 0]
    xa = q[ia]
    ya = q[ia + 1]
    tha = q[dof[na, 2]]
    xb = q[ib]
    yb = q[ib + 1]
    thb = q[dof[nb, 2]]
    vxa = qd[ia]
    vya = qd[ia + 1]
    wa = qd[dof[na, 2]]
    vxb = qd[ib]
    vyb = qd[ib + 1]
    wb = qd[dof[nb, 2]]

    # centre line
    dx = mf[MF_L0] * cg + xb - xa
    dy = mf[MF_L0] * sg + yb - ya
    ddx = vxb - vxa
    ddy = vyb - vya
    L = math.sqrt(dx * dx + dy * dy)
    cos_a = R / L
    if cos_a >= 1.0:
        cos_a = 1.0 - 1e-15
    alpha = math.acos(cos_a)
    sin_a = math.sin(alpha)
    Ldot = (dx * ddx + dy * ddy) / L
    # beta - gamma0 measured in the frame of the nominal centre line (no wrap-around)
    rel_b = math.atan2(-sg * dx + cg * dy, cg * dx + sg * dy)
    beta = g0 + rel_b
    betad = (dx * ddy - dy * ddx) / (L * L)

    te = sigma * (r_ba * tha + r_bb * thb)
    ted = sigma * (r_ba * wa + r_bb * wb)

    if kin == 2:  # linear: fixed line of action, constant backlash
        ang = g0 + sigma * (0.5 * math.pi - mf[MF_ALPHA0])
        ndx = math.cos(ang)
        ndy = math.sin(ang)
        ncx = ndx
        ncy = ndy
        delta = (xa - xb) * ndx + (ya - yb) * ndy + te
        deltad = (vxa - vxb) * ndx + (vya - vyb) * ndy + ted
        b = mf[MF_B0]
        bd = 0.0
        alpha_out = mf[MF_ALPHA0]
        L_out = L
    else:
        b = mf[MF_B0] + R * (_inv(alpha) - mf[MF_INV0])
        bd = Ldot * sin_a
        angd = beta + sigma * (0.5 * math.pi - alpha)
        ndx = math.cos(angd)
        ndy = math.sin(angd)
        if kin == 0:  # involute: exact roll-length kinematics
            angc = beta + sigma * (0.5 * math.pi + alpha)
            ncx = math.cos(angc)
            ncy = math.sin(angc)
            delta = te - sigma * R * rel_b
            deltad = ted - sigma * R * betad
        else:  # paper: projection on the current drive line, force along it on both flanks
            ncx = ndx
            ncy = ndy
            alphad = R * Ldot / (L * L * sin_a)
            angdd = betad - sigma * alphad
            delta = (xa - xb) * ndx + (ya - yb) * ndy + te
            deltad = (
                (vxa - vxb) * ndx + (vya - vyb) * ndy + ((xa - xb) * (-ndy) + (ya - yb) * ndx) * angdd + ted
            )
        alpha_out = alpha
        L_out = L

    # mesh position from the actual angle of gear a
    phi_a = node_omega[na] * t + tha
    s = sigma * mf[MF_ZA] * phi_a / (2.0 * math.pi) + mf[MF_S0]
    s = s - math.floor(s)
    if static_mode == 1:
        km = mf[MF_KMEAN]
        cm = mf[MF_CMEAN]
    elif s < mf[MF_EPS] - 1.0:
        km = mf[MF_KD]
        cm = mf[MF_CD]
    else:
        km = mf[MF_KS]
        cm = mf[MF_CS]

    if static_mode == 1 or delta > b:
        F = km * (delta - b) + cm * (deltad - bd)
        contact = 1.0
        nx = ndx
        ny = ndy
    elif delta < -b:
        F = km * (delta + b) + cm * (deltad + bd)
        contact = -1.0
        nx = ncx
        ny = ncy
    else:
        F = 0.0
        contact = 0.0
        nx = ndx
        ny = ndy

    out[MO_DTE] = delta
    out[MO_TE] = te
    out[MO_B] = b
    out[MO_F] = F
    out[MO_K] = km
    out[MO_CONTACT] = contact
    out[MO_L] = L_out
    out[MO_ALPHA] = alpha_out
    out[MO_S] = s
    out[MO_NX] = nx
    out[MO_NY] = ny
    out[MO_DTED] = deltad


def new_output_row() -> np.ndarray:
    """A work row for :func:`mesh_eval`."""
    return np.zeros(N_MO)
