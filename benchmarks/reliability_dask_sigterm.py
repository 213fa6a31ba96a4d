"""issue 14: SIGTERM of a ``gearrotor sweep --scheduler`` stops it within 10 s, N trials out of N.

Starts a real ``distributed.LocalCluster`` (worker processes, tcp), then for each trial runs
``gearrotor sweep`` on it in a subprocess, waits until the driver is storing cases, sends
SIGTERM and measures how long the driver takes to exit. Prints one line per trial and a
summary; exit code 0 if every trial stopped within 10 s with exit code 143.

    PYTHONPATH=src python benchmarks/reliability_dask_sigterm.py --trials 20
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.cli.test_reliability_studies import _sigterm_trial, sigterm_study  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    import distributed

    times = []
    with tempfile.TemporaryDirectory() as tmp, distributed.LocalCluster(
        n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None, protocol="tcp"
    ) as cluster:
        study = sigterm_study(Path(tmp), n=80)
        for trial in range(args.trials):
            seconds, code, err = _sigterm_trial(study, Path(tmp) / f"t{trial}", cluster.scheduler_address)
            ok = seconds < 10 and code == 143 and "Traceback" not in err
            times.append(seconds if ok else float("inf"))
            print(f"trial {trial + 1:2d}: exit {code} after {seconds:.2f} s {'ok' if ok else 'FAILED: ' + err[-300:]}",
                  flush=True)  # fmt: skip
    good = sum(t < 10 for t in times)
    finite = [t for t in times if t < 10]
    print(f"{good} of {len(times)} trials stopped within 10 s; max {max(finite, default=float('nan')):.2f} s, "
          f"mean {sum(finite) / max(1, len(finite)):.2f} s")
    return 0 if good == len(times) else 1


if __name__ == "__main__":
    sys.exit(main())
