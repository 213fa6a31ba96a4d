"""The recycled-model eigen-iteration (gearrotor.analysis.floquet_recycling) on matrices with
known eigenvalues: an operator M = V diag(mu) V^-1 built from chosen multipliers (a clustered
spectrum without a gap, as the paper preset's at one mesh period: 0.98 down to 0.5), applied
exactly; the model the iteration starts from is M perturbed by a random matrix (a stale model).
The leading multipliers must be the chosen ones within ten times the residual bound the
iteration reports (itself at most 1e-7 at ``tol`` = 1e-6; errors 1.1e-9 and 4.9e-10 found, bounds
1.1e-8 and 2.9e-9, 27 and 29 products of 60), with fewer
products than the dimension; a model already exact needs no product.
"""

from __future__ import annotations

import numpy as np
import pytest

from gearrotor.analysis.floquet_recycling import recycled_multipliers
from gearrotor.errors import ConfigError
from gearrotor.studies.periodic_spec import continuation_from_dict


class _Flow:
    n_trivial = 0


class _Shooting:
    pin = -1  # no phase condition: no trivial multiplier
    flow = _Flow()


class _Op:
    """Products of a fixed matrix, counted, as PeriodMapOperator gives them."""

    def __init__(self, M):
        self.M, self.n, self.sh, self.products = M, M.shape[0], _Shooting(), 0

    def matvec(self, v):
        self.products += 1
        return self.M @ v


def _matrix(n: int, mu: np.ndarray, rng) -> np.ndarray:
    """A real matrix with the eigenvalues ``mu`` (conjugate pairs given once, as a + bi with b > 0)."""
    D = np.zeros((n, n))
    i = 0
    for m in mu:
        if abs(m.imag) > 0:
            D[i : i + 2, i : i + 2] = [[m.real, m.imag], [-m.imag, m.real]]
            i += 2
        else:
            D[i, i] = m.real
            i += 1
    V = np.eye(n) + 0.3 * rng.standard_normal((n, n)) / np.sqrt(n)  # non-normal, well conditioned
    return V @ D @ np.linalg.inv(V)


@pytest.mark.parametrize("double", [False, True])
def test_leading_multipliers_of_a_stale_model_made_exact(double):
    rng = np.random.default_rng(3)
    n = 60
    # 0.98 .. 0.5 in modulus, complex pairs and reals, no gap; optionally the leading pair double
    pairs = [0.98 * np.exp(1j * 0.7), 0.975 * np.exp(1j * 2.1), 0.97 * np.exp(1j * 1.3)]
    if double:
        pairs[1] = pairs[0]
    lead = pairs + [0.965 + 0j, -0.96 + 0j]
    rest = list(np.linspace(0.95, 0.5, n - 8))
    M = _matrix(n, np.array(lead + rest, dtype=complex), rng)
    exact = np.linalg.eigvals(M)
    exact = exact[np.argsort(-np.abs(exact), kind="stable")]
    stale = M + 2e-3 * rng.standard_normal((n, n))  # a model off by about 0.03 in norm
    op = _Op(M)
    k = 6
    mu, trivial, Mh, info = recycled_multipliers(op, np.zeros(n), k, stale, tol=1e-6)
    assert info.converged and trivial.size == 0
    err = max(float(np.min(np.abs(mu - m))) for m in exact[:k])
    # within the Ritz residual bound the iteration reports (the eigenvectors are well conditioned)
    assert err <= 10 * info.residual and info.residual <= 1e-7, (err, info.residual)
    assert op.products == info.products < n
    probe = rng.standard_normal(n)
    assert np.linalg.norm((Mh - M) @ probe) > 1e-6  # the model is not M everywhere: the rest stays stale
    assert np.abs(info.guard).max() <= np.abs(mu).min() + 1e-12


def test_a_model_that_is_exact_needs_no_product():
    rng = np.random.default_rng(5)
    M = _matrix(30, np.array([0.9 * np.exp(0.5j), 0.8, 0.7] + list(np.linspace(0.6, 0.1, 26)), dtype=complex), rng)
    op = _Op(M)
    pairs = [(e, M @ e) for e in np.eye(30)]
    mu, _, _, info = recycled_multipliers(op, np.zeros(30), 3, M, pairs)
    assert info.products == 0 and info.distance == 0.0
    ev = np.linalg.eigvals(M)
    ev = ev[np.argsort(-np.abs(ev), kind="stable")][:3]
    np.testing.assert_allclose(np.sort_complex(mu), np.sort_complex(ev), atol=1e-12)


def test_toml_keys_of_the_recycling():
    data = {"base": "paper", "parameter": "drive.input_speed", "start": 2000.0, "stop": 2100.0,
            "continuation": {"multipliers": "arnoldi", "recycle_tol": 1e-5, "recycle_guard": 3,
                             "multiplier_restart_every": 10, "multiplier_check": True}}  # fmt: skip
    o = continuation_from_dict(data).options
    assert (o.multipliers, o.recycle_tol, o.recycle_guard, o.multiplier_restart_every, o.multiplier_check) == (
        "arnoldi", 1e-5, 3, 10, True)
    with pytest.raises(ConfigError, match="continuation.multipliers"):
        continuation_from_dict({**data, "continuation": {"multipliers": "Arnoldi"}})


def test_refined_eigenpairs_are_those_of_the_changed_matrix():
    """refine_eigen follows the leading eigenpairs of A0 to those of A0 plus a rank-3 change
    (as a probe changes the model), against numpy's eigendecomposition of the changed matrix;
    on the clustered spectrum of the stale-model test (moduli 0.98 .. 0.5, no gap)."""
    from gearrotor.analysis.floquet_recycling import REFINE_TOL, dominant_eigen, refine_eigen

    rng = np.random.default_rng(11)
    n = 60
    lead = [0.98 * np.exp(1j * 0.7), 0.975 * np.exp(1j * 2.1), 0.97 * np.exp(1j * 1.3), 0.965 + 0j, -0.96 + 0j]
    A0 = _matrix(n, np.array(lead + list(np.linspace(0.95, 0.5, n - 8)), dtype=complex), rng)
    mu0, Z0 = dominant_eigen(A0, 8)
    A1 = A0 + 1e-3 * rng.standard_normal((n, 3)) @ rng.standard_normal((3, n))
    mu, Z = refine_eigen(A1, mu0, Z0, range(8))
    ev, V = np.linalg.eig(A1)
    for m, z in zip(mu, Z.T):
        j = int(np.argmin(np.abs(ev - m)))
        assert abs(ev[j] - m) <= 1e-8, (m, ev[j])
        v = V[:, j] / np.linalg.norm(V[:, j])
        assert abs(v.conj() @ z) >= 1 - 1e-8
        assert np.linalg.norm(A1 @ z - m * z) <= REFINE_TOL * np.linalg.norm(A1, 1)
    assert np.all(np.diff(np.abs(mu)) <= 0)  # by decreasing modulus
    for m in mu[np.abs(mu.imag) > 0]:  # the pairs stay exact conjugates
        assert np.min(np.abs(mu - np.conj(m))) == 0.0
    assert abs(mu[0] - mu0[0]) > 1e-5  # the change moved them: the check is not of the start


def test_refinement_that_meets_one_eigenvector_twice_is_refused():
    from gearrotor.analysis.floquet_recycling import refine_eigen

    rng = np.random.default_rng(2)
    A = _matrix(20, np.array([0.9, 0.5] + list(np.linspace(0.4, 0.1, 18)), dtype=complex), rng)
    ev, V = np.linalg.eig(A)
    v = np.real(V[:, np.argmax(np.abs(ev))])
    Z = np.column_stack([v + 1e-3 * rng.standard_normal(20), v + 1e-3 * rng.standard_normal(20)])
    assert refine_eigen(A, np.array([0.9, 0.9 + 1e-4]), Z, range(2)) is None


def test_following_the_last_eigenpairs_gives_the_dense_answer():
    """recycled_multipliers started from the eigenpairs of the last call (``start``, as along a
    branch) on a changed operator: the same leading multipliers as numpy's, within the bound."""
    rng = np.random.default_rng(3)
    n = 60
    lead = [0.98 * np.exp(1j * 0.7), 0.975 * np.exp(1j * 2.1), 0.97 * np.exp(1j * 1.3), 0.965 + 0j, -0.96 + 0j]
    M = _matrix(n, np.array(lead + list(np.linspace(0.95, 0.5, n - 8)), dtype=complex), rng)
    stale = M + 2e-3 * rng.standard_normal((n, n))
    _, _, Mh, info = recycled_multipliers(_Op(M), np.zeros(n), 6, stale, tol=1e-6)
    M2 = M + 1e-3 * rng.standard_normal((n, n))  # the next point's operator
    op = _Op(M2)
    mu, _, _, info2 = recycled_multipliers(op, np.zeros(n), 6, Mh, tol=1e-6, start=info.tracked)
    exact = np.linalg.eigvals(M2)
    exact = exact[np.argsort(-np.abs(exact), kind="stable")]
    assert info2.converged
    err = max(float(np.min(np.abs(mu - m))) for m in exact[:6])
    assert err <= 10 * info2.residual and info2.residual <= 1e-7, (err, info2.residual)
    assert op.products == info2.products < n
