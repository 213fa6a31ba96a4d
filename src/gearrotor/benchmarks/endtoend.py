"""What the user waits for: the whole ``gearrotor paper`` command, and the cost of a study's
cases outside the kernel (the ``paper_study`` and ``study_grid`` figures of ``gearrotor bench``).

- :func:`paper_study` runs ``gearrotor paper`` in a fresh process (warm kernel cache) and
  reads, from the files it wrote, how long each case spent in the compiled integrator
  (the ``kernel_s`` attribute of a result). It reports the wall time, the integration time
  (the sum over the cases: what one core would spend integrating), their ratio, and the
  kernel share: the integration time over the core-seconds the command had
  (wall time x workers).
- :func:`study_grid` runs a 64-case bow grid (8 magnitudes x 8 phases of the pinion-shaft
  bow at 2000 rpm, 0.3 s per case) through the study runner (:mod:`gearrotor.studies.runner`,
  the path of :func:`gearrotor.studies.bow_grid`) on one worker and on all cores. The per-case
  overhead is everything a case costs besides its kernel time (set-up, result, metrics,
  store, worker start), over the kernel time; the speed-up is the one-worker wall time over
  the all-core one.
"""

from __future__ import annotations

import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

#: The spans of the paper study: (duration, transient) in s; full and quick.
PAPER_SPANS = {False: (0.36, 0.2), True: (0.01, 0.01)}
#: The bow grid: (magnitudes, phases, duration, transient); full and quick.
GRID = {False: (8, 8, 0.2, 0.1), True: (4, 2, 0.004, 0.002)}


def paper_study(quick: bool = False) -> dict:
    """Wall time of ``gearrotor paper`` (fresh process) and the part of it spent integrating."""
    from ..results.result import Result
    from ..studies.paper import _cores

    duration, transient = PAPER_SPANS[quick]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "paper"
        cmd = [sys.executable, "-m", "gearrotor.cli", "paper", "--out", str(out), "--no-progress",
               "--duration", repr(duration), "--transient", repr(transient)]  # fmt: skip
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        wall = time.perf_counter() - t0
        kernel = []
        for path in sorted(out.glob("*.nc")):
            with Result.load(path, lazy=True).ds as ds:
                kernel.append(float(ds.attrs["kernel_s"]))
        files = len(list(out.iterdir()))
    workers = min(len(kernel), _cores())
    integration = float(sum(kernel))
    return {
        "wall_s": wall,
        "integration_s": integration,
        "wall_over_integration": wall / integration,
        "workers": workers,
        "kernel_share": integration / (wall * workers),
        "cases": len(kernel),
        "files": files,
        "simulated_s_per_case": duration + transient,
    }


def kernel_seconds(result) -> float:
    """The wall time a result spent in the compiled integrator (s): an extra metric of a case."""
    return float(result.ds.attrs["kernel_s"])


def _grid_cases(quick: bool):
    from ..model.presets import paper
    from ..simulation import SimulationOptions
    from ..studies.bow import with_bow
    from ..studies.cases import SimulationCase
    from ..studies.runner import Case

    n_mag, n_phase, duration, transient = GRID[quick]
    system = paper()
    opts = SimulationOptions(transient=transient, duration=duration)
    cases = []
    for i, m in enumerate(np.linspace(0.005e-3, 0.05e-3, n_mag)):
        for j, p in enumerate(np.linspace(0.0, 2 * math.pi, n_phase, endpoint=False)):
            payload = SimulationCase(with_bow(system, "pinion_shaft", float(m), float(p)), opts,
                                     extra={"kernel_s": kernel_seconds})  # fmt: skip
            cases.append(Case(f"m{i:03d}-p{j:03d}", {"magnitude": float(m), "phase": float(p)}, payload))
    return cases


def study_grid(quick: bool = False, workers: int | None = None) -> dict:
    """A 64-case bow grid on one worker and on all cores: per-case overhead and speed-up."""
    from ..studies.paper import _cores
    from ..studies.runner import Runner
    from ..studies.cases import simulate_case
    from ..studies.store import CaseStore

    from dataclasses import replace

    from ..simulation import simulate

    workers = workers or _cores()
    cases = _grid_cases(quick)
    first = cases[0].payload
    simulate(first.system, replace(first.options, transient=0.0, duration=0.001))  # load the compiled kernels
    out = {"cases": len(cases), "workers": workers, "simulated_s_per_case": cases[0].payload.options.transient
           + cases[0].payload.options.duration}  # fmt: skip
    for label, n in (("one_worker", 1), ("all_cores", workers)):
        store = CaseStore(None)
        t0 = time.perf_counter()
        with Runner(workers=n, progress=False) as runner:
            records = runner.run(cases, simulate_case, store, desc="bench grid")
        wall = time.perf_counter() - t0
        if not all(r.ok for r in records):
            raise RuntimeError(f"a case of the bench grid failed: {[r.error for r in records if not r.ok][:1]}")
        kernel = sum(r.metrics["kernel_s"] for r in records)
        out[label] = {
            "wall_s": wall,
            "kernel_s": kernel,
            "case_wall_s": sum(r.wall_s for r in records),
            # all the time the cases cost beyond their kernels, per core-second of kernel
            "overhead": (wall * n - kernel) / kernel,
            "cases_per_min": len(cases) / wall * 60.0,
        }
        out.setdefault("dte_rms", [r.metrics["dte_rms"] for r in records])
        if n > 1 and not np.array_equal(out["dte_rms"], [r.metrics["dte_rms"] for r in records]):
            raise RuntimeError("the parallel grid gave other results than the serial one")
    out["speedup"] = out["one_worker"]["wall_s"] / out["all_cores"]["wall_s"]
    out["overhead_per_case"] = out["one_worker"]["overhead"]
    del out["dte_rms"]
    return out


__all__ = ["paper_study", "study_grid", "kernel_seconds", "PAPER_SPANS", "GRID"]
