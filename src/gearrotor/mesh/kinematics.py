"""Compiled mesh kinematics and contact force (docs/model.md §5).

One function, :func:`mesh_eval`, evaluates a mesh for the current state: dynamic transmission
error, backlash, contact state, stiffness and the force with its line of action. The three
kinematics are selected by an integer code (:data:`KINEMATICS_CODE`). The parameters of a mesh
are packed in a float row (indices ``MF_*``) and an int row (``MI_*``) by
:mod:`gearrotor.dynamics.assembly`.
"""

from __future__ import annotations

import math

from numba import njit

from .. import _jit  # noqa: F401  (the kernel cache location, before the first njit)

# the plain constants (codes, parameter and output columns) live in .layout, importable without numba
from .layout import (  # noqa: F401  (re-exported: the names of this module)
    KINEMATICS_CODE,
    MF_ALPHA0, MF_B0, MF_CD, MF_CMEAN, MF_CS, MF_EPS, MF_ES, MF_ESTAB, MF_GAMMA0, MF_INV0, MF_KD, MF_KMEAN,
    MF_KS, MF_L0, MF_N0X, MF_N0Y, MF_NES, MF_NESTAB, MF_NREV, MF_NTAB, MF_PREV, MF_R, MF_REVK, MF_RBA, MF_RBB, MF_S0, MF_SIGMA, MF_TAB,
    MF_ZA, N_ES, N_ESTAB, N_MF, N_TAB,
    MF_HEL, MF_XA, MF_XB, MF_YA, MF_YB,
    MI_KIN, MI_NODE_A, MI_NODE_B, N_MI,
    MI_PA, MI_PB, MI_ZA, MI_ZB,
    CONTACT_AUTO, CONTACT_BACK, CONTACT_DRIVE, MODE_AUTO, MODE_DOUBLE, MODE_SINGLE,
    MO_ALPHA, MO_B, MO_CONTACT, MO_DTE, MO_DTED, MO_F, MO_FB, MO_K, MO_L, MO_NBX, MO_NBY, MO_NX, MO_NY, MO_S, MO_TE,
    N_MO,
)  # fmt: skip

# node columns used here (see gearrotor.dynamics.assembly)
_NF_OMEGA, _NF_ALPHA = 6, 11


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def _inv(x):
    return math.tan(x) - x


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def nominal_angle(node_f, i, t):
    """Nominal angle (rad) and speed (rad/s) of node ``i`` at ``t``: omega t + alpha t^2 / 2."""
    w = node_f[i, _NF_OMEGA]
    a = node_f[i, _NF_ALPHA]
    return w * t + 0.5 * a * t * t, w + a * t


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def _plane_state(v, dof, n):
    """x, y and theta of node ``n`` in ``v`` (the displacements q or the velocities qd)."""
    i = dof[n, 0]
    return v[i], v[i + 1], v[dof[n, 2]]


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def axial_approach(mf, mi, v):
    """w_a - w_b: the axial displacement (or, for ``v`` = qd, velocity) of gear a at the pitch
    point less that of gear b (m), w = z - X psi_x - Y psi_y with (X, Y) the pitch point
    relative to the gear's centre (a helical mesh only: its DOF in ``mi``). A gear on a ``chain``
    shaft has no tilts (``MI_PA`` / ``MI_PB`` = -1): w = z there."""
    pa = mi[MI_PA]
    pb = mi[MI_PB]
    wa = v[mi[MI_ZA]]
    if pa >= 0:
        wa = wa - mf[MF_XA] * v[pa] - mf[MF_YA] * v[pa + 1]
    wb = v[mi[MI_ZB]]
    if pb >= 0:
        wb = wb - mf[MF_XB] * v[pb] - mf[MF_YB] * v[pb + 1]
    return wa - wb


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def _flank_force(mf, mi, F, nx, ny, f, dof):
    """Add the force F (N) of one flank along (nx, ny) to ``f`` (:func:`apply_mesh_force`)."""
    na = mi[MI_NODE_A]
    nb = mi[MI_NODE_B]
    fx = F * nx
    fy = F * ny
    f[dof[na, 0]] -= fx
    f[dof[na, 1]] -= fy
    f[dof[nb, 0]] += fx
    f[dof[nb, 1]] += fy
    sf = mf[MF_SIGMA] * F
    f[dof[na, 2]] -= sf * mf[MF_RBA]
    f[dof[nb, 2]] -= sf * mf[MF_RBB]
    hel = mf[MF_HEL]
    if hel != 0.0:
        fa = F * hel
        pa = mi[MI_PA]
        pb = mi[MI_PB]
        f[mi[MI_ZA]] -= fa
        if pa >= 0:  # the tilting moments (none on a chain shaft, which has no tilts)
            f[pa] += fa * mf[MF_XA]
            f[pa + 1] += fa * mf[MF_YA]
        f[mi[MI_ZB]] += fa
        if pb >= 0:
            f[pb] -= fa * mf[MF_XB]
            f[pb + 1] -= fa * mf[MF_YB]


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def apply_mesh_force(mf, mi, out, f, dof):
    """Add the force of one mesh (its outputs ``out``, row ``MO_*`` of :func:`mesh_eval`) to
    the generalized forces ``f`` (N, N m) of the DOF (``dof``: the (node, 3) map).

    Gear b gets +F n and gear a -F n (n the line of action in the transverse plane), the
    torques -sigma F r_b; a helical mesh (``MF_HEL`` = s_h tan beta_b != 0) adds the axial
    force -/+ F s_h tan beta_b on z of gear a / b and its tilting moments at the pitch point
    (on the tilts of a gear on a beam shaft; a ``chain`` shaft has none and omits them):
    exactly -F d(delta)/dq of the deflection of :func:`mesh_eval` (docs/model.md §5 and
    "Helical gears"). In a tight mesh (both flanks in contact) the back flank's force
    ``MO_FB`` along its own line ``MO_NBX, MO_NBY`` is added the same way. The full and the
    reduced kernels both apply the meshes with it.
    """
    F = out[MO_F]
    if F != 0.0:
        _flank_force(mf, mi, F, out[MO_NX], out[MO_NY], f, dof)
    F = out[MO_FB]
    if F != 0.0:
        _flank_force(mf, mi, F, out[MO_NBX], out[MO_NBY], f, dof)


# Called, not inlined, by every kernel version (it takes a few arrays, not the kernel data): its
# inlined copies took most of the compilation of each version (docs/performance.md, "Compile
# time"); no reference counting (``_nrt=False``: it allocates nothing).
@njit(cache=True, error_model="numpy", nogil=True, _nrt=False)
def mesh_eval(mf, mi, t, q, qd, node_f, dof, static_mode, mode, cmode, out, rev):
    """Evaluate one mesh; write the quantities ``MO_*`` into ``out``.

    Parameters
    ----------
    mf, mi : 1-D arrays
        Float and int parameters of the mesh.
    t : float
        Time (s).
    q, qd : 1-D arrays
        Displacements and velocities of all DOF (m, rad; m/s, rad/s).
    node_f : 2-D array
        Node rows of the assembly (nominal speed and acceleration are read).
    dof : 2-D int array
        (node, 3) map to the x, y, theta DOF indices.
    static_mode : int
        1: mean stiffness and drive-flank contact imposed, the nominal rotation frozen (no rate
        of the static transmission error from it): static equilibrium, linearisation.
    mode : int
        ``MODE_AUTO`` (stiffness from the mesh position), or ``MODE_SINGLE`` / ``MODE_DOUBLE``
        imposed by an integrator that has located the switch and steps up to it.
    cmode : int
        ``CONTACT_AUTO`` (the flanks in contact from delta and b), or the flags
        ``CONTACT_DRIVE | CONTACT_BACK`` of the flanks held in contact by an integrator that
        locates the contact changes and steps up to them (:mod:`gearrotor.solvers.rk4`).
    out : 1-D array
        Output row of length ``N_MO``.
    rev : 1-D array
        The mesh's per-revolution table (``ForceRows.mesh_rev`` row): k (N/m), c (N s/m) and
        e_s (m) at ``MF_NREV`` points over ``MF_PREV`` mesh cycles; read only where
        ``MF_NREV`` > 0 (tooth faults, tooth-wise errors).
    """
    na = mi[MI_NODE_A]
    nb = mi[MI_NODE_B]
    kin = mi[MI_KIN]
    r_ba = mf[MF_RBA]
    r_bb = mf[MF_RBB]
    R = mf[MF_R]
    sigma = mf[MF_SIGMA]
    cg = math.cos(mf[MF_GAMMA0]) if mf[MF_GAMMA0] != 0.0 else 1.0
    sg = math.sin(mf[MF_GAMMA0])

    xa, ya, tha = _plane_state(q, dof, na)
    xb, yb, thb = _plane_state(q, dof, nb)
    vxa, vya, wa = _plane_state(qd, dof, na)
    vxb, vyb, wb = _plane_state(qd, dof, nb)

    # centre line d, its direction e(beta) = (cb, sb), length L and rates
    dx = mf[MF_L0] * cg + xb - xa
    dy = mf[MF_L0] * sg + yb - ya
    ddx = vxb - vxa
    ddy = vyb - vya
    L = math.sqrt(dx * dx + dy * dy)
    cb = dx / L
    sb = dy / L
    Ldot = cb * ddx + sb * ddy
    betad = (dx * ddy - dy * ddx) / (L * L)

    # mesh position from the actual angle of gear a
    phi0, w0 = nominal_angle(node_f, na, t)
    u = sigma * mf[MF_ZA] * (phi0 + tha) / (2.0 * math.pi) + mf[MF_S0]  # mesh cycles, unwrapped
    s = u - math.floor(u)
    # static transmission error e_s(s) = sum_k A_k cos(2 pi k s + phase_k), and its rate; in the
    # static mode the nominal rotation is frozen (nothing moves in a static equilibrium: no
    # damping force from e_s turning at the nominal speed, so the equilibrium, and the
    # linearisation about it, do not depend on the speed, docs/model.md §8)
    es = 0.0
    esd = 0.0
    w_turn = wa if static_mode == 1 else w0 + wa
    n_es = int(mf[MF_NES])
    if n_es > 0:
        sdot = sigma * mf[MF_ZA] * w_turn / (2.0 * math.pi)
        for h in range(n_es):
            amp = mf[MF_ES + 2 * h]
            if amp != 0.0:
                arg = 2.0 * math.pi * (h + 1) * s + mf[MF_ES + 2 * h + 1]
                es += amp * math.cos(arg)
                esd -= amp * math.sin(arg) * 2.0 * math.pi * (h + 1) * sdot
    n_et = int(mf[MF_NESTAB])
    if n_et > 0:  # tabulated e_s(s): periodic linear interpolation, its slope times s_dot
        x = s * n_et
        if x >= n_et:
            x -= n_et
        j = int(x) if x >= 0.0 else 0
        j1 = j + 1 if j + 1 < n_et else 0
        e0 = mf[MF_ESTAB + j]
        de = mf[MF_ESTAB + j1] - e0
        es += e0 + (x - j) * de
        esd += de * n_et * sigma * mf[MF_ZA] * w_turn / (2.0 * math.pi)
    n_rv = int(mf[MF_NREV])
    jr = 0
    jr1 = 0
    frr = 0.0
    if n_rv > 0:  # per-revolution table over P mesh cycles: u modulo P, periodic linear interpolation
        per = mf[MF_PREV]
        x = (u - per * math.floor(u / per)) * (n_rv / per)
        if x >= n_rv:
            x -= n_rv
        jr = int(x) if x >= 0.0 else 0
        jr1 = jr + 1 if jr + 1 < n_rv else 0
        frr = x - jr
        e0 = rev[2 * n_rv + jr]
        de = rev[2 * n_rv + jr1] - e0
        es += e0 + frr * de
        esd += de * (n_rv / per) * sigma * mf[MF_ZA] * w_turn / (2.0 * math.pi)
    te = sigma * (r_ba * tha + r_bb * thb)
    ted = sigma * (r_ba * wa + r_bb * wb)

    if kin == 2:  # linear: fixed line of action, constant backlash
        ndx = mf[MF_N0X]
        ndy = mf[MF_N0Y]
        ncx = ndx
        ncy = ndy
        delta = (xa - xb) * ndx + (ya - yb) * ndy + te - es
        deltad = (vxa - vxb) * ndx + (vya - vyb) * ndy + ted - esd
        b = mf[MF_B0]
        bd = 0.0
        alpha = mf[MF_ALPHA0]
    else:
        cos_a = R / L
        if cos_a >= 1.0:
            cos_a = 1.0 - 1e-15
        sin_a = math.sqrt(1.0 - cos_a * cos_a)
        alpha = math.acos(cos_a)
        b = mf[MF_B0] + R * (sin_a / cos_a - alpha - mf[MF_INV0])
        bd = Ldot * sin_a
        # n_d = e(beta + sigma (pi/2 - alpha)) = sin(alpha) e(beta) + sigma cos(alpha) e_perp(beta)
        ndx = sin_a * cb - sigma * cos_a * sb
        ndy = sin_a * sb + sigma * cos_a * cb
        if kin == 0:  # involute: exact roll-length kinematics
            # n_c = e(beta + sigma (pi/2 + alpha)) = -sin(alpha) e(beta) + sigma cos(alpha) e_perp(beta)
            ncx = -sin_a * cb - sigma * cos_a * sb
            ncy = -sin_a * sb + sigma * cos_a * cb
            # beta - gamma0 in the frame of the nominal centre line (no wrap-around)
            rel_b = math.atan2(-sg * dx + cg * dy, cg * dx + sg * dy)
            delta = te - sigma * R * rel_b - es
            deltad = ted - sigma * R * betad - esd
        else:  # paper: projection on the current drive line, force along it on both flanks
            ncx = ndx
            ncy = ndy
            alphad = R * Ldot / (L * L * sin_a)
            angdd = betad - sigma * alphad
            delta = (xa - xb) * ndx + (ya - yb) * ndy + te - es
            deltad = (
                (vxa - vxb) * ndx + (vya - vyb) * ndy + ((xa - xb) * (-ndy) + (ya - yb) * ndx) * angdd + ted - esd
            )

    hel = mf[MF_HEL]
    if hel != 0.0:  # helical: the axial approach of the flanks at the pitch point (docs/model.md, "Helical gears")
        delta += hel * axial_approach(mf, mi, q)
        deltad += hel * axial_approach(mf, mi, qd)

    if static_mode == 1:
        km = mf[MF_KMEAN]
        cm = mf[MF_CMEAN]
    elif mf[MF_NTAB] > 0.0:  # tabulated k(s), c(s): periodic linear interpolation
        n_tab = int(mf[MF_NTAB])
        x = s * n_tab
        if x >= n_tab:  # s = 1 by round-off
            x -= n_tab
        j = int(x) if x >= 0.0 else 0  # (a NaN state of a diverging run reads row 0)
        fr = x - j
        j1 = j + 1 if j + 1 < n_tab else 0
        km = mf[MF_TAB + j] + fr * (mf[MF_TAB + j1] - mf[MF_TAB + j])
        cm = mf[MF_TAB + N_TAB + j] + fr * (mf[MF_TAB + N_TAB + j1] - mf[MF_TAB + N_TAB + j])
    elif mode == MODE_DOUBLE or (mode == MODE_AUTO and s < mf[MF_EPS] - 1.0):
        km = mf[MF_KD]
        cm = mf[MF_CD]
    else:
        km = mf[MF_KS]
        cm = mf[MF_CS]
    if n_rv > 0 and static_mode != 1 and mf[MF_REVK] > 0.0:
        km = rev[jr] + frr * (rev[jr1] - rev[jr])
        cm = rev[n_rv + jr] + frr * (rev[n_rv + jr1] - rev[n_rv + jr])

    fb = 0.0
    if static_mode == 1:
        drive = True
        back = False
    elif cmode < 0:
        drive = delta > b
        back = delta < -b  # with drive: a tight mesh (b < 0), both flanks in contact
    else:
        drive = (cmode & CONTACT_DRIVE) != 0
        back = (cmode & CONTACT_BACK) != 0
    if drive:
        F = km * (delta - b) + cm * (deltad - bd)
        contact = 1.0
        nx = ndx
        ny = ndy
        if back:  # a tight mesh (b < 0): the back flank is in contact too
            fb = km * (delta + b) + cm * (deltad + bd)
    elif back:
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
    out[MO_L] = L
    out[MO_ALPHA] = alpha
    out[MO_S] = s
    out[MO_NX] = nx
    out[MO_NY] = ny
    out[MO_DTED] = deltad
    out[MO_FB] = fb
    out[MO_NBX] = ncx
    out[MO_NBY] = ncy


@njit(cache=True, error_model="numpy", nogil=True)
def next_switch(mf, mi, t, q, qd, node_f, dof):
    """Predicted time (s) of the next change of the rectangular stiffness of a mesh after ``t``.

    The mesh position advances at sigma z_a phi_a_dot / 2 pi; its next boundary (s = eps - 1 or
    s = 1) is reached after (boundary - s) over that rate. Returns +inf if the gear stands
    still or turns backwards relative to its nominal direction, and for a tabulated
    (continuous) stiffness, which has no switch.
    """
    if mf[MF_NTAB] > 0.0:
        return math.inf
    na = mi[MI_NODE_A]
    it = dof[na, 2]
    scale = mf[MF_SIGMA] * mf[MF_ZA] / (2.0 * math.pi)
    phi0, w0 = nominal_angle(node_f, na, t)
    u = scale * (phi0 + q[it]) + mf[MF_S0]
    rate = scale * (w0 + qd[it])
    if rate <= 0.0:
        return math.inf
    s = u - math.floor(u)
    edge = mf[MF_EPS] - 1.0
    boundary = edge if s < edge else 1.0
    return t + (boundary - s) / rate



@njit(cache=True, error_model="numpy", nogil=True)
def mode_ahead(mf, mi, t, q, qd, node_f, dof, ahead):
    """Stiffness mode (``MODE_SINGLE`` or ``MODE_DOUBLE``) predicted ``ahead`` seconds after ``t``
    (``MODE_AUTO`` for a tabulated stiffness)."""
    if mf[MF_NTAB] > 0.0:
        return MODE_AUTO
    na = mi[MI_NODE_A]
    it = dof[na, 2]
    scale = mf[MF_SIGMA] * mf[MF_ZA] / (2.0 * math.pi)
    phi0, w0 = nominal_angle(node_f, na, t)
    u = scale * (phi0 + q[it] + (w0 + qd[it]) * ahead) + mf[MF_S0]
    s = u - math.floor(u)
    return MODE_DOUBLE if s < mf[MF_EPS] - 1.0 else MODE_SINGLE
