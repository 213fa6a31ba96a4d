"""Is the structure held? Unsupported motions of the linearised structure, named by field.

Called when the static equilibrium cannot be solved (a singular or absurdly soft stiffness):
the null (or near-null) modes of the stiffness at the static state are attributed to the shaft
and the kind of motion that carries most of their kinetic energy, and reported as a
:class:`~gearrotor.errors.ConfigError` naming the shaft (docs/reliability.md).
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError

#: A mode is unsupported when its stiffness eigenvalue is below this fraction of the largest.
NULL_TOLERANCE = 1e-12
#: A static translation beyond this (m) means the structure is (nearly) unsupported.
ABSURD_DEFLECTION = 1.0

_KIND = {
    0: "moves freely in x: no bearing on it has a stiffness kx > 0 (or its material is far too soft)",
    1: "moves freely in y: no bearing on it has a stiffness ky > 0 (or its material is far too soft)",
    2: "turns freely: it is not joined by a mesh to the shaft of the input torque, or its torsional stiffness is 0",
    3: "tilts freely: a beam shaft needs bearings at two nodes at least",
}


def absurd_deflection(asm, q: np.ndarray) -> ConfigError | None:
    """The error that names the largest static translation of ``q`` if it exceeds :data:`ABSURD_DEFLECTION`."""
    lat = asm.dof[:, :2]
    big = np.abs(q[lat])
    if not np.all(np.isfinite(big)) or big.max(initial=0.0) <= ABSURD_DEFLECTION:
        return None
    i, c = np.unravel_index(int(np.argmax(big)), big.shape)
    si = int(asm.node_shaft[i])
    return ConfigError(f"shaft[{si}]", f"shaft {asm.shaft_names[si]!r} would deflect by {big[i, c]:.3g} m in "
                       f"{'xy'[c]} at node {i + 1} under its static load: it is held far too softly; expected "
                       "deflections well below a millimetre (check the units of its material, dimensions and "
                       "bearings)")  # fmt: skip


def unsupported_motion(asm, K: np.ndarray, free: np.ndarray) -> ConfigError | None:
    """The error that names the first unsupported (null) motion of ``K`` restricted to ``free``, or None."""
    Kf = K[np.ix_(free, free)]
    Kf = 0.5 * (Kf + Kf.T)
    M = asm.M0.toarray()[np.ix_(free, free)]
    if not np.all(np.isfinite(Kf)):
        return ConfigError("system", "the stiffness of the structure is not finite: check for extreme values "
                           "(a stiffness, modulus or length many orders of magnitude off)")  # fmt: skip
    import scipy.linalg

    try:
        lam, V = scipy.linalg.eigh(Kf, M)
    except (np.linalg.LinAlgError, ValueError):
        lam, V = np.linalg.eigh(Kf)
    big = float(np.max(np.abs(lam))) if lam.size else 0.0
    null = np.nonzero(np.abs(lam) <= NULL_TOLERANCE * max(big, 1e-300))[0]
    if null.size == 0:
        return None
    kind_of = np.zeros(asm.n_dof, dtype=np.int64)
    node_of = np.zeros(asm.n_dof, dtype=np.int64)
    for i in range(asm.n_nodes):
        for c in range(3):
            kind_of[asm.dof[i, c]], node_of[asm.dof[i, c]] = c, i
        for c in range(2):
            if asm.tilt[i, c] >= 0:
                kind_of[asm.tilt[i, c]], node_of[asm.tilt[i, c]] = 3, i
    v = V[:, null[0]]
    w = v * (M @ v)  # kinetic energy per DOF
    j = free[int(np.argmax(np.abs(w)))]
    si = int(asm.node_shaft[node_of[j]])
    return ConfigError(f"shaft[{si}]", f"shaft {asm.shaft_names[si]!r} {_KIND[int(kind_of[j])]}; the static "
                       "equilibrium has no solution (expected every shaft held by bearings and joined to the input "
                       "by meshes)")  # fmt: skip


__all__ = ["ABSURD_DEFLECTION", "NULL_TOLERANCE", "absurd_deflection", "unsupported_motion"]
