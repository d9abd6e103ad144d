"""The paper's closed-form strategies (section 3) and their stated properties."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from shellguide.core.errors import SingularMatrixError
from shellguide.solvers import closed_form as cf


def _random(rng: np.random.Generator, m: int, k: int) -> tuple[np.ndarray, np.ndarray]:
    return rng.standard_normal((m, k)), rng.standard_normal(m)


def test_inverse_solves_square_systems(rng) -> None:
    W, t = _random(rng, 3, 3)
    np.testing.assert_allclose(W @ cf.inverse(W, t), t, atol=1e-12)


def test_inverse_rejects_non_square_and_singular(rng) -> None:
    W, t = _random(rng, 2, 3)
    with pytest.raises(SingularMatrixError, match="square"):
        cf.inverse(W, t)
    W = np.array([[1.0, 2.0], [2.0, 4.0]])
    with pytest.raises(SingularMatrixError, match="singular"):
        cf.inverse(W, np.ones(2))


def test_pseudo_inverse_overdetermined_is_least_squares(rng) -> None:
    W, t = _random(rng, 5, 3)  # eq. 7
    x = cf.pseudo_inverse(W, t)
    np.testing.assert_allclose(x, np.linalg.lstsq(W, t, rcond=None)[0], atol=1e-12)
    # normal equations: the residual is orthogonal to the columns of W
    np.testing.assert_allclose(W.T @ (W @ x - t), 0.0, atol=1e-12)


def test_pseudo_inverse_underdetermined_is_minimum_norm(rng) -> None:
    W, t = _random(rng, 2, 5)  # eq. 8
    x = cf.pseudo_inverse(W, t)
    np.testing.assert_allclose(W @ x, t, atol=1e-12)
    # any other exact solution x + n (n in the null space) is longer
    null = np.linalg.svd(W)[2][2:].T
    for _ in range(10):
        n = null @ rng.standard_normal(3)
        assert np.linalg.norm(x + n) > np.linalg.norm(x)


def test_pseudo_inverse_rejects_rank_deficient() -> None:
    W = np.array([[1.0, 1.0, 0.0], [2.0, 2.0, 0.0]])
    with pytest.raises(SingularMatrixError):
        cf.pseudo_inverse(W, np.ones(2))


@pytest.mark.parametrize("shape", [(2, 3), (3, 3), (5, 3), (1, 3)])
def test_damped_least_squares_tends_to_pseudo_inverse(rng, shape) -> None:
    W, t = _random(rng, *shape)
    x_pinv = np.linalg.pinv(W) @ t
    errors = [
        np.linalg.norm(cf.damped_least_squares(W, t, lam2) - x_pinv)
        for lam2 in (1e-1, 1e-3, 1e-5, 1e-8)
    ]
    assert all(a > b for a, b in itertools.pairwise(errors))
    assert errors[-1] < 1e-6


def test_damped_least_squares_is_eq_9_on_both_sides(rng) -> None:
    for shape in [(2, 4), (4, 2)]:
        W, t = _random(rng, *shape)
        lam2 = 0.1
        direct = np.linalg.solve(W.T @ W + lam2 * np.eye(W.shape[1]), W.T @ t)  # eq. 9 as printed
        np.testing.assert_allclose(cf.damped_least_squares(W, t, lam2), direct, atol=1e-12)


def test_damped_least_squares_bounded_at_singularity() -> None:
    W = np.array([[1.0, 1.0], [1.0, 1.0]])  # rank one
    x = cf.damped_least_squares(W, np.array([1.0, -1.0]), 0.1)  # t orthogonal to range(W)
    np.testing.assert_allclose(x, 0.0, atol=1e-12)


@pytest.mark.parametrize("shape", [(2, 3), (3, 3), (1, 3), (4, 2)])
def test_eq_9_and_eq_19_agree(rng, shape) -> None:
    """Sec. 6: 'It can be shown that eqs. 9 and 19 yield the same results.'"""
    W, t = _random(rng, *shape)
    for lam2 in (0.0001, 0.1, 3.0):
        np.testing.assert_allclose(
            cf.damped_svd(W, t, lam2), cf.damped_least_squares(W, t, lam2), atol=1e-12
        )


def test_jacobian_transpose_scale_minimises_the_error(rng) -> None:
    """Eq. 13 is the minimiser of ||t - alpha J J^T t|| over alpha."""
    for _ in range(20):
        W, t = _random(rng, 3, 4)
        alpha = cf.jacobian_transpose_scale(W, t)
        u = W @ W.T @ t

        def err(a: float, t=t, u=u) -> float:
            return float(np.linalg.norm(t - a * u))

        grid = np.linspace(alpha - 1.0, alpha + 1.0, 2001)
        assert err(alpha) <= min(err(a) for a in grid) + 1e-12
        assert alpha >= 0.0  # eq. 12 makes the numerator non-negative
        np.testing.assert_allclose(cf.jacobian_transpose(W, t), alpha * W.T @ t)


def test_jacobian_transpose_scale_defined_when_JJt_t_is_zero() -> None:
    W = np.array([[1.0, 0.0], [0.0, 0.0]])
    t = np.array([0.0, 1.0])  # W W^T t = 0
    assert cf.jacobian_transpose_scale(W, t) == 0.0
    np.testing.assert_array_equal(cf.jacobian_transpose(W, t), 0.0)


def test_svd_pseudo_inverse_truncates_small_singular_values(rng) -> None:
    W, t = _random(rng, 3, 4)
    np.testing.assert_allclose(cf.svd_pseudo_inverse(W, t), np.linalg.pinv(W) @ t, atol=1e-10)
    W = np.array([[1.0, 0.0], [0.0, 1e-9]])
    x = cf.svd_pseudo_inverse(W, np.array([1.0, 1.0]), tolerance=1e-6)  # eq. 17: drop 1e-9
    np.testing.assert_allclose(x, [1.0, 0.0])


def test_variable_damping_ramp() -> None:
    """Eq. 29 corrected: lambda^2 at sigma=0, 0 from sigma0 on, C^1 at sigma0, never negative."""
    lam2, s0 = 0.1, 1.0
    assert cf.variable_damping(np.array([0.0]), lam2, s0)[0] == pytest.approx(lam2)
    sig = np.linspace(0.0, 2.0, 2001)
    d = cf.variable_damping(sig, lam2, s0)
    assert np.all(d >= 0.0)
    assert np.all(np.diff(d) <= 1e-15)  # non-increasing
    eps = 1e-7
    below = cf.variable_damping(np.array([s0 - eps]), lam2, s0)[0]
    above = cf.variable_damping(np.array([s0 + eps]), lam2, s0)[0]
    assert below == pytest.approx(0.0, abs=1e-12) and above == 0.0  # continuous at sigma0
    slope = (cf.variable_damping(np.array([s0 - 2 * eps]), lam2, s0)[0] - below) / eps
    assert abs(slope) < 1e-5  # and flat: C^1
    d2 = cf.variable_damping(np.array([0.5]), lam2, sigma0=2.0)[0]
    assert d2 == pytest.approx(lam2 * (1 - 3 * 0.25**2 + 2 * 0.25**3))


def test_variably_damped_svd_between_pinv_and_dls(rng) -> None:
    W = np.diag([2.0, 0.3])  # one singular value above sigma0, one below
    t = np.array([1.0, 1.0])
    x = cf.variably_damped_svd(W, t, 0.1, sigma0=1.0)
    assert x[0] == pytest.approx(0.5)  # undamped (sigma >= sigma0)
    lam = 0.1 * (1 - 3 * 0.09 + 2 * 0.027)
    assert x[1] == pytest.approx(0.3 / (0.09 + lam))


def test_sdls_equals_pseudo_inverse_for_small_targets(rng) -> None:
    W, t = _random(rng, 2, 3)
    t *= 1e-4  # far from the clamps
    np.testing.assert_allclose(
        cf.selectively_damped_least_squares(W, t), np.linalg.pinv(W) @ t, atol=1e-12
    )


def test_sdls_is_bounded_near_singularity() -> None:
    W = np.array([[1.0, 1.0], [1.0, 1.0 + 1e-8]])
    x = cf.selectively_damped_least_squares(W, np.array([1.0, -1.0]), gamma_max=0.5)
    assert np.max(np.abs(x)) <= 0.5 + 1e-12
    assert np.all(np.isfinite(x))


def test_damped_svd_without_damping_is_the_pseudo_inverse_and_finite() -> None:
    W = np.array([[1.0, 0.0], [0.0, 0.0]])  # a zero singular value
    x = cf.damped_svd(W, np.array([2.0, 1.0]), 0.0)
    np.testing.assert_allclose(x, [2.0, 0.0])
