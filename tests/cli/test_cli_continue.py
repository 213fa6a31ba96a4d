"""``gearrotor continue STUDY.toml --out DIR``: a short continuation of the light gear pair,
its files, and a resumed rerun that keeps the stored points."""

from __future__ import annotations

import numpy as np
import pandas as pd
from click.testing import CliRunner

from gearrotor.analysis import load
from gearrotor.cli import main
from gearrotor.config import dumps
from tests.unit.study_systems import small_pair

STUDY = """
name = "pair, mesh damping"
base = "pair.toml"
parameter = "mesh[0].damping_ratio"
start = 0.07
stop = 0.09
metrics = ["dte_p2p", "dte_rms"]

[continuation]
max_points = {n}
settle_periods = 10
dp_max = 0.25
"""


def test_continue_command_writes_and_resumes(tmp_path):
    (tmp_path / "pair.toml").write_text(dumps(small_pair()))
    (tmp_path / "study.toml").write_text(STUDY.format(n=2))
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["continue", str(tmp_path / "study.toml"), "--out", str(out), "--no-progress"])
    assert r.exit_code == 0, r.output
    assert "2 points, 2 stable; INCOMPLETE: the branch stopped inside the range: max_points reached" in r.output
    assert "warning: continuation in mesh[0].damping_ratio: the branch stopped at mesh[0].damping_ratio = 0.07" in r.output
    for f in ("branch.nc", "branch.csv", "branch.png"):
        assert (out / f).is_file()
    first = load(out / "branch.nc")
    table = pd.read_csv(out / "branch.csv")
    assert list(table["parameter"]) == list(first.parameter) and first.parameter[0] == 0.07
    assert np.all(np.diff(first.parameter) > 0)
    # a rerun with more points resumes: the stored points are kept as they are
    (tmp_path / "study.toml").write_text(STUDY.format(n=3))
    r = CliRunner().invoke(main, ["continue", str(tmp_path / "study.toml"), "--out", str(out), "--no-progress"])
    assert r.exit_code == 0, r.output
    again = load(out / "branch.nc")
    assert again.ds.sizes["point"] == 3
    np.testing.assert_array_equal(again.parameter[:2], first.parameter)


def test_continue_command_rejects_unknown_keys(tmp_path):
    (tmp_path / "pair.toml").write_text(dumps(small_pair()))
    (tmp_path / "study.toml").write_text(STUDY.format(n=3) + "bogus = 1\n")
    r = CliRunner().invoke(main, ["continue", str(tmp_path / "study.toml"), "--out", str(tmp_path / "o")])
    assert r.exit_code != 0 and "bogus" in r.output


def test_branch_file_loads_in_a_fresh_process(tmp_path):
    import subprocess
    import sys

    (tmp_path / "pair.toml").write_text(dumps(small_pair()))
    (tmp_path / "study.toml").write_text(STUDY.format(n=1))
    out = tmp_path / "out"
    assert CliRunner().invoke(main, ["continue", str(tmp_path / "study.toml"), "--out", str(out)]).exit_code == 0
    code = f"import gearrotor.analysis as a; print(type(a.load({str(out / 'branch.nc')!r})).__name__)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.stdout.strip() == "Branch", r.stderr


def _continue(tmp_path, study: str, out):
    """``gearrotor continue`` on ``study`` (the light pair beside it) into ``out``; the result."""
    (tmp_path / "pair.toml").write_text(dumps(small_pair()))
    (tmp_path / "study.toml").write_text(study)
    return CliRunner().invoke(main, ["continue", str(tmp_path / "study.toml"), "--out", str(out), "--no-progress"])


def test_continue_from_both_ends_writes_both_branches_and_resumes(tmp_path):
    """``both_ends = true``: the branch from start stops inside the range (max_points), so the
    branch from stop towards start is run too, into branch_from_end.nc/.csv, drawn in the same
    figure; the part that neither reached is named in a warning; a rerun resumes both."""
    study = STUDY.replace("[continuation]", "both_ends = true\n\n[continuation]")
    out = tmp_path / "out"
    r = _continue(tmp_path, study.format(n=2), out)
    assert r.exit_code == 0, r.output
    assert "in mesh[0].damping_ratio from 0.07: 2 points, 2 stable; stopped inside the range" in r.output
    assert "in mesh[0].damping_ratio from 0.09: 2 points, 2 stable; INCOMPLETE" in r.output
    assert "from both ends: neither branch reached 0.07" in r.output
    for f in ("branch.nc", "branch.csv", "branch_from_end.nc", "branch_from_end.csv", "branch.png"):
        assert (out / f).is_file()
    first, second = load(out / "branch.nc"), load(out / "branch_from_end.nc")
    assert first.parameter[0] == 0.07 and np.all(np.diff(first.parameter) > 0)
    assert second.parameter[0] == 0.09 and np.all(np.diff(second.parameter) < 0)
    assert first.parameter[-1] < second.parameter[-1]  # the gap the warning names
    assert list(pd.read_csv(out / "branch_from_end.csv")["parameter"]) == list(second.parameter)
    r = _continue(tmp_path, study.format(n=3), out)
    assert r.exit_code == 0, r.output
    again, again2 = load(out / "branch.nc"), load(out / "branch_from_end.nc")
    assert again.ds.sizes["point"] == again2.ds.sizes["point"] == 3
    np.testing.assert_array_equal(again.parameter[:2], first.parameter)
    np.testing.assert_array_equal(again2.parameter[:2], second.parameter)


def test_continue_both_ends_must_be_true_or_false(tmp_path):
    r = _continue(tmp_path, STUDY.replace("[continuation]", 'both_ends = "yes"\n\n[continuation]').format(n=2),
                  tmp_path / "o")
    assert r.exit_code != 0 and "both_ends" in r.output and "expected true or false" in r.output
