"""The ``[[mesh]]`` tables of a configuration: the pair, its stiffness model, static
transmission error, tooth faults and manufacturing errors (docs/model.md §5, read by
:mod:`gearrotor.config.schema`)."""

from __future__ import annotations

import math

from ..errors import ConfigError
from ..mesh.faults import FAULT_TYPES, BrokenTooth, Crack, Spall, ToothFault
from ..mesh.stiffness import ISO6336, ISO_WAVES, STIFFNESS_MODELS, Fourier, PotentialEnergy, Table
from ..model import elements as el
from ..model.elements import Mesh
from ..units import to_si
from .table import TomlTable

#: The [[mesh]] keys of each stiffness model (``stiffness = ...``).
STIFFNESS_KEYS: dict[str, tuple[str, ...]] = {
    "rectangular": ("k_single", "k_double"),
    "fourier": ("stiffness_mean", "stiffness_cos", "stiffness_sin"),
    "table": ("stiffness_table_s", "stiffness_table_k"),
    "iso6336": ("iso_wave", "iso_smoothing", "iso_blank_factor", "iso_rack_dedendum", "profile_shift_a",
                "profile_shift_b"),
    "potential-energy": ("bore_diameter_a", "bore_diameter_b", "poisson_ratio", "plane_strain", "profile_shift_a",
                         "profile_shift_b"),
}  # fmt: skip


def _stiffness(t: TomlTable):
    """The stiffness model of a [[mesh]]: (k_single, k_double, model); model None for rectangular."""
    kind = t.string("stiffness", "rectangular", choices=STIFFNESS_MODELS)
    own = STIFFNESS_KEYS[kind]
    for other, keys in STIFFNESS_KEYS.items():
        for key in keys:
            if key in t.data and key not in own:
                raise ConfigError(
                    t.field(key),
                    f"is a key of stiffness = {other!r}, but this mesh has stiffness = {kind!r}"
                    + (" (the default)" if kind == "rectangular" else "") + f", whose keys are: {', '.join(own)}",
                )
    if kind == "rectangular":
        return t.quantity("k_single", "stiffness"), t.quantity("k_double", "stiffness"), None
    if kind == "fourier":
        model = Fourier(mean=t.quantity("stiffness_mean", "stiffness"),
                        cos=t.quantity_list("stiffness_cos", "stiffness", []),
                        sin=t.quantity_list("stiffness_sin", "stiffness", []))  # fmt: skip
    elif kind == "table":
        model = Table(s=t.quantity_list("stiffness_table_s", "dimensionless"),
                      k=t.quantity_list("stiffness_table_k", "stiffness"))  # fmt: skip
    elif kind == "iso6336":
        model = ISO6336(
            wave=t.string("iso_wave", "rectangular", choices=ISO_WAVES),
            smoothing=t.quantity("iso_smoothing", "dimensionless", 0.1),
            blank_factor=t.quantity("iso_blank_factor", "dimensionless", 1.0),
            rack_dedendum=t.quantity("iso_rack_dedendum", "dimensionless", 1.25),
            profile_shift_a=t.quantity("profile_shift_a", "dimensionless", 0.0),
            profile_shift_b=t.quantity("profile_shift_b", "dimensionless", 0.0),
        )
    else:
        model = PotentialEnergy(
            bore_diameter_a=t.auto("bore_diameter_a", "length"),
            bore_diameter_b=t.auto("bore_diameter_b", "length"),
            poisson_ratio=t.quantity("poisson_ratio", "dimensionless", 0.3),
            plane_strain=t.boolean("plane_strain", True),
            profile_shift_a=t.quantity("profile_shift_a", "dimensionless", 0.0),
            profile_shift_b=t.quantity("profile_shift_b", "dimensionless", 0.0),
        )
    return None, None, model


def read_mesh(t: TomlTable, k: int) -> Mesh:
    """The ``[[mesh]]`` table number ``k`` (from 0): the :class:`~gearrotor.model.elements.Mesh`."""
    eps_v = t.auto("contact_ratio", "dimensionless")
    k_single, k_double, model = _stiffness(t)
    m = Mesh(
        gear_a=t.string("gear_a"),
        gear_b=t.string("gear_b"),
        k_single=k_single,
        k_double=k_double,
        damping_ratio=t.quantity("damping_ratio", "dimensionless", 0.07),
        backlash=t.quantity("backlash", "length"),
        kinematics=t.string("kinematics", "involute", choices=el.KINEMATICS),
        contact_ratio=eps_v,
        gamma0=t.quantity("gamma0", "angle", 0.0),
        mesh_phase=t.quantity("mesh_phase", "dimensionless", 0.0),
        static_te=_static_te(t),
        static_te_table=_static_te_table(t),
        name=t.string("name", f"mesh{k + 1}"),
        stiffness=model,
        faults=tuple(_fault(TomlTable(f, f"{t.field('fault')}[{i}]")) for i, f in enumerate(t.array("fault"))),
        pitch_error_a=t.quantity_list("pitch_error_a", "length", []),
        pitch_error_b=t.quantity_list("pitch_error_b", "length", []),
        runout_a=t.quantity("runout_a", "length", 0.0),
        runout_phase_a=t.quantity("runout_phase_a", "angle", 0.0),
        runout_b=t.quantity("runout_b", "length", 0.0),
        runout_phase_b=t.quantity("runout_phase_b", "angle", 0.0),
        slices=t.integer("slices", 32),
    )
    t.finish()
    return m


def _fault(t: TomlTable) -> ToothFault:
    """A ``[[mesh.fault]]`` table: gear, tooth, type and the type's keys (docs/model.md §5)."""
    kind = t.string("type", choices=FAULT_TYPES)
    gear = t.string("gear")
    tooth = t.integer("tooth")
    if kind == "crack":
        f = Crack(gear, tooth, depth=t.quantity("depth", "length"), angle=t.quantity("angle", "angle", math.pi / 4),
                  width_fraction=t.quantity("width_fraction", "dimensionless", 1.0))  # fmt: skip
    elif kind == "spall":
        f = Spall(gear, tooth, start=t.quantity("start", "dimensionless"), end=t.quantity("end", "dimensionless"),
                  width_fraction=t.quantity("width_fraction", "dimensionless"),
                  depth=t.quantity("depth", "length", 0.0))  # fmt: skip
    else:
        f = BrokenTooth(gear, tooth)
    t.finish()
    return f


def _static_te_table(t: TomlTable) -> tuple[tuple[float, float], ...]:
    s_pts = t.raw("static_te_table_s", [])
    e_pts = t.raw("static_te_table", [])
    if not isinstance(s_pts, list) or not isinstance(e_pts, list) or len(s_pts) != len(e_pts):
        raise ConfigError(t.field("static_te_table"), "expected two lists of equal length: mesh positions "
                          "static_te_table_s in [0, 1) and static TE values static_te_table (m)")  # fmt: skip
    s_v = [to_si(v, "dimensionless", f"{t.field('static_te_table_s')}[{i}]") for i, v in enumerate(s_pts)]
    e_v = [to_si(v, "length", f"{t.field('static_te_table')}[{i}]") for i, v in enumerate(e_pts)]
    return tuple(zip(s_v, e_v))


def _static_te(t: TomlTable) -> tuple[tuple[float, float], ...]:
    amps = t.raw("static_te_amplitudes", [])
    phases = t.raw("static_te_phases", [])
    if not isinstance(amps, list) or not isinstance(phases, list):
        raise ConfigError(t.field("static_te_amplitudes"), "expected lists: one amplitude (m) and one phase (rad) per mesh order")
    if phases and len(phases) != len(amps):
        raise ConfigError(t.field("static_te_phases"), f"expected one phase per amplitude ({len(amps)}), got {len(phases)}")
    a = [to_si(v, "length", f"{t.field('static_te_amplitudes')}[{i}]") for i, v in enumerate(amps)]
    ph = [to_si(v, "angle", f"{t.field('static_te_phases')}[{i}]") for i, v in enumerate(phases)] or [0.0] * len(a)
    return tuple(zip(a, ph))


__all__ = ["read_mesh", "STIFFNESS_KEYS"]
