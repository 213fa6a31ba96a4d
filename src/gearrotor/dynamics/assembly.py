"""Assembly of a :class:`~gearrotor.model.system.System` into one linear structure and the
force elements, for every shaft model.

The structure is constant: a DOF map per node (x, y, theta, and the tilts psi_x, psi_y on the
nodes of beam shafts), sparse mass M0, stiffness K, damping C and gyroscopic G (per unit spin
speed) matrices built by one block builder per shaft model (:mod:`gearrotor.dynamics.shafts`),
the gravity load, the bow as a rotating displacement-and-slope shape and the eccentric nodes.
The force elements (bearings, torques, meshes) are rows of parameters read by the kernel
whatever the shaft model. The DOF layout is node-major: x, y, theta of a node, then its tilts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.sparse as sp

from .._memo import Memo
from ..errors import ConfigError
from ..fe.shaft import bow_dofs
from ..mesh.kinematics import CONTACT_AUTO, MF_HEL, MODE_AUTO
from ..model.bow import node_offsets
from ..model.system import System
from .forces import ForceRows, axial_bearings, force_rows, helical_dofs
from .kernel import KernelData
from .reduced_kernel import empty_reduced_kernel
from .layout import (
    MASS_GENERAL, MASS_NODAL, N_NF, NF_ALPHA, NF_CCHI, NF_CHI, NF_CPSI, NF_E, NF_J, NF_M, NF_OMEGA, NF_PSI, NF_RHO,
    NF_SCHI, NF_SPSI, PF_G, PI_HELD, PI_MASS, PI_STATIC,
)  # fmt: skip
from .shafts import Attachment, ShaftBlock, axial_block, beam_block, chain_block

#: Mass solvers by name (``assemble(..., mass_solver=)``).
MASS_SOLVERS = {"nodal": MASS_NODAL, "general": MASS_GENERAL}
#: The constant linear parts of recently assembled systems, by what they depend on (shafts,
#: gears, disks, bearings, drive inertias and law, gravity): the cases of a study that change
#: only bow, eccentricity, phase, speed, torque or a mesh reuse them.
_STRUCTURES = Memo(8)


@dataclass(frozen=True)
class Assembly:
    """The system as arrays (SI). See the module docstring for the layout.

    Attributes
    ----------
    node_f : (n, 12) float array
        Per node (columns ``NF_*`` of :mod:`.kernel`): lumped m, J, eccentricity e, chi, bow
        rho, psi, nominal speed omega, cos psi, sin psi, cos chi, sin chi, nominal angular
        acceleration alpha (rad/s^2).
    dof, tilt : (n, 3), (n, 2) int arrays
        Indices of x, y, theta and of psi_x, psi_y (-1: not a DOF) of each node.
    axial : (n,) int array
        Index of the axial DOF z of each node (-1: not a DOF; only the nodes of shafts that
        carry a helical gear have one, docs/model.md "Helical gears").
    seg_axial : (n_seg,) float array
        Axial bar stiffness E A / l of each segment (N/m; 0 on shafts without axial DOF).
    brg_axial : (n_brg, 2) float array
        kz (N/m), cz (N s/m) of each bearing on an axial DOF (0 elsewhere); part of K and C.
    bow0 : (n, 4) float array
        Bow displacement and slope (bx, by, bpsix, bpsiy) at shaft angle 0 (m, rad).
    K, C, G, M0 : scipy.sparse CSR matrices (n_dof, n_dof)
        Shaft stiffness, shaft damping, gyroscopic matrix per unit speed, healthy mass.
    grav : (n_dof,) array
        Gravity load (N, N m).
    seg_f, seg_i : arrays
        Per segment: k_lateral, k_theta, c_lateral, c_theta (lateral ones 0 on beam shafts);
        end nodes (0-based).
    seg_lat_dofs, seg_lat_k : (n_seg, 8) int, (n_seg, 8, 8) float arrays
        Per segment, the lateral DOF and its bending stiffness on them (element energies).
    rows : ForceRows
        The force elements (bearings, meshes, torques) and the global parameters; each of
        its arrays is also an attribute (``brg_f``, ``mesh_i``, ``par_i``, ...).
    beta : dict
        The stiffness-proportional damping factor (s) of each shaft, by name (0: none).
    node_shaft, shaft_names : (n,) int array, tuple of str
        The shaft (index) of each node, and the shafts' names (for messages).
    """

    node_f: np.ndarray
    dof: np.ndarray
    tilt: np.ndarray
    axial: np.ndarray
    seg_axial: np.ndarray
    brg_axial: np.ndarray
    bow0: np.ndarray
    seg_f: np.ndarray
    seg_i: np.ndarray
    rows: ForceRows
    K: sp.csr_matrix
    C: sp.csr_matrix
    G: sp.csr_matrix
    M0: sp.csr_matrix
    grav: np.ndarray
    seg_lat_dofs: np.ndarray
    seg_lat_k: np.ndarray
    beta: dict
    node_shaft: np.ndarray
    shaft_names: tuple
    packed: dict = field(repr=False)

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return self.node_f.shape[0]

    @property
    def n_dof(self) -> int:
        """Number of DOF."""
        return int(self.M0.shape[0])

    @property
    def has_tilts(self) -> bool:
        """Whether any node carries the tilts psi_x, psi_y (beam shafts)."""
        return bool(np.any(self.tilt >= 0))

    @property
    def has_axial(self) -> bool:
        """Whether any node carries the axial DOF z (shafts with a helical gear)."""
        return bool(np.any(self.axial >= 0))

    @property
    def held_dof(self) -> int:
        """Index of the DOF held at zero (``speed`` drive law), or -1."""
        node = int(self.par_i[PI_HELD])
        return -1 if node < 0 else int(self.dof[node, 2])

    def with_rows(self, **rows) -> "Assembly":
        """A copy with some arrays of :attr:`rows` replaced (e.g. ``mesh_f=``)."""
        return replace(self, rows=self.rows._replace(**rows))

    def healthy(self) -> "Assembly":
        """A copy without bow and eccentricity (docs/model.md §8)."""
        nf = self.node_f.copy()
        nf[:, NF_E] = 0.0
        nf[:, NF_RHO] = 0.0
        return replace(self, node_f=nf, bow0=np.zeros_like(self.bow0))

    def static(self, flag: bool = True) -> "Assembly":
        """A copy with the static flag set: mean mesh stiffness and drive contact imposed."""
        pi = self.par_i.copy()
        pi[PI_STATIC] = 1 if flag else 0
        return self.with_rows(par_i=pi)

    def params(self) -> KernelData:
        """The named arrays the compiled kernel takes (:class:`~gearrotor.dynamics.kernel.KernelData`).

        Fresh mutable parts every call: the per-mesh stiffness modes (which an integrator
        that locates the stiffness switches sets while it steps up to one) and the scratch.
        """
        pk = self.packed
        nd = self.n_dof
        nf = self.node_f
        held = int(self.par_i[PI_HELD])
        bowed = np.nonzero(np.any(self.bow0 != 0.0, axis=1))[0].astype(np.int64)
        if self.par_i[PI_MASS] == MASS_GENERAL:
            ecc = np.array([i for i in range(self.n_nodes) if nf[i, NF_E] != 0.0 and i != held], dtype=np.int64)
        else:
            ecc = np.zeros(0, dtype=np.int64)
        cols = self.dof[ecc].reshape(-1)  # x, y, theta of each eccentric node
        a_nom = np.zeros(nd)
        a_nom[self.dof[:, 2]] = nf[:, NF_ALPHA]
        minv = pk["minv"]
        c = np.ascontiguousarray
        return KernelData(
            node_f=c(nf), dof=c(self.dof), tilt=c(self.tilt), bow0=c(self.bow0), bowed=bowed,
            spr_i=pk["spr_i"], spr_f=pk["spr_f"], kp=pk["kp"], kc=pk["kc"], kv=pk["kv"], cv=pk["cv"],
            gp=pk["gp"], gc=pk["gc"], gv=pk["gv"],
            row_node=pk["row_node"], grav=c(self.grav), acc_nom=np.ascontiguousarray(self.M0 @ a_nom),
            mp=pk["mp"], mc=pk["mc"], mv=pk["mv"], ecc=ecc,
            mee=c(minv[cols][:, cols].toarray()) if cols.size else np.zeros((0, 0)),
            rows=ForceRows(*(c(a) for a in self.rows)),
            mesh_mode=np.full(self.mesh_i.shape[0], MODE_AUTO, dtype=np.int64),
            contact_mode=np.full(self.mesh_i.shape[0], CONTACT_AUTO, dtype=np.int64),
            sv=np.zeros((nd, 4)), cap=np.zeros((2 * ecc.size, 2 * ecc.size + 1)),
            mass_kind=np.zeros((0,) * (1 if self.par_i[PI_MASS] == MASS_NODAL else 2), dtype=np.int8),
            red_kind=np.zeros(0, dtype=np.int8), red_Tt=np.zeros((0, 0)), red_q=np.zeros(0),
            red_qd=np.zeros(0), red_dof=np.zeros((0, 3), dtype=np.int64), red_c=np.zeros(0),
            red_gnode=np.zeros(0, dtype=np.int64), red_G1=np.zeros((0, 0)), red_G2=np.zeros((0, 0)),
            red_Z1=np.zeros((0, 0)), red_Z2=np.zeros((0, 0)), red_gw=np.zeros((0, 4)),
            red_Minv=np.zeros((0, 0)), red_grange=np.zeros((0, 2), dtype=np.int64),
            rb_out=np.zeros((self.rows.rb_i.shape[0], 2)), rk=empty_reduced_kernel(),
        )  # fmt: skip


for _name in ForceRows._fields:
    setattr(Assembly, _name, property(lambda self, _n=_name: getattr(self.rows, _n), doc=f"``rows.{_name}``"))


def _node_rows(system: System) -> tuple[np.ndarray, dict[int, list[Attachment]], np.ndarray]:
    """Lumped node masses and inertias, speeds, offsets; the rigid bodies on each node; the
    drive inertias per node."""
    n = system.n_nodes
    node_f = np.zeros((n, N_NF))
    attached: dict[int, list[Attachment]] = {}
    drive_j = np.zeros(n)
    for si, shaft in enumerate(system.shafts):
        first = system.shaft_first_node[si] - 1
        node_f[first : first + shaft.n_nodes, NF_OMEGA] = system.shaft_speeds[si]
        node_f[first : first + shaft.n_nodes, NF_ALPHA] = system.shaft_accelerations[si]
        rho = shaft.material.density
        for j, (l, d, di) in enumerate(zip(shaft.segment_lengths, shaft.outer_diameters, shaft.inner_diameters)):
            mass = rho * math.pi * (d * d - di * di) / 4.0 * l
            jp = mass * (d * d + di * di) / 8.0
            for node in (first + j, first + j + 1):
                node_f[node, NF_M] += mass / 2
                node_f[node, NF_J] += jp / 2
    for body in (*system.gears, *system.disks):
        rigid = Attachment(body.mass, body.polar_inertia, body.transverse_inertia)
        attached.setdefault(body.node - 1, []).append(rigid)
        node_f[body.node - 1, NF_M] += body.mass
        node_f[body.node - 1, NF_J] += body.polar_inertia
    d = system.drive
    drive_j[d.input_node - 1] += d.input_inertia
    if d.output_node is not None:
        drive_j[d.output_node - 1] += d.output_inertia
    for ld in system.loads:
        drive_j[ld.node - 1] += ld.inertia
    node_f[:, NF_J] += drive_j
    for i in range(n):
        if not (node_f[i, NF_M] > 0 and node_f[i, NF_J] > 0):
            raise ConfigError(f"node {i + 1}",
                              "has no mass or no polar inertia: give the shaft a density or add a disk")  # fmt: skip
    rho, psi, e, chi = node_offsets(system)
    node_f[:, NF_RHO], node_f[:, NF_PSI], node_f[:, NF_E], node_f[:, NF_CHI] = rho, psi, e, chi
    node_f[:, NF_CPSI], node_f[:, NF_SPSI] = np.cos(psi), np.sin(psi)
    node_f[:, NF_CCHI], node_f[:, NF_SCHI] = np.cos(chi), np.sin(chi)
    return node_f, attached, drive_j


def _helical_shafts(system: System) -> set[int]:
    """The shafts (indices) that carry a helical gear: their nodes get the axial DOF z."""
    return {system.shaft_of_node(g.node) for g in system.gears if g.is_helical}


def _layout(system: System) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Node-major DOF map: x, y, theta of every node, then psi_x, psi_y on beam-shaft nodes,
    then z on the nodes of shafts with a helical gear."""
    n = system.n_nodes
    dof = np.zeros((n, 3), dtype=np.int64)
    tilt = np.full((n, 2), -1, dtype=np.int64)
    axial = np.full(n, -1, dtype=np.int64)
    helical = _helical_shafts(system)
    k = 0
    for si, shaft in enumerate(system.shafts):
        first = system.shaft_first_node[si] - 1
        for i in range(first, first + shaft.n_nodes):
            dof[i] = [k, k + 1, k + 2]
            k += 3
            if shaft.model == "fe":
                tilt[i] = [k, k + 1]
                k += 2
            if si in helical:
                axial[i] = k
                k += 1
    return dof, tilt, axial


def _seg_axial(system: System, axial: np.ndarray) -> np.ndarray:
    """E A / l of every segment on an axial DOF (N/m), 0 elsewhere (element energies)."""
    out = []
    for si, shaft in enumerate(system.shafts):
        on = axial[system.shaft_first_node[si] - 1] >= 0
        for l, d, di in zip(shaft.segment_lengths, shaft.outer_diameters, shaft.inner_diameters):
            out.append(shaft.material.youngs_modulus * math.pi * (d * d - di * di) / 4.0 / l if on else 0.0)
    return np.array(out, dtype=float)


def _axial_blocks(system: System, node_f, attached, axial) -> list[ShaftBlock]:
    """The axial bars of the shafts with a helical gear (:func:`~.shafts.axial_block`)."""
    blocks = []
    for si in sorted(_helical_shafts(system)):
        shaft = system.shafts[si]
        f0 = system.shaft_first_node[si] - 1
        local = {i - f0: a for i, a in attached.items() if f0 <= i < f0 + shaft.n_nodes}
        brg: dict[int, tuple[float, float]] = {}
        for b in system.bearings:
            j = b.node - 1 - f0
            if 0 <= j < shaft.n_nodes:
                kz, cz = brg.get(j, (0.0, 0.0))
                brg[j] = (kz + b.axial_stiffness, cz + b.axial_damping)
        blocks.append(axial_block(shaft, axial[f0 : f0 + shaft.n_nodes], node_f[f0 : f0 + shaft.n_nodes, NF_M],
                                  local, brg, lumped=shaft.model == "chain"))  # fmt: skip
    return blocks


def _blocks(system: System, node_f, attached, drive_j, dof, tilt) -> list[ShaftBlock]:
    blocks = []
    for si, shaft in enumerate(system.shafts):
        f0 = system.shaft_first_node[si] - 1
        sl = slice(f0, f0 + shaft.n_nodes)
        m, J = node_f[sl, NF_M], node_f[sl, NF_J]
        if shaft.model == "fe":
            local = {i - f0: a for i, a in attached.items() if f0 <= i < f0 + shaft.n_nodes}
            brg = {}
            for b in system.bearings:
                j = b.node - 1 - f0
                if 0 <= j < shaft.n_nodes:
                    kx, ky = brg.get(j, (0.0, 0.0))
                    # a rolling bearing by its tangent stiffness under its reference load (omega_1 only)
                    kr = 0.0 if b.rolling is None else b.rolling.reference_stiffness()
                    brg[j] = (kx + b.kx + kr, ky + b.ky + kr)
            blocks.append(beam_block(shaft, dof[sl], tilt[sl], m, J, local, brg, drive_j[sl]))
        else:
            blocks.append(chain_block(shaft, dof[sl], m, J))
    return blocks


def _global(blocks: list[ShaftBlock], nd: int, name: str, springs: int = -1) -> sp.csr_matrix:
    """The global matrix ``name`` of the blocks, with column ``springs`` of their spring rows
    (0: k, 1: c) added as two-DOF elements where given."""
    rows, cols, vals = [np.zeros(0, dtype=np.int64)], [np.zeros(0, dtype=np.int64)], [np.zeros(0)]
    for b in blocks:
        A = getattr(b, name)
        r, c = np.nonzero(A)
        rows.append(b.idx[r])
        cols.append(b.idx[c])
        vals.append(A[r, c])
        if springs >= 0:
            a, bb = b.springs[:, 0], b.springs[:, 1]
            v = b.spring_f[:, springs]
            rows += [a, bb, a, bb]
            cols += [a, bb, bb, a]
            vals += [v, v, -v, -v]
    m = sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(nd, nd)).tocsr()
    m.sum_duplicates()
    m.sort_indices()
    return m


def _bow(system: System, node_f: np.ndarray) -> np.ndarray:
    """(n, 4): the bow at shaft angle 0 (displacements on every node, slopes on beam shafts)."""
    bow0 = np.zeros((system.n_nodes, 4))
    bow0[:, 0] = node_f[:, NF_RHO] * node_f[:, NF_CPSI]
    bow0[:, 1] = node_f[:, NF_RHO] * node_f[:, NF_SPSI]
    for bw in system.bows:
        si = system.shaft_index(bw.shaft)
        shaft = system.shafts[si]
        if shaft.model != "fe":
            continue
        f0 = system.shaft_first_node[si] - 1
        v = bow_dofs(system, bw).reshape(-1, 5)
        bow0[f0 : f0 + shaft.n_nodes] = v[:, [0, 2, 1, 3]]  # (ux, uy, psix, psiy) of (ux, psix, uy, psiy, theta)
    return bow0


def _csr_arrays(A: sp.csr_matrix) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return (np.ascontiguousarray(A.indptr, dtype=np.int64), np.ascontiguousarray(A.indices, dtype=np.int64),
            np.ascontiguousarray(A.data, dtype=float))  # fmt: skip


def constrained_inverse(M0: sp.csr_matrix, held: int = -1) -> sp.csr_matrix:
    """Inverse of M0 with the DOF ``held`` constrained (its row and column replaced by the
    identity), block by block over the connected components of M0's pattern (exact zeros
    between blocks)."""
    from scipy.sparse.csgraph import connected_components

    M = M0.tolil(copy=True)
    if held >= 0:
        M[held, :] = 0.0
        M[:, held] = 0.0
        M[held, held] = 1.0
    M = M.tocsr()
    n_comp, labels = connected_components(M, directed=False)
    rows, cols, vals = [], [], []
    order = np.argsort(labels, kind="stable")
    bounds = np.searchsorted(labels[order], np.arange(n_comp + 1))
    for c in range(n_comp):
        idx = order[bounds[c] : bounds[c + 1]]
        inv = np.linalg.inv(M[idx][:, idx].toarray())
        r, cc = np.meshgrid(idx, idx, indexing="ij")
        rows.append(r.ravel())
        cols.append(cc.ravel())
        vals.append(inv.ravel())
    nd = M.shape[0]
    out = sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(nd, nd)).tocsr()
    out.sort_indices()
    return out


def _pack(blocks, G, M0, dof, tilt, held: int, axial=None) -> dict:
    """The constant kernel arrays: the springs, the rest of K and C on one CSR pattern, G, the
    node of each DOF row and the constrained inverse of M0."""
    nd = M0.shape[0]
    K, C = _global(blocks, nd, "K"), _global(blocks, nd, "C")
    pattern = (abs(K) + abs(C)).tocsr()
    pattern.sort_indices()
    kp, kc, _ = _csr_arrays(pattern)
    rows = np.repeat(np.arange(K.shape[0]), np.diff(kp))
    kv, cv = ((np.ascontiguousarray(np.asarray(A[rows, kc]).ravel(), dtype=float) if kc.size else np.zeros(0))
              for A in (K, C))  # fmt: skip
    gp, gc, gv = _csr_arrays(G)
    row_node = np.zeros(K.shape[0], dtype=np.int64)
    for i in range(dof.shape[0]):
        row_node[dof[i]] = i
        if tilt[i, 0] >= 0:
            row_node[tilt[i]] = i
        if axial is not None and axial[i] >= 0:
            row_node[axial[i]] = i
    minv = constrained_inverse(M0, held)
    mp, mc, mv = _csr_arrays(minv)
    spr_i = np.ascontiguousarray(np.concatenate([b.springs for b in blocks]).reshape(-1, 2), dtype=np.int64)
    spr_f = np.ascontiguousarray(np.concatenate([b.spring_f for b in blocks]).reshape(-1, 2), dtype=float)
    return {"spr_i": spr_i, "spr_f": spr_f, "kp": kp, "kc": kc, "kv": kv, "cv": cv, "gp": gp, "gc": gc, "gv": gv,
            "row_node": row_node,
            "minv": minv, "mp": mp, "mc": mc, "mv": mv}  # fmt: skip


def assemble(system: System, mass_solver: str = "auto") -> Assembly:
    """Pack ``system`` into an :class:`Assembly` (validates it first).

    Parameters
    ----------
    system : System
        The model.
    mass_solver : str
        ``"auto"`` (closed form per node where M0 is diagonal per node, i.e. every shaft is a
        ``chain``; the general solver otherwise), ``"nodal"`` or ``"general"`` (any M0; for
        chain shafts it reproduces the closed form to round-off).
    """
    system.validate()
    node_f, attached, drive_j = _node_rows(system)
    # the closed form per node solves x, y, theta: chain shafts without the axial DOF of helical gears
    lumped = all(s.model == "chain" for s in system.shafts) and not _helical_shafts(system)
    if mass_solver == "auto":
        mass_solver = "nodal" if lumped else "general"
    if mass_solver not in MASS_SOLVERS:
        raise ConfigError("mass_solver", f"unknown mass solver {mass_solver!r}; expected 'auto', 'nodal' or 'general'")
    if mass_solver == "nodal" and not lumped:
        raise ConfigError("mass_solver", "'nodal' needs a mass matrix that is diagonal per node with x, y, theta "
                          "only (chain shafts without helical gears)")  # fmt: skip
    rows = force_rows(system, MASS_SOLVERS[mass_solver])
    d = system.drive
    key = (system.shafts, system.gears, system.disks, system.bearings, d.input_node, d.output_node, d.input_inertia,
           d.output_inertia, d.law, system.gravity, tuple((ld.node, ld.inertia) for ld in system.loads))  # fmt: skip
    st = _STRUCTURES.get(key, lambda: _structure(system, node_f, attached, drive_j, int(rows.par_i[PI_HELD])))
    if np.any(rows.mesh_f[:, MF_HEL] != 0.0):
        rows = helical_dofs(rows, st["axial"], st["tilt"])
    if np.any(st["axial"] >= 0):
        rows = axial_bearings(rows, st["axial"], st["brg_axial"])
    return Assembly(node_f=node_f, bow0=_bow(system, node_f), rows=rows, **st)


def _structure(system: System, node_f, attached, drive_j, held: int) -> dict:
    """The constant linear part: DOF map, shaft blocks, sparse matrices, gravity, kernel arrays."""
    dof, tilt, axial = _layout(system)
    nd = int(max(dof.max(), tilt.max(), axial.max())) + 1
    blocks = _blocks(system, node_f, attached, drive_j, dof, tilt)
    every = blocks + _axial_blocks(system, node_f, attached, axial)  # the shaft blocks stay first
    K = _global(every, nd, "K", springs=0)
    C = _global(every, nd, "C", springs=1)
    G, M0 = _global(every, nd, "G"), _global(every, nd, "M")
    ey = np.zeros(nd)
    ey[dof[:, 1]] = 1.0
    grav = -system.gravity * (M0 @ ey)
    grav[dof[:, 2]] = 0.0
    seg_i = np.array([[system.shaft_first_node[si] - 1 + j, system.shaft_first_node[si] + j]
                      for si, s in enumerate(system.shafts) for j in range(s.n_nodes - 1)],
                     dtype=np.int64).reshape(-1, 2)  # fmt: skip
    return {
        "dof": dof, "tilt": tilt, "axial": axial, "seg_axial": _seg_axial(system, axial),
        "brg_axial": np.array([[b.axial_stiffness, b.axial_damping] if axial[b.node - 1] >= 0 else [0.0, 0.0]
                               for b in system.bearings], dtype=float).reshape(-1, 2),
        "K": K, "C": C, "G": G, "M0": M0, "grav": grav,
        "seg_f": np.concatenate([b.seg_f for b in blocks]).reshape(-1, 4), "seg_i": seg_i,
        "seg_lat_dofs": np.concatenate([b.seg_lat_dofs for b in blocks]).reshape(-1, 8),
        "seg_lat_k": np.concatenate([b.seg_lat_k for b in blocks]).reshape(-1, 8, 8),
        "beta": {s.name: b.beta for s, b in zip(system.shafts, blocks)},
        "node_shaft": np.repeat(np.arange(len(system.shafts)), [s.n_nodes for s in system.shafts]),
        "shaft_names": tuple(s.name for s in system.shafts),
        "packed": _pack(every, G, M0, dof, tilt, -1 if held < 0 else int(dof[held, 2]), axial),
    }  # fmt: skip


__all__ = ["Assembly", "MASS_SOLVERS", "PF_G", "assemble", "constrained_inverse"]
