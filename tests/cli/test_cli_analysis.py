"""The analysis commands: ``gearrotor modes`` and ``gearrotor campbell``, and their bad input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import gearrotor as gr
from tests.cli.helpers import assert_one_line_error, run

PNG = b"\x89PNG\r\n\x1a\n"






@pytest.fixture
def config_file(tmp_path) -> Path:
    res = run("config", "paper", "--kinematics", "linear")
    assert res.exit_code == 0, res.stderr
    path = tmp_path / "lin.toml"
    path.write_text(res.stdout)
    return path


def test_modes_of_the_paper_preset(tmp_path):
    out = tmp_path / "m"
    res = run("modes", "paper", "--out", str(out), "--kinematics", "linear")
    assert res.exit_code == 0, res.stderr
    table = pd.read_csv(out / "modes.csv")
    for col in ("mode", "frequency_hz", "mesh_energy_fraction", "shaft_energy_fraction", "bearing_energy_fraction"):
        assert col in table.columns
    assert len(table) == 60 and table["frequency_hz"].iloc[0] == 0.0
    np.testing.assert_allclose(table["frequency_hz"].iloc[1:5], [2376.3, 2747.8, 2907.4, 3030.9], rtol=2e-5)
    assert (out / "mode_shapes.png").read_bytes()[:8] == PNG
    assert isinstance(gr.analysis.load(out / "modes.nc"), gr.analysis.ModalResult)
    assert "2376.33" in res.stdout and "rigid-body" in res.stdout
    assert not list(out.glob(".*")), "temporary files left behind"


def test_modes_of_a_config_file_equal_the_api(config_file, tmp_path):
    out = tmp_path / "m"
    res = run("modes", str(config_file), "-o", str(out), "--figure-modes", "2")
    assert res.exit_code == 0, res.stderr
    table = pd.read_csv(out / "modes.csv")
    api = gr.analysis.modal_analysis(gr.presets.paper(kinematics="linear")).to_dataframe()
    np.testing.assert_allclose(table["frequency_hz"], api["frequency_hz"], rtol=1e-9)
    np.testing.assert_allclose(table["mesh_energy_fraction"].iloc[1:], api["mesh_energy_fraction"].iloc[1:], atol=1e-9)


def test_campbell_of_the_paper_preset(tmp_path):
    out = tmp_path / "c"
    res = run("campbell", "paper", "--out", str(out), "--kinematics", "linear", "--speeds", "1000:6000:11 rpm",
              "--harmonics", "2")  # fmt: skip
    assert res.exit_code == 0, res.stderr
    freq = pd.read_csv(out / "campbell.csv")
    assert list(freq.columns) == ["speed_rad_s", "speed_rpm", "mode", "frequency_hz", "damping_ratio", "whirl",
                                  "damped_frequency_hz", "log_decrement"]  # fmt: skip
    np.testing.assert_allclose(sorted(set(freq["speed_rpm"].round(6))), np.linspace(1000, 6000, 11))
    cross = pd.read_csv(out / "crossings.csv")
    row = cross[(cross.excitation == "f_m") & (cross["mode"] == 2)].iloc[0]
    assert row.speed_rpm == pytest.approx(5703.2, abs=0.1) and row.frequency_hz == pytest.approx(2376.3, abs=0.1)
    assert (out / "campbell.png").read_bytes()[:8] == PNG
    assert isinstance(gr.analysis.load(out / "campbell.nc"), gr.analysis.CampbellResult)
    assert "5703.2" in res.stdout


@pytest.mark.parametrize("speeds", ["1000 rpm:6000 rpm:3", "100,200,300", "100, 300 rad/s", "10:50:3 Hz"])
def test_campbell_speed_forms(speeds, tmp_path):
    res = run("campbell", "paper", "-o", str(tmp_path / "c"), "--speeds", speeds)
    assert res.exit_code == 0, res.stderr
    w = sorted(set(pd.read_csv(tmp_path / "c" / "campbell.csv")["speed_rad_s"]))
    expected = {"1000 rpm:6000 rpm:3": gr.rpm(np.array([1000, 3500, 6000])), "100,200,300": [100, 200, 300],
                "100, 300 rad/s": [100, 300], "10:50:3 Hz": 2 * np.pi * np.array([10, 30, 50])}[speeds]  # fmt: skip
    np.testing.assert_allclose(w, expected, rtol=1e-12)


@pytest.mark.parametrize("args", [
    ["modes", "nothere", "--out", "X"],
    ["modes", "CFG", "--out", "X", "--kinematics", "linear"],
    ["modes", "paper", "--out", "X", "--kinematics", "wrong"],
    ["modes", "paper"],
    ["campbell", "paper", "--out", "X", "--speeds", "abc"],
    ["campbell", "paper", "--out", "X", "--speeds", "1000:2000"],
    ["campbell", "paper", "--out", "X", "--speeds", "1000:2000:1"],
    ["campbell", "paper", "--out", "X", "--speeds", "3 kg:4 kg:5"],
    ["campbell", "paper", "--out", "X", "--speeds", "2000 rpm"],
    ["campbell", "paper", "--out", "X", "--speeds", "3000 rpm,1000 rpm"],
    ["campbell", "paper", "--out", "X", "--speeds", "-5,100"],
    ["campbell", "paper", "--out", "X", "--f-max", "-1"],
])  # fmt: skip
def test_bad_input_is_one_error_line(args, config_file, tmp_path):
    args = [a.replace("CFG", str(config_file)).replace("X", str(tmp_path / "x")) for a in args]
    res = run(*args)
    assert_one_line_error(res, 2)
    assert not (tmp_path / "x").exists()
