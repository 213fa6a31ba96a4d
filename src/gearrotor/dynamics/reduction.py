"""Reduced-order models of the linear structure: Craig-Bampton with static shifts (docs/reduction.md).

The structure (shafts, bearings) is linear; the nonlinear forces (meshes, the eccentric
inertia, a held drive angle) act on a few DOF. The full displacement vector is written

    q = T q_r + c + sum_k (cos phi_k G1_k + sin phi_k G2_k),
    T = [[I, 0], [Psi, Phi_i]]   (boundary rows first in the notation)

with the boundary DOF kept as physical coordinates (identity columns), the static
constraint modes Psi = -K_ii^-1 K_ib and the fixed-interface modes Phi_i (M-normalised,
frequency up to the cutoff); the interior static responses to the constant loads (c) and to
the bow of each bowed node turned by its actual angle (G1, G2) are added outside T, so that
they cost no coordinate and no frequency. K is the shaft stiffness plus the bearings' (the
linear force elements); M is the healthy M0. The nodes of rolling-element bearings
(docs/model.md §13) are boundary nodes whatever the boundary choice.

The compiled right-hand side (:mod:`gearrotor.dynamics.reduced_kernel`) evaluates the
projection f_r = T^T f of the full forces without forming the full state: the linear part as
constant reduced arrays (:func:`reduced_kernel_data`), the rest on the rows where it acts;
the reduced mass matrix is T^T M0 T plus the eccentric couplings of each eccentric node
through the rows of T at its x, y, theta. The reduced model at rest (its static equilibrium,
start state, linearisation and fastest rate) is in :mod:`gearrotor.dynamics.reduced_linear`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp

from .._memo import Memo
from ..errors import ConfigError
from ..mesh.layout import MI_PA, MI_PB, MI_ZA, MI_ZB
from .layout import NF_ALPHA, NF_E, NF_M, NF_OMEGA, PI_HELD

from ..options import BOUNDARIES, HARMONICS, Reduction  # noqa: F401  (the options, re-exported)

_BASES = Memo(8)


@dataclass(frozen=True)
class ReducedBasis:
    """The expansion q = T q_r + c + sum_k (cos phi_k G1_k + sin phi_k G2_k) (SI; docs/reduction.md).

    Attributes
    ----------
    T : (n_full, n_r) float array
        The basis; its first ``n_b`` columns are the boundary DOF (identity on their rows),
        with their static constraint modes; then the fixed-interface modes (M-normalised).
    boundary : (n_b,) int array
        The full indices of the boundary DOF, ascending (reduced index = position).
    c : (n_full,) float array
        The interior static response to the constant loads (gravity, the constant torques
        at interior torque nodes) with the boundary held (m, rad).
    gnode : (n_g,) int array
        The bowed nodes; ``G1``, ``G2`` (n_g, n_full): the interior static response to the
        bow of each, turned to 0 and 90 deg (m, rad): with the boundary DOF, the quasi-static
        response to the bow turning with each node's actual angle is exact.
    n_modes : int
        Fixed-interface modes kept.
    cutoff : float
        The cutoff used (Hz).
    mode_frequencies : array
        Frequencies of the fixed-interface modes kept (Hz).
    kind : str
        The boundary choice (``Reduction.boundary``).
    """

    T: np.ndarray
    boundary: np.ndarray
    c: np.ndarray
    gnode: np.ndarray
    G1: np.ndarray
    G2: np.ndarray
    n_modes: int
    cutoff: float
    mode_frequencies: np.ndarray
    kind: str

    @property
    def n_r(self) -> int:
        """Number of reduced coordinates."""
        return int(self.T.shape[1])

    @property
    def n_b(self) -> int:
        """Number of boundary DOF."""
        return int(self.boundary.size)

    def reduced_index(self, full: int) -> int:
        """The reduced index of a boundary DOF (full index ``full``), or -1."""
        k = int(np.searchsorted(self.boundary, full))
        return k if k < self.boundary.size and self.boundary[k] == full else -1

    def project(self, q: np.ndarray, M: np.ndarray) -> np.ndarray:
        """The M-orthogonal projection of full displacements ``q`` less the shift ``c`` onto T: q_r."""
        T = self.T
        return np.linalg.solve(T.T @ M @ T, T.T @ (M @ (q - self.c)))

    def expand(self, q_r: np.ndarray, angles: np.ndarray | None = None) -> np.ndarray:
        """Full displacements of q_r, with the bow responses of the bowed nodes turned by
        ``angles`` (rad, per node of ``gnode``; default: without them, as in the healthy system)."""
        q = self.T @ q_r + self.c
        if self.gnode.size and angles is not None:
            a = np.asarray(angles, dtype=float)
            q = q + np.cos(a) @ self.G1 + np.sin(a) @ self.G2
        return q


def reduced_mesh_rows(mesh_i: np.ndarray, basis: ReducedBasis) -> np.ndarray:
    """A copy of the mesh int rows with the helical DOF (``MI_ZA``, ``MI_PA``, ``MI_ZB``,
    ``MI_PB``: full indices) as the reduced indices of those boundary DOF, for a kernel that
    applies the mesh forces in reduced coordinates (``mesh.kinematics.apply_mesh_force``);
    psi_y stays next to psi_x (the boundary is sorted). Spur meshes keep -1."""
    out = np.array(mesh_i, dtype=np.int64, copy=True)
    for k in range(out.shape[0]):
        for c in (MI_ZA, MI_PA, MI_ZB, MI_PB):
            if out[k, c] >= 0:
                r = basis.reduced_index(int(out[k, c]))
                if r < 0 or (c in (MI_PA, MI_PB) and basis.reduced_index(int(out[k, c]) + 1) != r + 1):
                    raise ValueError(f"DOF {out[k, c]} of mesh {k} is not a boundary DOF of the reduced basis")
                out[k, c] = r
    return out


def structure_stiffness(asm) -> np.ndarray:
    """Dense K of the shafts plus the bearings' stiffness (N/m, N m/rad)."""
    return (asm.K + _linear_supports(asm)[0]).toarray()


def boundary_dofs(asm, kind: str) -> np.ndarray:
    """The full indices of the boundary DOF of ``kind`` (``Reduction.boundary``), ascending."""
    nodes = set(int(n) for n in asm.mesh_i[:, :2].ravel())
    # rolling-element bearings are nonlinear force elements: their nodes are boundary nodes of
    # either kind, so that their (zero) linear stiffness never enters the interior modes
    nodes |= set(int(n) for n in asm.rb_i[:, 0])
    dofs = set()
    held = int(asm.par_i[PI_HELD])
    if held >= 0:
        dofs.add(int(asm.dof[held, 2]))
    if kind == "forces":
        nodes |= set(int(n) for n in asm.brg_i) | set(int(n) for n in asm.trq_i)
    for n in nodes:
        dofs |= set(int(d) for d in asm.dof[n])
    for k in range(asm.mesh_i.shape[0]):  # a helical mesh acts on z and the tilts of its gears too
        for c in (MI_ZA, MI_PA, MI_ZB, MI_PB):
            d = int(asm.mesh_i[k, c])
            if d >= 0:
                dofs |= {d, d + 1} if c in (MI_PA, MI_PB) else {d}
    return np.array(sorted(dofs), dtype=np.int64)


def bow_pairs(asm) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The bowed nodes and, per node, its bow at angle 0 and turned by 90 deg as full-size
    vectors (n_g, n_dof) (displacements, and slopes on beam shafts; m, rad)."""
    bow0 = asm.bow0
    nodes = np.nonzero(np.any(bow0 != 0.0, axis=1))[0].astype(np.int64)
    U, V = np.zeros((nodes.size, asm.n_dof)), np.zeros((nodes.size, asm.n_dof))
    for k, i in enumerate(nodes):
        for p, (ix, iy) in enumerate(((asm.dof[i, 0], asm.dof[i, 1]), (asm.tilt[i, 0], asm.tilt[i, 1]))):
            if ix < 0:
                continue
            bx, by = bow0[i, 2 * p], bow0[i, 2 * p + 1]
            U[k, ix], U[k, iy] = bx, by
            V[k, ix], V[k, iy] = -by, bx
    return nodes, U, V


def _fixed_interface(asm, kind: str):
    """The bow-independent part: boundary, K, M, the constraint modes and all fixed-interface modes."""
    K = structure_stiffness(asm)
    M = asm.M0.toarray()
    B = boundary_dofs(asm, kind)
    interior = np.setdiff1d(np.arange(asm.n_dof), B)
    Kii = K[np.ix_(interior, interior)]
    try:
        lu = scipy.linalg.lu_factor(Kii)
        Psi = -scipy.linalg.lu_solve(lu, K[np.ix_(interior, B)])
    except (np.linalg.LinAlgError, ValueError) as exc:  # pragma: no cover - guarded by the boundary choice
        raise ConfigError("reduction.boundary", "the interior stiffness is singular: a shaft has no boundary DOF "
                                                "in its rotation; use boundary = 'forces'") from exc  # fmt: skip
    if not np.all(np.isfinite(Psi)) or np.linalg.cond(Kii) > 1e15:
        raise ConfigError("reduction.boundary", "the interior stiffness is singular: a shaft has no boundary DOF "
                                                "in its rotation; use boundary = 'forces'")  # fmt: skip
    from .._blas import one_blas_thread

    with one_blas_thread():  # small dense problem: see gearrotor._blas
        lam, Phi = scipy.linalg.eigh(Kii, M[np.ix_(interior, interior)])
    return K, M, B, interior, lu, Psi, np.sqrt(np.clip(lam, 0.0, None)) / (2 * np.pi), Phi


def reduce(asm, reduction: Reduction, system=None) -> ReducedBasis:
    """The Craig-Bampton basis of ``asm`` and its static shifts (docs/reduction.md).

    Parameters
    ----------
    asm : Assembly
        The full model (its loads and bow give the shifts).
    reduction : Reduction
        Cutoff and boundary.
    system : System, optional
        For the default cutoff (the mesh frequencies); needed when ``reduction.cutoff`` is None.
    """
    cutoff = reduction.cutoff_for(system) if reduction.cutoff is None else float(reduction.cutoff)
    key = (asm.n_dof, reduction.boundary, asm.K.data.tobytes(), asm.K.indices.tobytes(), asm.M0.data.tobytes(),
           asm.brg_f.tobytes(), asm.brg_i.tobytes(), asm.mesh_i.tobytes(), asm.trq_i.tobytes(), asm.rb_i.tobytes(),
           int(asm.par_i[PI_HELD]))  # fmt: skip
    K, M, B, interior, lu, Psi, freq, Phi = _BASES.get(key, lambda: _fixed_interface(asm, reduction.boundary))
    keep = freq <= cutoff
    Phi_k = Phi[:, keep]
    nd, nb = asm.n_dof, B.size
    T = np.zeros((nd, nb + Phi_k.shape[1]))
    T[B, np.arange(nb)] = 1.0
    T[np.ix_(interior, np.arange(nb))] = Psi
    T[np.ix_(interior, np.arange(nb, T.shape[1]))] = Phi_k
    # the constant loads on the interior: gravity and the constant part of the torques
    F = asm.grav.copy()
    for k in range(asm.trq_i.shape[0]):
        F[asm.dof[int(asm.trq_i[k]), 2]] += asm.trq_f[k, 0]
    c = np.zeros(nd)
    c[interior] = scipy.linalg.lu_solve(lu, F[interior])
    gnode, U, V = bow_pairs(asm)
    Kshaft = asm.K
    G1, G2 = np.zeros((gnode.size, nd)), np.zeros((gnode.size, nd))
    theta = asm.dof[:, 2]
    for k in range(gnode.size):
        for G, b in ((G1, U[k]), (G2, V[k])):
            G[k, interior] = scipy.linalg.lu_solve(lu, (Kshaft @ b)[interior])
            G[k, theta] = 0.0  # the shafts' bending and torsion are uncoupled: only round-off there
    c_ = np.ascontiguousarray
    return ReducedBasis(T=c_(T), boundary=B, c=c, gnode=gnode, G1=c_(G1), G2=c_(G2), n_modes=int(Phi_k.shape[1]),
                        cutoff=cutoff, mode_frequencies=freq[keep], kind=reduction.boundary)  # fmt: skip


#: Steps per period of the fastest mode of the reduced model and per mesh period at least
#: (docs/reduction.md, "Time step").
STEPS_PER_FASTEST_PERIOD = 3.0
STEPS_PER_MESH_PERIOD = 80.0


def reduced_time_step(f_max: float, mesh_frequency: float, sample_dt: float) -> float:
    """The RK4 step (s) of a reduced model:
    dt = min(1 / (STEPS_PER_FASTEST_PERIOD f_max), 1 / (STEPS_PER_MESH_PERIOD f_m)) with
    ``f_max`` (Hz) the fastest rate of its linearised system over 2 pi (docs/reduction.md),
    on the grid of the output interval as the full model's step
    (:func:`gearrotor.solvers.base.on_sample_grid`: a step longer than the interval spans
    whole intervals, sampled by the dense output)."""
    from ..solvers.base import on_sample_grid

    target = 1.0 / (STEPS_PER_FASTEST_PERIOD * f_max) if f_max > 0 else math.inf
    if mesh_frequency > 0:
        target = min(target, 1.0 / (STEPS_PER_MESH_PERIOD * mesh_frequency))
    return on_sample_grid(target, sample_dt)


# ---------------------------------------------------------------------- the reduced model
def reduced_params(asm, basis: ReducedBasis):
    """The kernel data of the reduced model (:class:`~gearrotor.dynamics.kernel.KernelData`):
    ``asm.params()`` with the basis, the shifts, (T^T M0 T)^-1 with the held DOF's row and
    column zero, and the constant arrays of the reduced right-hand side
    (:func:`reduced_kernel_data`; docs/reduction.md)."""
    P = asm.params()
    T = basis.T
    nd, nr = T.shape
    Mr = T.T @ (asm.M0 @ T)
    red_dof = np.full((asm.n_nodes, 3), -1, dtype=np.int64)
    for i in range(asm.n_nodes):
        r = [basis.reduced_index(int(d)) for d in asm.dof[i]]
        if min(r) >= 0:
            red_dof[i] = r
    held = int(asm.par_i[PI_HELD])
    keep = np.arange(nr)
    if held >= 0:
        keep = keep[keep != int(red_dof[held, 2])]
    Minv = np.zeros((nr, nr))
    inv = np.linalg.inv(Mr[np.ix_(keep, keep)])
    Minv[np.ix_(keep, keep)] = 0.5 * (inv + inv.T)
    ecc = np.array([i for i in range(asm.n_nodes) if asm.node_f[i, NF_E] != 0.0 and i != held], dtype=np.int64)
    grange = np.zeros((basis.gnode.size, 2), dtype=np.int64)
    for k in range(basis.gnode.size):
        nz = np.nonzero((basis.G1[k] != 0.0) | (basis.G2[k] != 0.0))[0]
        grange[k] = (nz[0], nz[-1] + 1) if nz.size else (0, 0)
    c = np.ascontiguousarray
    Z = [c((Minv @ (T.T @ (asm.M0 @ G.T))).T) if G.shape[0] else np.zeros((0, nr)) for G in (basis.G1, basis.G2)]
    held_r = int(red_dof[held, 2]) if held >= 0 else -1
    rk = reduced_kernel_data(asm, basis, Minv, ecc, held_r)
    # a helical mesh's z and tilts are boundary DOF: in the reduced state, at their reduced indices
    rows = P.rows._replace(mesh_i=np.ascontiguousarray(reduced_mesh_rows(P.rows.mesh_i, basis)))
    return P._replace(
        rows=rows, rk=rk, ecc=ecc, red_kind=np.zeros((0, 0), dtype=np.int8), red_Tt=c(T.T), red_q=np.zeros(nd), red_qd=np.zeros(nd),
        red_dof=red_dof, red_c=c(basis.c), red_gnode=c(basis.gnode), red_G1=basis.G1,
        red_G2=basis.G2, red_Z1=Z[0], red_Z2=Z[1], red_gw=np.zeros((basis.gnode.size, 4)), red_Minv=c(Minv),
        red_grange=grange,
    )  # fmt: skip


def _linear_supports(asm) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """The bearings' stiffness K_b and the damping of the bearings and of the torques' speed
    slopes C_b as sparse diagonal matrices (N/m, N s/m, N m s/rad)."""
    nd = asm.n_dof
    kb, cb = np.zeros(nd), np.zeros(nd)
    for b in range(asm.brg_i.shape[0]):
        i = int(asm.brg_i[b])
        for a in range(2):
            kb[asm.dof[i, a]] += asm.brg_f[b, a]
            cb[asm.dof[i, a]] += asm.brg_f[b, 2 + a]
    for k in range(asm.trq_i.shape[0]):
        cb[asm.dof[int(asm.trq_i[k]), 2]] += asm.trq_f[k, 1]
    return sp.diags(kb).tocsr(), sp.diags(cb).tocsr()


#: An entry of a reduced array below this fraction of the sum of the absolute values of its
#: terms is round-off of a cancellation (its exact value is zero) and is dropped
#: (docs/reduction.md, "The reduced equations").
CANCELLATION = 1e-12


def _sparse_rows(X: np.ndarray, bound: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """CSR (row pointers, columns, values) of ``X`` without the entries that are round-off of a
    cancellation: |X| <= CANCELLATION * ``bound``, ``bound`` the sums of the absolute terms."""
    keep = (X != 0.0) & (np.abs(X) > CANCELLATION * bound)
    ptr = np.zeros(X.shape[0] + 1, dtype=np.int64)
    ptr[1:] = np.cumsum(keep.sum(axis=1))
    rows, cols = np.nonzero(keep)
    return ptr, cols.astype(np.int64), np.ascontiguousarray(X[rows, cols], dtype=float)


def reduced_kernel_data(asm, basis: ReducedBasis, Minv: np.ndarray, ecc: np.ndarray, held_r: int):
    """The constant arrays of the reduced right-hand side
    (:class:`~gearrotor.dynamics.reduced_kernel.ReducedKernel`; the equations in that module).

    ``Minv`` is (T^T M0 T)^-1 with the held DOF's row and column zero, ``ecc`` the eccentric
    nodes of the mass solve, ``held_r`` the reduced index of the held theta (-1: none).
    """
    from .reduced_kernel import ReducedKernel

    c_ = np.ascontiguousarray
    T, cvec = basis.T, basis.c
    nd, nr = T.shape
    Ks, Cs = asm.K, asm.C
    Kb, Cb = _linear_supports(asm)
    Kt, Ct = Ks + Kb, Cs + Cb
    a_nom = np.zeros(nd)
    a_nom[asm.dof[:, 2]] = asm.node_f[:, NF_ALPHA]
    F = asm.grav - asm.M0 @ a_nom
    for k in range(asm.trq_i.shape[0]):
        F[asm.dof[int(asm.trq_i[k]), 2]] += asm.trq_f[k, 0]
    aT_ = np.abs(T)
    Kr, Cr = T.T @ (Kt @ T), T.T @ (Ct @ T)
    Kr_b, Cr_b = aT_.T @ (abs(Kt) @ aT_), aT_.T @ (abs(Ct) @ aT_)
    f0 = T.T @ (F - Kt @ cvec)
    gnode, U, V = bow_pairs(asm)
    ng = gnode.size
    G1, G2 = basis.G1, basis.G2
    H1, H2 = G1 - U, G2 - V
    aG1, aG2, aH1, aH2 = abs(G1), abs(G2), abs(G1) + abs(U), abs(G2) + abs(V)
    aKs, aCs, aKb, aCb = abs(Ks), abs(Cs), abs(Kb), abs(Cb)
    # x = [q_r, qd_r, (cos, sin, phi' cos, phi' sin) per bowed node]: the linear terms as
    # sparse rows over x, each entry with the sum of the absolute values of its terms
    nx = 2 * nr + 4 * ng
    L, Lb = np.zeros((nr, nx)), np.zeros((nr, nx))
    L[:, :nr], L[:, nr:2 * nr], Lb[:, :nr], Lb[:, nr:2 * nr] = Kr, Cr, Kr_b, Cr_b
    for k in range(ng):
        o = 2 * nr + 4 * k
        L[:, o] = T.T @ (Ks @ H1[k] + Kb @ G1[k])
        L[:, o + 1] = T.T @ (Ks @ H2[k] + Kb @ G2[k])
        L[:, o + 2] = T.T @ (Cs @ H2[k] + Cb @ G2[k])
        L[:, o + 3] = -(T.T @ (Cs @ H1[k] + Cb @ G1[k]))
        Lb[:, o] = aT_.T @ (aKs @ aH1[k] + aKb @ aG1[k])
        Lb[:, o + 1] = aT_.T @ (aKs @ aH2[k] + aKb @ aG2[k])
        Lb[:, o + 2] = aT_.T @ (aCs @ aH2[k] + aCb @ aG2[k])
        Lb[:, o + 3] = aT_.T @ (aCs @ aH1[k] + aCb @ aG1[k])
    # the bow torques: the shafts' force at x, y, psi_x, psi_y of each bowed node
    KsT, CsT, Ksc = Ks @ T, Cs @ T, Ks @ cvec
    KsTb, CsTb = aKs @ aT_, aCs @ aT_
    KH = [Ks @ H.T if ng else np.zeros((nd, 0)) for H in (H1, H2)]
    CH = [Cs @ H.T if ng else np.zeros((nd, 0)) for H in (H1, H2)]
    aKH = [aKs @ H.T if ng else np.zeros((nd, 0)) for H in (aH1, aH2)]
    aCH = [aCs @ H.T if ng else np.zeros((nd, 0)) for H in (aH1, aH2)]
    brow = np.zeros((ng, 4), dtype=np.int64)
    Fm, Fb, b0 = np.zeros((4 * ng, nx)), np.zeros((4 * ng, nx)), np.zeros((ng, 4))
    for k, i in enumerate(gnode):
        for slot, r in enumerate((asm.dof[i, 0], asm.dof[i, 1], asm.tilt[i, 0], asm.tilt[i, 1])):
            if r < 0:
                continue
            brow[k, slot], b0[k, slot], row = 1, Ksc[r], 4 * k + slot
            Fm[row, :nr], Fm[row, nr:2 * nr], Fb[row, :nr], Fb[row, nr:2 * nr] = KsT[r], CsT[r], KsTb[r], CsTb[r]
            o = slice(2 * nr, nx)
            Fm[row, o] = np.column_stack((KH[0][r], KH[1][r], CH[1][r], -CH[0][r])).ravel()
            Fb[row, o] = np.column_stack((aKH[0][r], aKH[1][r], aCH[1][r], aCH[0][r])).ravel()
    # gyroscopic rows (beam shafts)
    G = asm.G.tocsr()
    grows = np.unique(G.nonzero()[0]) if G.nnz else np.zeros(0, dtype=np.int64)
    row_node = asm.packed["row_node"]
    egrav = np.array([i for i in range(asm.n_nodes) if asm.node_f[i, NF_E] != 0.0], dtype=np.int64)
    anode = np.array(sorted(set(gnode.tolist()) | set(ecc.tolist()) | set(egrav.tolist())), dtype=np.int64)
    where = {int(n): a for a, n in enumerate(anode)}
    theta = asm.dof[anode, 2]
    aT, ac = T[theta], cvec[theta]
    # the gyroscopic moments: each node's speed as a combination of a few components (zeta)
    gnodes = np.unique(row_node[grows])
    pairs = sorted({(float(asm.node_f[i, NF_OMEGA]), float(asm.node_f[i, NF_ALPHA])) for i in gnodes})
    Tg = T[asm.dof[gnodes, 2]] if gnodes.size else np.zeros((0, nr))
    if gnodes.size:
        _, svg, vtg = np.linalg.svd(Tg, full_matrices=False)
        gV = vtg[: int(np.sum(svg > 1e-12 * max(svg[0], 1e-300)))]
    else:
        gV = np.zeros((0, nr))
    sigma = np.zeros((asm.n_nodes, len(pairs) + gV.shape[0]))  # node speed = sigma zeta
    for i in gnodes:
        sigma[i, pairs.index((float(asm.node_f[i, NF_OMEGA]), float(asm.node_f[i, NF_ALPHA])))] = 1.0
    sigma[gnodes, len(pairs):] = Tg @ gV.T
    n_z = sigma.shape[1] if grows.size else 0
    Gd = G.toarray()
    aG = np.abs(Gd)
    Gm, Gb = np.zeros((n_z * nr, nx)), np.zeros((n_z * nr, nx))
    for cz in range(n_z):
        d = sigma[row_node, cz]  # D_c on the rows
        DG, aDG = d[:, None] * Gd, np.abs(d)[:, None] * aG
        rows_c = slice(cz * nr, (cz + 1) * nr)
        Gm[rows_c, nr:2 * nr], Gb[rows_c, nr:2 * nr] = T.T @ (DG @ T), aT_.T @ (aDG @ aT_)
        for k in range(ng):
            o = 2 * nr + 4 * k
            Gm[rows_c, o + 2], Gb[rows_c, o + 2] = T.T @ (DG @ G2[k]), aT_.T @ (aDG @ aG2[k])
            Gm[rows_c, o + 3], Gb[rows_c, o + 3] = -(T.T @ (DG @ G1[k])), aT_.T @ (aDG @ aG1[k])
    # the eccentric couplings: V spans the rows of T at their theta (held column zero)
    zero_held = (lambda X: X) if held_r < 0 else (lambda X: np.where(np.arange(nr) == held_r, 0.0, X))
    Tx = zero_held(T[asm.dof[ecc, 0]]) if ecc.size else np.zeros((0, nr))
    Ty = zero_held(T[asm.dof[ecc, 1]]) if ecc.size else np.zeros((0, nr))
    Th = zero_held(T[asm.dof[ecc, 2]]) if ecc.size else np.zeros((0, nr))
    if ecc.size:
        _, sv, vt = np.linalg.svd(Th, full_matrices=False)
        rank = int(np.sum(sv > 1e-12 * max(sv[0], 1e-300)))
        Vr = vt[:rank].T
    else:
        Vr = np.zeros((nr, 0))
    rank = Vr.shape[1]
    s_e = Th @ Vr
    me2 = asm.node_f[ecc, NF_M] * asm.node_f[ecc, NF_E] ** 2
    B = (s_e.T * me2) @ s_e
    Lp, Li, Lv = _sparse_rows(L, Lb)
    Fp, Fi, Fv = _sparse_rows(Fm, Fb)
    Gp, Gi, Gv = _sparse_rows(Gm, Gb)
    MV = c_(Minv @ Vr)
    Us, Ys = np.zeros((nr, 2 * rank)), np.zeros((nr, 2 * rank))
    Us[:, :rank], Ys[:, :rank] = Vr, MV
    return ReducedKernel(
        f0=c_(f0), Lp=Lp, Li=Li, Lv=Lv, Fp=Fp, Fi=Fi, Fv=Fv, Gp=Gp, Gi=Gi, Gv=Gv, x=np.zeros(nx), anode=anode,
        aT=c_(aT), ac=c_(ac), ang=np.zeros((anode.size, 3)), g_a=np.array([where[int(n)] for n in gnode], dtype=np.int64),
        brow=brow, b0=b0, e_a=np.array([where[int(n)] for n in ecc], dtype=np.int64), Tx=c_(Tx), Ty=c_(Ty),
        MTx=c_(Tx @ Minv), MTy=c_(Ty @ Minv), V=c_(Vr), MV=MV, s=c_(s_e), B=c_(B), egrav=egrav,
        eg_a=np.array([where[int(n)] for n in egrav], dtype=np.int64), gw=np.array(pairs, dtype=float).reshape(-1, 2),
        gV=c_(gV), U=Us, Y=Ys, S=np.zeros((2 * rank, 2 * rank + 1)), z=np.zeros(nr), t_last=np.zeros(1),
    )  # fmt: skip


__all__ = ["Reduction", "ReducedBasis", "reduce", "reduced_mesh_rows", "reduced_params", "reduced_time_step", "boundary_dofs",
           "structure_stiffness", "HARMONICS", "BOUNDARIES"]  # fmt: skip
