"""issue 14, one reproducer per class: each ends in a result or a one-line message naming the field or file.

See docs/reliability.md for the table of classes. Every run here is a few ms of simulated time.
"""

from __future__ import annotations

import dataclasses
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import gearrotor as gr
from gearrotor.config import loads
from gearrotor.errors import ConfigError
from tests.cli.helpers import assert_one_line_error, run

SRC = str(Path(gr.__file__).resolve().parents[1])
SHORT = ["--duration", "0.004", "--transient", "0.002", "--no-progress"]


@pytest.fixture
def paper_text() -> str:
    res = run("config", "paper")
    assert res.exit_code == 0, res.stderr
    return res.stdout


def _set(text: str, key: str, value: str, nth: int = 0) -> str:
    """``text`` with the ``nth`` line ``key = ...`` set to ``key = value``."""
    lines = text.splitlines()
    hits = [i for i, line in enumerate(lines) if line.startswith(f"{key} = ")]
    lines[hits[nth]] = f"{key} = {value}"
    return "\n".join(lines) + "\n"


def _write(tmp_path: Path, text: str, name: str = "c.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _field_error(text: str) -> ConfigError:
    with pytest.raises(ConfigError) as info:
        loads(text)
    return info.value


# ------------------------------------------------------------------ 1. silent wrong answers
def test_config_paper_balances_its_torques_with_auto(paper_text):
    assert 'output_torque = "auto"' in paper_text
    system, _ = loads(_set(paper_text, "input_torque", "100.0"))  # editing the input keeps the train balanced
    assert system.output_torque == pytest.approx(120.0, rel=1e-14)


def test_unbalanced_torque_law_is_refused(paper_text):
    err = _field_error(_set(_set(paper_text, "input_torque", "100.0"), "output_torque", "60.0"))
    assert err.field == "drive.output_torque"
    assert "does not balance" in err.message and '"auto"' in err.message and "120" in err.message


def test_mean_speed_drift_is_an_error_with_the_result_kept(paper_text, tmp_path):
    # a motor law too soft to hold an unbalanced load: the run completes, but the speed runs off
    text = _set(_set(_set(_set(paper_text, "law", '"motor"'), "input_torque", "100.0"), "output_torque", "60.0"),
                "motor_slope", "0.01")  # fmt: skip
    out = tmp_path / "run"
    stale = out / ".result.nc.999999999.abcd.tmp"  # the temporary of a killed run (its process is gone)
    out.mkdir()
    stale.write_text("half a file")
    res = run("simulate", str(_write(tmp_path, text)), "-o", str(out), *SHORT)
    line = assert_one_line_error(res, 1) if "warning" not in res.stderr else res.stderr.strip().splitlines()[-1]
    assert res.exit_code == 1 and line.startswith("error: ") and "mean speed" in line and "nominal" in line
    assert not stale.exists()  # stale temporaries of dead runs are cleaned
    result = gr.Result.load(out / "result.nc")
    assert result.ds.attrs["speed_drift"] > 0.01 and "mean speed" in result.ds.attrs["speed_drift_warning"]
    assert (os.stat(out / "result.nc").st_mode & 0o777) == 0o666 & ~_umask()  # 0644, not 0600


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@pytest.mark.parametrize("value, rpm", [('"2000 1/min"', 2000.0), ('"2000 min^-1"', 2000.0), ('"33.3 Hz"', 1998.0),
                                        ('"2000 rpm"', 2000.0)])  # fmt: skip
def test_speed_units_mean_revolutions(paper_text, value, rpm):
    system, _ = loads(_set(paper_text, "input_speed", value))
    assert system.drive.input_speed == pytest.approx(gr.rpm(rpm), rel=1e-12)


@pytest.mark.parametrize("key, value, field, words", [
    ("backlash", '"mm"', "mesh[0].backlash", "a number first"),
    ("input_speed", '"rpm"', "drive.input_speed", "a number first"),
    ("gamma0", '"90"', "mesh[0].gamma0", "has no unit"),
])  # fmt: skip
def test_unit_traps_are_refused(paper_text, key, value, field, words):
    err = _field_error(_set(paper_text, key, value))
    assert err.field == field and words in err.message


def test_bow_keys_its_shape_ignores_are_refused(paper_text):
    base = paper_text + '\n[[bow]]\nshaft = "pinion_shaft"\nmagnitude = "10 um"\n'
    err = _field_error(base + "values = [1e-5, 2e-5]\n")
    assert err.field == "bow[0].values" and "'custom'" in err.message
    err = _field_error(base + "node = 3\n")
    assert err.field == "bow[0].node" and "'kink'" in err.message
    err = _field_error(base + 'phase = "90"\n')
    assert err.field == "bow[0].phase" and "has no unit" in err.message


def test_unit_slips_warn_and_strict_refuses(paper_text, tmp_path):
    path = _write(tmp_path, _set(paper_text, "backlash", "40"))  # 40 m: meant 40 um
    res = run("simulate", str(path), "-o", str(tmp_path / "strict"), "--strict", *SHORT)
    line = assert_one_line_error(res, 2)
    assert "mesh[0].backlash" in line and "--strict" in line
    assert not (tmp_path / "strict" / "result.nc").exists()
    from gearrotor.model.plausibility import plausibility_warnings

    for key, value, field in (("module", "2.0", "gear[0].module"), ("kx", "6.56e5", "bearing[0].kx"),
                              ("mass", "308.3", "gear[0].mass"), ("polar_inertia", "96.0", "gear[0].polar_inertia"),
                              ("outer_diameter", "20.0", "shaft[0].outer_diameter")):  # fmt: skip
        try:
            system, _ = loads(_set(paper_text, key, value))
        except ConfigError as exc:  # a slip that validation catches (e.g. a contact ratio out of range) is fine too
            assert exc.field, exc
            continue
        assert field in [f.field for f in plausibility_warnings(system)], (key, value)
    assert plausibility_warnings(loads(paper_text)[0]) == []


# ------------------------------------------------------------------ 2. runs that cannot finish, and loading
def test_runs_that_cannot_finish_are_refused_up_front(paper_text, tmp_path):
    cases = [
        (_set(paper_text, "duration", "1e12"), "simulation.duration", "samples"),
        (_set(paper_text, "transient", "1e9"), "simulation.transient", "samples"),
        (_set(paper_text, "transient", "2e4"), "simulation.duration", "estimated"),
        (_set(paper_text, "duration", repr(gr.SimulationOptions().sample_dt)), "simulation.duration", "single sample"),
        (_set(paper_text, "cy", "1.8e9"), "simulation.duration", "estimated"),
    ]
    for text, field, words in cases:
        t0 = time.perf_counter()
        res = run("simulate", str(_write(tmp_path, text)), "-o", str(tmp_path / "never"), "--no-progress")
        assert res.exit_code == 2 and time.perf_counter() - t0 < 20
        last = res.stderr.strip().splitlines()[-1]
        assert last.startswith(f"error: {field}: ") and words in last, res.stderr
        assert "Traceback" not in res.stderr
    assert "warning: simulation.dt: the automatic step is" in res.stderr and "e-11 s" in res.stderr  # the stiff damper


def test_shaft_speeds_are_linear_in_the_mesh_order():
    n = 300
    shafts = tuple(gr.Shaft.uniform(f"s{i}", 2, 0.1, 0.02) for i in range(n))
    gears = tuple(g for i in range(n) for g in (gr.Gear(f"a{i}", 2 * i + 1, 20, 2e-3, math.radians(20), 0.02, 0.3, 1e-4),
                                                 gr.Gear(f"b{i}", 2 * i + 2, 20, 2e-3, math.radians(20), 0.02, 0.3, 1e-4)))
    meshes = tuple(gr.Mesh(f"b{i}", f"a{i + 1}", 2.4e8, 4.3e8, 0.07, 4e-5, name=f"m{i}") for i in reversed(range(n - 1)))
    bearings = tuple(gr.Bearing(2 * i + 1, 1e8, 1e8) for i in range(n))
    system = gr.System(shafts, gears, bearings, meshes, gr.Drive(1, 100.0))
    t0 = time.perf_counter()
    speeds = system.shaft_speeds
    assert time.perf_counter() - t0 < 1.0  # was 69 s (cubic)
    assert speeds[-1] == pytest.approx(100.0 * (-1) ** (n - 1))
    t0 = time.perf_counter()
    system.validate()
    assert time.perf_counter() - t0 < 2.0


def test_validation_is_linear_in_the_segments():
    paper = gr.presets.paper()
    long = dataclasses.replace(paper.shafts[0], segment_lengths=(0.3 / 5000,) * 5000, outer_diameters=(0.02,) * 5000,
                               inner_diameters=(0.0,) * 5000)  # fmt: skip
    system = dataclasses.replace(paper, shafts=(long,), gears=(), meshes=(), bows=(),
                                 bearings=(gr.Bearing(2, 1e8, 1e8), gr.Bearing(5000, 1e8, 1e8)),
                                 drive=gr.Drive(1, 100.0))  # fmt: skip
    t0 = time.perf_counter()
    system.validate()
    assert time.perf_counter() - t0 < 2.0  # was quadratic: 28 s for 2000 segments


# ------------------------------------------------------------------ 4. tracebacks
@pytest.mark.parametrize("content", [b"\x00\x01\x02\xff binary", "name = 'x'\n".encode("utf-16"),
                                     ("a = " + "{b = " * 3000 + "1" + "}" * 3000).encode()])  # fmt: skip
def test_unreadable_config_files_are_named(tmp_path, content):
    path = tmp_path / "bad.toml"
    path.write_bytes(content)
    line = assert_one_line_error(run("simulate", str(path), "-o", str(tmp_path / "o")), 2)
    assert str(path) in line


def test_singular_structure_is_one_line(paper_text, tmp_path):
    text = paper_text
    for k in range(4):
        text = _set(text, "kx", "0.0", k)
    line = assert_one_line_error(run("simulate", str(_write(tmp_path, text)), "-o", str(tmp_path / "o"), *SHORT))
    assert "Traceback" not in line


def test_info_names_temporary_empty_damaged_and_sampleless_files(paper_text, tmp_path):
    out = tmp_path / "run"
    assert run("simulate", str(_write(tmp_path, paper_text)), "-o", str(out), *SHORT).exit_code == 0
    good = (out / "result.nc").read_bytes()
    tmp = out / ".result.nc.12345.abc.tmp"
    tmp.write_bytes(good)
    assert "temporary file" in assert_one_line_error(run("info", str(tmp)), 2)
    (tmp_path / "empty.nc").write_bytes(b"")
    assert "empty" in assert_one_line_error(run("info", str(tmp_path / "empty.nc")), 2)
    flipped = bytearray(good)
    rng = np.random.default_rng(1)
    for i in rng.integers(2048, len(flipped), 3000):
        flipped[i] ^= 0xFF
    (tmp_path / "flip.nc").write_bytes(bytes(flipped))
    assert "flip.nc" in assert_one_line_error(run("info", str(tmp_path / "flip.nc")), 2)
    ds = gr.Result.load(out / "result.nc").ds.isel(time=slice(0, 0))
    ds.to_netcdf(tmp_path / "zero.nc")
    assert "0 sample(s)" in assert_one_line_error(run("info", str(tmp_path / "zero.nc")), 2)


def test_full_disk_during_simulate_is_one_line_and_keeps_the_old_result(paper_text, tmp_path, monkeypatch):
    from gearrotor.results import store

    out = tmp_path / "run"
    path = _write(tmp_path, paper_text)
    assert run("simulate", str(path), "-o", str(out), *SHORT).exit_code == 0
    before = (out / "result.nc").read_bytes()

    def full(self, *args):
        raise RuntimeError("NetCDF: HDF error")

    monkeypatch.setattr(store.NetCDFStore, "_write", full)
    calls = []

    def disk_usage(p):  # room when the run is estimated, none when it writes
        calls.append(p)
        return type("U", (), {"free": 1 << 40 if len(calls) == 1 else 0})()

    monkeypatch.setattr(store.shutil, "disk_usage", disk_usage)
    line = assert_one_line_error(run("simulate", str(path), "-o", str(out), *SHORT), 1)
    assert "no space left" in line and "result.nc" in line
    assert (out / "result.nc").read_bytes() == before and sorted(p.name for p in out.iterdir()) == ["result.nc"]


# ------------------------------------------------------------------ 3. signals and leftovers
def test_sigterm_of_simulate_is_an_interruption(paper_text, tmp_path):
    path = _write(tmp_path, _set(paper_text, "duration", "5.0"))
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "gearrotor.cli", "simulate", str(path), "-o", str(out),
                             "--no-progress"], env={**os.environ, "PYTHONPATH": SRC}, stderr=subprocess.PIPE,
                            text=True)  # fmt: skip
    deadline = time.monotonic() + 60
    while not list(out.glob(".result.nc.*.tmp")) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert list(out.glob(".result.nc.*.tmp")), "the run did not start"
    proc.send_signal(signal.SIGTERM)
    t0 = time.monotonic()
    _, err = proc.communicate(timeout=20)
    assert proc.returncode == 143 and time.monotonic() - t0 < 10
    assert "error: terminated" in err and "Traceback" not in err
    assert list(out.iterdir()) == []  # no temporary left, nothing written
