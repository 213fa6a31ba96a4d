"""Bow shapes along a shaft and the per-node offsets they give (docs/model.md §3)."""

from __future__ import annotations

import math

import numpy as np

from ..errors import ConfigError
from .elements import Bow
from .system import System


def bend_profile(system: System, bow: Bow, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Signed bow radius rho(z) (m) and slope rho'(z) of a ``single-bend`` or ``double-bend`` bow.

    A half (single) or full (double) sine between the shaft's outermost bearings,
    rho = c sin(n pi xi), rho' = c n pi / (z1 - z0) cos(n pi xi), zero outside the bearings
    (exactly zero at them); c is scaled so that the largest |rho| at the shaft's nodes is
    ``bow.magnitude``. ``z`` are axial positions from the shaft's first node (m).
    """
    si = system.shaft_index(bow.shaft)
    shaft = system.shafts[si]
    first = system.shaft_first_node[si]
    z_nodes = np.asarray(shaft.node_positions)
    brg = sorted(b.node - first for b in system.bearings if first <= b.node < first + shaft.n_nodes)
    if len(brg) < 2:
        raise ConfigError(f"bow[{bow.shaft}].shape", f"{bow.shape!r} needs two bearings on shaft {bow.shaft!r}")
    z0, z1 = z_nodes[brg[0]], z_nodes[brg[-1]]
    n_half = 1 if bow.shape == "single-bend" else 2

    def sine(zz):
        xi = (np.asarray(zz, dtype=float) - z0) / (z1 - z0)
        tol = 1e-12
        inside = (xi >= -tol) & (xi <= 1 + tol)
        s = np.where(inside, np.sin(n_half * math.pi * np.clip(xi, 0, 1)), 0.0)
        s[np.abs(s) < 1e-12] = 0.0  # sin(n pi) at the bearings
        return s, np.where(inside, np.cos(n_half * math.pi * np.clip(xi, 0, 1)), 0.0)

    peak = np.max(np.abs(sine(z_nodes)[0]))
    if peak == 0:
        return np.zeros(len(z)), np.zeros(len(z))
    c = bow.magnitude / peak
    s, co = sine(z)
    return c * s, c * n_half * math.pi / (z1 - z0) * co


def bow_shape(system: System, bow: Bow) -> tuple[np.ndarray, np.ndarray]:
    """Signed bow radius rho_i (m) and phase psi_i (rad) at each node of the bent shaft.

    ``single-bend`` and ``double-bend``: :func:`bend_profile` at the nodes; ``kink``: the
    magnitude at one node; ``custom``: the given values (and phases).
    """
    si = system.shaft_index(bow.shaft)
    shaft = system.shafts[si]
    first = system.shaft_first_node[si]
    n = shaft.n_nodes
    psi = np.full(n, bow.phase)
    if bow.shape == "custom":
        rho = np.asarray(bow.values, dtype=float)
        if bow.phases:
            psi = np.asarray(bow.phases, dtype=float)
        return rho, psi
    if bow.shape == "kink":
        rho = np.zeros(n)
        rho[bow.node - first] = bow.magnitude
        return rho, psi
    return bend_profile(system, bow, np.asarray(shaft.node_positions))[0], psi


def node_offsets(system: System) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per-node bow (rho, psi) and mass eccentricity (e, chi) of the whole system.

    The eccentricity combines, as vectors in the shaft-fixed frame, the ``balanced`` bow's mass
    offset (e = rho, chi = psi + pi) and every user-given :class:`Eccentricity`. The returned
    e is >= 0.
    """
    n = system.n_nodes
    rho = np.zeros(n)
    psi = np.zeros(n)
    ex = np.zeros(n)
    ey = np.zeros(n)
    for bow in system.bows:
        si = system.shaft_index(bow.shaft)
        first = system.shaft_first_node[si] - 1
        r, p = bow_shape(system, bow)
        rho[first : first + len(r)] = r
        psi[first : first + len(r)] = p
        if bow.formulation == "balanced":
            ex[first : first + len(r)] += r * np.cos(p + math.pi)
            ey[first : first + len(r)] += r * np.sin(p + math.pi)
    for ecc in system.eccentricities:
        ex[ecc.node - 1] += ecc.value * math.cos(ecc.phase)
        ey[ecc.node - 1] += ecc.value * math.sin(ecc.phase)
    e = np.hypot(ex, ey)
    chi = np.arctan2(ey, ex)
    return rho, psi, e, chi
