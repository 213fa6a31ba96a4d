"""The study runner: local processes, one process, Dask; failures recorded; interrupt and resume.

Every case is a short simulation of a small 18-DOF gear pair (tens of ms), or a trivial function.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import gearrotor as gr
from gearrotor.studies.cases import SimulationCase, simulate_case
from gearrotor.studies.runner import WORKER_DIED, Case, CaseOutput, Runner, run_cases
from gearrotor.studies.store import CaseStore

from .study_systems import small_pair

ROOT = Path(__file__).resolve().parents[2]
SHORT = gr.SimulationOptions(transient=0.004, duration=0.006)
METRICS = ("dte_rms", "dte_p2p", "dte_amp_fm")


def bow_cases(n: int = 6, options: gr.SimulationOptions = SHORT) -> list[Case]:
    """n cases of the small pair with growing pinion bow."""
    bows = np.linspace(0.0, 30e-6, n)
    return [Case(f"bow-{i}", {"bow": float(b)}, SimulationCase(small_pair(bow=float(b)), options, METRICS, keep="mesh"))
            for i, b in enumerate(bows)]  # fmt: skip


def metrics_of(records) -> list[dict]:
    return [(r.id, r.status, r.metrics) for r in records]


# ---------------------------------------------------------------------- trivial case functions
def square(case: Case) -> dict:
    """x^2, and a random number from the case's own seed."""
    return {"x2": case.params["x"] ** 2, "draw": float(np.random.default_rng(case.seed).random())}


def fragile(case: Case) -> dict:
    """Raises for ``fail``, kills its worker process for ``die``."""
    if case.params.get("die"):
        os._exit(3)
    if case.params.get("fail"):
        raise ValueError(f"case {case.id} is bad")
    return square(case)


_INTERRUPT = {"after": None, "count": 0}


def interruptible(case: Case) -> CaseOutput:
    """simulate_case, but a KeyboardInterrupt (as from Ctrl-C) once ``_INTERRUPT['after']`` cases ran."""
    if _INTERRUPT["after"] is not None and _INTERRUPT["count"] >= _INTERRUPT["after"]:
        raise KeyboardInterrupt
    _INTERRUPT["count"] += 1
    return simulate_case(case)


# ---------------------------------------------------------------------- tests
def test_case_seed_and_token_are_deterministic():
    a, b = Case("c1", {"x": 1.0}), Case("c1", {"x": 1.0})
    assert a.seed == b.seed and a.token == b.token
    assert Case("c2", {"x": 1.0}).seed != a.seed
    assert Case("c1", {"x": 2.0}).token != a.token
    s = small_pair(bow=1e-5)
    _ = s.shaft_speeds  # a cached property filled in one copy only must not change the token
    p1 = Case("c", {}, SimulationCase(s, SHORT))
    p2 = Case("c", {}, SimulationCase(small_pair(bow=1e-5), SHORT))
    assert p1.token == p2.token
    assert Case("c", {}, SimulationCase(small_pair(bow=2e-5), SHORT)).token != p1.token


def test_one_worker_runs_in_this_process_and_pool_gives_the_same(tmp_path):
    cases = [Case(f"c{i}", {"x": float(i)}) for i in range(5)]
    pid_seen = []

    def local(case):  # a closure: only the in-process runner can run it
        pid_seen.append(os.getpid())
        return square(case)

    one = run_cases(cases, local, tmp_path / "one", workers=1, progress=False)
    assert set(pid_seen) == {os.getpid()}
    two = run_cases(cases, square, tmp_path / "two", workers=2, progress=False)
    assert metrics_of(one) == metrics_of(two)
    assert {r.worker.split(":")[1] for r in two} != {str(os.getpid())}
    assert (tmp_path / "two" / "index.csv").read_text().splitlines()[0].startswith("id,status,x,x2,draw")


def test_a_failing_case_and_a_dead_worker_are_recorded_and_the_study_completes(tmp_path):
    cases = [Case(f"c{i}", {"x": float(i), "fail": i == 1, "die": i == 3}) for i in range(6)]
    recs = run_cases(cases, fragile, tmp_path, workers=2, progress=False)
    status = {r.id: r.status for r in recs}
    assert status == {"c0": "done", "c1": "failed", "c2": "done", "c3": "failed", "c4": "done", "c5": "done"}
    assert recs[1].error == "ValueError: case c1 is bad" and "Traceback" in recs[1].traceback
    assert recs[3].error == WORKER_DIED
    assert recs[5].metrics["x2"] == 25.0
    index = (tmp_path / "index.csv").read_text()
    assert "ValueError: case c1 is bad" in index and "worker process died" in index
    # failed cases are kept on a rerun, and run again on request
    again = run_cases(cases, fragile, tmp_path, workers=1, progress=False)
    assert metrics_of(again) == metrics_of(recs)
    fixed = [Case(c.id, {**c.params, "die": False, "fail": False}) for c in cases]
    assert all(r.ok for r in run_cases(fixed, fragile, tmp_path, workers=1, progress=False))


def test_a_diverging_configuration_is_recorded_with_its_error(tmp_path):
    bad = gr.SimulationOptions(transient=0.0, duration=0.01, sample_dt=1e-4, solver=gr.SolverOptions(dt=1e-4))
    cases = bow_cases(3)
    cases[1] = Case("bow-1", cases[1].params, SimulationCase(cases[1].payload.system, bad, METRICS))
    recs = run_cases(cases, simulate_case, tmp_path, workers=1, progress=False)
    assert [r.status for r in recs] == ["done", "failed", "done"]
    assert recs[1].error.startswith("SimulationError: the run diverged") and "too large" in recs[1].error


def test_dask_local_cluster_gives_the_same_results_as_the_local_runner(tmp_path):
    distributed = pytest.importorskip("distributed")
    cases = bow_cases(4)
    local = run_cases(cases, simulate_case, tmp_path / "local", workers=1, progress=False)
    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None)
    with cluster, distributed.Client(cluster) as client:
        remote = run_cases(cases, simulate_case, tmp_path / "dask", scheduler=client, progress=False)
        assert client.status == "running"  # a client given is left open
    assert metrics_of(remote) == metrics_of(local)
    a, b = CaseStore(tmp_path / "local"), CaseStore(tmp_path / "dask")
    for c in cases:
        np.testing.assert_array_equal(a.data(c.id)["dte"].values, b.data(c.id)["dte"].values)


def test_interrupted_study_resumes_without_recomputing_and_matches_an_uninterrupted_run(tmp_path):
    cases = bow_cases(6)
    full = run_cases(cases, simulate_case, tmp_path / "full", workers=1, progress=False)
    _INTERRUPT.update(after=3, count=0)
    try:
        with pytest.raises(KeyboardInterrupt):
            run_cases(cases, interruptible, tmp_path / "cut", workers=1, progress=False)
    finally:
        _INTERRUPT.update(after=None)
    store = CaseStore(tmp_path / "cut")
    assert sorted(store.records()) == ["bow-0", "bow-1", "bow-2"]
    assert len((tmp_path / "cut" / "index.csv").read_text().splitlines()) == 4  # written on the way out
    stamps = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "cut" / "records").iterdir()}
    _INTERRUPT.update(count=0)
    resumed = run_cases(cases, interruptible, tmp_path / "cut", workers=1, progress=False)
    assert _INTERRUPT["count"] == 3  # only the missing cases ran
    assert {p.name: p.stat().st_mtime_ns for p in (tmp_path / "cut" / "records").iterdir() if p.name in stamps} == stamps
    assert metrics_of(resumed) == metrics_of(full)
    for c in cases:
        np.testing.assert_array_equal(CaseStore(tmp_path / "cut").data(c.id)["dte"].values,
                                      CaseStore(tmp_path / "full").data(c.id)["dte"].values)  # fmt: skip


_KILLED_SCRIPT = """
import sys
sys.path.insert(0, {root!r})
from gearrotor.studies.cases import simulate_case
from gearrotor.studies.runner import run_cases
from tests.unit.test_runner import bow_cases, SLOW
run_cases(bow_cases(6, SLOW), simulate_case, {store!r}, workers=1, progress=False)
"""
#: Long enough per case (about 0.1 s) for the kill to fall mid-study.
SLOW = gr.SimulationOptions(transient=0.03, duration=0.05)


def test_a_killed_process_leaves_complete_cases_and_the_rerun_matches(tmp_path):
    """SIGKILL (no clean-up at all) while the study runs in another process, then resume here."""
    store = tmp_path / "killed"
    script = _KILLED_SCRIPT.format(root=str(ROOT), store=str(store))
    proc = subprocess.Popen([sys.executable, "-c", script], cwd=ROOT)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            if len(list((store / "records").glob("*.json"))) >= 2:
                break
            time.sleep(0.01)
        assert proc.poll() is None, "the study finished before it could be killed"
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait(timeout=60)
    done = sorted(p.stem for p in (store / "records").glob("*.json"))
    assert 2 <= len(done) < 6
    for p in (store / "records").glob("*.json"):
        rec = json.loads(p.read_text())  # every record is complete, and so are its data
        assert rec["status"] == "done" and (store / "data" / f"{rec['id']}.nc").is_file()
    cases = bow_cases(6, SLOW)
    with Runner(workers=1, progress=False) as runner:
        resumed = runner.run(cases, simulate_case, store)
        assert not list(store.rglob(".*.tmp"))
        full = runner.run(cases, simulate_case, tmp_path / "full")
    assert metrics_of(resumed) == metrics_of(full)
