"""MODEL.md B5 by continuation of periodic orbits (gearrotor.studies.periodic_continuation).

One pseudo-arclength continuation in Omega from 0.5 towards 0.9 follows the Kahraman-Singh
oscillator's response (tests/unit/study_systems.ks_system) through both turning points: up the
linear branch to the fold where the time-domain sweep jumps up (B5: between Omega = 0.730 and
0.732), back along the unstable middle branch to the fold where the sweep drops (between 0.586
and 0.584), and up the upper branch to 0.9. The folds must lie within 0.003 of those jumps, the
middle branch be unstable and the others stable, and the amplitudes on the stable branches
(orbits solved at B5's speeds from the branch) equal B5's time-integration values within 0.2 %:
linear branch X = 0.0727 at 0.65, upper branch 0.4887 at 0.65, 0.4363 at 0.70, 0.3520 at 0.80.
"""

from __future__ import annotations

import numpy as np
import pytest

from gearrotor.analysis.periodic import FlowMap, ShootingOptions, find_periodic_orbit
from gearrotor.studies.periodic_continuation import ContinuationOptions, continue_orbits
from tests.unit.study_systems import B0, ks_speed, ks_system


def ks_of_omega(Omega: float):
    return ks_system(ks_speed(Omega))


@pytest.fixture(scope="module")
def branch():
    opts = ContinuationOptions(dp_max=0.03, shooting=ShootingOptions(settle_periods=300))
    return continue_orbits(ks_of_omega, 0.5, 0.9, parameter="Omega", options=opts)


def test_b5_folds_at_the_time_domain_jumps(branch):
    folds = [b["parameter"] for b in branch.bifurcations("fold")]
    assert len(folds) == 2, folds
    up, down = folds
    assert abs(up - 0.731) <= 0.003, up
    assert abs(down - 0.585) <= 0.003, down
    p = branch.parameter
    assert p[0] == pytest.approx(0.5) and p[-1] >= 0.9  # one continuation across the whole range


def test_b5_middle_branch_unstable_outer_branches_stable(branch):
    p, st = branch.parameter, branch.stable
    tp = branch.ds["tangent_parameter"].values
    k_up = int(np.nonzero(tp < 0)[0][0])  # first point past the upper fold
    k_down = int(np.nonzero((tp > 0) & (np.arange(len(p)) > k_up))[0][0])
    assert st[: k_up - 1].all()  # the linear branch up to the fold
    middle = st[k_up + 1 : k_down - 1]
    assert middle.size > 3 and not middle.any()
    assert st[k_down + 1 :].all()


def _orbit_at(branch, Omega: float, upper: bool):
    """The orbit at ``Omega`` solved from the nearest branch point on the lower or upper stable branch."""
    p, st = branch.parameter, branch.stable
    X = branch.metric("dte_p2p") / 2 / B0
    cand = np.nonzero(st & ((X > 0.3) if upper else (X < 0.2)))[0]
    k = cand[np.argmin(np.abs(p[cand] - Omega))]
    s = ks_of_omega(Omega)
    flow = FlowMap(s, steps=int(branch.ds.attrs["steps_per_period"]))
    return find_periodic_orbit(s, y0=branch.ds["y0"].values[k], flow=flow, options=ShootingOptions(settle_periods=0))


@pytest.mark.parametrize("Omega, upper, X_b5", [(0.65, False, 0.0727), (0.65, True, 0.4887), (0.70, True, 0.4363),
                                                (0.80, True, 0.3520)])  # fmt: skip
def test_b5_amplitudes_on_the_stable_branches(branch, Omega, upper, X_b5):
    orbit = _orbit_at(branch, Omega, upper)
    assert orbit.stable
    assert orbit.summary()["dte_p2p"] / 2 / B0 == pytest.approx(X_b5, rel=2e-3)


def test_branch_saves_netcdf_and_csv(branch, tmp_path):
    import pandas as pd

    from gearrotor.analysis import load

    path = branch.save(tmp_path / "b5.nc")
    table = pd.read_csv(path.with_suffix(".csv"))
    assert len(table) == branch.ds.sizes["point"] and {"parameter", "dte_p2p", "stable"} <= set(table.columns)
    back = load(path)
    np.testing.assert_allclose(back.parameter, branch.parameter)
    assert [b["label"] for b in back.bifurcations()] == ["fold", "fold"]


def test_the_whole_branch_is_complete(branch, tmp_path):
    from gearrotor.analysis import load

    assert branch.complete and branch.ds.attrs["end"] == "p1" and branch.parameter[-1] >= 0.9
    assert load(branch.save(tmp_path / "b5.nc")).complete


def test_a_branch_that_stops_inside_the_range_says_so(tmp_path):
    """Stopped by max_points, or by a corrector that fails down to ds_min (here: no system
    between Omega = 0.6 and 0.85), the branch is marked incomplete and a warning names where it
    stopped."""
    from gearrotor.analysis import load
    from gearrotor.errors import ConfigError
    from gearrotor.studies import BranchStoppedWarning

    opts = ContinuationOptions(dp_max=0.03, max_points=4, shooting=ShootingOptions(settle_periods=300))
    with pytest.warns(BranchStoppedWarning, match=r"stopped at Omega = 0\.5\d+.*inside the range 0\.5 \.\. 0\.9.*max_points = 4"):
        short = continue_orbits(ks_of_omega, 0.5, 0.9, parameter="Omega", options=opts)
    assert not short.complete and short.ds.attrs["end"] == "max_points" and short.ds.sizes["point"] == 4
    assert not load(short.save(tmp_path / "short.nc")).complete

    def bounded(Omega: float):
        if 0.6 < Omega < 0.85:
            raise ConfigError("Omega", "no system between 0.6 and 0.85")
        return ks_of_omega(Omega)

    opts = ContinuationOptions(dp_max=0.03, ds_min=1e-3, shooting=ShootingOptions(settle_periods=300))
    with pytest.warns(BranchStoppedWarning, match=r"stopped at Omega = 0\.(5|6)\d*.*ds_min = 0\.001"):
        stuck = continue_orbits(bounded, 0.5, 0.9, parameter="Omega", options=opts)
    assert not stuck.complete and stuck.ds.attrs["end"] == "ds_min" and stuck.parameter[-1] <= 0.6


def test_a_branch_that_turns_back_says_what_it_did_not_reach(tmp_path):
    """From Omega = 0.7 (between the folds, on the linear branch) towards 0.9 the branch turns
    back at the upper fold (B5's jump up, 0.730-0.732) and leaves the range past its start on
    the unstable middle branch: complete as a branch, but 0.731 .. 0.9 holds none of its
    points. A warning, the saved branch and :meth:`Branch.end_note` name that part; the
    continuation they point to (from 0.9 towards 0.7) covers it, on the upper branch, with
    B5's time-integration amplitude there (0.3520 at 0.80, within 0.2 %)."""
    from gearrotor.analysis import load
    from gearrotor.studies import BranchTurnedBackWarning

    opts = ContinuationOptions(dp_max=0.03, shooting=ShootingOptions(settle_periods=300))
    with pytest.warns(BranchTurnedBackWarning, match=r"turned back at Omega = 0\.73\d+ and left the range past its "
                                                     r"start 0\.7: none of its points lies in 0\.73\d+ \.\. 0\.9"):
        back = continue_orbits(ks_of_omega, 0.7, 0.9, parameter="Omega", options=opts)
    assert back.complete and back.ds.attrs["end"] == "p0" and back.parameter[-1] < 0.7
    far, end = back.ds.attrs["unreached"]
    assert far == pytest.approx(back.parameter.max()) and abs(far - 0.731) <= 0.003 and end == 0.9
    assert not back.stable[-3:].any()  # it left on the middle branch
    assert back.end_note().startswith(f"the branch turned back and left the range past its start: {far:.6g} .. 0.9 "
                                      "NOT REACHED")
    assert load(back.save(tmp_path / "back.nc")).end_note() == back.end_note()
    # the remedy, from both ends: the same first branch, then the one from 0.9, no warning left
    import warnings

    from gearrotor.studies.both_ends import continue_from_both_ends, from_end_path

    ck = tmp_path / "both.nc"
    with warnings.catch_warnings():
        warnings.simplefilter("error", BranchTurnedBackWarning)
        first, other = continue_from_both_ends(ks_of_omega, 0.7, 0.9, parameter="Omega", options=opts,
                                               checkpoint=ck)  # fmt: skip
    np.testing.assert_allclose(first.parameter, back.parameter, rtol=1e-9)
    assert from_end_path(ck).is_file() and load(from_end_path(ck)).ds.sizes["point"] == other.ds.sizes["point"]
    assert other.ds.attrs["end"] == "p1" and other.end_note() == ""
    assert other.parameter.min() <= 0.7 and other.stable.all()  # the upper branch over the whole unreached part
    orbit = _orbit_at(other, 0.80, upper=True)
    assert orbit.stable and orbit.summary()["dte_p2p"] / 2 / B0 == pytest.approx(0.3520, rel=2e-3)


def test_from_both_ends_names_the_part_neither_branch_reached():
    """No system between Omega = 0.75 and 0.85: from 0.7 the branch turns back at the upper fold
    (0.731), from 0.9 it stops at ds_min near 0.85; 0.731 .. 0.85 is named. A branch that reaches
    the end needs no second one."""
    from gearrotor.errors import ConfigError
    from gearrotor.studies import BranchStoppedWarning, BranchTurnedBackWarning
    from gearrotor.studies.both_ends import continue_from_both_ends

    def bounded(Omega: float):
        if 0.75 < Omega < 0.85:
            raise ConfigError("Omega", "no system between 0.75 and 0.85")
        return ks_of_omega(Omega)

    opts = ContinuationOptions(dp_max=0.03, ds_min=1e-3, shooting=ShootingOptions(settle_periods=300))
    with pytest.warns(BranchStoppedWarning, match=r"stopped at Omega = 0\.8[5-9]"), \
            pytest.warns(BranchTurnedBackWarning, match=r"from both ends: neither branch reached 0\.73\d* \.\. "
                                                        r"0\.8[5-9]\d*.*see the warnings of the branch that stopped"):
        first, second = continue_from_both_ends(bounded, 0.7, 0.9, parameter="Omega", options=opts)
    assert first.ds.attrs["end"] == "p0" and second.ds.attrs["end"] == "ds_min"
    assert abs(first.parameter.max() - 0.731) <= 0.003 and 0.85 <= second.parameter.min() <= 0.87
    opts = ContinuationOptions(dp_max=0.05, shooting=ShootingOptions(settle_periods=300))
    assert len(continue_from_both_ends(ks_of_omega, 0.8, 0.9, parameter="Omega", options=opts)) == 1


def test_rerunning_a_finished_branch_changes_nothing(branch, tmp_path):
    """A checkpointed branch that has left its range is resumed as it is: no point is added past
    the end, and it is still complete."""
    opts = ContinuationOptions(dp_max=0.03, shooting=ShootingOptions(settle_periods=300))
    ck = tmp_path / "b5.nc"
    first = continue_orbits(ks_of_omega, 0.5, 0.9, parameter="Omega", options=opts, checkpoint=ck)
    again = continue_orbits(ks_of_omega, 0.5, 0.9, parameter="Omega", options=opts, checkpoint=ck)
    np.testing.assert_array_equal(again.parameter, first.parameter)
    assert again.complete and again.ds.attrs["end"] == "p1"
    np.testing.assert_allclose(first.parameter, branch.parameter, rtol=1e-9)
