"""The TOML configuration: dumps -> loads round trips, units in the file, and bad input.

Bad input that the schema itself rejects (unknown and missing keys, wrong units and types,
unknown choices, invalid TOML) is tested here; the model-level checks of System.validate, reached
through the same files, are in test_validation.py. Each test asserts the field path in the
message and that the message says what is expected.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import re
import tomllib

import pytest

import gearrotor as gr
from gearrotor import ConfigError
from gearrotor.config import dumps, from_dict, load, loads
from gearrotor.model.elements import Bow, Disk, Drive, Eccentricity, Mesh, Shaft, Material, rpm
from gearrotor.simulation import SimulationOptions
from gearrotor.solvers.base import SolverOptions


# ---------------------------------------------------------------------------------------- helpers
def _parts(path: str) -> list:
    """``"mesh[0].backlash"`` -> ``["mesh", 0, "backlash"]``."""
    out: list = []
    for token in path.split("."):
        m = re.fullmatch(r"([A-Za-z_]\w*)(?:\[(\d+)\])?", token)
        assert m, path
        out.append(m[1])
        if m[2] is not None:
            out.append(int(m[2]))
    return out


def _parent(data: dict, path: str):
    *head, last = _parts(path)
    node = data
    for p in head:
        node = node[p]
    return node, last


def set_path(data: dict, path: str, value) -> dict:
    node, last = _parent(data, path)
    node[last] = value
    return data


def del_path(data: dict, path: str) -> dict:
    node, last = _parent(data, path)
    del node[last]
    return data


def paper_dict(system: gr.System | None = None, options: SimulationOptions | None = None) -> dict:
    """The parsed TOML document of a system (default: the paper preset with a pinion bow)."""
    return tomllib.loads(dumps(system or gr.presets.paper(bow={"pinion_shaft": 0.05e-3}), options))


def config_error(data: dict) -> ConfigError:
    with pytest.raises(ConfigError) as info:
        from_dict(copy.deepcopy(data))
    return info.value


def text_error(text: str) -> ConfigError:
    with pytest.raises(ConfigError) as info:
        loads(text)
    return info.value


def _flat(x) -> list:
    if isinstance(x, (tuple, list)):
        return [y for e in x for y in _flat(e)]
    return [x]


def assert_same_system(a: gr.System, b: gr.System, rel: float = 0.0) -> None:
    if rel == 0.0:
        assert a == b
        return
    fa, fb = _flat(dataclasses.astuple(a)), _flat(dataclasses.astuple(b))
    assert len(fa) == len(fb)
    for x, y in zip(fa, fb):
        if isinstance(x, float) or isinstance(y, float):
            assert x == pytest.approx(y, rel=rel, abs=1e-300)
        else:
            assert x == y


def round_trip(system: gr.System, options: SimulationOptions | None = None):
    text = dumps(system, options)
    tomllib.loads(text)  # plain TOML, readable by any TOML reader
    system2, options2 = loads(text)
    assert system2 == system
    assert options2 == (options or SimulationOptions())
    assert dumps(system2, options2) == text  # and stable
    return text


# ---------------------------------------------------------------------------------------- systems
def _paper(**changes) -> gr.System:
    return dataclasses.replace(gr.presets.paper(), **changes)


def _hollow_stepped_shafts() -> tuple[Shaft, Shaft]:
    steel = Material()
    pinion = Shaft(
        "pinion_shaft",
        segment_lengths=(0.02, 0.035, 0.03, 0.04, 0.025, 0.03, 0.045, 0.035, 0.04),
        outer_diameters=(0.02, 0.02, 0.024, 0.024, 0.024, 0.024, 0.022, 0.02, 0.02),
        inner_diameters=(0.0, 0.004, 0.004, 0.006, 0.006, 0.006, 0.004, 0.0, 0.0),
        material=steel,
    )
    gear = Shaft.uniform("gear_shaft", 10, 0.31, 0.022, inner_diameter=0.008,
                         material=Material(2.1e11, 8.1e10, 7800.0), damping_coefficient=0.03)  # fmt: skip
    return pinion, gear


def _custom_values(n: int, peak: float) -> tuple[float, ...]:
    return tuple(peak * math.sin(math.pi * k / (n - 1)) for k in range(n))


# -------------------------------------------------------------------------------- round trips
@pytest.mark.parametrize("kinematics", ["involute", "paper", "linear"])
def test_round_trip_paper_preset_each_kinematics(kinematics):
    system = gr.presets.paper(kinematics=kinematics)
    text = round_trip(system)
    assert f'kinematics = "{kinematics}"' in text


@pytest.mark.parametrize("case", sorted(gr.presets.PAPER_CASES))
def test_round_trip_paper_bow_cases(case):
    round_trip(gr.presets.paper(bow=gr.presets.PAPER_CASES[case]))


@pytest.mark.parametrize(
    "bows",
    [
        (Bow("pinion_shaft", 0.05e-3), Bow("gear_shaft", 0.01e-3, phase=math.pi / 3)),
        (Bow("pinion_shaft", 0.03e-3, phase=1.2, shape="double-bend", formulation="unbalanced"),
         Bow("gear_shaft", 0.02e-3, phase=-0.5, shape="kink", node=15)),
        (Bow("pinion_shaft", 0.0, shape="custom", values=_custom_values(10, 0.04e-3),
             phases=tuple(0.1 * k for k in range(10))),
         Bow("gear_shaft", 0.02e-3, shape="custom", values=_custom_values(10, -0.02e-3), formulation="unbalanced")),
    ],
    ids=["single-bend", "double-bend+kink", "custom-with-phases"],
)  # fmt: skip
def test_round_trip_bows(bows):
    text = round_trip(gr.presets.paper().with_bows(*bows))
    assert text.count("[[bow]]") == 2


def test_round_trip_eccentricities_disks_stepped_hollow_shafts():
    system = _paper(
        shafts=_hollow_stepped_shafts(),
        disks=(Disk(1, 1.2, 3.1e-3, name="coupling"), Disk(11, 0.8, 1.0e-3), Disk(20, 0.0, 0.0, name="brake")),
        eccentricities=(Eccentricity(6, 10e-6, 0.3), Eccentricity(16, 5e-6), Eccentricity(3, 1e-6, -2.0)),
        bows=(Bow("pinion_shaft", 0.02e-3, phase=0.7),),
    )
    system.validate()
    text = round_trip(system)
    assert "segment_lengths = [" in text
    assert "inner_diameter = [" in text
    assert text.count("[[disk]]") == 3 and text.count("[[eccentricity]]") == 3


def test_round_trip_mesh_and_drive_variants():
    mesh = Mesh("pinion", "gear", k_single=2.5e8, k_double=4.1e8, damping_ratio=0.1, backlash=0.0,
                kinematics="linear", contact_ratio=1.55, gamma0=0.3, mesh_phase=0.25, name="")  # fmt: skip
    for drive in (
        Drive(1, rpm(3000.0), 40.0, output_node=11, output_torque=None, law="motor", motor_slope=2.5),
        Drive(1, 100.0, 0.0, output_node=None, law="speed"),
        Drive(5, 50.0, 10.0, output_node=None, output_torque=12.0),
    ):
        round_trip(_paper(meshes=(mesh,), drive=drive, gravity=0.0, name='odd "name" \\ with\nnewline'))


@pytest.mark.parametrize(
    "options",
    [
        SimulationOptions(),
        SimulationOptions(transient=0.05, duration=0.1, sample_dt=5e-6, solver=SolverOptions(dt=1.25e-6)),
        SimulationOptions(transient=0.0, duration=0.02, sample_dt=1e-5, solver=SolverOptions(dt=1e-5 / 3)),
        SimulationOptions(solver=SolverOptions("dopri5", rtol=1e-8, atol=1e-13), with_velocity=True),
        SimulationOptions(solver=SolverOptions(locate_contacts=True)),
    ],
    ids=["defaults", "dt", "dt-third", "dopri5", "located-contacts"],
)
def test_round_trip_simulation_options(options):
    text = round_trip(gr.presets.paper(), options)
    if options.solver.dt is not None:
        assert f"dt = {options.solver.dt!r}" in text


def test_dumped_text_is_commented_toml():
    text = dumps(gr.presets.paper(bow={"pinion_shaft": 0.05e-3}), header="study: pinion bow\n\nsecond line")
    doc = tomllib.loads(text)
    assert doc["mesh"][0]["contact_ratio"] == "auto" and doc["simulation"]["dt"] == "auto"
    lines = text.splitlines()
    assert lines[:3] == ["# study: pinion bow", "#", "# second line"]
    assert any(line.startswith("# gearrotor configuration. Numbers are SI (m, kg, s, N, rad)") for line in lines)
    assert any(line.startswith("# Nodes are numbered globally from 1") for line in lines)

    def comment(key: str) -> str:
        line = next(line for line in lines if line.startswith(f"{key} = "))
        assert "#" in line, line
        return line.split("#", 1)[1].strip()

    assert comment("kinematics").startswith("involute (exact, default) | paper")
    assert comment("backlash") == "m, nominal half backlash b0"
    assert comment("magnitude").startswith("m, largest bow radius")
    assert comment("law").startswith("torque (constant torques) | motor")
    assert comment("input_speed").startswith("rad/s")
    assert comment("dt").startswith("s, rk4 step")
    # every quantity in the simulation table says its unit or meaning
    sim = text.split("[simulation]")[1].strip().splitlines()
    assert all("#" in line for line in sim)


def test_load_reads_a_file(tmp_path):
    system = gr.presets.paper(bow={"gear_shaft": 0.01e-3})
    options = SimulationOptions(duration=0.1, solver=SolverOptions(dt=1.25e-6))
    path = tmp_path / "case.toml"
    path.write_text(dumps(system, options))
    assert load(path) == (system, options)
    assert load(str(path)) == (system, options)


def test_load_missing_file(tmp_path):
    path = tmp_path / "nope.toml"
    with pytest.raises(ConfigError) as info:
        load(path)
    assert str(path) in str(info.value) and "no such configuration file" in str(info.value)


# ------------------------------------------------------------------------------- units in the file
PAPER_WITH_UNITS = """
name = "paper"
gravity = "9.81 m/s**2"

[[shaft]]
name = "pinion_shaft"
nodes = 10
length = "300 mm"
outer_diameter = "20 mm"
[shaft.material]
youngs_modulus = "206 GPa"
shear_modulus = "79.2 GPa"
density = "7850 kg/m**3"

[[shaft]]
name = "gear_shaft"
nodes = 10
length = "30 cm"
outer_diameter = 0.02

[[gear]]
name = "pinion"
node = 6
teeth = 25
module = "2 mm"
pressure_angle = "20 deg"
face_width = "20 mm"
mass = "308.3 g"
polar_inertia = "0.96e-4 kg*m**2"

[[gear]]
name = "gear"
node = 16
teeth = 30
module = "2 mm"
face_width = "20 mm"
mass = 0.4439
polar_inertia = "2 kg*cm**2"

[[bearing]]
node = 2
kx = "6.56e8 N/m"
ky = "656 N/um"
cx = "1.8 kN*s/m"
cy = 1800
[[bearing]]
node = 10
kx = 6.56e8
ky = 6.56e8
cx = 1.8e3
cy = 1.8e3
[[bearing]]
node = 12
kx = 6.56e8
ky = 6.56e8
cx = 1.8e3
cy = 1.8e3
[[bearing]]
node = 20
kx = 6.56e8
ky = 6.56e8
cx = 1.8e3
cy = 1.8e3

[[mesh]]
name = "mesh"
gear_a = "pinion"
gear_b = "gear"
k_single = "2.43e8 N/m"
k_double = "4.27e8 N/m"
backlash = "40 um"

[[bow]]
shaft = "pinion_shaft"
magnitude = "0.05 mm"

[drive]
input_node = 1
input_speed = "2000 rpm"
input_torque = "50 N*m"
output_node = 11
output_torque = "60 N*m"

[simulation]
transient = "200 ms"
duration = "0.36 s"
sample_dt = "5 us"
dt = "1.25 us"
"""


def test_strings_with_units_in_the_file():
    system, options = loads(PAPER_WITH_UNITS)
    expected = gr.presets.paper(bow={"pinion_shaft": 0.05e-3})
    # the preset balances its load torque ("auto", issue 14); the file gives the same 60 N m explicitly
    expected = dataclasses.replace(expected, drive=dataclasses.replace(expected.drive, output_torque=60.0))
    assert_same_system(system, expected, rel=1e-12)
    assert system.drive.input_speed == pytest.approx(rpm(2000.0), rel=1e-14)
    assert system.meshes[0].backlash == pytest.approx(40e-6, rel=1e-14)
    assert system.gears[0].pressure_angle == pytest.approx(math.radians(20.0), rel=1e-14)
    assert options.solver.dt == pytest.approx(1.25e-6, rel=1e-12)
    assert options.transient == pytest.approx(0.2) and options.sample_dt == pytest.approx(5e-6)


def test_hz_input_speed_counts_cycles():
    data = set_path(paper_dict(), "drive.input_speed", "33.5 Hz")
    system, _ = from_dict(data)
    assert system.drive.input_speed == pytest.approx(2 * math.pi * 33.5, rel=1e-14)


# ------------------------------------------------------------------------------------ bad input
def test_unknown_key_top_level():
    err = config_error({**paper_dict(), "gravty": 9.81})
    assert err.field == "gravty"
    assert "unknown key(s) gravty at the top level" in str(err)
    assert "expected keys: name, gravity, shaft" in str(err)


@pytest.mark.parametrize(
    "table, known",
    [
        ("shaft[0]", "outer_diameter"),
        ("shaft[1].material", "youngs_modulus"),
        ("gear[1]", "polar_inertia"),
        ("bearing[3]", "kx"),
        ("mesh[0]", "backlash"),
        ("bow[0]", "magnitude"),
        ("disk[0]", "polar_inertia"),
        ("eccentricity[0]", "value"),
        ("drive", "input_speed"),
        ("simulation", "sample_dt"),
    ],
)
def test_unknown_key_inside_each_table(table, known):
    system = dataclasses.replace(
        gr.presets.paper(bow={"pinion_shaft": 0.05e-3}), disks=(Disk(1, 1.0, 1e-3),), eccentricities=(Eccentricity(6, 1e-6),)
    )
    data = paper_dict(system)
    node, last = _parent(data, f"{table}.x")
    node["stiffnes"] = 1.0
    err = config_error(data)
    assert err.field == f"{table}.stiffnes"
    assert f"unknown key(s) stiffnes in [{table}]" in str(err)
    assert "expected keys:" in str(err) and known in str(err).split("expected keys:")[1]


def test_unknown_array_of_tables_is_an_unknown_key():
    data = paper_dict()
    data["bearings"] = data.pop("bearing")
    err = config_error(data)
    assert "bearings" in str(err) and "unknown key" in str(err) and "bearing," in str(err)


@pytest.mark.parametrize(
    "path, expected",
    [
        ("drive", "a [drive] table"),
        ("drive.input_speed", "expected a speed"),
        ("drive.input_node", "expected an integer"),
        ("gear[0].teeth", "expected an integer"),
        ("gear[1].module", "expected a length"),
        ("gear[0].name", "expected a string"),
        ("gear[0].polar_inertia", "expected an inertia"),
        ("mesh[0].backlash", "expected a length"),
        ("mesh[0].k_single", "expected a stiffness"),
        ("mesh[0].gear_b", "expected a string"),
        ("shaft[1].outer_diameter", "expected a length"),
        ("shaft[0].name", "expected a string"),
        ("shaft[0].length", "expected a length"),
        ("shaft[0].nodes", "expected nodes (an integer >= 2) and length, or segment_lengths"),
        ("bearing[2].kx", "expected a stiffness"),
        ("bow[0].shaft", "expected a string"),
        ("bow[0].magnitude", "expected a length"),
    ],
)
def test_missing_key(path, expected):
    err = config_error(del_path(paper_dict(), path))
    assert err.field == path
    assert f"{path}: is missing" in str(err)
    assert expected in str(err)


@pytest.mark.parametrize(
    "path, value, expected",
    [
        ("shaft[0].length", "300 rpm", "expected a length"),  # a length given in rpm
        ("shaft[1].outer_diameter", "20 deg/s", "expected a length"),
        ("gear[0].module", "2 kg", "expected a length"),
        ("gear[0].pressure_angle", "20 mm", "expected an angle"),
        ("gear[1].mass", "0.4 m", "expected a mass"),
        ("bearing[0].kx", "6.56e8 N", "expected a stiffness"),
        ("bearing[0].cx", "1.8e3 N/m", "expected a damping"),
        ("mesh[0].backlash", "40 s", "expected a length"),
        ("mesh[0].k_double", "4.27e8 Pa", "expected a stiffness"),
        ("bow[0].magnitude", "0.05 rpm", "expected a length"),
        ("drive.input_speed", "2000 mm", "expected a speed"),
        ("drive.input_torque", "50 N", "expected a torque"),
        ("simulation.duration", "0.3 m", "expected a time"),
        ("gravity", "9.81 m/s", "expected an acceleration"),
    ],
)
def test_wrong_unit(path, value, expected):
    err = config_error(set_path(paper_dict(), path, value))
    assert err.field == path
    assert "wrong unit" in str(err)
    assert expected in str(err)


@pytest.mark.parametrize(
    "path, value, expected",
    [
        ("mesh[0].backlash", "forty microns", "expected a length"),  # a string where a number is expected
        ("mesh[0].backlash", "0.00004", "has no unit"),
        ("mesh[0].backlash", [4e-5], "expected a number or a string with a unit of length"),
        ("mesh[0].backlash", True, "expected a number or a string with a unit of length"),
        ("gear[0].node", 6.0, "expected an integer, got 6.0"),  # a float node
        ("gear[0].teeth", "25", "expected an integer"),
        ("bearing[1].node", True, "expected an integer"),
        ("shaft[0].nodes", 10.0, "expected an integer"),
        ("drive.input_node", "1", "expected an integer"),
        ("shaft[0].name", 3, "expected a string"),
        ("mesh[0].kinematics", 1, "expected a string, one of ['involute', 'paper', 'linear']"),
        ("simulation.with_velocity", "yes", "expected true or false"),
        ("simulation.locate_contacts", "yes", "expected true or false"),
        ("shaft[0].material", 7.0, "expected a table"),
        ("drive", "torque", "expected a table"),
        ("shaft[0].outer_diameter", [0.02, 0.02], "expected 9 values (one per segment)"),
        ("bow[0].values", 1e-5, "expected a list of lengths in m, one per node"),
    ],
)
def test_wrong_type(path, value, expected):
    err = config_error(set_path(paper_dict(), path, value))
    assert err.field == path or err.field.startswith(path + "[")
    assert expected in str(err)


def test_wrong_type_element_of_list():
    data = set_path(paper_dict(), "shaft[0].outer_diameter", [0.02] * 8 + ["20 kg"])
    err = config_error(data)
    assert err.field == "shaft[0].outer_diameter[8]" and "expected a length" in str(err)


def test_shaft_table_must_be_an_array_of_tables():
    data = paper_dict()
    data["shaft"] = data["shaft"][0]
    err = config_error(data)
    assert err.field == "shaft" and "expected an array of tables ([[shaft]])" in str(err)


@pytest.mark.parametrize(
    "path, value",
    [
        ("mesh[0].kinematics", "involut"),
        ("bow[0].shape", "single_bend"),
        ("bow[0].formulation", "balance"),
        ("drive.law", "torq"),
        ("simulation.solver", "rk45"),
    ],
)
def test_unknown_choice(path, value):
    err = config_error(set_path(paper_dict(), path, value))
    assert err.field == path
    assert f"unknown value {value!r}; expected one of [" in str(err)


@pytest.mark.parametrize("path", ["mesh[0].contact_ratio", "simulation.dt", "drive.output_torque"])
def test_auto_or_quantity(path):
    err = config_error(set_path(paper_dict(), path, "automatic"))
    assert err.field == path
    assert 'expected "auto" or a' in str(err)


def test_segment_lengths_and_nodes_together():
    data = set_path(paper_dict(), "shaft[0].segment_lengths", [0.1, 0.1, 0.1])
    err = config_error(data)
    assert err.field == "shaft[0].segment_lengths" and "either segment_lengths or nodes and length" in str(err)


@pytest.mark.parametrize("value", [[], 0.3, "0.3 m"])
def test_segment_lengths_must_be_a_list(value):
    data = del_path(del_path(paper_dict(), "shaft[0].nodes"), "shaft[0].length")
    err = config_error(set_path(data, "shaft[0].segment_lengths", value))
    assert err.field == "shaft[0].segment_lengths" and "expected a non-empty list of lengths" in str(err)


@pytest.mark.parametrize(
    "path, value, expected",
    [
        ("simulation.duration", 0.0, "must be a positive time"),
        ("simulation.transient", -0.1, "must be a time >= 0"),
        ("simulation.sample_dt", "-5 us", "must be a positive time"),
        ("simulation.sample_dt", 1.0, "longer than the recorded duration"),
        ("simulation.dt", -1e-6, "must be a positive time step"),
        ("simulation.dt", "3 us", "must be a whole multiple of dt"),  # 10 us samples
        ("simulation.rtol", 0.0, "must be a positive number"),
    ],
)
def test_bad_simulation_options(path, value, expected):
    err = config_error(set_path(paper_dict(), path, value))
    assert err.field == path
    assert expected in str(err)


@pytest.mark.parametrize(
    "text",
    [
        "name = 'paper\n[[shaft]]\n",  # unterminated string
        "[[shaft]\nname = 'a'\n",  # unbalanced bracket
        "gravity = = 9.81\n",
        "a = 1\na = 2\n",  # duplicate key
        "gravity = 9.81 m/s2\n",  # a unit outside a string
    ],
)
def test_invalid_toml_syntax(text):
    err = text_error(text)
    assert err.field == "file"
    assert "not valid TOML" in str(err)


def test_dumped_values_with_units_in_comments_are_readable_back():
    """A file edited by hand: a value replaced by a string with units, its comment kept."""
    text = dumps(gr.presets.paper())
    text = re.sub(r"(?m)^backlash = \S+", 'backlash = "50 um"', text)
    text = re.sub(r"(?m)^input_speed = \S+", 'input_speed = "3000 rpm"', text)
    system, _ = loads(text)
    assert system.meshes[0].backlash == pytest.approx(50e-6, rel=1e-14)
    assert system.drive.input_speed == pytest.approx(rpm(3000.0), rel=1e-14)
