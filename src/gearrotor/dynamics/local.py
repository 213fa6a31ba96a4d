"""What the full and the reduced kernels share: the force elements that act on a few nodes
(rolling-element bearings, meshes) and the carried rotation of the node angles.

Written once for the full kernel (:mod:`gearrotor.dynamics.kernel`, on the full state) and
the reduced one (:mod:`gearrotor.dynamics.reduced_kernel`, on the reduced state, where these
nodes are boundary nodes whose x, y, theta are reduced coordinates): ``dof`` is the map of
each node to the indices of its x, y, theta in ``q``, ``qd`` and ``f`` (``P.dof`` or
``P.red_dof``).
"""

from __future__ import annotations

import math

from numba import njit

from .. import _jit  # noqa: F401  (the kernel cache location, before the first njit)
from ..mesh.kinematics import apply_mesh_force, mesh_eval
from .layout import NF_ALPHA, NF_OMEGA, PI_STATIC, RB_CP, RB_HC, RB_K, RB_N, RB_NB, RB_PHASE, RB_RATIO, RB_SP, RBI_NODE


# Called, not inlined, with its own arrays, as :func:`gearrotor.mesh.kinematics.mesh_eval` is.
@njit(cache=True, error_model="numpy", nogil=True, _nrt=False)
def rolling_bearing_forces(t, q, rb_f, rb_i, nf, out, f, dof):
    """Subtract the Hertz forces of the rolling-element bearings from ``f`` (docs/model.md §13).

    Element j of a bearing at node i sits at theta_j = r_c phi_i + phase + 2 pi j / N_b (the
    cage turns at r_c times the inner ring, the node's actual angle phi_i; outer ring fixed)
    and carries Q_j = K <x cos theta_j + y sin theta_j - P_d/2>^n; the bearing's load
    sum_j Q_j (cos, sin theta_j) goes to ``out`` (``P.rb_out``; ``rb_f``, ``rb_i`` are
    ``P.rows.rb_f``, ``P.rows.rb_i``, ``nf`` is ``P.node_f``). The angles advance by the rotation
    by 2 pi / N_b (no trigonometric call per element).
    """
    for r in range(rb_i.shape[0]):
        i = rb_i[r, RBI_NODE]
        ix = dof[i, 0]
        iy = dof[i, 1]
        phi = nf[i, NF_OMEGA] * t + 0.5 * nf[i, NF_ALPHA] * t * t + q[dof[i, 2]]
        th = rb_f[r, RB_RATIO] * phi + rb_f[r, RB_PHASE]
        c = math.cos(th)
        s = math.sin(th)
        cp = rb_f[r, RB_CP]
        sp = rb_f[r, RB_SP]
        k = rb_f[r, RB_K]
        n = rb_f[r, RB_N]
        hc = rb_f[r, RB_HC]
        x = q[ix]
        y = q[iy]
        fx = 0.0
        fy = 0.0
        ball = n == 1.5  # d^1.5 as d sqrt(d): a square root instead of a power per loaded element
        for j in range(int(rb_f[r, RB_NB])):
            d = x * c + y * s - hc
            if d > 0.0:
                qj = k * d * math.sqrt(d) if ball else k * d**n
                fx += qj * c
                fy += qj * s
            c, s = c * cp - s * sp, s * cp + c * sp
        out[r, 0] = fx
        out[r, 1] = fy
        f[ix] -= fx
        f[iy] -= fy


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def mesh_forces(t, q, qd, P, f, mo, dof):
    """Add the force of every mesh to ``f``; its outputs go to ``mo`` (docs/model.md §5; a helical
    mesh also acts on the axial DOF and the tilts of its gears, whose indices are in its int
    row: a reduced model's rows hold them as reduced indices, :func:`gearrotor.dynamics.reduction.reduced_mesh_rows`)."""
    rows = P.rows
    mesh_f, mesh_i, mesh_rev = rows.mesh_f, rows.mesh_i, rows.mesh_rev
    mesh_mode, contact_mode, node_f = P.mesh_mode, P.contact_mode, P.node_f
    static_mode = rows.par_i[PI_STATIC]
    for k in range(mesh_i.shape[0]):
        mesh_eval(mesh_f[k], mesh_i[k], t, q, qd, node_f, dof, static_mode, mesh_mode[k], contact_mode[k], mo[k],
                  mesh_rev[k])  # fmt: skip
        apply_mesh_force(mesh_f[k], mesh_i[k], mo[k], f, dof)


@njit(cache=True, inline="always", error_model="numpy", nogil=True)
def turn(c, sn, phi, phi_prev):
    """cos, sin of ``phi`` from those of ``phi_prev``: along a shaft the angles of neighbouring
    nodes differ by the twist of a segment (well below 0.01 rad), so the rotation by the
    difference is a short Taylor series exact to round-off; a fresh cos/sin where it is larger."""
    x = phi - phi_prev
    if abs(x) < 0.01:
        x2 = x * x
        sx = x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0)))
        cx = 1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0 * (1.0 - x2 / 56.0)))
        return c * cx - sn * sx, sn * cx + c * sx
    return math.cos(phi), math.sin(phi)
