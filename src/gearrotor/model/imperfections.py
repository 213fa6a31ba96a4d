"""What makes a shaft run out of true: a manufactured bow and a mass eccentricity (SI units).

docs/model.md §3 (the bow's shapes and its balanced and unbalanced formulations) and §7 (the
eccentric inertia).
"""

from __future__ import annotations

from dataclasses import dataclass

#: Bow shapes of docs/model.md §3.
BOW_SHAPES = ("single-bend", "double-bend", "kink", "custom")
#: Bow formulations of docs/model.md §3.
BOW_FORMULATIONS = ("balanced", "unbalanced")


@dataclass(frozen=True)
class Bow:
    """A manufactured bow of one shaft, rotating with it.

    Parameters
    ----------
    shaft : str
        Name of the bent shaft.
    magnitude : float
        Largest bow radius abs(rho_i) along the shaft (m), half the total indicator reading.
    phase : float
        Angular position psi of the bow in the shaft-fixed frame (rad).
    shape : str
        ``"single-bend"`` (half sine between the bearings), ``"double-bend"`` (full sine),
        ``"kink"`` (one node) or ``"custom"``.
    node : int or None
        Global node of a ``"kink"``.
    values : tuple of float
        For ``"custom"``: the bow radius at each node of the shaft (m).
    phases : tuple of float
        For ``"custom"``: the phase at each node (rad); empty means ``phase`` everywhere.
    formulation : str
        ``"balanced"`` (the paper's: the mass centre stays on the bearing axis, e = rho,
        chi = psi + pi) or ``"unbalanced"`` (the classical bowed rotor: the mass follows the bow).
    """

    shaft: str
    magnitude: float
    phase: float = 0.0
    shape: str = "single-bend"
    node: int | None = None
    values: tuple[float, ...] = ()
    phases: tuple[float, ...] = ()
    formulation: str = "balanced"


@dataclass(frozen=True)
class Eccentricity:
    """A mass eccentricity (unbalance or gear mounting eccentricity) at a node.

    Parameters
    ----------
    node : int
        Global node number.
    value : float
        Offset e of the mass centre from the geometric centre (m).
    phase : float
        Angular position chi in the shaft-fixed frame (rad).
    """

    node: int
    value: float
    phase: float = 0.0


__all__ = ["Bow", "Eccentricity", "BOW_SHAPES", "BOW_FORMULATIONS"]
