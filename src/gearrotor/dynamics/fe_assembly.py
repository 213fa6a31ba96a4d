"""Assembly of a system with beam finite-element shafts (``Shaft.model = "fe"``).

The chain :class:`~gearrotor.dynamics.assembly.Assembly` is extended by global matrices:
every shaft (chain or FE) becomes rows of a constant stiffness K, damping C and gyroscopic G
(per unit speed) over the DOF vector, and the healthy mass matrix M0 is factorised once
(its dense inverse is kept). The kernel is :mod:`gearrotor.dynamics.fe_kernel`.

DOF layout, node-major: x, y, theta of every node (their meaning and the map ``dof`` are those
of the chain model, so the meshes, bearings and loads are unchanged), then on the nodes of FE
shafts the slopes psi_x, psi_y (``tilt``; -1 on chain nodes). One beam element per segment
(:func:`gearrotor.fe.shaft.assemble_shaft`), so the FE nodes are the shaft's nodes.

Modelling choices (documented approximations):

- Lateral mass: the consistent mass of the beam elements (translation and, for Timoshenko,
  rotary inertia) plus the gears' and disks' masses, and their diametral inertia
  (``diametral_inertia``, default I_p/2, thin disks) on the slopes; gears and disks add their
  gyroscopic coupling I_p. Beam elements of ``Shaft.beam_theory`` with ``Shaft.shear_coefficient``
  (:func:`gearrotor.fe.beam.beam_model`).
- Torsion: lumped, as in the chain model (half of each segment's polar inertia to each end
  node, plus the gears, disks and drive inertias); torsional stiffness G I_p / l per segment
  (the beam element's, equal to the chain's) and the chain's segment dampers c_theta.
- Damping of bending (``Shaft.fe_damping``): ``"stiffness"``, C = beta K_beam with
  beta = 2 lambda / omega_1, omega_1 the lowest bending natural frequency (rad/s) of the shaft
  alone on its bearings with its gears and disks (the mesh left out), so that this mode has
  the damping ratio lambda = ``Shaft.damping_coefficient``. Its higher bending modes are
  overdamped (ratio lambda omega / omega_1), and their fast real eigenvalues (about
  beta omega_max^2, 1.7e6 1/s for ``paper-fe``) set RK4's step (0.2 us instead of the 4 us
  that the highest frequency would allow). ``"modal"``, C = M Phi diag(2 lambda omega_k) Phi^T M
  over the free-free bending modes of the shaft (with its gears and disks; the rigid-body
  motions undamped): every mode has the ratio lambda and the step is set by the frequencies.
  ``"none"``: no shaft damping in bending.
- Eccentricity (MODEL.md section 3, ``balanced`` puts e = rho at the nodes): the kinetic
  energy is 1/2 qd^T M0 qd + sum_i [m_i e_i phid_i ud_i . e_perp + 1/2 m_i e_i^2 phid_i^2] with
  m_i the node's lumped mass (half of each adjacent segment's mass plus its gears and disks),
  so the mass matrix is M0 plus the exact per-node couplings of MODEL.md section 7; the kernel
  solves it exactly with a Schur complement on the rotations of the eccentric nodes.
- Gravity: the consistent load -g M0 on the y DOF (forces and, on FE shafts, moments), plus
  the torques -m_i g e_i cos(phi_i + chi_i) with the lumped masses.
- Bow: the nodal displacements and slopes of :func:`gearrotor.fe.shaft.bow_dofs`, turning
  with each node's angle; on chain nodes the chain's bow (no slope).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..fe.beam import (
    EULER_BERNOULLI,
    PSIX,
    PSIY,
    RAYLEIGH,
    THETA,
    TIMOSHENKO,
    UX,
    UY,
    BeamModel,
    beam_model,
    element_stiffness,
)
from ..fe.shaft import assemble_shaft, bow_dofs
from ..model.system import System
from .assembly import NF_CPSI, NF_J, NF_M, NF_RHO, NF_SPSI, Assembly

#: Beam models by ``Shaft.beam_theory``.
BEAM_MODELS = {
    "timoshenko": TIMOSHENKO,
    "rayleigh": RAYLEIGH,
    "shear-beam": BeamModel(shear=True, rotary_inertia=False),
    "euler-bernoulli": EULER_BERNOULLI,
}


def _csr(A: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    ptr, col, val = [0], [], []
    for r in range(A.shape[0]):
        nz = np.nonzero(A[r])[0]
        col.extend(nz.tolist())
        val.extend(A[r, nz].tolist())
        ptr.append(len(col))
    return np.array(ptr, dtype=np.int64), np.array(col, dtype=np.int64), np.array(val, dtype=float)


@dataclass(frozen=True)
class FEAssembly(Assembly):
    """An :class:`Assembly` with global shaft matrices (see the module docstring).

    Attributes
    ----------
    tilt : (n, 2) int array
        Indices of psi_x, psi_y of each node, -1 on chain nodes.
    bow0 : (n, 4) float array
        Bow displacement and slope (bx, by, bpsix, bpsiy) at shaft angle 0 (m, rad).
    K, C, G, M0 : (n_dof, n_dof) arrays
        Shaft stiffness, shaft damping, gyroscopic matrix per unit speed, healthy mass.
    grav : (n_dof,) array
        Gravity load (N, N m).
    beta : dict
        The stiffness-proportional damping factor of each FE shaft (s), by name.
    seg_lat_dofs, seg_lat_k : (n_seg, 8) int and (n_seg, 8, 8) float arrays
        Per segment, the global lateral DOF and its bending stiffness on them (element
        strain energies, :func:`gearrotor.analysis.modes.element_energies`).
    """

    tilt: np.ndarray = None
    bow0: np.ndarray = None
    K: np.ndarray = None
    C: np.ndarray = None
    G: np.ndarray = None
    M0: np.ndarray = None
    grav: np.ndarray = None
    beta: dict = None
    packed: tuple = None
    seg_lat_dofs: np.ndarray = None
    seg_lat_k: np.ndarray = None

    @property
    def is_fe(self) -> bool:
        """True: the kernel is :mod:`gearrotor.dynamics.fe_kernel`."""
        return True

    @property
    def n_dof(self) -> int:
        """Number of DOF."""
        return int(self.M0.shape[0])

    def healthy(self) -> FEAssembly:
        """A copy without bow and eccentricity."""
        a = super().healthy()
        return replace(a, bow0=np.zeros_like(self.bow0))

    def params(self) -> tuple:
        """The tuple the compiled FE kernel takes: the chain's 13 entries, then the FE arrays."""
        n = self.n_dof
        scratch = np.zeros((n, 4))
        S = np.zeros((self.n_nodes, self.n_nodes + 1))
        idx = np.zeros(self.n_nodes, dtype=np.int64)
        return super().params() + (self.tilt, self.bow0) + self.packed + (self.grav, scratch, S, idx)


def _pack(K, C, G, dof, tilt) -> tuple:
    """CSR rows of K and C (one pattern), of G, the node of each DOF, and the inverse of M0 (later)."""
    nd = K.shape[0]
    kp, kc, _ = _csr(np.abs(K) + np.abs(C))
    kv = np.array([K[r, c] for r in range(nd) for c in kc[kp[r] : kp[r + 1]]], dtype=float)
    cv = np.array([C[r, c] for r in range(nd) for c in kc[kp[r] : kp[r + 1]]], dtype=float)
    gp, gc, gv = _csr(G)
    row_node = np.zeros(nd, dtype=np.int64)
    for i in range(dof.shape[0]):
        row_node[dof[i]] = i
        if tilt[i, 0] >= 0:
            row_node[tilt[i]] = i
    return kp, kc, kv, cv, gp, gc, gv, row_node


def _omega1(Kl: np.ndarray, Ml: np.ndarray) -> float:
    """Lowest positive natural frequency (rad/s) of K, M (lateral DOF only)."""
    import scipy.linalg

    lam = scipy.linalg.eigh(Kl, Ml, eigvals_only=True)
    pos = lam[lam > 1e-6 * max(float(lam.max()), 1e-300)]
    return math.sqrt(float(pos.min())) if pos.size else 0.0


def _modal_damping(Kl: np.ndarray, Ml: np.ndarray, ratio: float) -> np.ndarray:
    """C = M Phi diag(2 ratio omega_k) Phi^T M over the free-free bending modes (rigid ones undamped)."""
    import scipy.linalg

    lam, phi = scipy.linalg.eigh(Kl, Ml)
    w = np.sqrt(np.clip(lam, 0.0, None))
    w[lam <= 1e-9 * max(float(lam.max()), 1e-300)] = 0.0
    mp = Ml @ phi
    C = mp @ np.diag(2.0 * ratio * w) @ mp.T
    return 0.5 * (C + C.T)


def assemble_fe(system: System, base: Assembly) -> FEAssembly:
    """Extend the chain assembly ``base`` of ``system`` to an :class:`FEAssembly`."""
    n = system.n_nodes
    is_fe_node = np.zeros(n, dtype=bool)
    for si, s in enumerate(system.shafts):
        if s.model == "fe":
            f0 = system.shaft_first_node[si] - 1
            is_fe_node[f0 : f0 + s.n_nodes] = True
    dof = np.zeros((n, 3), dtype=np.int64)
    tilt = np.full((n, 2), -1, dtype=np.int64)
    k = 0
    for i in range(n):
        dof[i] = [k, k + 1, k + 2]
        k += 3
        if is_fe_node[i]:
            tilt[i] = [k, k + 1]
            k += 2
    nd = k
    nf = base.node_f
    K, C, G, M = (np.zeros((nd, nd)) for _ in range(4))
    for i in range(n):
        M[dof[i, 2], dof[i, 2]] = nf[i, NF_J]
        if not is_fe_node[i]:
            M[dof[i, 0], dof[i, 0]] = nf[i, NF_M]
            M[dof[i, 1], dof[i, 1]] = nf[i, NF_M]

    def add2(A, a, b, val):
        A[a, a] += val
        A[b, b] += val
        A[a, b] -= val
        A[b, a] -= val

    # chain segments (and the torsion of every shaft): the chain's springs and dampers
    seg_lat_dofs = np.zeros((base.seg_i.shape[0], 8), dtype=np.int64)
    seg_lat_k = np.zeros((base.seg_i.shape[0], 8, 8))
    for s in range(base.seg_i.shape[0]):
        a, b = base.seg_i[s]
        k_lat, k_tor, c_lat, c_tor = base.seg_f[s]
        add2(K, dof[a, 2], dof[b, 2], k_tor)
        add2(C, dof[a, 2], dof[b, 2], c_tor)
        if not is_fe_node[a]:
            for c in (0, 1):
                add2(K, dof[a, c], dof[b, c], k_lat)
                add2(C, dof[a, c], dof[b, c], c_lat)
            seg_lat_dofs[s, :4] = [dof[a, 0], dof[a, 1], dof[b, 0], dof[b, 1]]
            for c in (0, 1):
                seg_lat_k[s, c, c] = seg_lat_k[s, c + 2, c + 2] = k_lat
                seg_lat_k[s, c, c + 2] = seg_lat_k[s, c + 2, c] = -k_lat
    # FE shafts: bending (and gyroscopics) from the beam elements
    attached = {}
    for g in system.gears:
        attached.setdefault(g.node - 1, []).append((g.mass, g.polar_inertia, g.transverse_inertia))
    for dk in system.disks:
        attached.setdefault(dk.node - 1, []).append((dk.mass, dk.polar_inertia, dk.transverse_inertia))
    beta = {}
    bow0 = np.zeros((n, 4))
    bow0[:, 0] = nf[:, NF_RHO] * nf[:, NF_CPSI]
    bow0[:, 1] = nf[:, NF_RHO] * nf[:, NF_SPSI]
    for si, s in enumerate(system.shafts):
        if s.model != "fe":
            continue
        f0 = system.shaft_first_node[si] - 1
        fe = assemble_shaft(s, beam_model(s))
        lat = np.array([r for r in range(fe.n_dof) if r % 5 != THETA])
        # global index of each FE DOF
        gidx = np.zeros(fe.n_dof, dtype=np.int64)
        for j in range(s.n_nodes):
            i = f0 + j
            gidx[fe.dof[j, UX]] = dof[i, 0]
            gidx[fe.dof[j, UY]] = dof[i, 1]
            gidx[fe.dof[j, THETA]] = dof[i, 2]
            gidx[fe.dof[j, PSIX]] = tilt[i, 0]
            gidx[fe.dof[j, PSIY]] = tilt[i, 1]
        Kb = np.zeros_like(fe.K)
        Kb[np.ix_(lat, lat)] = fe.K[np.ix_(lat, lat)]
        for j in range(s.n_nodes - 1):  # segment rows of this shaft follow its nodes (chain assembly order)
            row = int(np.nonzero(base.seg_i[:, 0] == f0 + j)[0][0])
            loc = np.concatenate([fe.dof[j, [UX, PSIX, UY, PSIY]], fe.dof[j + 1, [UX, PSIX, UY, PSIY]]])
            ke = element_stiffness(s.segment_lengths[j], s.outer_diameters[j], s.inner_diameters[j], s.material,
                                   beam_model(s))  # fmt: skip
            el = np.array([0, 1, 2, 3, 5, 6, 7, 8])  # the element's lateral DOF (torsion 4, 9 left out)
            seg_lat_dofs[row] = gidx[loc]
            seg_lat_k[row] = ke[np.ix_(el, el)]
        Ms = np.zeros_like(fe.M)
        Ms[np.ix_(lat, lat)] = fe.M[np.ix_(lat, lat)]
        Gs = fe.G.copy()
        for j in range(s.n_nodes):
            for mass, ip, i_d in attached.get(f0 + j, []):
                ux, px, uy, py, _ = fe.dof[j]
                Ms[ux, ux] += mass
                Ms[uy, uy] += mass
                Ms[px, px] += i_d
                Ms[py, py] += i_d
                Gs[px, py] += ip
                Gs[py, px] -= ip
        Kbrg = Kb.copy()
        for brg in system.bearings:
            j = brg.node - 1 - f0
            if 0 <= j < s.n_nodes:
                Kbrg[fe.dof[j, UX], fe.dof[j, UX]] += brg.kx
                Kbrg[fe.dof[j, UY], fe.dof[j, UY]] += brg.ky
        b = 0.0
        Cb = np.zeros_like(Kb)
        if s.fe_damping == "stiffness" and s.damping_coefficient > 0:
            w1 = _omega1(Kbrg[np.ix_(lat, lat)], Ms[np.ix_(lat, lat)])
            b = 2.0 * s.damping_coefficient / w1 if w1 > 0 else 0.0
            Cb = b * Kb
        elif s.fe_damping == "modal" and s.damping_coefficient > 0:
            Cb[np.ix_(lat, lat)] = _modal_damping(Kb[np.ix_(lat, lat)], Ms[np.ix_(lat, lat)], s.damping_coefficient)
        beta[s.name] = b
        ix = np.ix_(gidx, gidx)
        K[ix] += Kb
        C[ix] += Cb
        M[ix] += Ms
        G[ix] += Gs
        bow0[f0 : f0 + s.n_nodes] = 0.0
        for bw in system.bows:
            if bw.shaft == s.name:
                v = bow_dofs(system, bw, fe).reshape(-1, 5)
                bow0[f0 : f0 + s.n_nodes, 0] += v[:, UX]
                bow0[f0 : f0 + s.n_nodes, 1] += v[:, UY]
                bow0[f0 : f0 + s.n_nodes, 2] += v[:, PSIX]
                bow0[f0 : f0 + s.n_nodes, 3] += v[:, PSIY]
    ey = np.zeros(nd)
    ey[dof[:, 1]] = 1.0
    grav = -system.gravity * (M @ ey)
    for i in range(n):
        grav[dof[i, 2]] = 0.0
    packed = _pack(K, C, G, dof, tilt) + (np.linalg.inv(M),)
    return FEAssembly(
        base.node_f, dof, base.seg_f, base.seg_i, base.brg_f, base.brg_i, base.mesh_f, base.mesh_i, base.trq_f,
        base.trq_i, base.par_f, base.par_i, tilt=tilt, bow0=bow0, K=K, C=C, G=G, M0=M, grav=grav, beta=beta,
        packed=packed, seg_lat_dofs=seg_lat_dofs, seg_lat_k=seg_lat_k,
    )  # fmt: skip


__all__ = ["BEAM_MODELS", "FEAssembly", "assemble_fe"]
