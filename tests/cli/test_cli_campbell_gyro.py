"""``gearrotor campbell`` with beam shafts: the gyroscopic split and the damping/whirl columns (issue 8).

Reference: issue 8, the linearised matrices of ``paper-fe`` give 1916.8 / 2019.5 Hz at
30000 rpm for the 1984 Hz group; ROSS 2.3.0 gives 1915.9 / 2018.4 Hz for the same system.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from .helpers import run


def test_campbell_of_paper_fe_splits_the_1984_hz_pair(tmp_path):
    out = tmp_path / "c"
    res = run("campbell", "paper-fe", "--speeds", "100, 30000 rpm", "--kinematics", "linear", "--out", str(out))
    assert res.exit_code == 0, res.stderr
    df = pd.read_csv(out / "campbell.csv")
    assert {"damping_ratio", "whirl"} <= set(df.columns)
    slow, fast = (df[np.isclose(df.speed_rpm, rpm)] for rpm in (100.0, 30000.0))
    before = np.sort(slow.frequency_hz[(slow.frequency_hz > 1980) & (slow.frequency_hz < 1990)])
    assert before.size == 2 and np.ptp(before) < 1.0  # the (nearly) degenerate pair at 100 rpm
    band = np.sort(fast.frequency_hz[(fast.frequency_hz > 1800) & (fast.frequency_hz < 2100)])
    assert band[0] == pytest.approx(1916.8, rel=5e-3) and band[1] == pytest.approx(2019.5, rel=5e-3)
    low = fast[np.isclose(fast.frequency_hz, band[0])].iloc[0]
    assert low.whirl == "backward" and 0 < low.damping_ratio < 0.1
    assert set(df.whirl) <= {"forward", "backward", "none", "torsional"}
    assert {"forward", "backward"} <= set(fast.whirl)
