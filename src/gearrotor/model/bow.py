"""Bow shapes along a shaft and the per-node offsets they give (MODEL.md section 3)."""

from __future__ import annotations

import math

import numpy as np

from .elements import Bow
from .system import System


def bow_shape(system: System, bow: Bow) -> tuple[np.ndarray, np.ndarray]:
    """Signed bow radius rho_i (m) and phase psi_i (rad) at each node of the bent shaft.

    ``single-bend`` is a half sine between the shaft's outermost bearings and ``double-bend`` a
    full sine, both zero outside the bearings; the result is scaled so that the largest |rho_i|
    equals ``bow.magnitude``.
    """
    si = system.shaft_index(bow.shaft)
    shaft = system.shafts[si]
    first = system.shaft_first_node[si]
    n = shaft.n_nodes
    z = np.asarray(shaft.node_positions)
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
    brg = sorted(b.node - first for b in system.bearings if first <= b.node < first + n)
    z0, z1 = z[brg[0]], z[brg[-1]]
    xi = (z - z0) / (z1 - z0)
    inside = (xi >= 0) & (xi <= 1)
    half_waves = 1 if bow.shape == "single-bend" else 2
    shape = np.where(inside, np.sin(half_waves * math.pi * np.clip(xi, 0, 1)), 0.0)
    peak = np.max(np.abs(shape))
    rho = bow.magnitude * shape / peak if peak > 0 else np.zeros(n)
    return rho, psi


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
