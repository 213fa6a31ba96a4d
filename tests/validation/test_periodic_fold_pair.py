"""A pair of close folds on the paper preset is followed, not stepped over (the tangent's turn
limit of gearrotor.studies.continue_orbits, ``max_turn``; docs/analyses.md, "Continuation").

The frequency-response benchmark's system (gearrotor.benchmarks.periodic: the paper preset
with a 3 um static transmission error, ``torque`` law) at 60 N m over 19 000-23 000 rpm, the
parameter step at most 1/16 of the range (the benchmark's 17-speed case): at the contact-loss
onset the branch folds back and forth within 30 rpm (folds at 19 868 and 19 847 rpm, the
middle branch unstable). With the step control of before the limit (growth by every corrector
iteration, no turn limit) the same run converged from 19 864 to 20 012 rpm in one step with
the tangent turned by 1.04 rad, past both folds, and reported none; without the limit
(``max_turn = pi``) and the present growth it finds them, with steps that turn by up to
1.14 rad (at 19 891 rpm); with the limit (0.6 rad) those steps are refused and no accepted
one turns by more.
Independent check: at an unstable point between them the dense monodromy (central
differences column by column, another code path than the branch's recycled multipliers) has
a multiplier outside the unit circle. About 10 s.
"""

from __future__ import annotations

import math
from functools import partial

import numpy as np

from gearrotor.analysis.periodic import FlowMap, ShootingOptions, find_periodic_orbit
from gearrotor.benchmarks.periodic import KRYLOV_TOL, SETTLE, system_at
from gearrotor.model.elements import rpm
from gearrotor.studies.periodic_continuation import ContinuationOptions, continue_orbits


def test_a_pair_of_close_folds_is_followed_and_its_middle_is_unstable():
    of = partial(system_at, torque=60.0)
    opts = ContinuationOptions(dp_max=1.0 / 16, ds=0.02, max_points=400,
                               shooting=ShootingOptions(jacobian="krylov", settle_periods=SETTLE, krylov_tol=KRYLOV_TOL,
                                                        min_samples=64))  # fmt: skip
    branch = continue_orbits(of, rpm(19000.0), rpm(23000.0), parameter="input_speed", options=opts)
    assert branch.complete and branch.ds.attrs["refused_steps"] >= 1
    assert np.nanmax(branch.ds["tangent_turn"].values) <= opts.max_turn
    folds = sorted(b["parameter"] * 30 / math.pi for b in branch.bifurcations("fold"))
    assert len(folds) == 2 and 19800.0 < folds[0] < folds[1] < 19900.0, folds
    p = branch.parameter * 30 / math.pi
    middle = np.nonzero(~branch.stable & (p > folds[0]) & (p < folds[1]))[0]
    assert middle.size >= 1
    k = int(middle[0])
    s = of(float(branch.parameter[k]))
    dense = find_periodic_orbit(s, y0=branch.ds["y0"].values[k],
                                flow=FlowMap(s, steps=int(branch.ds.attrs["steps_per_period"])),
                                options=ShootingOptions(settle_periods=0, jacobian="dense"))  # fmt: skip
    assert not dense.stable and np.max(np.abs(dense.multipliers)) > 1.0 + 1e-4
    assert branch.stable[0] and branch.stable[-1]


def test_the_arnoldi_multipliers_branch_crosses_the_50_Nm_fold_pair():
    """``multipliers = "arnoldi"`` through the benchmark's fold pair at 50 N m (19 631 and
    19 687 rpm on its default branch, which has the recycled multipliers). Until 2026-12-21
    the corrector's model also learned ARPACK's products, and as GMRES's preconditioner it made
    the tangents stall: this run stopped at ds_min at 19 660 rpm after 52 points, no fold
    found. The folds come from the tangent, the stability from ARPACK here: the points between
    the folds must be its unstable ones. About 7 s."""
    of = partial(system_at, torque=50.0)
    opts = ContinuationOptions(dp_max=0.2, ds=0.02, max_points=200, multipliers="arnoldi",
                               shooting=ShootingOptions(jacobian="krylov", settle_periods=SETTLE, krylov_tol=KRYLOV_TOL,
                                                        min_samples=64))  # fmt: skip
    branch = continue_orbits(of, rpm(19400.0), rpm(19900.0), parameter="input_speed", options=opts)
    assert branch.complete and branch.ds.attrs["end"] == "p1"
    folds = sorted(b["parameter"] * 30 / math.pi for b in branch.bifurcations("fold"))
    assert len(folds) == 2
    np.testing.assert_allclose(folds, [19631.0, 19687.0], atol=3.0)
    s = branch.ds["arclength"].values
    fs = sorted(b["arclength"] for b in branch.bifurcations("fold"))
    inside = (s > fs[0]) & (s < fs[1])
    assert inside.any() and not branch.stable[inside].any() and branch.stable[~inside].all()
