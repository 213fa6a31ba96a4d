"""MODEL.md B5, the Kahraman-Singh backlash oscillator, to its stated precision.

Built from gearrotor's elements (a gear pair on stiff supports, constant mesh stiffness,
``linear`` kinematics, driven by a harmonic static transmission error; the construction and
its nondimensional scaling are in ``tests/unit/study_systems.ks_system``) and swept by
continuation (``gearrotor.studies.frequency_sweep``) on a grid refined near both jumps.
B5: linear branch X = 0.0727 at Omega = 0.65; sweeping up the response jumps between
Omega = 0.730 and 0.732 (X 0.127 -> 0.406); sweeping down the upper branch (X = 0.4887 at
0.65, 0.4363 at 0.70, 0.3520 at 0.80, 0.2501 at 1.00) drops between 0.586 and 0.584.
X is half the peak-to-peak of x = delta / b0.
"""

from __future__ import annotations

import numpy as np
import pytest

from gearrotor.studies import SweepOptions, frequency_sweep
from tests.unit.study_systems import B0, ks_speed, ks_system

FINE_DOWN = np.round(np.arange(0.575, 0.6001, 0.0025), 4)
FINE_UP = np.round(np.arange(0.7225, 0.7451, 0.0025), 4)
OMEGAS = np.unique(np.concatenate([FINE_DOWN, [0.62, 0.65, 0.68, 0.70, 0.71], FINE_UP, [0.76, 0.8, 0.9, 1.0]]))
OPTIONS = SweepOptions(settle_periods=400, record_periods=40, samples_per_period=64)


@pytest.fixture(scope="module")
def b5():
    fr = frequency_sweep(ks_system, [ks_speed(o) for o in OMEGAS], options=OPTIONS, workers=2)
    return {d: fr.metric("dte_p2p", d) / 2 / B0 for d in ("up", "down")}


def _jump(X: np.ndarray, direction: str) -> tuple[float, float]:
    """(Omega before, Omega after) of the largest change of X between neighbours, in sweep order."""
    order = np.arange(len(OMEGAS)) if direction == "up" else np.arange(len(OMEGAS))[::-1]
    dx = np.abs(np.diff(X[order]))
    k = int(np.argmax(dx))
    return float(OMEGAS[order][k]), float(OMEGAS[order][k + 1])


@pytest.mark.slow
def test_b5_jump_speeds_within_0005(b5):
    before, after = _jump(b5["up"], "up")
    assert abs(0.5 * (before + after) - 0.731) <= 0.005, (before, after)
    before, after = _jump(b5["down"], "down")
    assert abs(0.5 * (before + after) - 0.585) <= 0.005, (before, after)


@pytest.mark.slow
def test_b5_branch_amplitudes_within_1_percent(b5):
    at = {round(float(o), 4): i for i, o in enumerate(OMEGAS)}
    assert b5["up"][at[0.65]] == pytest.approx(0.0727, rel=0.01)  # linear branch
    for omega, X in ((0.65, 0.4887), (0.70, 0.4363), (0.80, 0.3520), (1.00, 0.2501)):  # upper branch
        assert b5["down"][at[omega]] == pytest.approx(X, rel=0.01), omega
