"""Plausibility of a valid system: values that run, but are most likely a unit slip.

A backlash of 40 m (``40`` meant in µm), a module of 2 m, a stiffness given in N/mm, an
inertia in kg mm² or a mass in g all pass :meth:`System.validate` (they are positive finite
numbers) and give a run that finishes with a wrong answer. :func:`plausibility_warnings`
lists such values, each with its field, what was found and the usual range;
:func:`check_plausibility` issues them as :class:`PlausibilityWarning` or, with
``strict=True``, raises the first as :class:`~gearrotor.errors.ConfigError` (the CLI's
``--strict``). The ranges are wide (a factor of about 100 around common gear-rotor values,
docs/reliability.md): a warning means "check the unit", not "wrong".
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..errors import ConfigError

if TYPE_CHECKING:  # pragma: no cover
    from .system import System


class PlausibilityWarning(UserWarning):
    """A value of a valid system is outside its usual range (probably a unit slip)."""


@dataclass(frozen=True)
class Finding:
    """One implausible value.

    Parameters
    ----------
    field : str
        The configuration path, e.g. ``"mesh[0].backlash"``.
    message : str
        The value, the usual range, and the likely slip.
    """

    field: str
    message: str

    def __str__(self) -> str:
        return f"{self.field}: {self.message}"


#: Usual ranges (SI): (low, high, unit printed, hint). 0 is always allowed where validation allows it.
RANGES: dict[str, tuple[float, float, str, str]] = {
    "backlash": (0.0, 2e-3, "m", "a half backlash is usually 5-500 µm; write e.g. '40 um'"),
    "module": (2e-4, 0.05, "m", "a module is usually 0.5-25 mm; write e.g. '2 mm'"),
    "diameter": (1e-3, 2.0, "m", "a shaft diameter is usually 5 mm-1 m; write e.g. '20 mm'"),
    "length": (1e-3, 20.0, "m", "a shaft segment is usually 1 mm-5 m; write e.g. '30 mm'"),
    "face_width": (5e-4, 1.0, "m", "a face width is usually 2-500 mm; write e.g. '20 mm'"),
    "bearing_stiffness": (1e6, 1e11, "N/m", "a bearing stiffness is usually 1e6-1e10 N/m (N/mm is 1000 times "
                                            "smaller: write e.g. '6.56e5 N/mm')"),
    "mesh_stiffness": (5e6, 1e11, "N/m", "a mesh stiffness is usually 1e7-1e10 N/m (N/mm is 1000 times smaller: "
                                         "write e.g. '2.43e5 N/mm')"),
    "youngs_modulus": (1e9, 1e12, "Pa", "a Young's modulus is usually 10-400 GPa; write e.g. '206 GPa'"),
    "shear_modulus": (5e8, 5e11, "Pa", "a shear modulus is usually 5-160 GPa; write e.g. '79.2 GPa'"),
    "density": (100.0, 3e4, "kg/m^3", "a density is usually 1000-20000 kg/m^3; write e.g. '7.85 g/cm**3'"),
    "input_speed": (0.1, 2e4, "rad/s", "an input speed is usually 1-100000 rpm; write e.g. '2000 rpm'"),
}

#: Largest factor between a gear's mass (or inertia) and that of a solid steel disk of its pitch
#: circle and face width (kg, or kg m^2) before it is reported (a mass in g is 1000 times larger).
DISK_FACTOR = 30.0


def plausibility_warnings(system: "System") -> list[Finding]:
    """The values of ``system`` (valid) that are outside their usual range; see :data:`RANGES`."""
    out: list[Finding] = []

    def check(value: float, kind: str, field: str) -> None:
        lo, hi, unit, hint = RANGES[kind]
        if value != 0 and not lo <= abs(value) <= hi:
            side = "above" if abs(value) > hi else "below"
            out.append(Finding(field, f"{value:.4g} {unit} is {side} the usual range {lo:.3g}..{hi:.3g} {unit} "
                                      f"(a unit slip?): {hint}"))  # fmt: skip

    for i, s in enumerate(system.shafts):
        p = f"shaft[{i}]"
        for j, d in enumerate(s.outer_diameters):
            check(d, "diameter", f"{p}.outer_diameter" if len(set(s.outer_diameters)) == 1 else f"{p}.outer_diameter[{j}]")
            if len(set(s.outer_diameters)) == 1:
                break
        for j, length in enumerate(s.segment_lengths):
            uniform = len(set(s.segment_lengths)) == 1
            check(length, "length", f"{p}.length" if uniform else f"{p}.segment_lengths[{j}]")
            if uniform:
                break
        check(s.material.youngs_modulus, "youngs_modulus", f"{p}.material.youngs_modulus")
        check(s.material.shear_modulus, "shear_modulus", f"{p}.material.shear_modulus")
        check(s.material.density, "density", f"{p}.material.density")
    for i, g in enumerate(system.gears):
        p = f"gear[{i}]"
        check(g.module, "module", f"{p}.module")
        check(g.face_width, "face_width", f"{p}.face_width")
        r = g.pitch_radius
        rho = system.shafts[system.shaft_of_node(g.node)].material.density or 7850.0
        m_disk = rho * math.pi * r * r * g.face_width
        j_disk = 0.5 * m_disk * r * r
        for key, value, ref, unit, slip in (("mass", g.mass, m_disk, "kg", "a mass in g"),
                                            ("polar_inertia", g.polar_inertia, j_disk, "kg m^2", "an inertia in kg mm^2 "
                                             "or kg cm^2")):  # fmt: skip
            if value > 0 and ref > 0 and not 1 / DISK_FACTOR <= value / ref <= DISK_FACTOR:
                out.append(Finding(f"{p}.{key}", f"{value:.4g} {unit} is {value / ref:.3g} times that of a solid disk "
                                                 f"of the gear's pitch diameter and face width ({ref:.3g} {unit}): "
                                                 f"{slip}? Write the unit, e.g. '{ref:.3g} {unit.replace(' ', '*')}'"))
    for i, b in enumerate(system.bearings):
        for key in ("kx", "ky"):
            check(getattr(b, key), "bearing_stiffness", f"bearing[{i}].{key}")
    for i, m in enumerate(system.meshes):
        p = f"mesh[{i}]"
        check(m.backlash, "backlash", f"{p}.backlash")
        for key in ("k_single", "k_double"):
            if getattr(m, key) is not None:
                check(getattr(m, key), "mesh_stiffness", f"{p}.{key}")
    check(system.drive.input_speed, "input_speed", "drive.input_speed")
    d = system.drive
    if d.law == "torque" and d.output_node is None and d.input_torque > 0:
        out.append(Finding("drive.input_torque", f"{d.input_torque:.4g} N m with law = 'torque' and no output_node: "
                                                 "nothing balances it and the train accelerates; expected an "
                                                 "output_node (with output_torque = \"auto\") or law = 'speed'"))
    return out


def check_plausibility(system: "System", strict: bool = False) -> list[Finding]:
    """Warn about (or, with ``strict``, refuse) the implausible values of ``system``.

    Parameters
    ----------
    system : System
        A valid system.
    strict : bool
        Raise the first finding as :class:`~gearrotor.errors.ConfigError` instead of warning.

    Returns
    -------
    list of Finding
        What was found (each also issued as a :class:`PlausibilityWarning` unless ``strict``).
    """
    found = plausibility_warnings(system)
    if strict and found:
        first = found[0]
        more = f" (and {len(found) - 1} more)" if len(found) > 1 else ""
        raise ConfigError(first.field, f"{first.message}{more} [refused by --strict]")
    for f in found:
        warnings.warn(str(f), PlausibilityWarning, stacklevel=2)
    return found


__all__ = ["Finding", "PlausibilityWarning", "plausibility_warnings", "check_plausibility", "RANGES"]
