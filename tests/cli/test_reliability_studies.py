"""issue 14, studies: folder ownership, failed cases, workers that outlive their driver, Dask hangs.

See docs/reliability.md. The Dask tests use a real ``distributed.LocalCluster``; the 20-trial
SIGTERM measurement is ``benchmarks/reliability_dask_sigterm.py``.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

import gearrotor as gr
from gearrotor.errors import ConfigError
from gearrotor.studies.runner import Case, ClusterError, Runner
from gearrotor.studies.store import CaseStore
from tests.cli.helpers import assert_one_line_error, run

SRC = str(Path(gr.__file__).resolve().parents[1])
ENV = {**os.environ, "PYTHONPATH": SRC}


def _sleep_case(case):
    time.sleep(float(case.params.get("sleep", 60.0)))
    return {"x": 1.0}


@pytest.fixture
def grid(tmp_path) -> Path:
    """A grid of two cases of the paper system: dt = 2e-5 s diverges (beyond RK4's limit), 1e-5 s runs."""
    study = tmp_path / "grid.toml"
    study.write_text(textwrap.dedent("""
        name = "dt"
        base = "paper"
        metrics = ["dte_rms"]
        [set]
        "simulation.duration" = "2 ms"
        "simulation.transient" = "2 ms"
        "simulation.sample_dt" = "20 us"
        [[parameter]]
        path = "simulation.dt"
        values = [2e-5, 1e-5]
    """))
    return study


def test_a_study_with_failed_cases_exits_non_zero_listing_them(grid, tmp_path):
    res = run("sweep", str(grid), "--out", str(tmp_path / "s"), "--workers", "1", "--no-progress")
    assert res.exit_code == 1
    lines = res.stderr.strip().splitlines()
    assert any(line.startswith("failed: ") and "diverged" in line for line in lines), res.stderr
    assert lines[-1].startswith("error: 1 of 2 case(s) failed") and "--allow-failures" in lines[-1]
    res = run("sweep", str(grid), "--out", str(tmp_path / "s"), "--workers", "1", "--no-progress", "--allow-failures")
    assert res.exit_code == 0, res.stderr  # resumed: nothing rerun, failures allowed


def test_a_second_run_on_a_study_folder_is_refused_while_one_runs(tmp_path):
    holder = subprocess.Popen([sys.executable, "-c", "import sys, time; from gearrotor.studies.store import CaseStore; "
                               f"s = CaseStore({str(tmp_path / 'study')!r}); print('locked', flush=True); time.sleep(60)"],
                              env=ENV, stdout=subprocess.PIPE, text=True)  # fmt: skip
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(ConfigError) as info:
            CaseStore(tmp_path / "study")
        assert info.value.field == "--out" and "in use by a running study" in info.value.message
        assert f"pid {holder.pid}" in info.value.message
    finally:
        holder.kill()
        holder.wait()
    CaseStore(tmp_path / "study")  # the lock died with its process


def test_a_different_study_in_a_folder_that_holds_one_is_refused(grid, tmp_path):
    CaseStore(tmp_path / "s").claim({"kind": "grid", "name": "other", "parameters": ["mesh[0].backlash"]})
    line = assert_one_line_error(run("sweep", str(grid), "--out", str(tmp_path / "s"), "--workers", "1"), 2)
    assert "holds another study" in line and "'other'" in line
    assert not (tmp_path / "s" / "records" / "dt.json").exists()


def _children(pid: int) -> list[int]:
    out = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        out += [int(c) for c in (task / "children").read_text().split()]
    return out


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    stat = Path(f"/proc/{pid}/stat")
    return stat.exists() and stat.read_text().split()[2] != "Z"


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs /proc")
def test_pool_workers_die_with_a_killed_driver(tmp_path):
    driver = subprocess.Popen([sys.executable, "-c", textwrap.dedent(f"""
        from gearrotor.studies.runner import Case, run_cases
        from tests.cli.test_reliability_studies import _sleep_case
        run_cases([Case(str(i)) for i in range(4)], _sleep_case, {str(tmp_path / 's')!r}, workers=2, progress=False)
    """)], env={**ENV, "PYTHONPATH": SRC + os.pathsep + str(Path(__file__).resolve().parents[2])})  # fmt: skip
    deadline = time.monotonic() + 60
    workers: list[int] = []
    while len(workers) < 2 and time.monotonic() < deadline:
        time.sleep(0.2)
        workers = _children(driver.pid)
    assert len(workers) >= 2, "the pool did not start"
    driver.send_signal(signal.SIGKILL)
    driver.wait()
    deadline = time.monotonic() + 10
    while any(_alive(w) for w in workers) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(_alive(w) for w in workers)


# ------------------------------------------------------------------ Dask
distributed = pytest.importorskip("distributed")


def test_nonsense_and_silent_schedulers_fail_within_the_timeout(grid, tmp_path):
    line = assert_one_line_error(run("sweep", str(grid), "--out", str(tmp_path / "a"), "--scheduler", "nonsense"), 2)
    assert "scheduler" in line and "'nonsense'" in line
    with socket.socket() as silent:  # accepts connections, never answers (like a dashboard port to a Dask client)
        silent.bind(("127.0.0.1", 0))
        silent.listen()
        address = f"tcp://127.0.0.1:{silent.getsockname()[1]}"
        t0 = time.monotonic()
        res = run("sweep", str(grid), "--out", str(tmp_path / "b"), "--scheduler", address, "--scheduler-timeout", "2")
        assert time.monotonic() - t0 < 8
    assert res.exit_code == 2 and "cannot reach the Dask scheduler" in res.stderr.strip().splitlines()[-1]


def test_a_cluster_that_lost_all_its_workers_is_a_clear_error_within_the_timeout(tmp_path):
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cl:
        runner = Runner(scheduler=cl.scheduler_address, timeout=2.0, progress=False)
        backend = runner._get_backend()
        futures = {backend.submit(_sleep_case, Case(str(i), {"sleep": 30.0})): i for i in range(2)}
        cl.scale(0)
        t0 = time.monotonic()
        with pytest.raises(ClusterError) as info:
            while True:
                backend.wait(list(futures))
        assert time.monotonic() - t0 < 2.0 + 4.0
        assert "no workers for 2 s" in str(info.value) and "rerun the same command to resume" in str(info.value)
        runner.close()


def _sigterm_trial(study: Path, out: Path, address: str) -> tuple[float, int, str]:
    proc = subprocess.Popen([sys.executable, "-m", "gearrotor.cli", "sweep", str(study), "--out", str(out),
                             "--scheduler", address, "--no-progress"], env=ENV, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not list((out / "records").glob("*.json")) and time.monotonic() < deadline:
        time.sleep(0.05)  # wait until cases are being stored (the driver is in its loop, writing)
    proc.send_signal(signal.SIGTERM)
    t0 = time.monotonic()
    try:
        _, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        _, err = proc.communicate()
        return float("inf"), -9, err
    return time.monotonic() - t0, proc.returncode, err


def sigterm_study(tmp_path: Path, n: int = 40) -> Path:
    """A grid of ``n`` short cases of the paper system (a few ms each), saving their mesh data."""
    study = tmp_path / "many.toml"
    values = ", ".join(f'"{20 + i * 0.5} um"' for i in range(n))
    study.write_text(textwrap.dedent(f"""
        name = "many"
        base = "paper"
        save = "mesh"
        metrics = ["dte_rms"]
        [set]
        "simulation.duration" = "3 ms"
        "simulation.transient" = "1 ms"
        [[parameter]]
        path = "mesh[0].backlash"
        values = [{values}]
    """))
    return study


def test_sigterm_of_a_scheduler_sweep_stops_it_within_10_s(tmp_path):
    """One trial here (worker threads in this process, whose kernels are compiled already);
    benchmarks/reliability_dask_sigterm.py runs 20 with worker processes."""
    study = sigterm_study(tmp_path)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None,
                                  protocol="tcp") as cl:  # fmt: skip
        for trial in range(1):
            seconds, code, err = _sigterm_trial(study, tmp_path / f"t{trial}", cl.scheduler_address)
            assert seconds < 10 and code == 143, err
            assert "error: terminated" in err and "Traceback" not in err
