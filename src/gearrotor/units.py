"""Quantities with units at the boundary, SI floats inside.

Every value read from a configuration file or passed by a user may be a plain number (taken
as SI) or a string with a unit (``"0.05 mm"``, ``"2000 rpm"``, ``"20 deg"``). :func:`to_si`
converts it to a float in the SI unit of the expected dimension, or raises
:class:`~gearrotor.errors.ConfigError` naming the field.

pint is imported lazily, on the first string with a unit, so that importing gearrotor stays
fast.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

from .errors import ConfigError

#: SI unit of each dimension name used in the configuration schema.
SI_UNITS: dict[str, str] = {
    "length": "m",
    "mass": "kg",
    "inertia": "kg*m**2",
    "angle": "rad",
    "speed": "rad/s",
    "angular_acceleration": "rad/s**2",
    "time": "s",
    "frequency": "Hz",
    "stiffness": "N/m",
    "damping": "N*s/m",
    "torque": "N*m",
    "torsional_damping": "N*m*s/rad",
    "pressure": "Pa",
    "density": "kg/m**3",
    "acceleration": "m/s**2",
    "dimensionless": "",
}


@lru_cache(maxsize=1)
def registry():  # pragma: no cover - trivial
    """The package's pint unit registry (created on first use)."""
    import pint

    ureg = pint.UnitRegistry()
    if "rpm" not in ureg:  # newer pint defines it already
        ureg.define("rpm = revolution / minute")
    return ureg


def to_si(value: Any, dimension: str, field: str) -> float:
    """Convert ``value`` to a float in the SI unit of ``dimension``.

    Parameters
    ----------
    value : float, int or str
        A number (already SI) or a string such as ``"0.05 mm"``.
    dimension : str
        A key of :data:`SI_UNITS`.
    field : str
        The configuration path of the value, used in error messages.

    Returns
    -------
    float
        The value in SI units (rad for angles, rad/s for speeds). For a speed, rpm, rad/s and
        deg/s are rotation speeds and hertz-type units count cycles (``"1 Hz"`` is 2 pi rad/s);
        for a frequency, ``"60 rpm"`` is 1 Hz.
    """
    what = f"a number or a string with a unit of {dimension.replace('_', ' ')}"
    if isinstance(value, bool):
        raise ConfigError(field, f"expected {what}, got {value!r}")
    if isinstance(value, (int, float)):
        out = float(value)
    elif isinstance(value, str):
        out = _parse(value, dimension, field)
    else:
        raise ConfigError(
            field, f"expected {what}, got {type(value).__name__} {value!r}"
        )
    if not math.isfinite(out):
        raise ConfigError(field, f"expected a finite number, got {value!r}")
    return out


def _article(dimension: str) -> str:
    name = dimension.replace("_", " ")
    return f"{'an' if name[0] in 'aeiou' else 'a'} {name}"


def describe(dimension: str) -> str:
    """What a value of ``dimension`` must be, for error messages: 'a length (a number in m, ...)'."""
    target = SI_UNITS[dimension]
    return f"{_article(dimension)} (a number in {target or '1'}, or a string with a unit)"


def _parse(text: str, dimension: str, field: str) -> float:
    import pint

    ureg = registry()
    target = SI_UNITS[dimension]
    try:
        q = ureg.Quantity(text.strip())
    except Exception as exc:  # pint raises several types for malformed strings
        raise ConfigError(
            field, f"cannot read {text!r} as a quantity ({exc}); expected {describe(dimension)}"
        ) from None
    if not isinstance(q, pint.Quantity):  # pragma: no cover - older pint returned plain numbers
        q = ureg.Quantity(float(q))
    try:
        if dimension in ("speed", "frequency") and q.check("[frequency]"):
            # pint makes rad dimensionless, so rpm, rad/s, Hz and 1/s all have the dimension 1/time.
            # Tell them apart by their units: an angle per time (rpm, rad/s, deg/s) is a rotation
            # speed, a hertz-type unit (Hz, kHz) counts cycles (2 pi rad), plain 1/s is rad/s.
            angular = any(name == "radian" for name, _ in q.to_root_units().unit_items())
            cycles = any(name.endswith("hertz") for name, _ in q.unit_items())
            rad_s = float(q.to("1/s").magnitude)
            if dimension == "speed":
                return rad_s * 2.0 * math.pi if cycles and not angular else rad_s
            return rad_s / (2.0 * math.pi) if angular else rad_s
        return float(q.to(target).magnitude) if target else float(q.to("dimensionless").magnitude)
    except pint.DimensionalityError:
        if q.dimensionless and target and dimension != "angle":
            raise ConfigError(
                field,
                f"{text!r} has no unit: expected {_article(dimension)}, "
                f"a number in {target} or a string with a unit",
            ) from None
        raise ConfigError(
            field, f"{text!r} has the wrong unit ({q.units:~}): expected {describe(dimension)}"
        ) from None
