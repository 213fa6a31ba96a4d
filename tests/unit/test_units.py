"""Quantities with units at the boundary (gearrotor.units.to_si): SI floats out, field-named errors."""

from __future__ import annotations

import math

import pytest

from gearrotor import ConfigError
from gearrotor.units import SI_UNITS, to_si


@pytest.mark.parametrize(
    "value, dimension, expected",
    [
        ("0.05 mm", "length", 0.05e-3),
        ("40 um", "length", 40e-6),
        ("40 µm", "length", 40e-6),
        ("300mm", "length", 0.3),
        ("2 cm", "length", 0.02),
        ("2000 rpm", "speed", 2000 * 2 * math.pi / 60),
        ("3 rad/s", "speed", 3.0),
        ("360 deg/s", "speed", 2 * math.pi),
        ("1 Hz", "speed", 2 * math.pi),  # a frequency given for a speed counts cycles
        ("50 Hz", "speed", 100 * math.pi),
        ("1 kHz", "speed", 2000 * math.pi),
        ("60 rpm", "frequency", 1.0),
        ("2 kHz", "frequency", 2000.0),
        ("20 deg", "angle", math.radians(20.0)),
        ("0.5 rad", "angle", 0.5),
        ("2.43e8 N/m", "stiffness", 2.43e8),
        ("243 N/um", "stiffness", 2.43e8),
        ("1.8 kN*s/m", "damping", 1.8e3),
        ("50 N*m", "torque", 50.0),
        ("206 GPa", "pressure", 2.06e11),
        ("7.85 g/cm**3", "density", 7850.0),
        ("96 kg*cm**2", "inertia", 96e-4),
        ("308.3 g", "mass", 0.3083),
        ("1.25 us", "time", 1.25e-6),
        ("5 ms", "time", 5e-3),
        ("9.81 m/s**2", "acceleration", 9.81),
        ("7 %", "dimensionless", 0.07),
    ],
)
def test_to_si_converts_strings_with_units(value, dimension, expected):
    assert to_si(value, dimension, "f") == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("value", [0, 3, 0.25, -1.5, 2.43e8])
def test_numbers_are_taken_as_si(value):
    out = to_si(value, "length", "f")
    assert isinstance(out, float) and out == value


def test_rpm_and_hz_agree_for_speeds():
    assert to_si("60 rpm", "speed", "f") == pytest.approx(to_si("1 Hz", "speed", "f"), rel=1e-14)
    assert to_si("1 revolution/s", "speed", "f") == pytest.approx(2 * math.pi, rel=1e-14)


@pytest.mark.parametrize(
    "value, dimension, expected_word",
    [
        ("2000 rpm", "length", "length"),  # a length given in rpm
        ("0.05 mm", "speed", "speed"),
        ("20 mm", "angle", "angle"),
        ("2 s", "frequency", "frequency"),
        ("2.43e8 N", "stiffness", "stiffness"),
        ("50 N", "torque", "torque"),
        ("3 kg", "inertia", "inertia"),
        ("1 m", "time", "time"),
        ("5 mm", "dimensionless", "dimensionless"),
    ],
)
def test_wrong_dimension_names_field_and_expected_unit(value, dimension, expected_word):
    with pytest.raises(ConfigError) as info:
        to_si(value, dimension, "mesh[0].backlash")
    err = info.value
    assert err.field == "mesh[0].backlash"
    assert str(err).startswith("mesh[0].backlash: ")
    assert "wrong unit" in str(err)
    article = "an" if expected_word[0] in "aeiou" else "a"
    assert f"expected {article} {expected_word}" in str(err)
    assert f"a number in {SI_UNITS[dimension] or '1'}" in str(err)


def test_string_without_unit_for_a_dimensional_quantity():
    with pytest.raises(ConfigError) as info:
        to_si("0.05", "length", "bow[0].magnitude")
    assert "bow[0].magnitude" in str(info.value)
    assert "has no unit" in str(info.value) and "expected a length" in str(info.value)


def test_string_without_unit_is_fine_for_dimensionless_only():
    # issue 14: a bare "90" for a phase was read as 90 rad. A plain TOML number stays SI (rad);
    # a string must carry its unit (docs/reliability.md).
    assert to_si("0.07", "dimensionless", "f") == pytest.approx(0.07)
    assert to_si(0.5, "angle", "f") == 0.5
    with pytest.raises(ConfigError) as info:
        to_si("90", "angle", "bow[0].phase")
    assert info.value.field == "bow[0].phase" and "has no unit" in str(info.value) and "'90 deg'" in str(info.value)


@pytest.mark.parametrize("value, expected", [
    ("2000 1/min", 2000 * 2 * math.pi / 60), ("2000 min^-1", 2000 * 2 * math.pi / 60), ("2000/min", 2000 * 2 * math.pi / 60),
    ("33.3 Hz", 33.3 * 2 * math.pi), ("2 1/s", 4 * math.pi), ("2000 rpm", 2000 * 2 * math.pi / 60), ("3 rad/s", 3.0),
])  # fmt: skip
def test_reciprocal_time_speeds_count_revolutions(value, expected):
    """issue 14: "2000 1/min" gave 318 rpm (cycles read as radians)."""
    assert to_si(value, "speed", "drive.input_speed") == pytest.approx(expected, rel=1e-14)


@pytest.mark.parametrize("value, dimension", [("mm", "length"), ("rpm", "speed"), ("deg", "angle"), (" N/m", "stiffness"),
                                              ("kg", "mass")])  # fmt: skip
def test_unit_without_number_is_refused(value, dimension):
    """issue 14: backlash = "mm" was read as 1 mm."""
    with pytest.raises(ConfigError) as info:
        to_si(value, dimension, "mesh[0].backlash")
    assert info.value.field == "mesh[0].backlash" and "expected a number first" in str(info.value)


@pytest.mark.parametrize("value", ["forty", "40 furlongs per fortnight squared", "mm mm mm 3", "((", ""])
def test_unreadable_string(value):
    with pytest.raises(ConfigError) as info:
        to_si(value, "length", "mesh[0].backlash")
    assert info.value.field == "mesh[0].backlash"
    assert "expected a length" in str(info.value)


@pytest.mark.parametrize("value", [True, False, None, [1.0], {"a": 1}, (1,)])
def test_wrong_type(value):
    with pytest.raises(ConfigError) as info:
        to_si(value, "length", "shaft[0].length")
    assert "shaft[0].length" in str(info.value)
    assert "expected a number or a string with a unit of length" in str(info.value)


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan, "inf mm", "nan m"])
def test_non_finite(value):
    with pytest.raises(ConfigError) as info:
        to_si(value, "length", "gear[0].module")
    assert "gear[0].module" in str(info.value)
    assert "finite" in str(info.value)


def test_config_error_is_a_value_error_with_field_and_message():
    err = ConfigError("drive.input_speed", "must be positive")
    assert isinstance(err, ValueError)
    assert err.field == "drive.input_speed" and err.message == "must be positive"
    assert str(err) == "drive.input_speed: must be positive"
