"""Write a system and its simulation options as a commented TOML file (SI numbers).

The output of :func:`dumps` is accepted unchanged by :func:`gearrotor.config.loads` and gives
back the same system (numbers are written with ``repr``, so they round-trip exactly).
"""

from __future__ import annotations

import math

import numpy as np

from ..mesh.stiffness import ISO6336, Fourier, PotentialEnergy, Table
from ..model.system import System
from ..options import SimulationOptions


#: TOML basic-string escapes; other control characters are written as \uXXXX.
_ESCAPES = {"\\": "\\\\", '"': '\\"', "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}


def _v(x) -> str:
    if isinstance(x, (bool, np.bool_)):
        return "true" if x else "false"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if isinstance(x, float):
        if math.isinf(x) or math.isnan(x):
            raise ValueError(f"cannot write {x!r} to TOML")
        return repr(float(x))  # a numpy float64 reprs as np.float64(...)
    if isinstance(x, str):
        return '"' + "".join(_ESCAPES.get(c, c if c >= " " and c != "\x7f" else f"\\u{ord(c):04x}") for c in x) + '"'
    if isinstance(x, (list, tuple)):
        return "[" + ", ".join(_v(e) for e in x) + "]"
    raise TypeError(f"cannot write {type(x).__name__} to TOML")


def _line(key: str, value, comment: str = "") -> str:
    s = f"{key} = {_v(value)}"
    return f"{s:<40} # {comment}" if comment else s


def _uniform(values) -> bool:
    return all(v == values[0] for v in values)


def _fault_lines(m) -> list[str]:
    """The tooth-wise errors and the ``[[mesh.fault]]`` tables of a mesh (docs/model.md §5)."""
    L = []
    for key in ("a", "b"):
        pe = getattr(m, f"pitch_error_{key}")
        if pe:
            L.append(_line(f"pitch_error_{key}", list(pe), f"m, cumulative pitch deviation of each tooth of gear {key}"))
        if getattr(m, f"runout_{key}"):
            L.append(_line(f"runout_{key}", getattr(m, f"runout_{key}"), f"m, runout of gear {key} on the line of action"))
            L.append(_line(f"runout_phase_{key}", getattr(m, f"runout_phase_{key}"), "rad, its phase at u = 0"))
    for f in m.faults:
        L += ["", "[[mesh.fault]]", _line("type", f.type, "crack | spall | broken"), _line("gear", f.gear),
              _line("tooth", int(f.tooth), "0 .. z - 1, in the order the teeth come into mesh")]  # fmt: skip
        if f.type == "crack":
            L += [_line("depth", f.depth, "m, crack depth q from the root circle"),
                  _line("angle", f.angle, "rad, angle nu of the crack to the tooth centre line"),
                  _line("width_fraction", f.width_fraction, "share of the face width the crack runs through")]  # fmt: skip
        elif f.type == "spall":
            L += [_line("start", f.start, "pair roll (base pitches) where the spall begins"),
                  _line("end", f.end, "pair roll (base pitches) where it ends"),
                  _line("width_fraction", f.width_fraction, "share of the face width out of contact"),
                  _line("depth", f.depth, "m, profile deviation over the spall")]  # fmt: skip
    return L


def _rolling_lines(g) -> list[str]:
    """The geometry keys of a rolling-element bearing (docs/model.md §13), all explicit."""
    n = "1.5" if g.kind == "ball" else "(10/9)"
    L = [_line("type", g.kind, "linear (kx, ky) | ball | roller: Hertz contacts of the rolling elements"),
         _line("n_elements", g.n_elements, "number of rolling elements"),
         _line("element_diameter", g.element_diameter, "m, ball or roller diameter"),
         _line("pitch_diameter", g.pitch_diameter, "m, cage (pitch) diameter"),
         _line("contact_angle", g.contact_angle, "rad"),
         _line("clearance", g.clearance, "m, diametral internal clearance (negative: preload)"),
         _line("cage_phase", g.cage_phase, "rad, angle of element 0 at inner-ring angle 0")]  # fmt: skip
    if g.contact_stiffness is not None:
        L.append(_line("contact_stiffness", g.contact_stiffness, f"N/m^{n}, one element, both races"))
    if g.kind == "ball":
        L += [_line("inner_conformity", g.inner_conformity, "groove radius / ball diameter"),
              _line("outer_conformity", g.outer_conformity, "groove radius / ball diameter")]  # fmt: skip
    if g.roller_length is not None:
        L.append(_line("roller_length", g.roller_length, "m, effective roller length"))
    L += [_line("youngs_modulus", g.youngs_modulus, "Pa, elements and races"), _line("poisson", g.poisson),
          _line("reference_load", g.reference_load, "N, load of the linear stand-in stiffness")]  # fmt: skip
    return L


def _stiffness_lines(m) -> list[str]:
    """The stiffness model of a mesh: ``stiffness = ...`` and the model's keys."""
    model = m.stiffness
    kinds = "rectangular | fourier | table | iso6336 | potential-energy"
    if model is None:
        return [_line("stiffness", "rectangular", kinds),
                _line("k_single", m.k_single, "N/m, single-pair stiffness (rectangular wave)"),
                _line("k_double", m.k_double, "N/m, double-pair stiffness")]  # fmt: skip
    L = [_line("stiffness", model.name, kinds)]
    if isinstance(model, Fourier):
        L += [_line("stiffness_mean", model.mean, "N/m, k0 of k(s) = k0 + sum a_n cos(2 pi n s) + b_n sin(2 pi n s)"),
              _line("stiffness_cos", list(model.cos), "N/m, a_n for n = 1, 2, ..."),
              _line("stiffness_sin", list(model.sin), "N/m, b_n for n = 1, 2, ...")]  # fmt: skip
    elif isinstance(model, Table):
        L += [_line("stiffness_table_s", list(model.s), "mesh positions in [0, 1), increasing"),
              _line("stiffness_table_k", list(model.k), "N/m, periodic linear interpolation")]  # fmt: skip
    elif isinstance(model, ISO6336):
        L += [_line("iso_wave", model.wave, "rectangular (c'B single, c_gamma B mean) | smooth"),
              _line("iso_smoothing", model.smoothing, "transition width of the smooth wave (fraction of a cycle)"),
              _line("iso_blank_factor", model.blank_factor, "C_R, 1 for solid gear blanks"),
              _line("iso_rack_dedendum", model.rack_dedendum, "h_fP/m of the basic rack (C_B)"),
              _line("profile_shift_a", model.profile_shift_a, "x of gear a"),
              _line("profile_shift_b", model.profile_shift_b, "x of gear b")]  # fmt: skip
    elif isinstance(model, PotentialEnergy):
        bore = ("auto" if v is None else v for v in (model.bore_diameter_a, model.bore_diameter_b))
        L += [_line("bore_diameter_a", next(bore), 'm, gear body bore; "auto": the shaft diameter'),
              _line("bore_diameter_b", next(bore), 'm, gear body bore; "auto": the shaft diameter'),
              _line("poisson_ratio", model.poisson_ratio, "nu of the gears"),
              _line("plane_strain", model.plane_strain, "wide face: E/(1 - nu^2); false: plane stress"),
              _line("profile_shift_a", model.profile_shift_a, "x of gear a"),
              _line("profile_shift_b", model.profile_shift_b, "x of gear b")]  # fmt: skip
    else:
        raise TypeError(f"cannot write the stiffness model {type(model).__name__} to TOML")
    return L


def dumps(system: System, options: SimulationOptions | None = None, header: str = "") -> str:
    """The configuration as commented TOML text.

    Parameters
    ----------
    system : System
        The system.
    options : SimulationOptions, optional
        The ``[simulation]`` table (default :class:`~gearrotor.SimulationOptions`).
    header : str
        Comment lines put first.

    Returns
    -------
    str
        TOML text, SI numbers, a comment with the unit and meaning of every key.
    """
    options = options or SimulationOptions()
    L: list[str] = []
    if header:
        L += [f"# {h}" if h else "#" for h in header.splitlines()]
    L += [
        "# gearrotor configuration. Numbers are SI (m, kg, s, N, rad); strings with units are",
        '# accepted anywhere a quantity is expected, e.g. "0.05 mm", "2000 rpm", "20 deg".',
        "# Nodes are numbered globally from 1: the first shaft's nodes first, then the next shaft's.",
        "",
        _line("name", system.name, "label of the system"),
        _line("gravity", float(system.gravity), "m/s^2 along -y; 0 switches gravity off"),
    ]
    for s in system.shafts:
        L += ["", "[[shaft]]", _line("name", s.name)]
        if _uniform(s.segment_lengths):
            L.append(_line("nodes", s.n_nodes, "number of nodes (equal segments)"))
            L.append(_line("length", float(sum(s.segment_lengths)) if s.n_nodes > 2 else s.segment_lengths[0],
                           "m, total length"))  # fmt: skip
            if s.n_nodes > 2 and sum(s.segment_lengths) / (s.n_nodes - 1) != s.segment_lengths[0]:
                L[-2:] = [_line("segment_lengths", list(s.segment_lengths), "m, one per segment")]
        else:
            L.append(_line("segment_lengths", list(s.segment_lengths), "m, one per segment"))
        for key, vals, c in (("outer_diameter", s.outer_diameters, "m"), ("inner_diameter", s.inner_diameters, "m, 0 = solid")):
            L.append(_line(key, vals[0] if _uniform(vals) else list(vals), c + (" (or one per segment)" if _uniform(vals) else "")))
        L.append(_line("damping_coefficient", s.damping_coefficient, "lambda: c = 2 lambda sqrt(k / (1/m_j + 1/m_k))"))
        L += ["[shaft.material]",
              _line("youngs_modulus", s.material.youngs_modulus, "Pa"),
              _line("shear_modulus", s.material.shear_modulus, "Pa"),
              _line("density", s.material.density, "kg/m^3")]  # fmt: skip
        if (s.model, s.beam_theory, s.fe_damping, s.shear_coefficient, s.torsion_mass) != (
                "chain", "timoshenko", "stiffness", "hutchinson", "consistent"):
            L[-4:-4] = [_line("model", s.model, "chain | fe (beam finite elements, 5 DOF per node)"),
                        _line("beam_theory", s.beam_theory, "timoshenko | euler-bernoulli (fe only)"),
                        _line("fe_damping", s.fe_damping, "stiffness (beta = 2 lambda / omega_1) | modal | none (fe only)"),
                        _line("shear_coefficient", s.shear_coefficient if isinstance(s.shear_coefficient, str)
                              else float(s.shear_coefficient), "hutchinson | cowper | kappa (fe only)"),
                        _line("torsion_mass", s.torsion_mass, "consistent | mixed | lumped (fe only)")]  # fmt: skip
    for g in system.gears:
        size = (_line("module", g.module, "m") if g.radius is None
                else _line(f"{g.radius_type}_radius", g.radius, "m (instead of module)"))  # fmt: skip
        L += ["", "[[gear]]", _line("name", g.name), _line("node", g.node, "global node number"),
              _line("teeth", g.teeth), size,
              _line("pressure_angle", g.pressure_angle, "rad (20 deg)" if abs(g.pressure_angle - math.radians(20)) < 1e-12 else "rad"),
              _line("face_width", g.face_width, "m"), _line("mass", g.mass, "kg, gear body"),
              _line("polar_inertia", g.polar_inertia, "kg m^2, gear body")]  # fmt: skip
        if g.diametral_inertia is not None:
            L.append(_line("diametral_inertia", g.diametral_inertia, "kg m^2, gear body (default polar / 2)"))
        if g.is_helical:
            L += [_line("helix_angle", g.helix_angle, "rad at the pitch circle (module, pressure_angle: transverse)"),
                  _line("hand", g.hand, "right | left (opposite hands in an external mesh)")]  # fmt: skip
        if g.material is not None:
            L += ["[gear.material]", _line("youngs_modulus", g.material.youngs_modulus, "Pa"),
                  _line("shear_modulus", g.material.shear_modulus, "Pa"), _line("density", g.material.density, "kg/m^3")]  # fmt: skip
    for d in system.disks:
        L += ["", "[[disk]]", _line("name", d.name), _line("node", d.node), _line("mass", d.mass, "kg"),
              _line("polar_inertia", d.polar_inertia, "kg m^2")]  # fmt: skip
        if d.diametral_inertia is not None:
            L.append(_line("diametral_inertia", d.diametral_inertia, "kg m^2 (default polar / 2)"))
    for b in system.bearings:
        L += ["", "[[bearing]]", _line("node", b.node, "global node number")]
        if b.name:
            L.append(_line("name", b.name))
        if b.rolling is None:
            L += [_line("kx", b.kx, "N/m"), _line("ky", b.ky, "N/m")]
        else:
            L += _rolling_lines(b.rolling)
        L += [_line("cx", b.cx, "N s/m"), _line("cy", b.cy, "N s/m")]
        if b.kz is not None:
            L.append(_line("kz", b.kz, "N/m, axial (shafts with a helical gear; default max(kx, ky))"))
        if b.cz is not None:
            L.append(_line("cz", b.cz, "N s/m, axial (default max(cx, cy))"))
    for m in system.meshes:
        L += ["", "[[mesh]]", _line("name", m.name), _line("gear_a", m.gear_a, "driving gear: its angle indexes the mesh"),
              _line("gear_b", m.gear_b),
              _line("kinematics", m.kinematics, "involute (exact, default) | paper (the seed's equations) | linear")]  # fmt: skip
        L += _stiffness_lines(m)
        L += [_line("contact_ratio", "auto" if m.contact_ratio is None else m.contact_ratio, '"auto": from the geometry'),
              _line("damping_ratio", m.damping_ratio, "xi: c_m = 2 xi sqrt(k_m m_e)"),
              _line("backlash", m.backlash, "m, nominal half backlash b0"),
              _line("gamma0", m.gamma0, "rad, direction of the centre line from gear a to gear b"),
              _line("mesh_phase", m.mesh_phase, "mesh position s0 at zero angle (fraction of a mesh cycle)")]  # fmt: skip
        if m.static_te:
            L.append(_line("static_te_amplitudes", [a for a, _ in m.static_te], "m, static TE per mesh order 1, 2, ..."))
            L.append(_line("static_te_phases", [p for _, p in m.static_te], "rad: e_s = sum A_k cos(2 pi k s + phase_k)"))
        if m.static_te_table:
            L.append(_line("static_te_table_s", [p for p, _ in m.static_te_table], "mesh positions in [0, 1)"))
            L.append(_line("static_te_table", [e for _, e in m.static_te_table], "m, static TE at those positions"))
        if system.gear(m.gear_a).is_helical:
            L.append(_line("slices", m.slices, "face-width slices of the helical mesh stiffness"))
        L += _fault_lines(m)
    for bw in system.bows:
        L += ["", "[[bow]]", _line("shaft", bw.shaft), _line("shape", bw.shape, "single-bend | double-bend | kink | custom"),
              _line("formulation", bw.formulation, "balanced (the paper's) | unbalanced (classical bowed rotor)")]  # fmt: skip
        if bw.shape != "custom" or bw.magnitude != 0.0:
            L.append(_line("magnitude", bw.magnitude, "m, largest bow radius along the shaft (half the TIR)"
                           + ("; unused by 'custom'" if bw.shape == "custom" else "")))  # fmt: skip
        L.append(_line("phase", bw.phase, "rad, in the shaft-fixed frame"))
        if bw.node is not None:
            L.append(_line("node", bw.node, "node of a kink"))
        if bw.values:
            L.append(_line("values", list(bw.values), "m, bow radius per node"))
        if bw.phases:
            L.append(_line("phases", list(bw.phases), "rad, per node"))
    for e in system.eccentricities:
        L += ["", "[[eccentricity]]", _line("node", e.node), _line("value", e.value, "m"), _line("phase", e.phase, "rad")]
    d = system.drive
    L += ["", "[drive]",
          _line("law", d.law, "torque (constant torques) | motor (T_in - slope * speed deviation) | speed (input angle held)"),
          _line("input_node", d.input_node), _line("input_speed", d.input_speed, "rad/s, nominal, counter-clockwise"),
          _line("input_torque", d.input_torque, "N m, in the direction of rotation")]  # fmt: skip
    if d.output_node is not None:
        L.append(_line("output_node", d.output_node))
    if d.output_node is not None or d.output_torque is not None:
        L.append(_line("output_torque", "auto" if d.output_torque is None else d.output_torque,
                       'N m, opposing the rotation; "auto" balances the input'))  # fmt: skip
    L.append(_line("motor_slope", d.motor_slope, "N m s/rad, for law = motor"))
    L.append(_line("speed_ramp", d.speed_ramp, "rad/s^2, nominal speed = input_speed + speed_ramp * t"))
    L.append(_line("input_inertia", d.input_inertia, "kg m^2, motor rotor at the input node"))
    L.append(_line("output_inertia", d.output_inertia, "kg m^2, load (brake) at the output node"))
    for ld in system.loads:
        L += ["", "[[load]]", _line("node", ld.node, "a further load (power take-off)")]
        if ld.torque is not None:
            L.append(_line("torque", ld.torque, "N m, opposing the rotation"))
        else:
            L.append(_line("share", ld.share, "fraction of the input power"))
        L.append(_line("inertia", ld.inertia, "kg m^2, driven machine at the node"))
        if ld.name:
            L.append(_line("name", ld.name))
    so = options.solver
    L += ["", "[simulation]",
          _line("transient", options.transient, "s, simulated and discarded first"),
          _line("duration", options.duration, "s, recorded steady state"),
          _line("sample_dt", options.sample_dt, "s, output interval"),
          _line("solver", so.method, "rk4 (fixed step) | dopri5 (adaptive)"),
          _line("dt", "auto" if so.dt is None else so.dt, 's, rk4 step; "auto" follows from the model'),
          _line("rtol", so.rtol, "dopri5 relative tolerance"), _line("atol", so.atol, "dopri5 absolute tolerance"),
          _line("locate_switches", so.locate_switches, "end steps at the mesh-stiffness jumps (keeps RK4's order)"),
          _line("locate_contacts", so.locate_contacts, "rk4: end steps at the mesh's contact changes too"),
          _line("with_velocity", options.with_velocity, "also record the velocities")]  # fmt: skip
    red = options.reduction
    if red is not None:
        cut = "auto" if red.cutoff is None else "inf" if math.isinf(red.cutoff) else f"{red.cutoff:.17g} Hz"
        L.append(f'reduction = {{cutoff = "{cut}", harmonics = {red.harmonics!r}, boundary = "{red.boundary}"}}'
                 "  # reduced-order model, docs/reduction.md")  # fmt: skip
    if options.instrumentation is not None:
        L += _instrumentation_lines(options.instrumentation, system)
    return "\n".join(L) + "\n"


#: Comments of the [[sensor]] keys.
_SENSOR_COMMENTS = {
    "node": "global node number", "bearing": "node of the bearing whose housing carries the accelerometer",
    "angle": "rad, direction from +x towards +y", "noise": "standard deviation of additive noise, in the unit",
    "snr_db": "dB, signal-to-noise ratio (instead of noise)", "mass": "kg, housing mass",
    "stiffness": "N/m, housing to ground", "damping": "N s/m, housing to ground",
    "numerator": "force (N) -> acceleration (m/s^2), polynomial in s, highest power first",
    "denominator": "polynomial in s, highest power first", "unit": "output unit",
    "pulses_per_revolution": "key pulses per revolution", "duty": "fraction of a pulse interval the pulse is high",
    "counts_per_revolution": "encoder lines (0: ideal)",
}  # fmt: skip


def _instrumentation_lines(inst, system: System) -> list[str]:
    """The [[sensor]] tables and the [acquisition] table (docs/diagnostics.md)."""
    from ..model.sensors import sensor_type

    L: list[str] = []
    for s in inst.sensors:
        kind = sensor_type(s)
        L += ["", "[[sensor]]", _line("type", kind, "probe | accelerometer | tachometer | encoder | te_encoder"),
              _line("name", s.name)]  # fmt: skip
        for key, value in vars(s).items():
            if key == "name" or value is None or value == ():
                continue
            if key == "mesh":
                L.append(_line("mesh", system.meshes[value].name, "the mesh whose gears carry the two encoders"))
                continue
            L.append(_line(key, list(value) if isinstance(value, tuple) else value, _SENSOR_COMMENTS.get(key, "")))
    L += ["", "[acquisition]",
          _line("rate", "auto" if inst.rate is None else inst.rate, 'Hz, output rate (anti-alias filtered); "auto": the result\'s'),
          _line("seed", inst.seed, "seed of the sensor noise"),
          _line("wav", inst.wav, "also write one WAV file per signal")]  # fmt: skip
    return L
