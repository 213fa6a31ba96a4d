"""The drive of a gear train: its law, input and load torques, further loads (SI units).

docs/model.md §6; :func:`rpm` converts a speed given in rev/min.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: Drive laws of docs/model.md §6.
DRIVE_LAWS = ("torque", "motor", "speed")


@dataclass(frozen=True)
class Drive:
    """Input and load torques and the drive law (docs/model.md §6).

    Parameters
    ----------
    input_node : int
        Global node carrying the input torque.
    input_speed : float
        Nominal speed of the input shaft (rad/s, > 0: counter-clockwise).
    input_torque : float
        Input torque T_in (N m), in the input shaft's direction of rotation.
    output_node : int
        Global node carrying the load torque.
    output_torque : float or None
        Load torque opposing the output shaft's rotation (N m); ``None`` balances the input
        through the gear ratios.
    law : str
        ``"torque"``, ``"motor"`` or ``"speed"``.
    motor_slope : float
        For ``"motor"``: c_d in T = T_in - c_d * (speed deviation) (N m s/rad).
    speed_ramp : float
        Nominal angular acceleration of the input shaft (rad/s^2): the nominal speed is
        input_speed + speed_ramp * t (a run-up, or a run-down if negative). With the
        ``speed`` law the input follows it exactly, with ``motor`` it is tracked through the
        slope.
    input_inertia, output_inertia : float
        Polar inertia of the motor rotor at the input node and of the load (brake, generator)
        at the output node (kg m^2), added to those nodes: the torsional boundary conditions
        of a real test rig. 0 (the paper) for none.
    """

    input_node: int
    input_speed: float
    input_torque: float = 0.0
    output_node: int | None = None
    output_torque: float | None = None
    law: str = "torque"
    motor_slope: float = 0.0
    speed_ramp: float = 0.0
    input_inertia: float = 0.0
    output_inertia: float = 0.0


@dataclass(frozen=True)
class Load:
    """A further load torque on a shaft of a gear train (a power take-off), besides the drive's output.

    A pinion driving two gears, or a train with a power take-off on an intermediate shaft, has
    one load per driven branch: the drive's ``output_node`` carries one of them, each
    :class:`Load` another (docs/model.md §6).

    Parameters
    ----------
    node : int
        Global node carrying the load torque.
    torque : float or None
        Load torque opposing the rotation of the node's shaft (N m). ``None`` takes ``share``
        of the input power.
    share : float or None
        With ``torque = None``: the fraction (0, 1] of the input power T_in abs(omega_in) that this
        load takes, T = share T_in abs(omega_in / omega_node). The drive's output then balances
        the rest (when its ``output_torque`` is ``None``).
    inertia : float
        Polar inertia of the driven machine at the node (kg m^2).
    name : str
        A label.
    """

    node: int
    torque: float | None = None
    share: float | None = None
    inertia: float = 0.0
    name: str = ""


def rpm(value: float) -> float:
    """Convert a speed in rev/min to rad/s.

    Parameters
    ----------
    value : float
        Speed (rev/min).

    Returns
    -------
    float
        The same speed (rad/s): ``value * 2 pi / 60``.
    """
    return value * 2.0 * math.pi / 60.0


__all__ = ["Drive", "Load", "DRIVE_LAWS", "rpm"]
