"""Floquet multipliers at every continuation point from the recycled model of the monodromy
(gearrotor.analysis.floquet_recycling; docs/analyses.md, "Multipliers at every point").

Each branch is run once by the Newton-Krylov continuation with the recycled multipliers and
``multiplier_check = True``: at every point the multipliers of the dense monodromy (one forward
difference per unknown, on products of their own, not recycled; the from-scratch Arnoldi ones
before 2026-12-21, which can miss a pair of a clustered spectrum) are computed beside them on
the same orbit; they are "the check" below.
Independent answers:

- B5 (docs/validation.md, the Kahraman-Singh backlash oscillator; ``motor`` law, 24 unknowns,
  multipliers of modulus up to 0.99), Omega from 0.5 to 0.9 through both folds: at every point
  the recycled multipliers equal the check within 1e-5 (:data:`TOL_DOUBLE`:
  the leading pair is double), and at five points
  (on each branch and near the folds) the eigenvalues of the dense monodromy (central
  differences column by column, :func:`~gearrotor.analysis.periodic.find_periodic_orbit` with
  ``jacobian = "dense"``) within 1e-5; the stability labels of the three are the same at every
  point.
- The Meissner pair of tests/validation/test_periodic_ns.py (a linear periodic system whose
  exact monodromy is a product of matrix exponentials; ``speed`` law), the mesh damping ratio
  from 0.07 to 0.03 through a Neimark-Sacker point at xi* = 0.048052: the recycled multipliers
  equal the exact ones within 1e-6 at three points and the check within
  1e-6 at every point; the stability labels are the same at every point; the bifurcations
  detected from the recycled multipliers and from the check are the same list, at
  the same parameter within 1e-6, and the Neimark-Sacker point is at xi* within 1e-5.
"""

from __future__ import annotations

import numpy as np
import pytest

from gearrotor.analysis.periodic import FlowMap, ShootingOptions, find_periodic_orbit
from gearrotor.errors import ConfigError
from gearrotor.studies.periodic_continuation import ContinuationOptions, continue_orbits, detect
from tests.unit.study_systems import ks_speed, ks_system
from tests.validation.test_periodic_ns import XI_END, XI_START, exact_multipliers, meissner_pair

TOL = 1e-6
#: B5's leading complex pair is double (two equal oscillators); the recycled multipliers split
#: it by up to 4.4e-6 (at Omega = 0.55 and 0.63; Arnoldi and the dense monodromy keep it double
#: within 3e-9): for B5 the tolerance is the from-scratch Arnoldi's along a branch
#: (ARNOLDI_TOL of gearrotor.studies.continuation_krylov)
TOL_DOUBLE = 1e-5


def _mu(ds, name: str = "multiplier") -> list[np.ndarray]:
    z = ds[f"{name}_re"].values + 1j * ds[f"{name}_im"].values
    return [row[np.isfinite(row)] for row in z]


def _matched(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance from a multiplier of ``a`` to the nearest of ``b``."""
    return float(max(np.min(np.abs(b - m)) for m in a))


def _stable(mu: np.ndarray, tol: float) -> bool:
    return bool(np.max(np.abs(mu)) < 1.0 + tol)


def _bifurcations_of(branch, mus, opts) -> list[dict]:
    """The bifurcations ``detect`` finds on the branch's points with the multipliers ``mus``."""
    ds = branch.ds
    records = [{"p": float(ds["parameter"][i]), "s": float(ds["arclength"][i]), "mu": mus[i],
                "tau_p": float(ds["tangent_parameter"][i]), "checked": True,
                "metrics": {m: float(ds[m][i]) for m in opts.metrics}} for i in range(ds.sizes["point"])]  # fmt: skip
    return detect(records, opts.shooting.stability_tol, opts.metrics)


def _options(**kw) -> ContinuationOptions:
    shoot = kw.pop("shooting")
    return ContinuationOptions(multipliers="recycled", multiplier_check=True, shooting=shoot, **kw)


@pytest.fixture(scope="module")
def b5():
    # on the stepped-over map (contact changes not located): its multipliers are those of that
    # discrete map (1e-2 from the flow's, tests/validation/test_periodic_contact.py), but it is
    # nearly piecewise linear, so that the forward differences of the recycled method and of
    # the check agree to 1e-5; the located map is curved as the flow is on the unstable middle
    # branch (the forward differences' error there is 7e-7 of a product at the step 1e-6,
    # linear in the step), and its multipliers of modulus up to 2.3 differ by up to 3e-5
    # between forward and central differences, the recycled ones inside that spread
    opts = _options(dp_max=0.03, shooting=ShootingOptions(settle_periods=300, jacobian="krylov",
                                                          locate_contacts=False))  # fmt: skip
    return continue_orbits(lambda O: ks_system(ks_speed(O)), 0.5, 0.9, parameter="Omega", options=opts), opts


@pytest.fixture(scope="module")
def meissner():
    opts = _options(ds=0.02, dp_max=0.025, max_points=80, shooting=ShootingOptions(settle_periods=20, jacobian="krylov"))
    return continue_orbits(meissner_pair, XI_START, XI_END, parameter="mesh damping ratio", options=opts), opts


@pytest.mark.parametrize("case, tol", [("b5", TOL_DOUBLE), ("meissner", TOL)])
def test_recycled_multipliers_equal_arnoldi_at_every_point(case, tol, request):
    branch, opts = request.getfixturevalue(case)
    assert branch.ds.attrs["multipliers"] == "recycled" and branch.ds["checked"].values.all()
    ours, ref = _mu(branch.ds), _mu(branch.ds, "multiplier_check")
    k = opts.shooting.krylov_multipliers
    stol = opts.shooting.stability_tol
    for i, (a, b) in enumerate(zip(ours, ref)):
        assert len(a) == len(b) == k
        # all but the last (whose conjugate may rank just outside the k largest)
        assert _matched(a[: k - 1], b) <= tol, (i, branch.parameter[i])
        assert _matched(b[: k - 1], a) <= tol, (i, branch.parameter[i])
        assert _stable(a, stol) == _stable(b, stol) == bool(branch.stable[i])
    res = branch.ds["multiplier_residual"].values
    assert np.all(res[1:] <= 1e-4)  # the bound the recycled iteration reports (module docstring)


def test_b5_recycled_multipliers_equal_dense_eigenvalues(b5):
    branch, opts = b5
    p, tp = branch.parameter, branch.ds["tangent_parameter"].values
    assert len(branch.bifurcations("fold")) == 2
    k_up = int(np.nonzero(tp < 0)[0][0])
    k_down = int(np.nonzero((tp > 0) & (np.arange(len(tp)) > k_up))[0][0])
    ours = _mu(branch.ds)
    steps = int(branch.ds.attrs["steps_per_period"])
    for i in (0, k_up - 1, (k_up + k_down) // 2, k_down + 1, len(p) - 1):
        s = ks_system(ks_speed(float(p[i])))
        dense = find_periodic_orbit(s, y0=branch.ds["y0"].values[i],
                                    flow=FlowMap(s, steps=steps, locate_contacts=False),
                                    options=ShootingOptions(settle_periods=0, jacobian="dense"))  # fmt: skip
        assert _matched(ours[i], dense.multipliers) <= TOL_DOUBLE, (i, p[i])
        assert _matched(dense.multipliers[: len(ours[i]) - 1], ours[i]) <= TOL_DOUBLE, (i, p[i])
        assert dense.stable == bool(branch.stable[i])
    # the middle branch is unstable: the labels are not all the same
    assert not branch.stable[(k_up + k_down) // 2] and branch.stable[0] and branch.stable[-1]


def test_meissner_bifurcations_from_recycled_equal_arnoldi_and_exact(meissner):
    from scipy.optimize import brentq

    from tests.validation.test_periodic_ns import complex_radius

    branch, opts = meissner
    ours = branch.bifurcations()
    theirs = _bifurcations_of(branch, _mu(branch.ds, "multiplier_check"), opts)
    assert [b["label"] for b in ours] == [b["label"] for b in theirs] == ["neimark_sacker"], (ours, theirs)
    assert ours[0]["parameter"] == pytest.approx(theirs[0]["parameter"], abs=1e-6)
    xi_star = brentq(lambda x: complex_radius(exact_multipliers(x)) - 1.0, 0.035, 0.065, xtol=1e-10)
    assert ours[0]["parameter"] == pytest.approx(xi_star, abs=1e-5)
    p, mu = branch.parameter, _mu(branch.ds)
    for i in (0, int(np.argmin(np.abs(p - 0.048))), len(p) - 1):
        exact = exact_multipliers(float(p[i]))
        lead = exact[np.argsort(-np.abs(exact), kind="stable")][:6]
        assert _matched(lead, mu[i]) <= TOL, p[i]


def test_recycled_costs_fewer_products_than_arnoldi(meissner):
    branch, _ = meissner
    opts = ContinuationOptions(ds=0.02, dp_max=0.025, max_points=80, multipliers="arnoldi",
                               shooting=ShootingOptions(settle_periods=20, jacobian="krylov"))  # fmt: skip
    arnoldi = continue_orbits(meissner_pair, XI_START, XI_END, parameter="mesh damping ratio", options=opts)
    assert arnoldi.ds.attrs["multipliers"] == "arnoldi"
    n = branch.ds.sizes["point"]
    # 34 unknowns: the first point's dense M is 34 products, the Arnoldi ones 882 in all (42 points)
    assert branch.ds.attrs["stability_periods"] / n < 0.75 * arnoldi.ds.attrs["stability_periods"] / arnoldi.ds.sizes["point"]


def test_option_errors():
    with pytest.raises(ConfigError, match="continuation.multipliers"):
        ContinuationOptions(multipliers="ritz")
    with pytest.raises(ConfigError, match="continuation.recycle_tol"):
        ContinuationOptions(recycle_tol=0.0)
    with pytest.raises(ConfigError, match="continuation.recycle_guard"):
        ContinuationOptions(recycle_guard=-1)
    with pytest.raises(ConfigError, match="continuation.multiplier_restart_every"):
        ContinuationOptions(multiplier_restart_every=1.5)
    with pytest.raises(ConfigError, match="continuation.multiplier_check"):
        ContinuationOptions(multiplier_check="yes")


def test_restart_every_uses_arnoldi_there_and_keeps_the_branch(meissner):
    branch, _ = meissner
    opts = ContinuationOptions(ds=0.02, dp_max=0.025, max_points=80, multiplier_restart_every=10,
                               shooting=ShootingOptions(settle_periods=20, jacobian="krylov"))  # fmt: skip
    restarted = continue_orbits(meissner_pair, XI_START, XI_END, parameter="mesh damping ratio", options=opts)
    # the same points (the restarts' Arnoldi products also update the corrector's model, which
    # moves the converged points within the corrector's tolerance: 3e-11 in the parameter found)
    np.testing.assert_allclose(restarted.parameter, branch.parameter, rtol=0, atol=1e-8)
    res = restarted.ds["multiplier_residual"].values
    idx = np.arange(res.size)
    assert np.isnan(res[(idx % 10 == 0) & (idx > 0)]).all() and np.isfinite(res[idx % 10 != 0]).all()
    for a, b in zip(_mu(restarted.ds), _mu(branch.ds)):
        assert _matched(a[:-1], b) <= TOL
    assert (restarted.stable == branch.stable).all()
