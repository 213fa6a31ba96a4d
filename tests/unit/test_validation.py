"""Model-level checks (System.validate): each bad input stops with one ConfigError naming the field.

Every class of bad input is reached through a configuration file (the field path in the message
is then the path in the file) and, where it can be built in Python, through ``System.validate``.
The schema-level checks (unknown and missing keys, units, types, TOML) are in test_config.py.
"""

from __future__ import annotations

import dataclasses
import math
import time

import pytest

import gearrotor as gr
from gearrotor import ConfigError
from gearrotor.config import from_dict
from gearrotor.model.elements import Bearing, Bow, Disk, Drive, Eccentricity, Gear, Mesh, Shaft
from gearrotor.solvers.base import SolverOptions

from .test_config import config_error, del_path, paper_dict, set_path


def full_dict() -> dict:
    """The paper preset with a pinion bow, a disk and an eccentricity, as a parsed TOML document."""
    system = dataclasses.replace(
        gr.presets.paper(bow={"pinion_shaft": 0.05e-3}),
        disks=(Disk(1, 1.0, 1e-3, name="coupling"),),
        eccentricities=(Eccentricity(6, 1e-6, 0.5),),
    )
    return paper_dict(system)


def validate_error(system: gr.System) -> ConfigError:
    with pytest.raises(ConfigError) as info:
        system.validate()
    return info.value


def _paper(**changes) -> gr.System:
    return dataclasses.replace(gr.presets.paper(), **changes)


def _replace_gear(index: int, **changes) -> gr.System:
    gears = list(gr.presets.paper().gears)
    gears[index] = dataclasses.replace(gears[index], **changes)
    return _paper(gears=tuple(gears))


def _replace_mesh(**changes) -> gr.System:
    return _paper(meshes=(dataclasses.replace(gr.presets.paper().meshes[0], **changes),))


# ------------------------------------------------------------------------------------ the base
@pytest.mark.parametrize("kinematics", ["involute", "paper", "linear"])
@pytest.mark.parametrize("case", sorted(gr.presets.PAPER_CASES))
def test_presets_are_valid(case, kinematics):
    system = gr.presets.paper(kinematics=kinematics, bow=gr.presets.PAPER_CASES[case])
    assert system.validate() is system


def test_base_documents_are_valid():
    from_dict(paper_dict())
    from_dict(full_dict())


# ------------------------------------------------------------------------- non-positive sizes
@pytest.mark.parametrize(
    "path, value, field, expected",
    [
        ("shaft[0].length", 0.0, "shaft[0].length", "must be a positive length in m"),
        ("shaft[0].length", "-300 mm", "shaft[0].length", "must be a positive length in m"),
        ("shaft[0].nodes", 1, "shaft[0].nodes", "a shaft needs at least 2 nodes"),
        ("shaft[1].outer_diameter", 0.0, "shaft[1].outer_diameter", "must be a positive diameter in m"),
        ("shaft[1].outer_diameter", [0.02] * 8 + [-0.02], "shaft[1].outer_diameter[8]", "must be a positive diameter"),
        ("shaft[0].inner_diameter", "-1 mm", "shaft[0].inner_diameter", "must be a diameter >= 0 in m"),
        ("shaft[0].material.youngs_modulus", 0, "shaft[0].material.youngs_modulus", "must be a positive modulus"),
        ("shaft[0].material.density", -1.0, "shaft[0].material.density", "must be a density >= 0"),
        ("gear[0].module", 0, "gear[0].module", "must be a positive module in m"),
        ("gear[1].face_width", "-20 mm", "gear[1].face_width", "must be a positive width in m"),
        ("gear[0].teeth", 0, "gear[0].teeth", "must be an integer >= 5"),
        ("gear[1].teeth", -30, "gear[1].teeth", "must be an integer >= 5"),
        ("gear[0].polar_inertia", 0.0, "gear[0].polar_inertia", "must be a positive inertia in kg m^2"),
        ("gear[1].polar_inertia", "-2 kg*cm**2", "gear[1].polar_inertia", "must be a positive inertia"),
        ("gear[0].mass", -0.3, "gear[0].mass", "must be a mass >= 0 in kg"),
        ("gear[0].pressure_angle", "0 deg", "gear[0].pressure_angle", "must lie in (0, 45) deg"),
        ("disk[0].polar_inertia", -1e-3, "disk[0].polar_inertia", "must be an inertia >= 0"),
        ("disk[0].mass", -1.0, "disk[0].mass", "must be a mass >= 0"),
        ("bearing[1].kx", -6.56e8, "bearing[1].kx", "must be a number >= 0"),
        ("mesh[0].k_single", 0.0, "mesh[0].k_single", "must be a positive stiffness in N/m"),
        ("mesh[0].k_double", "-4.27e8 N/m", "mesh[0].k_double", "must be a positive stiffness in N/m"),
        ("mesh[0].backlash", "-40 um", "mesh[0].backlash", "must be a half backlash >= 0 in m"),
        ("mesh[0].damping_ratio", -0.07, "mesh[0].damping_ratio", "must be a number >= 0"),
        ("drive.input_speed", "0 rpm", "drive.input_speed", "must be a positive speed"),
        ("drive.input_speed", "-2000 rpm", "drive.input_speed", "must be a positive speed"),
        ("drive.input_torque", -50.0, "drive.input_torque", "must be a torque >= 0"),
        ("bow[0].magnitude", "-0.05 mm", "bow[0].magnitude", "must be a bow radius >= 0 in m"),
        ("eccentricity[0].value", -1e-6, "eccentricity[0].value", "must be an offset >= 0 in m"),
        ("gravity", -9.81, "gravity", "must be an acceleration >= 0"),
    ],
)
def test_non_positive_sizes(path, value, field, expected):
    err = config_error(set_path(full_dict(), path, value))
    assert err.field == field
    assert str(err).startswith(f"{field}: ")
    assert expected in str(err)


def test_non_positive_segment_length():
    data = del_path(del_path(paper_dict(), "shaft[1].nodes"), "shaft[1].length")
    set_path(data, "shaft[1].segment_lengths", [0.03] * 4 + [0.0] + [0.03] * 4)
    err = config_error(data)
    assert err.field == "shaft[1].segment_lengths[4]" and "must be a positive length in m" in str(err)


def test_non_positive_sizes_in_python():
    shafts = gr.presets.paper().shafts
    err = validate_error(_paper(shafts=(Shaft.uniform("pinion_shaft", 10, -0.3, 0.02), shafts[1])))
    assert err.field == "shaft[0].length" and "positive length" in str(err)
    stepped = dataclasses.replace(shafts[1], segment_lengths=(0.03,) * 8 + (0.0,))
    err = validate_error(_paper(shafts=(shafts[0], stepped)))
    assert err.field == "shaft[1].segment_lengths[8]" and "positive length" in str(err)
    for key, value, expected in [("module", -2e-3, "positive module"), ("face_width", 0.0, "positive width"),
                                 ("teeth", 4, "integer >= 5"), ("polar_inertia", 0.0, "positive inertia")]:  # fmt: skip
        err = validate_error(_replace_gear(1, **{key: value}))
        assert err.field == f"gear[1].{key}" and expected in str(err)


# --------------------------------------------------------------------- inner diameter >= outer
@pytest.mark.parametrize(
    "value, field",
    [
        (0.02, "shaft[0].inner_diameter"),
        ("25 mm", "shaft[0].inner_diameter"),
        ([0.01] * 5 + [0.02] + [0.01] * 3, "shaft[0].inner_diameter[5]"),
    ],
)
def test_inner_diameter_not_below_outer(value, field):
    err = config_error(set_path(paper_dict(), "shaft[0].inner_diameter", value))
    assert err.field == field
    assert "must be smaller than the outer diameter 0.02 m" in str(err)


# -------------------------------------------------------------------------- nodes out of range
@pytest.mark.parametrize(
    "path, value",
    [
        ("gear[0].node", 0),
        ("gear[1].node", 21),
        ("bearing[2].node", 25),
        ("disk[0].node", -1),
        ("drive.input_node", 21),
        ("drive.output_node", 0),
        ("eccentricity[0].node", 99),
    ],
)
def test_node_out_of_range(path, value):
    err = config_error(set_path(full_dict(), path, value))
    assert err.field == path
    assert f"node {value} is out of range: expected an integer in 1..20" in str(err)


@pytest.mark.parametrize("node, expected", [(21, "out of range: expected an integer in 1..20"),
                                            (15, "is not on shaft 'pinion_shaft': expected a node in 1..10")])  # fmt: skip
def test_bow_kink_node_out_of_range(node, expected):
    data = set_path(set_path(paper_dict(), "bow[0].shape", "kink"), "bow[0].node", node)
    err = config_error(data)
    assert err.field == "bow[0].node"
    assert expected in str(err)


def test_bow_kink_needs_a_node():
    err = config_error(set_path(paper_dict(), "bow[0].shape", "kink"))
    assert err.field == "bow[0].node" and "needs the node" in str(err)


def test_float_node_in_python():
    err = validate_error(_replace_gear(0, node=6.0))
    assert err.field == "gear[0].node" and "expected an integer in 1..20" in str(err)
    err = validate_error(_paper(bearings=gr.presets.paper().bearings[:3] + (Bearing(20.0, 1e8, 1e8),)))
    assert err.field == "bearing[3].node" and "expected an integer" in str(err)


# ----------------------------------------------------------------------------------- topology
def test_mesh_between_gears_on_the_same_shaft():
    err = config_error(set_path(paper_dict(), "gear[1].node", 8))
    assert err.field == "mesh[0]"
    assert "'pinion' (node 6) and 'gear' (node 8) are on the same shaft" in str(err)
    assert "a mesh must join gears on different shafts" in str(err)


def test_shaft_without_bearing():
    data = paper_dict()
    data["bearing"] = [b for b in data["bearing"] if b["node"] <= 10]
    err = config_error(data)
    assert err.field == "shaft[1]"
    assert "shaft 'gear_shaft' has no bearing: expected at least one bearing at one of its nodes 11..20" in str(err)


def test_shaft_not_connected_to_the_input_shaft():
    data = paper_dict()
    data["shaft"].append({"name": "idler_shaft", "nodes": 3, "length": 0.1, "outer_diameter": 0.02})
    data["bearing"].append({"node": 22, "kx": 1e8, "ky": 1e8})
    err = config_error(data)
    assert err.field == "shaft[2]"
    assert "'idler_shaft' is not connected to the input shaft" in str(err)
    assert "expected every shaft to be joined" in str(err)


def test_mesh_with_unknown_gear():
    err = config_error(set_path(paper_dict(), "mesh[0].gear_b", "wheel"))
    assert err.field == "mesh[0].gear_b" and "no gear named 'wheel'; gears: ['pinion', 'gear']" in str(err)


def test_gears_of_a_mesh_with_different_modules():
    err = config_error(set_path(paper_dict(), "gear[1].module", "2.5 mm"))
    assert err.field == "mesh[0]" and "different modules" in str(err) and "expects equal modules" in str(err)


def test_duplicate_names():
    err = config_error(set_path(paper_dict(), "shaft[1].name", "pinion_shaft"))
    assert err.field == "shaft" and "shaft names must be unique" in str(err)
    err = config_error(set_path(paper_dict(), "gear[1].name", "pinion"))
    assert err.field == "gear" and "gear names must be unique" in str(err)


# ------------------------------------------------------------------------------ contact ratio
@pytest.mark.parametrize("value", [0.95, 1.0, 2.0, 2.4, "2.5"])
def test_contact_ratio_given_outside_1_2(value):
    err = config_error(set_path(paper_dict(), "mesh[0].contact_ratio", value))
    assert err.field == "mesh[0].contact_ratio"
    assert "(given) is outside (1, 2)" in str(err)
    assert "expects a value in (1, 2)" in str(err)


def _wide_pair(data: dict) -> dict:
    """Low pressure angle, many teeth: the geometry gives eps = 2.09."""
    for k, z in ((0, 40), (1, 50)):
        set_path(data, f"gear[{k}].teeth", z)
        set_path(data, f"gear[{k}].pressure_angle", "14.5 deg")
    return data


def test_contact_ratio_from_geometry_above_2():
    err = config_error(_wide_pair(paper_dict()))
    assert err.field == "mesh[0].contact_ratio"
    assert "contact ratio 2.0904 (computed from the gear geometry) is outside (1, 2)" in str(err)
    assert "expects a value in (1, 2)" in str(err)
    # the same geometry with an explicit contact ratio is accepted
    system, _ = from_dict(set_path(_wide_pair(paper_dict()), "mesh[0].contact_ratio", 1.9))
    assert system.mesh_geometry(system.meshes[0]).contact_ratio == 1.9


def test_contact_ratio_in_python():
    err = validate_error(_replace_mesh(contact_ratio=2.2))
    assert err.field == "mesh[0].contact_ratio" and "outside (1, 2)" in str(err)
    err = validate_error(_replace_mesh(contact_ratio=math.nan))
    assert err.field == "mesh[0].contact_ratio" and "finite number" in str(err)


# -------------------------------------------------------------- bow and eccentricity size limit
@pytest.mark.parametrize(
    "changes, field",
    [
        ({"bow[0].magnitude": "2.01 mm"}, "bow[0].magnitude"),
        ({"bow[0].shape": "double-bend", "bow[0].magnitude": 0.0025}, "bow[0].magnitude"),
        ({"bow[0].shape": "kink", "bow[0].node": 6, "bow[0].magnitude": "3 mm"}, "bow[0].magnitude"),
        ({"bow[0].shape": "custom", "bow[0].magnitude": 0.0, "bow[0].values": [0.0] * 5 + ["-2.1 mm"] + [0.0] * 4},
         "bow[0].values"),
        ({"eccentricity[0].value": "2.5 mm"}, "eccentricity[0].value"),
    ],
)  # fmt: skip
def test_bow_or_eccentricity_above_a_tenth_of_the_diameter(changes, field):
    data = full_dict()
    for path, value in changes.items():
        set_path(data, path, value)
    err = config_error(data)
    assert err.field == field
    assert "exceeds a tenth of the shaft diameter" in str(err)
    assert "expected" in str(err) and "0.002 m" in str(err)


def test_bow_limit_uses_the_thinnest_segment():
    data = set_path(paper_dict(), "shaft[0].outer_diameter", [0.03] * 8 + [0.015])
    set_path(data, "bow[0].magnitude", "1.6 mm")  # below 3 mm, above 1.5 mm
    err = config_error(data)
    assert err.field == "bow[0].magnitude" and "expected at most 0.0015 m" in str(err)


def test_bow_checks_in_python():
    err = validate_error(gr.presets.paper().with_bows(Bow("pinion_shaft", 0.01e-3), Bow("pinion_shaft", 0.02e-3)))
    assert err.field == "bow" and "expected at most one bow per shaft" in str(err)
    err = validate_error(gr.presets.paper().with_bows(Bow("rotor", 0.01e-3)))
    assert err.field == "bow[0].shaft" and "no shaft named 'rotor'" in str(err)
    err = validate_error(gr.presets.paper().with_bows(Bow("gear_shaft", 0.0, shape="custom", values=(1e-6,) * 9)))
    assert err.field == "bow[0].values" and "expects one value per node (10), got 9" in str(err)
    err = validate_error(gr.presets.paper().with_bows(Bow("gear_shaft", 1e-5, phase=math.inf)))
    assert err.field == "bow[0].phase" and "finite number" in str(err)
    err = validate_error(gr.presets.paper().with_bows(Bow("gear_shaft", 3e-3)))
    assert err.field == "bow[0].magnitude" and "expected at most 0.002 m" in str(err)
    err = validate_error(_paper(eccentricities=(Eccentricity(16, 2.5e-3),)))
    assert err.field == "eccentricity[0].value" and "expected at most 0.002 m" in str(err)


def test_bent_shaft_shape_needs_two_bearings():
    data = paper_dict()
    data["bearing"] = [b for b in data["bearing"] if b["node"] != 10]
    err = config_error(data)
    assert err.field == "bow[0].shape" and "expected at least two on shaft 'pinion_shaft', which has 1" in str(err)


# ---------------------------------------------------------------- unknown names built in Python
@pytest.mark.parametrize(
    "system, field",
    [
        (_replace_mesh(kinematics="involut"), "mesh[0].kinematics"),
        (gr.presets.paper().with_bows(Bow("pinion_shaft", 1e-5, shape="bend")), "bow[0].shape"),
        (gr.presets.paper().with_bows(Bow("pinion_shaft", 1e-5, formulation="paper")), "bow[0].formulation"),
        (_paper(drive=dataclasses.replace(gr.presets.paper().drive, law="servo")), "drive.law"),
    ],
    ids=["kinematics", "shape", "formulation", "drive-law"],
)
def test_unknown_kinematics_shape_formulation_law(system, field):
    err = validate_error(system)
    assert err.field == field
    assert "unknown" in str(err) and "expected one of (" in str(err)


def test_unknown_solver():
    with pytest.raises(ConfigError) as info:
        SolverOptions(method="euler")
    assert info.value.field == "simulation.solver"
    assert "unknown solver 'euler'; expected one of ('rk4', 'dopri5')" in str(info.value)


def test_wrong_types_in_python():
    err = validate_error(_replace_gear(0, teeth=25.0))
    assert err.field == "gear[0].teeth" and "must be an integer >= 5" in str(err)
    err = validate_error(_replace_mesh(backlash="40 um"))  # units belong to the boundary: Python takes SI floats
    assert err.field == "mesh[0].backlash" and "must be a half backlash >= 0 in m, got '40 um'" in str(err)
    err = validate_error(_replace_mesh(k_single=True))
    assert err.field == "mesh[0].k_single" and "positive stiffness" in str(err)


# ---------------------------------------------------------------- validation before simulation
def _invalid_systems() -> list[gr.System]:
    paper = gr.presets.paper()
    return [
        _replace_mesh(backlash=-40e-6),
        _replace_gear(1, node=8),
        _paper(bearings=paper.bearings[:2]),
        paper.with_bows(Bow("pinion_shaft", 5e-3)),
        _paper(drive=Drive(input_node=0, input_speed=100.0)),
        _paper(meshes=(Mesh("pinion", "gear", 2.43e8, 4.27e8, contact_ratio=2.5),)),
        _paper(gears=paper.gears + (Gear("extra", 3, 0, 2e-3, 0.35, 0.02, 0.1, 1e-5),)),
    ]


@pytest.mark.parametrize("index", range(7))
def test_simulate_validates_before_any_work(index, monkeypatch):
    import gearrotor.simulation as simulation

    def fail(*args, **kwargs):  # the assembly (and everything after it) must not be reached
        raise AssertionError("simulation started on an invalid system")

    monkeypatch.setattr(simulation, "assemble", fail)
    system = _invalid_systems()[index]
    t0 = time.perf_counter()
    with pytest.raises(ConfigError):
        gr.simulate(system, duration=0.01, transient=0.0)
    assert time.perf_counter() - t0 < 1.0


def test_simulate_invalid_options():
    with pytest.raises(ConfigError) as info:
        gr.simulate(gr.presets.paper(), duration=-1.0)
    assert info.value.field == "simulation.duration" and "must be a positive time" in str(info.value)


def test_simulate_error_names_the_field():
    with pytest.raises(ConfigError) as info:
        gr.simulate(_replace_mesh(backlash=-40e-6))
    assert "mesh[0].backlash" in str(info.value) and "a half backlash >= 0 in m" in str(info.value)
