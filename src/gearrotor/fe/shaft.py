"""The global matrices of one shaft from beam elements, with disks, bearings, loads and the bow.

``M q'' + Omega G q' + K q = f`` over the DOF (u_x, psi_x, u_y, psi_y, theta) of every FE node,
node-major; the element matrices and the sign conventions are those of
:mod:`gearrotor.fe.beam`. FE nodes are numbered from 0 along the shaft (the model's global,
1-based node numbers are not used here); :attr:`ShaftMatrices.shaft_nodes` maps the nodes of
the :class:`~gearrotor.model.elements.Shaft` onto them.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field, replace

import numpy as np

from ..model.bow import bend_profile, bow_shape
from ..model.elements import Bow, Shaft
from ..model.system import System
from .beam import (
    N_NODE_DOF,
    PSIX,
    PSIY,
    TIMOSHENKO,
    UX,
    UY,
    BeamModel,
    element_gyroscopic,
    element_mass,
    element_stiffness,
)


@dataclass(frozen=True)
class ShaftMatrices:
    """The global matrices of one shaft: ``M q'' + Omega G q' + K q = f``.

    Unpacks as ``M, K, G = assemble_shaft(...)``.

    Attributes
    ----------
    M : (n_dof, n_dof) ndarray
        Mass (kg, kg m, kg m^2 by DOF).
    K : (n_dof, n_dof) ndarray
        Stiffness (N/m, N, N m by DOF).
    G : (n_dof, n_dof) ndarray
        Gyroscopic matrix per unit spin speed (kg m^2 on the slopes); skew-symmetric.
    z : (n_nodes,) ndarray
        Axial position of each FE node from the shaft's first node (m).
    shaft_nodes : (n_shaft_nodes,) int ndarray
        The FE node (0-based) of each node of the :class:`~gearrotor.model.elements.Shaft`.
    model : BeamModel
        The element model used.
    """

    M: np.ndarray
    K: np.ndarray
    G: np.ndarray
    z: np.ndarray
    shaft_nodes: np.ndarray
    model: BeamModel = field(default=TIMOSHENKO)

    def __iter__(self) -> Iterator[np.ndarray]:
        return iter((self.M, self.K, self.G))

    @property
    def n_nodes(self) -> int:
        """Number of FE nodes."""
        return int(self.z.shape[0])

    @property
    def n_dof(self) -> int:
        """Number of DOF, 5 per node."""
        return N_NODE_DOF * self.n_nodes

    @property
    def dof(self) -> np.ndarray:
        """(n_nodes, 5) int array: global index of (ux, psix, uy, psiy, theta) of each node."""
        return np.arange(self.n_dof, dtype=np.int64).reshape(self.n_nodes, N_NODE_DOF)

    def index(self, node: int, which: int) -> int:
        """Global index of DOF ``which`` (:data:`UX` ...) of FE node ``node`` (0-based, negative from the end)."""
        return int(self.dof[node, which])


def assemble_shaft(shaft: Shaft, model: BeamModel = TIMOSHENKO, elements_per_segment: int = 1) -> ShaftMatrices:
    """Global mass, stiffness and gyroscopic matrices of one shaft.

    Each segment of the shaft (its length, outer diameter and bore) becomes
    ``elements_per_segment`` equal elements, so hollow and stepped shafts follow their
    segments. Nothing is attached: add disks and bearings with :func:`add_disk`,
    :func:`add_bearing`.

    Parameters
    ----------
    shaft : Shaft
        Segment lengths (m), outer and inner diameters (m), material.
    model : BeamModel
        :data:`TIMOSHENKO` (the default), :data:`RAYLEIGH`, :data:`EULER_BERNOULLI` or another.
    elements_per_segment : int
        Elements per shaft segment (>= 1).

    Returns
    -------
    ShaftMatrices
        M, K, G (per unit spin speed), node positions and the node map; unpacks as (M, K, G).
    """
    if not isinstance(elements_per_segment, int) or elements_per_segment < 1:
        raise ValueError(f"elements_per_segment must be an integer >= 1, got {elements_per_segment!r}")
    nseg = len(shaft.segment_lengths)
    if nseg < 1 or len(shaft.outer_diameters) != nseg or len(shaft.inner_diameters) != nseg:
        raise ValueError(f"shaft {shaft.name!r}: expected one outer and inner diameter per segment ({nseg})")
    n_el = nseg * elements_per_segment
    n = N_NODE_DOF * (n_el + 1)
    M, K, G = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    z = [0.0]
    e = 0
    for l_seg, d, di in zip(shaft.segment_lengths, shaft.outer_diameters, shaft.inner_diameters):
        if not l_seg > 0:
            raise ValueError(f"shaft {shaft.name!r}: segment lengths must be positive, got {l_seg!r} m")
        l = l_seg / elements_per_segment
        ke = element_stiffness(l, d, di, shaft.material, model)
        me = element_mass(l, d, di, shaft.material, model)
        ge = element_gyroscopic(l, d, di, shaft.material, model)
        for _ in range(elements_per_segment):
            sl = slice(N_NODE_DOF * e, N_NODE_DOF * (e + 2))
            K[sl, sl] += ke
            M[sl, sl] += me
            G[sl, sl] += ge
            z.append(z[-1] + l)
            e += 1
    shaft_nodes = np.arange(0, n_el + 1, elements_per_segment, dtype=np.int64)
    return ShaftMatrices(M, K, G, np.asarray(z), shaft_nodes, model)


def add_disk(
    fe: ShaftMatrices,
    node: int,
    mass: float,
    polar_inertia: float = 0.0,
    diametral_inertia: float | None = None,
) -> ShaftMatrices:
    """A copy of ``fe`` with a rigid disk (or a point mass) at FE node ``node``.

    The disk adds ``mass`` to u_x and u_y, ``diametral_inertia`` to psi_x and psi_y,
    ``polar_inertia`` to theta, and its gyroscopic coupling I_p (G[psix, psiy] = +I_p,
    G[psiy, psix] = -I_p per unit speed; module docstring).

    Parameters
    ----------
    node : int
        FE node (0-based; negative counts from the end).
    mass : float
        Mass (kg).
    polar_inertia : float
        I_p about the spin axis (kg m^2).
    diametral_inertia : float or None
        I_d about a diameter (kg m^2); ``None`` takes I_p / 2 (a thin disk).
    """
    i_d = polar_inertia / 2.0 if diametral_inertia is None else diametral_inertia
    if min(mass, polar_inertia, i_d) < 0:
        raise ValueError("disk mass and inertias must be >= 0")
    M, G = fe.M.copy(), fe.G.copy()
    ux, px, uy, py, th = fe.dof[node]
    M[ux, ux] += mass
    M[uy, uy] += mass
    M[px, px] += i_d
    M[py, py] += i_d
    M[th, th] += polar_inertia
    G[px, py] += polar_inertia
    G[py, px] -= polar_inertia
    return replace(fe, M=M, G=G)


def add_bearing(fe: ShaftMatrices, node: int, kx: float, ky: float) -> ShaftMatrices:
    """A copy of ``fe`` with a linear bearing to ground at FE node ``node``: kx, ky (N/m) on u_x, u_y."""
    K = fe.K.copy()
    ux, _, uy, _, _ = fe.dof[node]
    K[ux, ux] += kx
    K[uy, uy] += ky
    return replace(fe, K=K)


def point_load(
    fe: ShaftMatrices,
    node: int,
    fx: float = 0.0,
    fy: float = 0.0,
    moment_x: float = 0.0,
    moment_y: float = 0.0,
    torque: float = 0.0,
) -> np.ndarray:
    """A load vector with generalised forces at FE node ``node``.

    Parameters
    ----------
    fx, fy : float
        Forces along x and y (N), on u_x, u_y.
    moment_x, moment_y : float
        Bending moments in the x-z and y-z planes (N m), the generalised forces on psi_x and
        psi_y (in global components: moment_x is M_y, moment_y is -M_x).
    torque : float
        Torque about +z (N m), on theta.
    """
    f = np.zeros(fe.n_dof)
    f[fe.dof[node]] = [fx, moment_x, fy, moment_y, torque]
    return f


def rotate_lateral(q: np.ndarray, angle: float) -> np.ndarray:
    """Rotate the lateral pairs (u_x, u_y) and (psi_x, psi_y) of a DOF vector by ``angle`` (rad, CCW).

    The bow turns with the shaft: its shape at shaft angle phi is ``rotate_lateral(q0, phi)``.
    """
    q = np.asarray(q, dtype=float).reshape(-1, N_NODE_DOF)
    c, s = math.cos(angle), math.sin(angle)
    out = q.copy()
    out[:, UX] = c * q[:, UX] - s * q[:, UY]
    out[:, UY] = s * q[:, UX] + c * q[:, UY]
    out[:, PSIX] = c * q[:, PSIX] - s * q[:, PSIY]
    out[:, PSIY] = s * q[:, PSIX] + c * q[:, PSIY]
    return out.reshape(-1)


# ---------------------------------------------------------------------- bow as nodal displacement and slope
def bow_dofs(system: System, bow: Bow, fe: ShaftMatrices | None = None) -> np.ndarray:
    """The bow of one shaft as an FE DOF vector (displacements and slopes), in the shaft frame.

    The unstressed centreline at shaft angle 0 (docs/model.md §3): u = rho(z) (cos psi, sin psi),
    psi_xy = rho'(z) (cos psi, sin psi), theta = 0; :func:`rotate_lateral` turns it with the
    shaft. ``single-bend`` and ``double-bend`` use the analytic half and full sine between the
    outermost bearings, rho = c sin(n pi xi), rho' = c n pi / (z1 - z0) cos(n pi xi), with c
    scaled as :func:`gearrotor.model.bow.bow_shape` does (the largest |rho| at the shaft's nodes
    is the magnitude), so the displacements at the shaft's nodes equal the chain model's. Both
    are zero outside the bearings; at a bearing node the slope is the one of the span (the
    shape has a kink there, which the C1 element interpolation rounds off over the adjacent
    overhang element). ``kink`` and ``custom`` are defined at the shaft's nodes only: their
    slopes are estimated from the nodal values by :func:`numpy.gradient` (second order), and
    they need FE nodes on the shaft's nodes (``elements_per_segment = 1``).

    Parameters
    ----------
    system : System
        The system that holds the bent shaft and its bearings.
    bow : Bow
        The bow.
    fe : ShaftMatrices or None
        The FE model of that shaft; ``None`` uses one element per segment.

    Returns
    -------
    (5 n_nodes,) ndarray
        The DOF vector (m, rad), node-major as :attr:`ShaftMatrices.dof`.
    """
    si = system.shaft_index(bow.shaft)
    shaft = system.shafts[si]
    z_shaft = np.asarray(shaft.node_positions)
    z = z_shaft if fe is None else np.asarray(fe.z)
    if fe is not None and not np.allclose(z[np.asarray(fe.shaft_nodes)], z_shaft, rtol=0, atol=1e-12):
        raise ValueError(f"the FE model does not match the nodes of shaft {bow.shaft!r}")
    out = np.zeros((z.shape[0], N_NODE_DOF))
    if bow.shape in ("single-bend", "double-bend"):
        rho, slope = bend_profile(system, bow, z)
        cpsi, spsi = math.cos(bow.phase), math.sin(bow.phase)
        out[:, UX], out[:, UY] = rho * cpsi, rho * spsi
        out[:, PSIX], out[:, PSIY] = slope * cpsi, slope * spsi
        return out.reshape(-1)
    if fe is not None and fe.n_nodes != shaft.n_nodes:
        raise ValueError(f"a {bow.shape!r} bow is defined at the shaft's nodes: expected elements_per_segment = 1")
    rho, psi = bow_shape(system, bow)
    bx, by = rho * np.cos(psi), rho * np.sin(psi)
    out[:, UX], out[:, UY] = bx, by
    out[:, PSIX] = np.gradient(bx, z_shaft, edge_order=2) if len(z_shaft) > 2 else np.gradient(bx, z_shaft)
    out[:, PSIY] = np.gradient(by, z_shaft, edge_order=2) if len(z_shaft) > 2 else np.gradient(by, z_shaft)
    return out.reshape(-1)


__all__ = ["ShaftMatrices", "add_bearing", "add_disk", "assemble_shaft", "bow_dofs", "point_load", "rotate_lateral"]
