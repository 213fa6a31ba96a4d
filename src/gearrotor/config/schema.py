"""The TOML configuration: reading (strict, with field-named errors) and writing (commented).

A configuration holds a system and its simulation options. Numbers are SI; strings with units
are accepted wherever a quantity is expected (``"0.05 mm"``, ``"2000 rpm"``, ``"20 deg"``).
Unknown keys, missing keys, wrong units and bad values raise
:class:`~gearrotor.errors.ConfigError` naming the field.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import replace
from pathlib import Path

from ..errors import ConfigError
from ..model import elements as el
from ..model.elements import Bearing, Bow, Disk, Drive, Eccentricity, Gear, Load, Material, Shaft
from ..model.checks import HANDS
from ..model.sensors import (ACCELERATION_UNITS, SENSOR_TYPES, TE_UNITS, Encoder, HousingAccelerometer,
                             Instrumentation, Probe, Tachometer, TransmissionErrorEncoder)  # fmt: skip
from ..model.rolling import DESIGNATIONS, RollingBearing
from ..model.system import System
from ..options import BOUNDARIES, HARMONICS, Reduction
from ..options import SimulationOptions
from ..solvers.base import SOLVERS, SolverOptions, step_grid
from ..units import describe as _expected
from ..units import to_si
from .mesh_tables import read_mesh
from .table import REQUIRED, TomlTable


def _shaft(t: TomlTable) -> Shaft:
    name = t.string("name")
    t.known += ["nodes", "length", "segment_lengths"]
    if "segment_lengths" in t.data:
        lengths_raw = t.raw("segment_lengths")
        if not isinstance(lengths_raw, list) or not lengths_raw:
            raise ConfigError(
                t.field("segment_lengths"), f"expected a non-empty list of lengths in m, got {lengths_raw!r}"
            )
        if "nodes" in t.data or "length" in t.data:
            raise ConfigError(t.field("segment_lengths"), "give either segment_lengths or nodes and length, not both")
        lengths = tuple(to_si(x, "length", f"{t.field('segment_lengths')}[{i}]") for i, x in enumerate(lengths_raw))
        for i, x in enumerate(lengths):
            if not x > 0:
                raise ConfigError(f"{t.field('segment_lengths')}[{i}]", f"must be a positive length in m, got {x!r}")
    else:
        if "nodes" not in t.data:
            raise ConfigError(
                t.field("nodes"), "is missing: expected nodes (an integer >= 2) and length, or segment_lengths"
            )
        n = t.integer("nodes")
        if n < 2:
            raise ConfigError(t.field("nodes"), f"a shaft needs at least 2 nodes, got {n!r}")
        length = t.quantity("length", "length")
        if not length > 0:
            raise ConfigError(t.field("length"), f"must be a positive length in m, got {length!r}")
        lengths = (length / (n - 1),) * (n - 1)
    ns = len(lengths)
    d = t.quantities("outer_diameter", "length", ns)
    di = t.quantities("inner_diameter", "length", ns, 0.0)
    lam = t.quantity("damping_coefficient", "dimensionless", 0.025)
    mat = _material(TomlTable(t.raw("material", {}), t.field("material")))
    model = t.string("model", "chain", el.SHAFT_MODELS)
    theory = t.string("beam_theory", "timoshenko", el.BEAM_THEORIES)
    fe_damping = t.string("fe_damping", "stiffness", el.FE_DAMPING)
    kappa = _shear_coefficient(t)
    torsion_mass = t.string("torsion_mass", "consistent", el.TORSION_MASSES)
    t.finish()
    return Shaft(name, lengths, d, di, mat, lam, model=model, beam_theory=theory, fe_damping=fe_damping,
                 shear_coefficient=kappa, torsion_mass=torsion_mass)  # fmt: skip


def _material(m: TomlTable) -> Material:
    mat = Material(
        youngs_modulus=m.quantity("youngs_modulus", "pressure", 2.06e11),
        shear_modulus=m.quantity("shear_modulus", "pressure", 7.92e10),
        density=m.quantity("density", "density", 7850.0),
    )
    m.finish()
    return mat


def _shear_coefficient(t: TomlTable) -> str | float:
    """``shear_coefficient``: "hutchinson" (default), "cowper" or a number kappa > 0."""
    v = t.raw("shear_coefficient", "hutchinson")
    if isinstance(v, str):
        if v not in el.SHEAR_COEFFICIENTS:
            raise ConfigError(t.field("shear_coefficient"),
                              f"unknown value {v!r}; expected one of {list(el.SHEAR_COEFFICIENTS)} or a number > 0")  # fmt: skip
        return v
    k = to_si(v, "dimensionless", t.field("shear_coefficient"))
    if not (math.isfinite(k) and k > 0):
        raise ConfigError(t.field("shear_coefficient"), f"must be a number > 0 or a name, got {v!r}")
    return k


def _gear(t: TomlTable) -> Gear:
    name, node, teeth = t.string("name"), t.integer("node"), t.integer("teeth")
    t.known += ["module", "pitch_radius", "base_radius"]
    given = [k for k in ("module", "pitch_radius", "base_radius") if k in t.data]
    if len(given) != 1:
        what = "is missing" if not given else f"is given {len(given)} ways ({', '.join(given)})"
        raise ConfigError(t.field(given[-1] if given else "module"),
                          f"{what}: expected {_expected('length')} as exactly one of module, pitch_radius "
                          "or base_radius")  # fmt: skip
    module = t.quantity("module", "length") if given[0] == "module" else None
    radius = None if module is not None else t.quantity(given[0], "length")
    material = None
    if "material" in t.data:
        material = _material(TomlTable(t.raw("material"), t.field("material")))
    else:
        t.known.append("material")
    g = Gear(
        name=name,
        node=node,
        teeth=teeth,
        module=module,
        pressure_angle=t.quantity("pressure_angle", "angle", math.radians(20.0)),
        face_width=t.quantity("face_width", "length"),
        mass=t.quantity("mass", "mass"),
        polar_inertia=t.quantity("polar_inertia", "inertia"),
        radius=radius,
        radius_type="base" if given[0] == "base_radius" else "pitch",
        diametral_inertia=t.quantity("diametral_inertia", "inertia", None),
        material=material,
        helix_angle=t.quantity("helix_angle", "angle", 0.0),
        hand=t.string("hand", "right", choices=HANDS),
    )
    t.finish()
    return g


def _disk(t: TomlTable) -> Disk:
    d = Disk(node=t.integer("node"), mass=t.quantity("mass", "mass"), polar_inertia=t.quantity("polar_inertia", "inertia"),
             name=t.string("name", ""), diametral_inertia=t.quantity("diametral_inertia", "inertia", None))  # fmt: skip
    t.finish()
    return d


#: ``[[bearing]] type``: a linear bearing (kx, ky) or a rolling-element one (docs/model.md §13).
BEARING_TYPES = ("linear", "ball", "roller")


def _bearing(t: TomlTable) -> Bearing:
    node = t.integer("node")
    kind = t.string("type", "linear", BEARING_TYPES)
    name = t.string("name", "")
    cx, cy = t.quantity("cx", "damping", 0.0), t.quantity("cy", "damping", 0.0)
    kz, cz = t.quantity("kz", "stiffness", None), t.quantity("cz", "damping", None)
    if kind == "linear":
        b = Bearing(node=node, kx=t.quantity("kx", "stiffness"), ky=t.quantity("ky", "stiffness"), cx=cx, cy=cy,
                    name=name, kz=kz, cz=cz)  # fmt: skip
    else:
        b = replace(Bearing.rolling_element(node, _rolling(t, kind), cx, cy, name), kz=kz, cz=cz)
    t.finish()
    return b


def _rolling(t: TomlTable, kind: str) -> RollingBearing:
    """The geometry of a ball or roller bearing: a ``designation`` of :data:`DESIGNATIONS`
    (nominal) with any key given replacing its value, or the explicit keys."""
    designation = t.string("designation", "")
    keys = {"element_diameter": "length", "pitch_diameter": "length", "contact_angle": "angle", "clearance": "length",
            "roller_length": "length", "cage_phase": "angle", "youngs_modulus": "pressure", "reference_load": "force",
            "contact_stiffness": f"{kind}_contact_stiffness"}  # fmt: skip
    given = {}
    n = t.integer("n_elements", None)
    if n is not None:
        given["n_elements"] = n
    for key, dim in keys.items():
        v = t.quantity(key, dim, None)
        if v is not None:
            given[key] = v
    for key in ("inner_conformity", "outer_conformity", "poisson"):
        v = t.quantity(key, "dimensionless", None)
        if v is not None:
            given[key] = v
    if designation:
        if designation not in DESIGNATIONS:
            raise ConfigError(t.field("designation"), f"unknown bearing {designation!r}; expected one of "
                              f"{sorted(DESIGNATIONS)} or the explicit geometry keys")  # fmt: skip
        geo = RollingBearing.designation(designation, **given)
        if geo.kind != kind:
            raise ConfigError(t.field("type"), f"bearing {designation} is a {geo.kind} bearing, got type = {kind!r}")
        return geo
    for key in ("n_elements", "element_diameter", "pitch_diameter"):
        if key not in given:
            raise ConfigError(t.field(key), f"is missing: a {kind} bearing needs a designation (one of "
                              f"{sorted(DESIGNATIONS)}) or n_elements, element_diameter and pitch_diameter")  # fmt: skip
    return RollingBearing(kind=kind, **given)


def _bow(t: TomlTable) -> Bow:
    shape = t.string("shape", "single-bend", choices=el.BOW_SHAPES)
    values = t.raw("values", [])
    phases = t.raw("phases", [])
    for key, v, what in (("values", values, "lengths in m"), ("phases", phases, "angles in rad")):
        if not isinstance(v, list):
            raise ConfigError(t.field(key), f"expected a list of {what}, one per node of the shaft, got {v!r}")
    b = Bow(
        shaft=t.string("shaft"),
        magnitude=t.quantity("magnitude", "length", 0.0 if shape == "custom" else REQUIRED),
        phase=t.quantity("phase", "angle", 0.0),
        shape=shape,
        node=t.integer("node", None),
        values=tuple(to_si(v, "length", f"{t.field('values')}[{i}]") for i, v in enumerate(values)),
        phases=tuple(to_si(v, "angle", f"{t.field('phases')}[{i}]") for i, v in enumerate(phases)),
        formulation=t.string("formulation", "balanced", choices=el.BOW_FORMULATIONS),
    )
    t.finish()
    return b


def _eccentricity(t: TomlTable) -> Eccentricity:
    e = Eccentricity(node=t.integer("node"), value=t.quantity("value", "length"), phase=t.quantity("phase", "angle", 0.0))
    t.finish()
    return e


def _drive(t: TomlTable) -> Drive:
    d = Drive(
        law=t.string("law", "torque", choices=el.DRIVE_LAWS),
        input_node=t.integer("input_node"),
        input_speed=t.quantity("input_speed", "speed"),
        input_torque=t.quantity("input_torque", "torque", 0.0),
        output_node=t.integer("output_node", None),
        output_torque=t.auto("output_torque", "torque"),
        motor_slope=t.quantity("motor_slope", "torsional_damping", 0.0),
        speed_ramp=t.quantity("speed_ramp", "angular_acceleration", 0.0),
        input_inertia=t.quantity("input_inertia", "inertia", 0.0),
        output_inertia=t.quantity("output_inertia", "inertia", 0.0),
    )
    t.finish()
    return d


def _load(t: TomlTable) -> Load:
    """``[[load]]``: a further load torque (a power take-off) at ``node``: ``torque`` (N m) or
    ``share`` (a fraction of the input power)."""
    ld = Load(
        node=t.integer("node"),
        torque=t.quantity("torque", "torque", None),
        share=t.quantity("share", "dimensionless", None),
        inertia=t.quantity("inertia", "inertia", 0.0),
        name=t.string("name", ""),
    )
    t.finish()
    return ld


def _reduction(t: TomlTable) -> Reduction | None:
    """``reduction = "none" | "auto" | {cutoff = "5 kHz", harmonics = 6, boundary = "nonlinear"}``
    (docs/reduction.md)."""
    v = t.raw("reduction", "none", "'none', 'auto' or a table {cutoff, harmonics, boundary}")
    field = t.field("reduction")
    if isinstance(v, str):
        if v not in ("none", "auto"):
            raise ConfigError(field, f"unknown value {v!r}; expected 'none', 'auto' or a table {{cutoff, boundary}}")
        return None if v == "none" else Reduction()
    r = TomlTable(v, field)
    cutoff = r.raw("cutoff", "auto", "a frequency, 'auto' or 'inf'")
    if cutoff in ("auto", "inf"):
        cutoff = None if cutoff == "auto" else math.inf
    else:
        cutoff = to_si(cutoff, "frequency", r.field("cutoff"))
    harmonics = r.quantity("harmonics", "dimensionless", HARMONICS)
    boundary = r.string("boundary", "nonlinear", choices=BOUNDARIES)
    r.finish()
    try:
        return Reduction(cutoff=cutoff, harmonics=harmonics, boundary=boundary)
    except ConfigError as e:
        raise ConfigError(f"{t.path}.{e.field}" if t.path else e.field, e.message) from None


def _simulation(t: TomlTable) -> SimulationOptions:
    solver = SolverOptions(
        method=t.string("solver", "rk4", choices=SOLVERS),
        dt=t.auto("dt", "time"),
        rtol=t.quantity("rtol", "dimensionless", 1e-7),
        atol=t.quantity("atol", "dimensionless", 1e-12),
        locate_switches=t.boolean("locate_switches", True),
        locate_contacts=t.boolean("locate_contacts", False),
    )
    opt = SimulationOptions(
        transient=t.quantity("transient", "time", 0.2),
        duration=t.quantity("duration", "time", 0.36),
        sample_dt=t.quantity("sample_dt", "time", SimulationOptions.sample_dt),
        solver=solver,
        with_velocity=t.boolean("with_velocity", False),
        reduction=_reduction(t),
    )
    t.finish()
    if solver.dt is not None:
        step_grid(solver.dt, opt.sample_dt)  # one of dt and the output interval a whole multiple of the other
    return opt


def _sensor(t: TomlTable, system: System):
    """One ``[[sensor]]`` table (docs/diagnostics.md, "Sensors")."""
    kind = t.string("type", choices=tuple(SENSOR_TYPES))
    name = t.string("name")

    def noise() -> dict:
        return {"noise": t.quantity("noise", "dimensionless", None), "snr_db": t.quantity("snr_db", "dimensionless", None)}

    if kind == "probe":
        s = Probe(name, t.integer("node"), t.quantity("angle", "angle", 0.0), **noise())
    elif kind == "accelerometer":
        s = HousingAccelerometer(name, t.integer("bearing"), t.quantity("angle", "angle", 0.0),
                                 mass=t.quantity("mass", "mass", None), stiffness=t.quantity("stiffness", "stiffness", None),
                                 damping=t.quantity("damping", "damping", None),
                                 numerator=t.quantity_list("numerator", "dimensionless", []),
                                 denominator=t.quantity_list("denominator", "dimensionless", []),
                                 unit=t.string("unit", "m/s^2", choices=ACCELERATION_UNITS), **noise())  # fmt: skip
    elif kind == "tachometer":
        s = Tachometer(name, t.integer("node"), t.integer("pulses_per_revolution", 1),
                       t.quantity("duty", "dimensionless", 0.05))  # fmt: skip
    elif kind == "encoder":
        s = Encoder(name, t.integer("node"), t.integer("counts_per_revolution", 0))
    else:
        names = [m.name for m in system.meshes]
        mesh = t.raw("mesh", names[0] if names else 0, f"a mesh name, one of {names}")
        if isinstance(mesh, str):
            if mesh not in names:
                raise ConfigError(t.field("mesh"), f"unknown mesh {mesh!r}; expected one of {names}")
            mesh = names.index(mesh)
        s = TransmissionErrorEncoder(name, mesh, t.string("unit", "rad", choices=TE_UNITS),
                                     t.integer("counts_per_revolution", 0))  # fmt: skip
    t.finish()
    try:
        s.validate(t.path)
    except ConfigError as e:
        raise ConfigError(e.field, e.message) from None
    node = getattr(s, "node", None)
    if node is not None and node > system.n_nodes:
        raise ConfigError(t.field("node"), f"node {node} does not exist: expected 1..{system.n_nodes}")
    if isinstance(s, HousingAccelerometer) and s.bearing not in [b.node for b in system.bearings]:
        raise ConfigError(t.field("bearing"), f"no bearing at node {s.bearing}; expected one of "
                                              f"{[b.node for b in system.bearings]}")  # fmt: skip
    if isinstance(s, TransmissionErrorEncoder) and s.mesh >= len(system.meshes):
        raise ConfigError(t.field("mesh"), f"mesh index {s.mesh} is out of range 0..{len(system.meshes) - 1}")
    return s


def _instrumentation(sensors: tuple, t: TomlTable) -> Instrumentation | None:
    """The ``[acquisition]`` table with the sensors; None if there is neither."""
    rate = t.auto("rate", "frequency")
    seed = t.integer("seed", 0)
    wav = t.boolean("wav", False)
    t.finish()
    if not sensors and (rate, seed, wav) == (None, 0, False):
        return None
    return Instrumentation(sensors, rate, seed, wav)


def from_dict(data: dict) -> tuple[System, SimulationOptions]:
    """Build (system, options) from a parsed TOML document; validate the system.

    Parameters
    ----------
    data : dict
        The document, as :mod:`tomllib` reads it (numbers SI, strings with units accepted).

    Returns
    -------
    (System, SimulationOptions)
        The validated system and its simulation options.
    """
    top = TomlTable(data, "")
    name = top.string("name", "")
    gravity = top.quantity("gravity", "acceleration", 9.81)
    shafts = tuple(_shaft(TomlTable(s, f"shaft[{i}]")) for i, s in enumerate(top.array("shaft")))
    gears = tuple(_gear(TomlTable(s, f"gear[{i}]")) for i, s in enumerate(top.array("gear")))
    disks = tuple(_disk(TomlTable(s, f"disk[{i}]")) for i, s in enumerate(top.array("disk")))
    bearings = tuple(_bearing(TomlTable(s, f"bearing[{i}]")) for i, s in enumerate(top.array("bearing")))
    meshes = tuple(read_mesh(TomlTable(s, f"mesh[{i}]"), i) for i, s in enumerate(top.array("mesh")))
    bows = tuple(_bow(TomlTable(s, f"bow[{i}]")) for i, s in enumerate(top.array("bow")))
    eccs = tuple(_eccentricity(TomlTable(s, f"eccentricity[{i}]")) for i, s in enumerate(top.array("eccentricity")))
    drive = _drive(TomlTable(top.raw("drive", expected="a [drive] table"), "drive"))
    extra_loads = tuple(_load(TomlTable(s, f"load[{i}]")) for i, s in enumerate(top.array("load")))
    options = _simulation(TomlTable(top.raw("simulation", {}), "simulation"))
    sensor_tables = top.array("sensor")
    acquisition = TomlTable(top.raw("acquisition", {}), "acquisition")
    top.finish()
    system = System(shafts, gears, bearings, meshes, drive, disks=disks, bows=bows, eccentricities=eccs,
                    gravity=gravity, name=name, loads=extra_loads)  # fmt: skip
    system.validate()
    sensors = tuple(_sensor(TomlTable(s, f"sensor[{i}]"), system) for i, s in enumerate(sensor_tables))
    inst = _instrumentation(sensors, acquisition)
    if inst is not None:
        options = replace(options, instrumentation=inst)
    return system, options


def loads(text: str) -> tuple[System, SimulationOptions]:
    """Parse TOML text into (system, options), as :func:`load` does a file.

    Parameters
    ----------
    text : str
        The configuration (the format of ``gearrotor config paper``).

    Returns
    -------
    (System, SimulationOptions)
        The validated system and its simulation options.
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError("file", f"not valid TOML: {exc}") from None
    except RecursionError:  # tomllib recurses once per level of nested inline tables or arrays
        raise ConfigError("file", "not a configuration: tables or arrays nested too deeply to read") from None
    return from_dict(data)


def read_text(path: Path) -> str:
    """The text of a configuration file (UTF-8); a binary or UTF-16 file raises :class:`ConfigError`."""
    raw = path.read_bytes()
    if raw[:2] in (b"\xff\xfe", b"\xfe\xff") or (len(raw) > 1 and b"\x00" in raw[:200]):
        raise ConfigError(str(path), "not a UTF-8 text file (UTF-16 or binary): expected a TOML file in UTF-8, "
                                     "e.g. as written by 'gearrotor config'")  # fmt: skip
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ConfigError(str(path), f"not a UTF-8 text file (byte {exc.start}: {raw[exc.start:exc.start + 1]!r}): "
                                     "expected a TOML file in UTF-8")  # fmt: skip


def load(path: str | Path) -> tuple[System, SimulationOptions]:
    """Read a configuration file (TOML; numbers SI, strings with units accepted).

    Parameters
    ----------
    path : path-like
        The file.

    Returns
    -------
    (System, SimulationOptions)
        The validated system and the options of its ``[simulation]`` table.

    Raises
    ------
    ConfigError
        Naming the field that is unknown, missing or wrong, before anything runs.
    """
    path = Path(path)
    if not path.is_file():
        raise ConfigError(str(path), "no such configuration file")
    return loads(read_text(path))
