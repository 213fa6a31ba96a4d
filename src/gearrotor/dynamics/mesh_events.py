"""What the integrators see of the meshes: their stiffness switches and contact changes.

The compiled RK4 (:mod:`gearrotor.solvers.rk4`) and Dormand-Prince
(:mod:`gearrotor.solvers.dopri5`) loops end steps at the predicted switches of the rectangular
mesh stiffness and hold the stiffness over each part (:func:`next_switch_time`,
:func:`hold_stiffness`); RK4 also locates the contact changes and holds the flanks in contact
(:func:`contact_gaps`, :func:`hold_contacts`, :func:`contact_event`). The held modes live in
the kernel data (``KernelData.mesh_mode``, ``contact_mode``), which
:func:`gearrotor.mesh.kinematics.mesh_eval` reads.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .. import _jit  # noqa: F401  (the kernel cache location, before the first njit)
from ..mesh.kinematics import (CONTACT_AUTO, CONTACT_BACK, CONTACT_DRIVE, MO_B, MO_DTE, MODE_AUTO, mesh_eval,
                               mode_ahead, next_switch)  # fmt: skip
from .layout import PI_STATIC


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def mesh_dof(P):
    """The (node, 3) map to the x, y, theta indices of the state the meshes read: the full
    model's DOF, or a reduced model's (the mesh nodes are its boundary nodes)."""
    return P.red_dof if P.red_kind.ndim == 2 else P.dof


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def next_switch_time(t, y, P):
    """Earliest predicted stiffness switch of any mesh after ``t`` (s); +inf if none."""
    nd = y.shape[0] // 2
    dof = mesh_dof(P)
    ts = math.inf
    for m in range(P.rows.mesh_i.shape[0]):
        tm = next_switch(P.rows.mesh_f[m], P.rows.mesh_i[m], t, y[:nd], y[nd:], P.node_f, dof)
        if tm < ts:
            ts = tm
    return ts


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def stiffness_record(P):
    """A fresh record of the held stiffness modes for :func:`hold_stiffness` (none held yet)."""
    return np.full(P.rows.mesh_i.shape[0], -2, dtype=np.int64)


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def hold_stiffness(t, y, P, h, used):
    """Hold each mesh's stiffness at its predicted value over [t, t + h].

    ``used`` (int array, one per mesh) holds the modes of the previous step; returns True if
    any mode changed (and updates ``used``).
    """
    nd = y.shape[0] // 2
    dof = mesh_dof(P)
    changed = False
    for m in range(P.rows.mesh_i.shape[0]):
        mode = mode_ahead(P.rows.mesh_f[m], P.rows.mesh_i[m], t, y[:nd], y[nd:], P.node_f, dof, 0.5 * h)
        P.mesh_mode[m] = mode
        if used[m] != mode:
            changed = True
            used[m] = mode
    return changed


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def release_stiffness(P):
    """Let the mesh position decide the stiffness again."""
    for m in range(P.rows.mesh_i.shape[0]):
        P.mesh_mode[m] = MODE_AUTO


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def contact_gaps(t, y, P, mo, g):
    """delta - b and delta + b of every mesh at the state ``y`` into ``g`` (n_meshes, 2), m: the
    drive flank is in contact where the first is positive, the back flank where the second is
    negative (docs/model.md §5). ``mo`` receives the meshes' outputs there."""
    nd = y.shape[0] // 2
    dof = mesh_dof(P)
    rows = P.rows
    static_mode = rows.par_i[PI_STATIC]
    for m in range(rows.mesh_i.shape[0]):
        mesh_eval(rows.mesh_f[m], rows.mesh_i[m], t, y[:nd], y[nd:], P.node_f, dof, static_mode, P.mesh_mode[m],
                  CONTACT_AUTO, mo[m], rows.mesh_rev[m])  # fmt: skip
        g[m, 0] = mo[m, MO_DTE] - mo[m, MO_B]
        g[m, 1] = mo[m, MO_DTE] + mo[m, MO_B]


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def hold_contacts(P, g):
    """Hold each mesh's flanks in contact at those of the gaps ``g`` (:func:`contact_gaps`)."""
    for m in range(g.shape[0]):
        P.contact_mode[m] = (CONTACT_DRIVE if g[m, 0] > 0.0 else 0) | (CONTACT_BACK if g[m, 1] < 0.0 else 0)


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def release_contacts(P):
    """Let delta and b decide the flanks in contact again."""
    for m in range(P.contact_mode.shape[0]):
        P.contact_mode[m] = CONTACT_AUTO


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def contact_event(P, gs, ge, tol):
    """The earliest contact change over a step whose gaps go from ``gs`` to ``ge``: 2 m + f
    for flank f (0 drive, 1 back) of mesh m, by the linear estimate of its time; -1 if no held
    flank's gap has crossed zero by more than ``tol`` (m)."""
    best = -1
    first = 2.0
    for m in range(gs.shape[0]):
        held = P.contact_mode[m]
        for fl in range(2):
            e = ge[m, fl]
            on = (held & (1 << fl)) != 0  # CONTACT_DRIVE = 1, CONTACT_BACK = 2
            if fl == 0:
                crossed = e < -tol if on else e > tol
            else:
                crossed = e > tol if on else e < -tol
            if crossed:
                s = gs[m, fl]
                fr = s / (s - e) if s != e else 0.0
                if fr < first:
                    first = fr
                    best = 2 * m + fl
    return best
