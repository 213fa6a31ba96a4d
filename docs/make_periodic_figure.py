"""Regenerate the continuation figure of docs/analyses.md: ``python docs/make_periodic_figure.py``.

The Kahraman-Singh oscillator of the tests (``tests/unit/study_systems.py``, benchmark B5 of
docs/validation.md): one continuation of its periodic orbits in Omega from 0.5 to 0.9, over the
time-domain sweep up and down at the same speeds. About a minute on 2 cores; the numbers quoted
in the text are printed.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import tests.unit.study_systems as ks
from gearrotor.analysis.periodic import ShootingOptions
from gearrotor.plot.sweeps import new_figure
from gearrotor.studies import SweepOptions, frequency_sweep
from gearrotor.studies.periodic_continuation import ContinuationOptions, continue_orbits

OUT = ROOT / "docs" / "figures"


def ks_of_omega(Omega: float):
    return ks.ks_system(ks.ks_speed(Omega))


def main():
    t = time.perf_counter()
    branch = continue_orbits(ks_of_omega, 0.5, 0.9, parameter="Omega",
                             options=ContinuationOptions(dp_max=0.02, shooting=ShootingOptions(settle_periods=300)))
    t_branch = time.perf_counter() - t
    print(f"continuation: {branch.ds.sizes['point']} points in {t_branch:.1f} s")
    for b in branch.bifurcations():
        print(f"  {b['label']} at Omega = {b['parameter']:.5f}, X = {b['dte_p2p'] / 2 / ks.B0:.4f}")
    omegas = np.round(np.arange(0.50, 0.9001, 0.01), 3)
    t = time.perf_counter()
    fr = frequency_sweep(ks.ks_system, [ks.ks_speed(o) for o in omegas],
                         options=SweepOptions(settle_periods=150, record_periods=30))
    print(f"time-domain sweep up and down, {len(omegas)} speeds: {time.perf_counter() - t:.1f} s")
    fig, (ax,) = new_figure(1, 1, width=6.4, row_height=3.6)
    branch.plot(metric="dte_p2p", ax=ax, scale=0.5 / ks.B0, xlabel="Ω = ω_mesh / ω_n",
                ylabel="X = half peak-to-peak of δ / b₀", label="continuation")
    for d, mk in (("up", "^"), ("down", "v")):
        ax.plot(omegas, fr.metric("dte_p2p", d) / 2 / ks.B0, mk, ms=4, color="C1" if d == "up" else "C2",
                label=f"time domain, sweep {d}")
    ax.legend(fontsize="small")
    OUT.mkdir(parents=True, exist_ok=True)
    fig.savefig(OUT / "study_periodic_continuation.png", dpi=90)


if __name__ == "__main__":
    main()
