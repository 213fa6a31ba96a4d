"""`gearrotor bench --quick` runs end to end and writes valid JSON with every figure."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

KEYS = {
    "single_case": {"wall_s", "mesh_periods_per_s", "rms_rel_error", "p2p_rel_error"},
    "baseline": {"mesh_periods_per_s"},
    "sweep": {"cases_per_min", "speedup"},
    "memory": {"case_peak_mb", "long_run_peak_mb"},
    "startup": {"warm_s", "cold_s"},
}


@pytest.mark.slow
def test_bench_quick_writes_valid_json(tmp_path):
    path = tmp_path / "bench.json"
    proc = subprocess.run([sys.executable, "-m", "gearrotor.cli", "bench", "--quick", "--json", str(path)],
                          capture_output=True, text=True, timeout=1500)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "gearrotor / baseline" in proc.stdout
    data = json.loads(path.read_text())
    for key, fields in KEYS.items():
        assert fields <= set(data[key]), key
        for f in fields - {"rms_rel_error", "p2p_rel_error"}:
            assert math.isfinite(data[key][f]) and data[key][f] > 0, (key, f)
    # the accuracy condition of the single case
    assert 0 <= data["single_case"]["rms_rel_error"] < 2e-3
    assert 0 <= data["single_case"]["p2p_rel_error"] < 1e-2
    assert math.isfinite(data["ratio"]) and data["ratio"] > 1
    assert {"platform", "cpu_count", "versions", "commit"} <= set(data["machine"])
    assert data["machine"]["versions"]["gearrotor"]
    assert data["sweep"]["cases"] == 32
