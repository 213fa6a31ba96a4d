"""Eigenfrequencies and static deflection of a beam finite-element shaft (:mod:`gearrotor.fe.beam`).

Boundary conditions are given per node as a :class:`Support`: ``PINNED`` holds u_x and u_y,
``FIXED`` (clamped) holds all five DOF of the node, ``FREE`` none. Held DOF are removed from
the problem; every result is returned on the full DOF vector (held DOF zero).

At zero speed the undamped problem K phi = omega^2 M phi is solved by the QZ algorithm. At a
spin speed Omega the quadratic problem (-omega^2 M + i omega Omega G + K) phi = 0 is solved in
its first-order form

    [[I, 0], [0, M]] z' = [[0, I], [-K, -Omega G]] z,    z = (q, q'),

whose eigenvalues are +-i omega. Each mode is labelled by its whirl (see :class:`BeamModes`).
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .beam import PSIX, PSIY, THETA, UX, UY
from .shaft import ShaftMatrices


class Support(enum.Enum):
    """A boundary condition at a node."""

    #: Nothing held.
    FREE = "free"
    #: u_x and u_y held, slopes and torsion free (a simple support).
    PINNED = "pinned"
    #: All five DOF held (a clamp).
    FIXED = "fixed"


_HELD = {Support.FREE: (), Support.PINNED: (UX, UY), Support.FIXED: (UX, PSIX, UY, PSIY, THETA)}


def held_dofs(fe: ShaftMatrices, supports: Mapping[int, Support | str] | None) -> np.ndarray:
    """Sorted global indices of the DOF held by ``supports``.

    Parameters
    ----------
    fe : ShaftMatrices
        The shaft.
    supports : mapping of int to Support (or its value, e.g. ``"pinned"``), or None
        FE node (0-based, negative from the end) -> boundary condition; ``None``: free-free.
    """
    held: set[int] = set()
    for node, kind in (supports or {}).items():
        for k in _HELD[Support(kind)]:
            held.add(fe.index(node, k))
    return np.array(sorted(held), dtype=np.int64)


def _free(fe: ShaftMatrices, supports) -> np.ndarray:
    held = held_dofs(fe, supports)
    return np.setdiff1d(np.arange(fe.n_dof), held)


@dataclass(frozen=True)
class BeamModes:
    """Modes of an FE shaft at one spin speed, by ascending frequency.

    Attributes
    ----------
    speed : float
        Spin speed Omega (rad/s).
    frequency : (n,) ndarray
        Natural frequencies (Hz), >= 0.
    whirl : (n,) ndarray
        Whirl index in [-1, 1]: +1 a circular forward whirl (the orbit turns with the spin; at
        Omega = 0, counter-clockwise about +z), -1 backward, 0 planar or torsional. It is
        ``v^H W H v / v^H W v`` over the lateral pairs (u_x, u_y), (psi_x, psi_y) of the mode
        v, H the Hermitian operator that is +1 on (1, -i) (forward) and -1 on (1, i), W the
        diagonal of M (its x and y entries averaged). Degenerate modes (equal frequencies,
        e.g. the x and y modes of a round shaft at Omega = 0) are recombined into the
        forward and backward pair.
    torsional : (n,) ndarray
        Share of each mode's kinetic energy in the torsion DOF, weighted by the diagonal of M
        (-); > 0.5 counts as a torsional mode.
    rigid : (n,) bool ndarray
        Zero-frequency (rigid-body) modes: |K v| <= 1e-10 |K| |v| (infinity norms).
    shapes : (n_dof, n) complex ndarray
        Mode shapes on the full DOF vector (held DOF zero), largest |entry| 1.
    """

    speed: float
    frequency: np.ndarray
    whirl: np.ndarray
    torsional: np.ndarray
    rigid: np.ndarray
    shapes: np.ndarray

    @property
    def lateral(self) -> np.ndarray:
        """Mask of the elastic lateral (bending) modes."""
        return (self.torsional < 0.5) & ~self.rigid

    @property
    def forward(self) -> np.ndarray:
        """Frequencies of the elastic lateral forward modes (whirl > 0) (Hz)."""
        return self.frequency[self.lateral & (self.whirl > 0)]

    @property
    def backward(self) -> np.ndarray:
        """Frequencies of the elastic lateral backward modes (whirl < 0) (Hz)."""
        return self.frequency[self.lateral & (self.whirl < 0)]

    @property
    def lateral_frequencies(self) -> np.ndarray:
        """Frequencies of the elastic lateral modes (Hz); pairs at Omega = 0 for a round shaft."""
        return self.frequency[self.lateral]

    @property
    def torsional_frequencies(self) -> np.ndarray:
        """Frequencies of the elastic torsional modes (Hz)."""
        return self.frequency[(self.torsional >= 0.5) & ~self.rigid]


def _whirl_operators(fe: ShaftMatrices) -> tuple[np.ndarray, np.ndarray]:
    """Weight W (diagonal, n_dof) and the Hermitian whirl operator H (n_dof x n_dof)."""
    n = fe.n_dof
    w = np.abs(np.diag(fe.M)).copy()
    dof = fe.dof
    h = np.zeros((n, n), dtype=complex)
    for a, b in ((UX, UY), (PSIX, PSIY)):
        ia, ib = dof[:, a], dof[:, b]
        mean = 0.5 * (w[ia] + w[ib])
        w[ia], w[ib] = mean, mean
        # Q (1, -i) = i (1, -i) with Q (x, y) = (-y, x); H = -i Q
        h[ia, ib] = 1j
        h[ib, ia] = -1j
    return w, h


def _normalise(v: np.ndarray) -> np.ndarray:
    k = np.argmax(np.abs(v))
    return v / v[k] if abs(v[k]) > 0 else v


def beam_modes(
    fe: ShaftMatrices,
    supports: Mapping[int, Support | str] | None = None,
    speed: float = 0.0,
    n_modes: int | None = None,
) -> BeamModes:
    """Natural frequencies and modes of an FE shaft, optionally spinning.

    Parameters
    ----------
    fe : ShaftMatrices
        The shaft (with its disks and bearings).
    supports : mapping of int to Support, or None
        Boundary conditions by FE node; ``None`` is free-free.
    speed : float
        Spin speed Omega (rad/s, CCW about +z positive). Nonzero speeds couple the planes
        through ``Omega G`` and split each lateral pair into a forward and a backward whirl.
    n_modes : int or None
        Keep the lowest ``n_modes`` modes; ``None`` keeps all (one per free DOF).

    Returns
    -------
    BeamModes
    """
    free = _free(fe, supports)
    M = fe.M[np.ix_(free, free)]
    K = fe.K[np.ix_(free, free)]
    nf = free.shape[0]
    if speed == 0.0:
        # QZ on the pencil (K, M), not eigh: the Cholesky reduction of eigh loses the low modes
        # when M spans many decades (a light shaft carrying a heavy disk)
        lam, vec = scipy.linalg.eig(K, M)
        freq = np.sqrt(np.clip(lam.real, 0.0, None)) / (2 * np.pi)
    else:
        G = speed * fe.G[np.ix_(free, free)]
        eye, zero = np.eye(nf), np.zeros((nf, nf))
        a = np.block([[zero, eye], [-K, -G]])
        b = np.block([[eye, zero], [zero, M]])
        lam, vec = scipy.linalg.eig(a, b)
        # one of each conjugate pair +-i omega: the nf largest imaginary parts
        order = np.argsort(lam.imag)[nf:]
        lam, vec = lam[order], vec[:nf, order]
        freq = np.abs(lam.imag) / (2 * np.pi)
    order = np.argsort(freq)
    freq, vec = freq[order], vec[:, order]

    full = np.zeros((fe.n_dof, nf), dtype=complex)
    full[free] = vec
    w, h = _whirl_operators(fe)
    # rigid-body modes: K v vanishes to round-off (a frequency threshold would fail on shafts
    # with very light elements, whose highest frequencies are enormous)
    k_norm = np.linalg.norm(K, np.inf) if nf else 0.0
    residual = np.abs(K @ vec).max(axis=0, initial=0.0)
    rigid = residual <= 1e-10 * k_norm * np.abs(vec).max(axis=0, initial=0.0)
    full = _split_degenerate(full, freq, rigid, w, h)
    mw = w[:, None] * full
    norm = np.real(np.sum(np.conj(full) * mw, axis=0))
    whirl = np.real(np.sum(np.conj(full) * (h @ mw), axis=0)) / norm
    if speed < 0:
        whirl = -whirl
    th = fe.dof[:, THETA]
    torsional = np.real(np.sum(np.conj(full[th]) * mw[th], axis=0)) / norm
    shapes = np.column_stack([_normalise(full[:, j]) for j in range(nf)]) if nf else full
    keep = slice(None) if n_modes is None else slice(0, n_modes)
    return BeamModes(float(speed), freq[keep], whirl[keep], torsional[keep], rigid[keep], shapes[:, keep])


def _split_degenerate(full, freq, rigid, w, h, rtol: float = 1e-7) -> np.ndarray:
    """Recombine clusters of equal frequencies into modes of definite whirl (diagonalise H in W)."""
    n = freq.shape[0]
    out = full.copy()
    j = 0
    while j < n:
        k = j + 1
        while k < n and (rigid[j] and rigid[k] or abs(freq[k] - freq[j]) <= rtol * max(freq[j], freq[k])):
            k += 1
        if k - j > 1:
            v = full[:, j:k]
            b = v.conj().T @ (w[:, None] * v)
            a = v.conj().T @ (h @ (w[:, None] * v))
            a = 0.5 * (a + a.conj().T)
            b = 0.5 * (b + b.conj().T)
            _, c = scipy.linalg.eigh(a, b)
            out[:, j:k] = v @ c
        j = k
    return out


def static_deflection(
    fe: ShaftMatrices, load: np.ndarray, supports: Mapping[int, Support | str] | None = None
) -> np.ndarray:
    """The static response K q = f with the held DOF at zero.

    Parameters
    ----------
    fe : ShaftMatrices
        The shaft (with its bearings).
    load : (n_dof,) ndarray
        Generalised forces (N, N m), e.g. from :func:`gearrotor.fe.shaft.point_load`.
    supports : mapping of int to Support, or None
        Boundary conditions by FE node.

    Returns
    -------
    (n_dof,) ndarray
        The displacements and rotations (m, rad).

    Raises
    ------
    ValueError
        If the load drives a rigid-body motion that the supports and bearings leave free. An
        unloaded free motion (the torsion of a shaft on pins under a lateral load) stays at zero.
    """
    load = np.asarray(load, dtype=float)
    if load.shape != (fe.n_dof,):
        raise ValueError(f"expected a load vector of {fe.n_dof} entries, got shape {load.shape}")
    free = _free(fe, supports)
    # Jacobi scaling (the DOF mix m and rad), then the rigid-body motions left by the supports
    # (e.g. the torsion of a pinned shaft): a load on one of them has no static answer; one
    # that leaves them unloaded has, with no motion along them.
    k = fe.K[np.ix_(free, free)]
    scale = 1.0 / np.sqrt(np.maximum(np.diag(k), np.finfo(float).tiny))
    ks = scale[:, None] * k * scale[None, :]
    fs = scale * load[free]
    w, v = scipy.linalg.eigh(ks)
    null = v[:, w <= 1e-12 * max(float(w.max(initial=0.0)), np.finfo(float).tiny)]
    if null.shape[1] and np.abs(null.T @ fs).max() > 1e-9 * max(float(np.abs(fs).max()), np.finfo(float).tiny):
        raise ValueError("the load drives a rigid-body motion the supports leave free (K is singular along it): "
                         "add supports or bearings")  # fmt: skip
    q = np.zeros(fe.n_dof)
    q[free] = scale * scipy.linalg.solve(ks + null @ null.T, fs, assume_a="sym")
    return q


__all__ = ["BeamModes", "Support", "beam_modes", "held_dofs", "static_deflection"]
