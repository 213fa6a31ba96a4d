"""Newton-Krylov shooting and continuation (gearrotor.analysis.krylov, studies.continuation_krylov).

The independent answer is the dense path, a different computation of the same quantities:
the monodromy matrix by central differences column by column, Gauss-Newton by least squares,
every Floquet multiplier by a dense eigensolver.

- B5's oscillator (``motor`` law, 24 unknowns, lightly damped: multipliers of modulus 0.99)
  and the paper preset (``torque`` law, 120 unknowns) at 2000 rpm: the Newton-Krylov orbit is
  the dense one within 1e-8 of the state scale, and its Arnoldi multipliers are the dense
  path's leading multipliers within 1e-6.
- A short continuation in speed of the paper preset with a static transmission error, through
  mesh separation: the stable branch equals a time-domain sweep up at three speeds within
  0.5 % in DTE RMS and peak-to-peak; its Arnoldi multipliers at the last point are the
  dense leading multipliers there within 1e-5 (a spectrum without a gap: at 20 000 rpm the
  largest multiplier has a modulus of 0.98, the 21st 0.83).
- B5 by the Newton-Krylov continuation: its folds at the time-domain jumps of B5
  (docs/validation.md), the middle branch unstable.
"""

from __future__ import annotations

import numpy as np
import pytest

from gearrotor.analysis.periodic import (FlowMap, KRYLOV_FROM, ShootingOptions, find_periodic_orbit,
                                         jacobian_method, period_doubled_orbit)  # fmt: skip
from gearrotor.benchmarks.periodic import compare, system_at
from gearrotor.errors import ConfigError
from gearrotor.model.elements import rpm
from gearrotor.model.presets import paper
from tests.unit.study_systems import ks_speed, ks_system


def _pair(system, settle):
    out = {}
    for jac in ("dense", "krylov"):
        flow = FlowMap(system)
        orbit = find_periodic_orbit(system, flow=flow, options=ShootingOptions(settle_periods=settle, jacobian=jac))
        out[jac] = (orbit, flow.integrated_steps / flow.steps)
    return out


@pytest.fixture(scope="module")
def b5():
    return _pair(ks_system(ks_speed(0.65)), 50)


@pytest.fixture(scope="module")
def paper_2000():
    return _pair(paper(), 20)


def test_start_monodromy_is_the_dense_monodromy_at_the_start(paper_2000):
    """``start_monodromy``: the forward-difference monodromy at the state Newton starts from;
    started on the dense path's orbit, its multipliers are the dense path's (central
    differences, another code) within 1e-5, and the orbit is the same."""
    from gearrotor.analysis.periodic import floquet_multipliers

    dense = paper_2000["dense"][0]
    flow = FlowMap(paper())
    orbit = find_periodic_orbit(paper(), y0=dense.y0, flow=flow, start_monodromy=True,
                                options=ShootingOptions(settle_periods=0, jacobian="krylov"))  # fmt: skip
    M0 = orbit.start_monodromy
    free = np.array([i for i in range(2 * flow.n) if i not in flow.held])
    assert M0.shape == (free.size, free.size)
    mu, _ = floquet_multipliers(M0, flow, dense.y0, 0.0, orbit.scale, free)
    assert _matched(dense.multipliers[:16], mu) <= 1e-5
    assert np.max(np.abs(orbit.y0 - dense.y0) / orbit.scale) <= 1e-8
    assert paper_2000["krylov"][0].start_monodromy is None  # only when asked


def _matched(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance from a multiplier of ``a`` to the nearest of ``b``."""
    return float(max(np.min(np.abs(b - m)) for m in a))


@pytest.mark.parametrize("case", ["b5", "paper_2000"])
def test_krylov_orbit_and_multipliers_equal_dense(case, request):
    res = request.getfixturevalue(case)
    (d, _), (k, _) = res["dense"], res["krylov"]
    assert k.monodromy.size == 0 and k.residual <= 1e-9
    assert np.max(np.abs(k.y0 - d.y0) / d.scale) <= 1e-8
    # a fixed point of a fresh period integration
    assert np.max(np.abs(k.flow(k.y0, k.t0) - k.y0) / k.scale) <= 1e-8
    n = len(k.multipliers)
    assert n == ShootingOptions().krylov_multipliers
    assert _matched(k.multipliers, d.multipliers) <= 1e-6
    # the dense leading ones (but the last, whose conjugate may rank just outside) are found
    assert _matched(d.multipliers[: n - 1], k.multipliers) <= 1e-6
    np.testing.assert_allclose(np.abs(k.trivial), 1.0, atol=1e-5)
    assert k.stable == d.stable


def test_krylov_is_cheaper_on_the_paper_preset(paper_2000):
    # 120 unknowns: one dense Jacobian is 240 period integrations, the whole Krylov solve fewer
    assert paper_2000["krylov"][1] < 0.3 * paper_2000["dense"][1]


def test_jacobian_choice_and_errors(paper_2000):
    assert jacobian_method(ShootingOptions(), KRYLOV_FROM) == "krylov"
    assert jacobian_method(ShootingOptions(), 24) == "dense"
    assert jacobian_method(ShootingOptions(segments=2), 200) == "dense"
    with pytest.raises(ConfigError, match="periodic.jacobian"):
        ShootingOptions(jacobian="lu")
    with pytest.raises(ConfigError, match="periodic.segments"):
        jacobian_method(ShootingOptions(jacobian="krylov", segments=2), 200)
    with pytest.raises(ConfigError, match="periodic.krylov_tol"):
        ShootingOptions(krylov_tol=2.0)
    with pytest.raises(ConfigError, match="dense"):
        period_doubled_orbit(paper_2000["krylov"][0])


# ---------------------------------------------------------------------- continuation against a sweep
SPEEDS = rpm(np.array([19000.0, 19200.0, 19400.0]))


@pytest.fixture(scope="module")
def branch_and_sweep():
    from gearrotor.studies import SweepOptions, frequency_sweep
    from gearrotor.studies.periodic_continuation import ContinuationOptions, continue_orbits

    opts = ContinuationOptions(dp_max=0.5, ds=0.05, shooting=ShootingOptions(jacobian="krylov", settle_periods=400,
                                                                           min_samples=64))  # fmt: skip
    branch = continue_orbits(system_at, float(SPEEDS[0]), float(SPEEDS[-1]), parameter="input_speed", options=opts)
    sweep = frequency_sweep(system_at, SPEEDS, directions=("up",), options=SweepOptions(settle_periods=400),
                            workers=1)  # fmt: skip
    return branch, sweep


def test_continuation_equals_sweep_on_the_stable_branch(branch_and_sweep):
    branch, sweep = branch_and_sweep
    assert branch.ds.attrs["jacobian"] == "krylov"
    assert branch.stable.all() and np.max(branch.metric("separated_fraction")) > 0.0  # through contact loss
    cmp = compare(sweep, branch)
    assert cmp["compared"] == 3 and cmp["skipped"] == 0
    assert cmp["rms"] <= 5e-3 and cmp["p2p"] <= 5e-3, cmp


class _Curve:
    """A stand-in for a Branch (parameter, stable, metric) or a sweep (directions, values, metric)."""

    def __init__(self, p, rms, stable=None, period=None):
        self.parameter = self.values = np.asarray(p, dtype=float)
        self.stable = np.ones(len(p), bool) if stable is None else np.asarray(stable, bool)
        self._m = {"dte_rms": np.asarray(rms, float), "dte_p2p": 3.0 * np.asarray(rms, float),
                   "poincare_period": np.ones(len(p)) if period is None else np.asarray(period)}
        self.directions = ("up",)

    def metric(self, name, direction=None):
        return self._m[name]


def test_compare_takes_the_stable_stretches_of_every_branch():
    """The benchmark's comparison with two branches (a first that turned back, a second from the
    end): each sweep step is compared with the stable stretch, of either branch, nearest in value;
    steps that no stable stretch spans are skipped."""
    sweep = _Curve([1.0, 2.0, 3.0, 4.0], [1.0, 2.0, 3.0, 4.0])
    first = _Curve([0.5, 1.5, 2.5, 2.2, 1.0], [0.5, 1.5, 2.5, 9.0, 9.0], stable=[1, 1, 1, 0, 0])
    second = _Curve([4.5, 3.5, 2.5, 1.8], [4.5 * 1.01, 3.5 * 1.01, 2.5 * 1.01, 1.8 * 1.01])
    alone = compare(sweep, first)
    assert alone["compared"] == 2 and alone["skipped"] == 2 and alone["rms"] == pytest.approx(0.0, abs=1e-12)
    both = compare(sweep, [first, second])
    assert both["compared"] == 4 and both["skipped"] == 0
    assert both["rms"] == pytest.approx(0.01) and both["p2p"] == pytest.approx(0.01)  # 3 and 4 from the second
    assert compare(sweep, [second])["compared"] == 3  # 1.0 lies outside it


@pytest.mark.parametrize("k", [0, -1])
def test_branch_multipliers_equal_dense_at_the_first_and_last_points(branch_and_sweep, k):
    """The first point's come from the model seeded with the monodromy at the start of the
    first orbit's Newton iteration (``start_monodromy``), made exact there by the recycled
    probes; the last point's from the model recycled along the branch."""
    branch, _ = branch_and_sweep
    s = system_at(float(branch.parameter[k]))
    flow = FlowMap(s, steps=int(branch.ds.attrs["steps_per_period"]))
    dense = find_periodic_orbit(s, y0=branch.ds["y0"].values[k], flow=flow,
                                options=ShootingOptions(settle_periods=0, jacobian="dense"))  # fmt: skip
    mu = branch.ds["multiplier_re"].values[k] + 1j * branch.ds["multiplier_im"].values[k]
    mu = mu[np.isfinite(mu)]
    assert branch.ds["checked"].values.all()
    assert _matched(mu, dense.multipliers) <= 1e-5
    assert _matched(dense.multipliers[: len(mu) - 1], mu) <= 1e-5
    assert dense.stable == bool(branch.stable[k])


def test_stability_every_checks_fewer_points(branch_and_sweep):
    from gearrotor.studies.periodic_continuation import ContinuationOptions, continue_orbits

    branch, _ = branch_and_sweep
    opts = ContinuationOptions(dp_max=0.5, ds=0.05, stability_every=3,
                               shooting=ShootingOptions(jacobian="krylov", settle_periods=400, min_samples=64))  # fmt: skip
    thin = continue_orbits(system_at, float(SPEEDS[0]), float(SPEEDS[-1]), parameter="input_speed", options=opts)
    checked = thin.ds["checked"].values
    assert checked[0] and checked[-1] and not checked.all()
    assert np.isnan(thin.ds["multiplier_re"].values[~checked]).all()
    assert thin.ds.attrs["stability_periods"] < branch.ds.attrs["stability_periods"]
    np.testing.assert_allclose(thin.parameter[checked][-1], branch.parameter[-1], rtol=1e-3)
    with pytest.raises(ConfigError, match="continuation.stability_every"):
        ContinuationOptions(stability_every=0)


def test_toml_keys_reach_the_options():
    from gearrotor.studies.periodic_spec import continuation_from_dict

    data = {"base": "paper", "parameter": "drive.input_speed", "start": 2000.0, "stop": 2100.0,
            "continuation": {"jacobian": "krylov", "krylov_tol": 1e-4, "krylov_multipliers": 6, "stability_every": 3}}
    opts = continuation_from_dict(data).options
    assert (opts.shooting.jacobian, opts.shooting.krylov_tol, opts.shooting.krylov_multipliers) == ("krylov", 1e-4, 6)
    assert opts.stability_every == 3
    with pytest.raises(ConfigError, match="periodic.jacobian"):
        continuation_from_dict({**data, "continuation": {"jacobian": "Krylov"}})


def test_b5_krylov_continuation_folds_at_the_time_domain_jumps():
    """B5 (docs/validation.md, Kahraman-Singh backlash oscillator) by the Newton-Krylov
    continuation: the folds lie within 0.003 of the time-domain sweep's jumps (B5: 0.730-0.732
    up, 0.586-0.584 down), the middle branch is unstable, the outer ones stable."""
    from gearrotor.studies.periodic_continuation import ContinuationOptions, continue_orbits

    opts = ContinuationOptions(dp_max=0.03, shooting=ShootingOptions(settle_periods=300, jacobian="krylov"))
    branch = continue_orbits(lambda O: ks_system(ks_speed(O)), 0.5, 0.9, parameter="Omega", options=opts)
    assert branch.ds.attrs["jacobian"] == "krylov"
    folds = [b["parameter"] for b in branch.bifurcations("fold")]
    assert len(folds) == 2, folds
    assert abs(folds[0] - 0.731) <= 0.003 and abs(folds[1] - 0.585) <= 0.003, folds
    assert branch.parameter[-1] >= 0.9
    st, tp = branch.stable, branch.ds["tangent_parameter"].values
    k_up = int(np.nonzero(tp < 0)[0][0])
    k_down = int(np.nonzero((tp > 0) & (np.arange(len(tp)) > k_up))[0][0])
    assert st[: k_up - 1].all() and st[k_down + 1 :].all()
    middle = st[k_up + 1 : k_down - 1]
    assert middle.size > 3 and not middle.any()
