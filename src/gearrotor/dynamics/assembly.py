"""Assembly of a :class:`~gearrotor.model.system.System` into flat arrays for the kernel.

The kernel never sees the model objects: it reads the per-node, per-segment, per-bearing,
per-mesh and per-load rows packed here. The per-node DOF layout lives only in ``dof`` (node ->
indices of x, y, theta), so a shaft model with more DOF per node (tilts) changes this module
and the shaft element, not the mesh, the loads or the solvers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import ConfigError
from ..mesh import kinematics as kin
from ..model.bow import node_offsets
from ..model.system import System

# node float columns (cos/sin of psi and chi are kept for the kernel; alpha is the nominal
# angular acceleration of a speed ramp)
NF_M, NF_J, NF_E, NF_CHI, NF_RHO, NF_PSI, NF_OMEGA, NF_CPSI, NF_SPSI, NF_CCHI, NF_SCHI, NF_ALPHA = range(12)
N_NF = 12
# global float / int parameters
PF_G = 0
PI_HELD, PI_STATIC = 0, 1


@dataclass(frozen=True)
class Assembly:
    """The system as arrays (SI). See the module docstring for the layout.

    Attributes
    ----------
    node_f : (n, 12) float array
        m, J, e, chi, rho, psi, omega of each node, cos psi, sin psi, cos chi, sin chi, and
        the nominal angular acceleration alpha (rad/s^2).
    dof : (n, 3) int array
        Indices of x, y, theta of each node in the DOF vector.
    seg_f, seg_i : arrays
        Per segment: lateral and torsional stiffness and damping; end nodes (0-based).
    brg_f, brg_i : arrays
        Per bearing: kx, ky, cx, cy; node.
    mesh_f, mesh_i : arrays
        Per mesh: the rows of :mod:`gearrotor.mesh.kinematics`.
    trq_f, trq_i : arrays
        Per applied torque: signed torque (N m) and motor slope (N m s/rad); node.
    par_f, par_i : arrays
        Gravity; held node (-1: none) and static flag.
    """

    node_f: np.ndarray
    dof: np.ndarray
    seg_f: np.ndarray
    seg_i: np.ndarray
    brg_f: np.ndarray
    brg_i: np.ndarray
    mesh_f: np.ndarray
    mesh_i: np.ndarray
    trq_f: np.ndarray
    trq_i: np.ndarray
    par_f: np.ndarray
    par_i: np.ndarray

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return self.node_f.shape[0]

    @property
    def is_fe(self) -> bool:
        """Whether the system has beam finite-element shafts (:mod:`.fe_assembly`)."""
        return False

    @property
    def n_dof(self) -> int:
        """Number of DOF."""
        return int(self.dof.max()) + 1

    @property
    def held_dof(self) -> int:
        """Index of the DOF held at zero (``speed`` drive law), or -1."""
        node = int(self.par_i[PI_HELD])
        return -1 if node < 0 else int(self.dof[node, 2])

    def params(self) -> tuple:
        """The tuple the compiled kernel takes.

        Its last entry is a fresh int array of per-mesh stiffness modes (``MODE_AUTO``), which
        an integrator that locates the stiffness switches sets while it steps up to one.
        """
        return (
            self.node_f, self.dof, self.seg_f, self.seg_i, self.brg_f, self.brg_i,
            self.mesh_f, self.mesh_i, self.trq_f, self.trq_i, self.par_f, self.par_i,
            np.full(self.mesh_i.shape[0], kin.MODE_AUTO, dtype=np.int64),
        )  # fmt: skip

    def healthy(self) -> "Assembly":
        """A copy without bow and eccentricity (MODEL.md section 8)."""
        nf = self.node_f.copy()
        nf[:, NF_E] = 0.0
        nf[:, NF_RHO] = 0.0
        return replace(self, node_f=nf)

    def static(self, flag: bool = True) -> "Assembly":
        """A copy with the static flag set: mean mesh stiffness and drive contact imposed."""
        pi = self.par_i.copy()
        pi[PI_STATIC] = 1 if flag else 0
        return replace(self, par_i=pi)


def _stiffness(system: System, mesh, contact_ratio: float):
    """(k_single, k_double, contact ratio, table) of a mesh for the kernel.

    A rectangular wave (the default, or ISO 6336 rectangular) gives its two values and its
    contact ratio, and no table; any other model a table of k(j/N_TAB) (N/m), with its mean as
    k_single = k_double (unused by the kernel, which interpolates the table).
    """
    if mesh.stiffness is None:
        return mesh.k_single, mesh.k_double, contact_ratio, None
    levels = mesh.stiffness.rectangular_levels(system.pair_geometry(mesh))
    if levels is not None:
        return levels[0], levels[1], levels[2], None
    table = np.array(system.mesh_stiffness(mesh, kin.N_TAB).k, dtype=float)
    k_mean = float(np.mean(table))
    return k_mean, k_mean, contact_ratio, table


def assemble(system: System) -> Assembly:
    """Pack ``system`` into an :class:`Assembly` (validates it first).

    A system with any ``fe`` shaft (``Shaft.model``) gives an
    :class:`~gearrotor.dynamics.fe_assembly.FEAssembly`, with 5 DOF on the nodes of its FE
    shafts and the kernel :mod:`gearrotor.dynamics.fe_kernel`.
    """
    base = _assemble_chain(system)
    if any(s.model == "fe" for s in system.shafts):
        from .fe_assembly import assemble_fe

        return assemble_fe(system, base)
    return base


def _assemble_chain(system: System) -> Assembly:
    """The chain model's :class:`Assembly` of ``system``."""
    system.validate()
    n = system.n_nodes
    node_f = np.zeros((n, N_NF))
    dof = np.arange(3 * n, dtype=np.int64).reshape(n, 3)

    seg_rows, seg_nodes = [], []
    for si, shaft in enumerate(system.shafts):
        first = system.shaft_first_node[si] - 1
        node_f[first : first + shaft.n_nodes, NF_OMEGA] = system.shaft_speeds[si]
        node_f[first : first + shaft.n_nodes, NF_ALPHA] = system.shaft_accelerations[si]
        mat = shaft.material
        for j, (l, d, di) in enumerate(zip(shaft.segment_lengths, shaft.outer_diameters, shaft.inner_diameters)):
            area = math.pi * (d * d - di * di) / 4.0
            inertia = math.pi * (d**4 - di**4) / 64.0
            mass = mat.density * area * l
            jp = mass * (d * d + di * di) / 8.0
            a, b = first + j, first + j + 1
            node_f[a, NF_M] += mass / 2
            node_f[b, NF_M] += mass / 2
            node_f[a, NF_J] += jp / 2
            node_f[b, NF_J] += jp / 2
            k_lat = 12.0 * mat.youngs_modulus * inertia / l**3
            k_tor = mat.shear_modulus * 2.0 * inertia / l
            seg_rows.append([k_lat, k_tor, 0.0, 0.0, shaft.damping_coefficient])
            seg_nodes.append([a, b])
    for g in system.gears:
        node_f[g.node - 1, NF_M] += g.mass
        node_f[g.node - 1, NF_J] += g.polar_inertia
    for dk in system.disks:
        node_f[dk.node - 1, NF_M] += dk.mass
        node_f[dk.node - 1, NF_J] += dk.polar_inertia
    node_f[system.drive.input_node - 1, NF_J] += system.drive.input_inertia
    if system.drive.output_node is not None:
        node_f[system.drive.output_node - 1, NF_J] += system.drive.output_inertia
    for i in range(n):
        if node_f[i, NF_M] <= 0 or node_f[i, NF_J] <= 0:
            raise ConfigError(f"node {i + 1}", "has no mass or no polar inertia: give the shaft a density or add a disk")

    seg_f = np.zeros((len(seg_rows), 4))
    seg_i = np.array(seg_nodes, dtype=np.int64).reshape(-1, 2)
    for s, (k_lat, k_tor, _, _, lam) in enumerate(seg_rows):
        a, b = seg_i[s]
        m_red = 1.0 / (1.0 / node_f[a, NF_M] + 1.0 / node_f[b, NF_M])
        j_red = 1.0 / (1.0 / node_f[a, NF_J] + 1.0 / node_f[b, NF_J])
        seg_f[s] = [k_lat, k_tor, 2 * lam * math.sqrt(k_lat * m_red), 2 * lam * math.sqrt(k_tor * j_red)]

    brg_f = np.array([[b.kx, b.ky, b.cx, b.cy] for b in system.bearings], dtype=float).reshape(-1, 4)
    brg_i = np.array([b.node - 1 for b in system.bearings], dtype=np.int64)

    rho, psi, e, chi = node_offsets(system)
    node_f[:, NF_RHO] = rho
    node_f[:, NF_PSI] = psi
    node_f[:, NF_E] = e
    node_f[:, NF_CHI] = chi
    node_f[:, NF_CPSI] = np.cos(psi)
    node_f[:, NF_SPSI] = np.sin(psi)
    node_f[:, NF_CCHI] = np.cos(chi)
    node_f[:, NF_SCHI] = np.sin(chi)

    mesh_f = np.zeros((len(system.meshes), kin.N_MF))
    mesh_i = np.zeros((len(system.meshes), kin.N_MI), dtype=np.int64)
    for k, m in enumerate(system.meshes):
        geo = system.mesh_geometry(m)
        ga, gb = system.gear(m.gear_a), system.gear(m.gear_b)
        m_e = ga.polar_inertia * gb.polar_inertia / (ga.polar_inertia * geo.r_bb**2 + gb.polar_inertia * geo.r_ba**2)
        k_single, k_double, eps, table = _stiffness(system, m, geo.contact_ratio)
        # the mean of the wave: static equilibrium and linearisation (MODEL.md section 8)
        k_mean = (eps - 1.0) * k_double + (2.0 - eps) * k_single if table is None else float(np.mean(table))
        row = mesh_f[k]
        row[kin.MF_RBA] = geo.r_ba
        row[kin.MF_RBB] = geo.r_bb
        row[kin.MF_L0] = geo.center_distance
        row[kin.MF_GAMMA0] = m.gamma0
        row[kin.MF_ALPHA0] = geo.pressure_angle
        row[kin.MF_B0] = m.backlash
        row[kin.MF_ZA] = ga.teeth
        row[kin.MF_EPS] = eps
        row[kin.MF_KS] = k_single
        row[kin.MF_KD] = k_double
        row[kin.MF_CS] = 2 * m.damping_ratio * math.sqrt(k_single * m_e)
        row[kin.MF_CD] = 2 * m.damping_ratio * math.sqrt(k_double * m_e)
        if table is not None:
            row[kin.MF_NTAB] = table.shape[0]
            row[kin.MF_TAB : kin.MF_TAB + table.shape[0]] = table
            c0 = kin.MF_TAB + kin.N_TAB
            row[c0 : c0 + table.shape[0]] = 2 * m.damping_ratio * np.sqrt(table * m_e)
        row[kin.MF_S0] = m.mesh_phase
        row[kin.MF_SIGMA] = geo.sigma
        row[kin.MF_R] = geo.r_ba + geo.r_bb
        row[kin.MF_INV0] = math.tan(geo.pressure_angle) - geo.pressure_angle
        row[kin.MF_KMEAN] = k_mean
        row[kin.MF_CMEAN] = 2 * m.damping_ratio * math.sqrt(k_mean * m_e)
        row[kin.MF_N0X] = math.cos(m.gamma0 + geo.sigma * (math.pi / 2 - geo.pressure_angle))
        row[kin.MF_N0Y] = math.sin(m.gamma0 + geo.sigma * (math.pi / 2 - geo.pressure_angle))
        row[kin.MF_NES] = len(m.static_te)
        for h, (amp, phase) in enumerate(m.static_te):
            row[kin.MF_ES + 2 * h] = amp
            row[kin.MF_ES + 2 * h + 1] = phase
        if m.static_te_table:
            s_tab = np.array([p[0] for p in m.static_te_table])
            e_tab = np.array([p[1] for p in m.static_te_table])
            grid = np.arange(kin.N_ESTAB) / kin.N_ESTAB
            row[kin.MF_NESTAB] = kin.N_ESTAB
            row[kin.MF_ESTAB : kin.MF_ESTAB + kin.N_ESTAB] = np.interp(grid, s_tab, e_tab, period=1.0)
        mesh_i[k] = [ga.node - 1, gb.node - 1, kin.KINEMATICS_CODE[m.kinematics]]

    d = system.drive
    trq = []
    w_in = system.shaft_speeds[system.shaft_of_node(d.input_node)]
    slope = d.motor_slope if d.law == "motor" else 0.0
    trq.append((d.input_node - 1, math.copysign(d.input_torque, w_in), slope))
    if d.output_node is not None:
        w_out = system.shaft_speeds[system.shaft_of_node(d.output_node)]
        trq.append((d.output_node - 1, -math.copysign(system.output_torque, w_out), 0.0))
    trq_i = np.array([t[0] for t in trq], dtype=np.int64)
    trq_f = np.array([[t[1], t[2]] for t in trq], dtype=float).reshape(-1, 2)

    par_f = np.array([system.gravity])
    par_i = np.array([d.input_node - 1 if d.law == "speed" else -1, 0], dtype=np.int64)
    return Assembly(node_f, dof, seg_f, seg_i, brg_f, brg_i, mesh_f, mesh_i, trq_f, trq_i, par_f, par_i)
