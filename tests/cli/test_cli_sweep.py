"""``gearrotor sweep STUDY.toml --out DIR``: a frequency sweep, a grid, resume, Dask, bad input.

The systems are small (the Kahraman-Singh oscillator, an 18-DOF gear pair) and the runs short.
"""

from __future__ import annotations

import pandas as pd
import pytest

import gearrotor as gr
from tests.cli.helpers import assert_one_line_error as _one_line_error
from tests.cli.helpers import run
from gearrotor.config import dumps

from ..unit.study_systems import ks_speed, ks_system, small_pair


def assert_one_line_error(res, code: int = 2):
    return _one_line_error(res, code)


@pytest.fixture
def ks_study(tmp_path):
    """A frequency sweep of the backlash oscillator (static TE amplitude fixed at its Omega = 0.65 value)."""
    (tmp_path / "ks.toml").write_text(dumps(ks_system(ks_speed(0.65))))
    speeds = ", ".join(repr(round(ks_speed(o), 3)) for o in (0.55, 0.6, 0.7, 0.75, 0.8))
    study = tmp_path / "sweep.toml"
    study.write_text(f"""
name = "backlash oscillator"
kind = "frequency-sweep"
base = "ks.toml"
[[parameter]]
path = "drive.input_speed"
values = [{speeds}]
[sweep]
settle_periods = 120
record_periods = 20
samples_per_period = 32
""")
    return study


@pytest.fixture
def grid_study(tmp_path):
    (tmp_path / "pair.toml").write_text(dumps(small_pair(bow=1e-5), gr.SimulationOptions(transient=0.004, duration=0.006)))
    study = tmp_path / "grid.toml"
    study.write_text("""
name = "bow and speed"
base = "pair.toml"
metrics = ["dte_rms", "dte_p2p"]
[[parameter]]
path = "bow[0].magnitude"
values = ["0 um", "10 um", "20 um"]
[[parameter]]
path = "drive.input_speed"
values = ["1500 rpm", "2500 rpm"]
""")
    return study


def test_frequency_sweep_writes_both_directions_and_the_figure(ks_study, tmp_path):
    out = tmp_path / "out"
    res = run("sweep", str(ks_study), "--out", str(out), "--no-progress")
    assert res.exit_code == 0, res.stderr
    for name in ("index.csv", "frequency_response.nc", "frequency_response.csv", "frequency_response.png",
                 "poincare.png", "study.toml"):  # fmt: skip
        assert (out / name).is_file(), name
    df = pd.read_csv(out / "frequency_response.csv")
    assert list(df["direction"]) == ["up"] * 5 + ["down"] * 5
    up = df[df.direction == "up"].set_index("drive.input_speed [rad/s]")["dte_p2p [m]"]
    down = df[df.direction == "down"].set_index("drive.input_speed [rad/s]")["dte_p2p [m]"]
    assert (down / up).max() > 3  # the two branches coexist somewhere in the sweep
    assert "jump sweeping up" in res.stdout and "jump sweeping down" in res.stdout
    assert "10 cases, 0 failed" in res.stdout
    # a rerun finds every step stored: nothing is recomputed, the output is the same
    stamps = {p.name: p.stat().st_mtime_ns for p in (out / "records").iterdir()}
    again = run("sweep", str(ks_study), "--out", str(out), "--no-progress")
    assert again.exit_code == 0
    assert {p.name: p.stat().st_mtime_ns for p in (out / "records").iterdir()} == stamps
    assert again.stdout.splitlines()[:-1] == res.stdout.splitlines()[:-1]


def test_grid_study_one_worker_and_on_a_dask_cluster(grid_study, tmp_path):
    res = run("sweep", str(grid_study), "--out", str(tmp_path / "one"), "--workers", "1", "--no-progress")
    assert res.exit_code == 0, res.stderr
    table = pd.read_csv(tmp_path / "one" / "results.csv")
    assert len(table) == 6 and set(table["status"]) == {"done"}
    assert table["bow[0].magnitude"].tolist() == pytest.approx([0, 0, 1e-5, 1e-5, 2e-5, 2e-5])
    assert (tmp_path / "one" / "results.png").is_file()
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cl:
        res2 = run("sweep", str(grid_study), "--out", str(tmp_path / "dask"), "--scheduler", cl.scheduler_address,
                   "--no-progress")  # fmt: skip
    assert res2.exit_code == 0, res2.stderr
    table2 = pd.read_csv(tmp_path / "dask" / "results.csv")
    pd.testing.assert_frame_equal(table2, table)


@pytest.mark.parametrize("edit, expected", [
    (('metrics = ["dte_rms", "dte_p2p"]', 'metrics = ["dte_rms", "dte_pp"]'), "metrics: unknown metric 'dte_pp'"),
    (('path = "bow[0].magnitude"', 'path = "bow[0].magnitud"'), "parameter[0].values: bow[0].magnitud: unknown key"),
    (('"10 um"', '"10 s"'), "parameter[0].values: bow[0].magnitude: '10 s' has the wrong unit"),
    (('"0 um"', '"-1 um"'), "bow[0].magnitude: must be a bow radius >= 0"),
    (('name = "bow and speed"', 'name = "bow and speed"\nkind = "sweep"'), "kind: unknown study kind 'sweep'"),
])  # fmt: skip
def test_bad_studies_are_refused_before_anything_runs(grid_study, tmp_path, edit, expected):
    grid_study.write_text(grid_study.read_text().replace(*edit))
    out = tmp_path / "never"
    line = assert_one_line_error(run("sweep", str(grid_study), "--out", str(out)))
    assert line.startswith(f"error: {grid_study}: ") and expected in line, line
    assert not out.exists()


def test_missing_study_file_and_help(tmp_path):
    line = assert_one_line_error(run("sweep", str(tmp_path / "none.toml"), "--out", str(tmp_path / "o")))
    assert "no such study file" in line
    res = run("sweep", "--help")
    assert res.exit_code == 0 and "--scheduler" in res.stdout and "--workers" in res.stdout
