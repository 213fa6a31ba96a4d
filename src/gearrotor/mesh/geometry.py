"""Spur-gear geometry (docs/model.md §5): radii, contact ratio, operating pressure angle.

All functions take and return SI values (m, rad).
"""

from __future__ import annotations

import math


def involute(angle: float) -> float:
    """Involute function inv(x) = tan(x) - x, x in rad."""
    return math.tan(angle) - angle


def pitch_radius(module: float, teeth: int) -> float:
    """Pitch radius r = m z / 2 (m)."""
    return module * teeth / 2.0


def base_radius(module: float, teeth: int, pressure_angle: float) -> float:
    """Base radius r_b = r cos(alpha0) (m)."""
    return pitch_radius(module, teeth) * math.cos(pressure_angle)


def tip_radius(module: float, teeth: int) -> float:
    """Tip radius r_t = r + m (standard addendum, m)."""
    return pitch_radius(module, teeth) + module


def base_pitch(module: float, pressure_angle: float) -> float:
    """Base pitch p_b = pi m cos(alpha0) (m)."""
    return math.pi * module * math.cos(pressure_angle)


def operating_pressure_angle(r_ba: float, r_bb: float, center_distance: float) -> float:
    """Operating pressure angle alpha with cos(alpha) = (r_ba + r_bb) / L (rad)."""
    c = (r_ba + r_bb) / center_distance
    if c >= 1.0:
        raise ValueError(
            f"centre distance {center_distance:.6g} m is not larger than the sum of the base radii "
            f"{r_ba + r_bb:.6g} m"
        )
    return math.acos(c)


def contact_ratio(
    module: float, teeth_a: int, teeth_b: int, pressure_angle: float, center_distance: float | None = None
) -> float:
    """Transverse contact ratio of an external spur pair with standard addenda.

    eps = [sqrt(r_ta^2 - r_ba^2) + sqrt(r_tb^2 - r_bb^2) - L sin(alpha)] / p_b, with alpha the
    operating pressure angle at centre distance L (default: the nominal L0 = r_a + r_b).
    """
    r_ba = base_radius(module, teeth_a, pressure_angle)
    r_bb = base_radius(module, teeth_b, pressure_angle)
    r_ta = tip_radius(module, teeth_a)
    r_tb = tip_radius(module, teeth_b)
    L = pitch_radius(module, teeth_a) + pitch_radius(module, teeth_b) if center_distance is None else center_distance
    alpha = operating_pressure_angle(r_ba, r_bb, L)
    return (
        math.sqrt(r_ta**2 - r_ba**2) + math.sqrt(r_tb**2 - r_bb**2) - L * math.sin(alpha)
    ) / base_pitch(module, pressure_angle)


def backlash_change(r_ba: float, r_bb: float, pressure_angle: float, center_distance: float) -> float:
    """Change of half backlash R (inv alpha - inv alpha0) at centre distance L (m)."""
    alpha = operating_pressure_angle(r_ba, r_bb, center_distance)
    return (r_ba + r_bb) * (involute(alpha) - involute(pressure_angle))
