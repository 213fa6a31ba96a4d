"""Gears by pitch or base radius, diametral inertias, gear material, slightly mismatched modules,
and the selectable shear coefficient of beam shafts (issue 8), with their configuration keys.

Answers the package does not produce: r_p = m z / 2 and r_b = r_p cos(alpha) written out here;
Cowper's kappa = 6 (1 + nu) / (7 + 6 nu) (solid circle) and 2 (1 + nu) / (4 + 3 nu) (thin
tube), G. R. Cowper, J. Appl. Mech. 33 (1966) 335-340; the shear-beam frequency of a pinned
beam, w_n = w_EB,n / sqrt(1 + (n pi / L)^2 E I / (kappa G A)) (Timoshenko's frequency equation
without rotary inertia); the thin-disk diametral inertia I_p / 2; ROSS's module rule
(``ross.gear_element.Mesh``: ``math.isclose(module_a, module_b, rel_tol=0.05)``).
"""

from __future__ import annotations

import dataclasses
import math
import sys
import tomllib
import warnings
from pathlib import Path

import numpy as np
import pytest

import gearrotor as gr
from gearrotor import fe
from gearrotor.config import dumps, loads
from gearrotor.dynamics.assembly import assemble
from gearrotor.model.checks import ModuleMismatchWarning

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))
from test_ross_geared import rao_system  # noqa: E402

NU = 2.06e11 / (2 * 7.92e10) - 1


# ---------------------------------------------------------------------- gears
def test_gear_by_module_pitch_or_base_radius():
    a = math.radians(20.0)
    by_module = gr.Gear("g", 1, 25, 2e-3, a, 0.02, 0.3, 1e-4)
    assert by_module.pitch_radius == pytest.approx(2e-3 * 25 / 2, rel=1e-15)
    assert by_module.base_radius == pytest.approx(2e-3 * 25 / 2 * math.cos(a), rel=1e-15)
    by_pitch = gr.Gear("g", 1, 25, None, a, 0.02, 0.3, 1e-4, radius=0.025, radius_type="pitch")
    assert by_pitch.module == pytest.approx(2e-3, rel=1e-15) and by_pitch.pitch_radius == 0.025
    by_base = gr.Gear("g", 1, 25, None, a, 0.02, 0.3, 1e-4, radius=0.025 * math.cos(a), radius_type="base")
    assert by_base.module == pytest.approx(2e-3, rel=1e-14) and by_base.base_radius == 0.025 * math.cos(a)
    # a changed tooth count keeps the given radius and derives the module anew
    assert dataclasses.replace(by_pitch, teeth=50).module == pytest.approx(1e-3, rel=1e-15)
    assert by_module.transverse_inertia == 0.5e-4  # thin disk: I_p / 2
    assert dataclasses.replace(by_module, diametral_inertia=0.7e-4).transverse_inertia == 0.7e-4
    assert gr.Disk(1, 1.0, 0.2).transverse_inertia == 0.1 and gr.Disk(1, 1.0, 0.2, "d", 0.15).transverse_inertia == 0.15


def _paper_gears(module_b: float) -> gr.System:
    s = gr.presets.paper()
    gb = dataclasses.replace(s.gears[1], module=module_b)
    return dataclasses.replace(s, gears=(s.gears[0], gb))


def test_slightly_different_modules_are_accepted_with_a_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _paper_gears(2e-3).validate()  # equal: no warning
    with pytest.warns(ModuleMismatchWarning, match="0.10%"):
        _paper_gears(2e-3 * 1.001).validate()
    with pytest.warns(ModuleMismatchWarning):
        _paper_gears(2e-3 * 1.049).validate()  # ROSS accepts up to 5 % silently; we warn
    with pytest.raises(gr.ConfigError, match="different modules") as info:
        _paper_gears(2e-3 * 1.06).validate()
    assert info.value.field == "mesh[0]"


def test_diametral_inertia_on_the_tilts_of_beam_shafts():
    system = gr.presets.paper_fe(kinematics="linear")
    g = system.gears[0]
    heavier = dataclasses.replace(system, gears=(dataclasses.replace(g, diametral_inertia=3 * g.polar_inertia),
                                                 system.gears[1]))  # fmt: skip
    a, b = assemble(system.validate()), assemble(heavier.validate())
    tilt = a.tilt[g.node - 1]
    diff = (b.M0 - a.M0).toarray()
    np.testing.assert_allclose(diff[tilt, tilt], 3 * g.polar_inertia - g.polar_inertia / 2, rtol=1e-12)
    diff[tilt, tilt] = 0.0
    assert not np.any(diff)  # nothing else changes (the gyroscopic I_p stays)
    np.testing.assert_array_equal(a.G.toarray(), b.G.toarray())


def test_bad_gear_values_name_their_field():
    s = gr.presets.paper()
    for gear, field in (
        (dataclasses.replace(s.gears[0], radius=-0.01, radius_type="base"), "gear[0].base_radius"),
        (dataclasses.replace(s.gears[0], radius=0.025, radius_type="root"), "gear[0].radius_type"),
        (dataclasses.replace(s.gears[0], diametral_inertia=-1.0), "gear[0].diametral_inertia"),
    ):
        with pytest.raises(gr.ConfigError) as info:
            dataclasses.replace(s, gears=(gear, s.gears[1])).validate()
        assert info.value.field == field
    with pytest.raises(gr.ConfigError) as info:
        dataclasses.replace(s, disks=(gr.Disk(3, 1.0, 0.1, "d", -0.1),)).validate()
    assert info.value.field == "disk[0].diametral_inertia"


# ---------------------------------------------------------------------- configuration
def round_trip(system: gr.System) -> str:
    text = dumps(system)
    tomllib.loads(text)
    back, _ = loads(text)
    assert back == system
    assert dumps(back) == text
    return text


@pytest.mark.filterwarnings("ignore::gearrotor.model.checks.ModuleMismatchWarning")
def test_round_trip_of_the_new_keys():
    text = round_trip(rao_system())  # base radii, diametral inertias, Cowper
    assert 'shear_coefficient = "cowper"' in text and "base_radius = 0.5086" in text
    assert "diametral_inertia = 56.95" in text and "module =" not in text.split("[[gear]]")[1].split("[[")[0]
    s = gr.presets.paper_fe()
    steel = gr.Material(2.1e11, 8.1e10, 7800.0)
    g0 = dataclasses.replace(s.gears[0], module=None, radius=0.025, radius_type="pitch", material=steel)
    shafts = (dataclasses.replace(s.shafts[0], shear_coefficient=0.9), s.shafts[1])
    text = round_trip(dataclasses.replace(s, gears=(g0, s.gears[1]), shafts=shafts,
                                          disks=(gr.Disk(3, 1.0, 0.1, "d", 0.07),)))  # fmt: skip
    assert "pitch_radius = 0.025" in text and "[gear.material]" in text and "shear_coefficient = 0.9" in text
    round_trip(gr.presets.paper())  # defaults: nothing new written
    assert "shear_coefficient" not in dumps(gr.presets.paper()) and "diametral" not in dumps(gr.presets.paper())


def _gear_text(extra: str, size: str = 'module = "2 mm"') -> str:
    base = dumps(gr.presets.paper())
    head, rest = base.split("[[gear]]", 1)
    first, others = rest.split("\n\n", 1)
    lines = [ln for ln in first.splitlines() if not ln.startswith("module")]
    return head + "[[gear]]" + "\n".join(lines) + f"\n{size}\n{extra}\n\n" + others


def test_gear_keys_with_units_and_errors():
    system, _ = loads(_gear_text('diametral_inertia = "0.5 kg*cm**2"', 'pitch_radius = "25 mm"'))
    g = system.gears[0]
    assert g.pitch_radius == pytest.approx(0.025) and g.module == pytest.approx(2e-3)
    assert g.diametral_inertia == pytest.approx(0.5e-4)
    system, _ = loads(_gear_text("", f"base_radius = {0.025 * math.cos(math.radians(20))!r}"))
    assert system.gears[0].module == pytest.approx(2e-3, rel=1e-14)
    for size, field in (('module = "2 mm"\npitch_radius = 0.025', "gear[0].pitch_radius"), ("", "gear[0].module"),
                        ('pitch_radius = "2 kg"', "gear[0].pitch_radius")):  # fmt: skip
        with pytest.raises(gr.ConfigError) as info:
            loads(_gear_text("", size))
        assert info.value.field == field, info.value
    with pytest.raises(gr.ConfigError) as info:
        loads(_gear_text("[gear.material]\ndensity = 7800.0\ncolour = 1"))
    assert info.value.field == "gear[0].material.colour"


@pytest.mark.parametrize("value, message", [('"timoshenko"', "unknown value"), ("-1.0", "number > 0"),
                                            ("true", "expected")])  # fmt: skip
def test_bad_shear_coefficient(value, message):
    text = dumps(gr.presets.paper_fe()).replace('shear_coefficient = "hutchinson"', f"shear_coefficient = {value}", 1)
    with pytest.raises(gr.ConfigError, match=message) as info:
        loads(text)
    assert info.value.field == "shaft[0].shear_coefficient"


# ---------------------------------------------------------------------- shear coefficient
def test_beam_model_of_a_shaft():
    d, di = 0.04, 0.03
    shaft = gr.Shaft.uniform("s", 3, 0.2, d, di, model="fe")
    assert fe.beam_model(shaft) == fe.TIMOSHENKO  # default: Hutchinson, shear and rotary inertia
    m = fe.beam_model(dataclasses.replace(shaft, shear_coefficient="cowper"))
    mm = (di / d) ** 2
    cowper = 6 * (1 + NU) * (1 + mm) ** 2 / ((7 + 6 * NU) * (1 + mm) ** 2 + (20 + 12 * NU) * mm)
    assert m.kappa(shaft.material, d, di) == pytest.approx(cowper, rel=1e-12)
    assert m.kappa(shaft.material, d, 0.0) == pytest.approx(6 * (1 + NU) / (7 + 6 * NU), rel=1e-12)
    assert m.kappa(shaft.material, 1.0, 1 - 1e-9) == pytest.approx(2 * (1 + NU) / (4 + 3 * NU), rel=1e-6)
    assert fe.beam_model(dataclasses.replace(shaft, shear_coefficient=0.75)).kappa(shaft.material, d, di) == 0.75
    rayleigh = fe.beam_model(dataclasses.replace(shaft, beam_theory="rayleigh"))
    assert not rayleigh.shear and rayleigh.rotary_inertia
    with pytest.raises(gr.ConfigError) as info:
        gr.System((dataclasses.replace(shaft, shear_coefficient="reissner"),), (), (gr.Bearing(1, 1e8, 1e8),), (),
                  gr.Drive(1, 100.0)).validate()  # fmt: skip
    assert info.value.field == "shaft[0].shear_coefficient"


def test_shear_coefficient_sets_the_shear_beam_frequencies():
    """Pinned shear beam (no rotary inertia): w_n = w_EB,n / sqrt(1 + (n pi/L)^2 E I / (kappa G A))."""
    L, d = 0.2, 0.05
    mat = gr.Material()
    area, inertia = math.pi * d * d / 4, math.pi * d**4 / 64
    pinned = {0: fe.Support.PINNED, -1: fe.Support.PINNED}
    kappas = {"cowper": 6 * (1 + NU) / (7 + 6 * NU), "hutchinson": 6 * (1 + NU) ** 2 / (7 + 12 * NU + 4 * NU**2),
              0.6: 0.6}  # fmt: skip
    fem, exact = {}, {}
    for name, kappa in kappas.items():
        shaft = gr.Shaft.uniform("s", 41, L, d, material=mat, model="fe", beam_theory="shear-beam",
                                 shear_coefficient=name)  # fmt: skip
        fem[name] = fe.beam_modes(fe.assemble_shaft(shaft, fe.beam_model(shaft)), pinned).lateral_frequencies[0:6:2]
        k = np.arange(1, 4) * math.pi / L
        w_eb = k * k * math.sqrt(mat.youngs_modulus * inertia / (mat.density * area))
        exact[name] = w_eb / np.sqrt(1 + k * k * mat.youngs_modulus * inertia / (kappa * mat.shear_modulus * area))
        np.testing.assert_allclose(fem[name], exact[name] / (2 * math.pi), rtol=2e-3)
    # the ratio between two coefficients (2.5 to 11 % here) cancels most of the discretisation error
    for name in ("cowper", 0.6):
        ratio = fem[name] / fem["hutchinson"]
        np.testing.assert_allclose(ratio, exact[name] / exact["hutchinson"], rtol=5e-4)
        assert ratio[2] < 0.99
