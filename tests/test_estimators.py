"""Estimators of issue 27: the maximum-likelihood exponent of a truncated power-law density
(the gap density of g(r) near contact) and the one-gap scale h* that sets its window."""
import numpy as np
import pytest

from jamrepro.analysis.fits import truncated_power_law_mle
from jamrepro.analysis.gr import one_gap_scale


def _sample(gamma, lo, hi, n, seed):
    """n draws of p(h) ~ h^-gamma on [lo, hi] by inverting the cumulative distribution."""
    u = np.random.default_rng(seed).random(n)
    s = 1.0 - gamma
    return lo * (hi / lo) ** u if s == 0 else (lo ** s + u * (hi ** s - lo ** s)) ** (1.0 / s)


@pytest.mark.parametrize("gamma", [0.41269, 0.5, 1.0, 1.4])
def test_the_likelihood_estimate_recovers_the_exponent_within_its_sampling_error(gamma):
    lo, hi, n = 1e-4, 1e-1, 50_000
    est = truncated_power_law_mle(_sample(gamma, lo, hi, n, 3), lo, hi)
    # Fisher information of u = log(h/lo): var(u) per sample; 4 standard errors
    u = np.log(_sample(gamma, lo, hi, 400_000, 4) / lo)
    assert abs(est - gamma) < 4.0 / np.sqrt(n * u.var())


def test_samples_outside_the_window_are_ignored_and_few_samples_give_nan():
    lo, hi = 1e-3, 1e-1
    h = _sample(0.5, lo, hi, 20_000, 5)
    noise = np.concatenate([h, np.full(5000, 1e-6), np.full(5000, 0.5)])
    assert truncated_power_law_mle(noise, lo, hi) == truncated_power_law_mle(h, lo, hi)
    assert np.isnan(truncated_power_law_mle(h[:9], lo, hi))


def test_the_one_gap_scale_is_the_nth_smallest_pooled_gap():
    packs = [{"h": np.array([0.3, 0.01, 0.5])}, {"h": np.array([0.02, 0.2])}, {"h": np.array([0.001])}]
    assert one_gap_scale(packs, "h") == 0.02          # three packings: the third smallest of six gaps


def test_the_shift_limit_of_two_sizes_is_the_exact_solution_of_the_finite_size_form():
    from jamrepro.analysis.phic_protocols import shift_limit
    x, s_inf, b = 0.704, 0.003, 0.05
    sizes = np.array([64, 256])
    s = s_inf + b * sizes ** -x
    reps = s[:, None] + np.random.default_rng(0).normal(0, 1e-4, (2, 200))
    est, r = shift_limit(sizes, reps, s, x)
    assert est == pytest.approx(s_inf, abs=1e-15)
    # a replica is the exact two-point solution too (weights do not matter with two points)
    n = sizes.astype(float)
    exact = (reps[1] * n[1] ** x - reps[0] * n[0] ** x) / (n[1] ** x - n[0] ** x)
    assert np.allclose(r, exact, rtol=0, atol=1e-14)
    assert np.isnan(shift_limit(sizes[:1], reps[:1], s[:1], x)[0])


def test_the_frictional_isostatic_counts():
    from jamrepro.analysis.friction import isostatic_count
    # 2 N_c = 3 N' - 1 with friction, N_c = 2 (N' - 1) + 1 without: z = 2 N_c / N'
    for n in (16, 128, 1000):
        assert isostatic_count(n, 0.5) == pytest.approx((3 * n - 1) / n, rel=1e-15)
        assert isostatic_count(n, 0.0) * n / 2 == pytest.approx(2 * (n - 1) + 1, rel=1e-15)


def test_the_rejam_table_fills_only_unjammed_rungs_whose_rejam_is_jammed():
    import xarray as xr
    from jamrepro.analysis.dz_sqrt import rejam_table, rung_table
    seed = np.array([0, 0, 1, 1, 2, 2])
    target = np.array([1e-3, 1e-2] * 3)
    jammed = np.array([1, 1, 0, 1, 0, 1])
    rejam = np.array([np.nan, np.nan, 1, np.nan, 0, np.nan])       # seed 1 re-jammed, seed 2 unjammed again
    ds = xr.Dataset({"seed": ("packing", seed), "delta_phi_target": ("packing", target),
                     "jammed": ("packing", jammed), "converged": ("packing", np.ones(6, int)),
                     "z": ("packing", np.array([4.1, 4.3, 0.0, 4.3, 0.0, 4.35])),
                     "rejam_jammed": ("packing", rejam), "rejam_z": ("packing", np.array([np.nan, np.nan, 4.08, np.nan,
                                                                                          0.0, np.nan]))})
    _, plain = rung_table(ds, "z")
    _, filled = rejam_table(ds, "z")
    assert np.isnan(plain[1, 0]) and filled[1, 0] == 4.08          # the re-jammed rung enters
    assert np.isnan(filled[2, 0])                                   # one that unjammed again does not
    np.testing.assert_array_equal(np.delete(filled.ravel(), 2), np.delete(plain.ravel(), 2))
    assert rejam_table(ds.drop_vars(["rejam_jammed", "rejam_z"]), "z") is None


def test_the_p_to_0_limit_with_a_floor_is_the_constrained_least_squares_solution():
    from jamrepro.analysis.friction import limit_fit
    P = np.array([1e-5, 1e-4, 1e-3, 1e-2])
    x = P ** (1 / 3)
    # above the floor the bound is inactive: the free solution, exact on noise-free data
    y = 0.02 + 0.7 * x
    assert limit_fit(P, y, 1 / 3, floor=0.0) == limit_fit(P, y, 1 / 3)
    assert limit_fit(P, y, 1 / 3) == pytest.approx((0.02, 0.7))
    # data whose free intercept lies below 0: y_0 = 0 and c minimizes |y - c x|^2 alone
    y = -0.03 + 0.7 * x + np.array([0.001, -0.002, 0.0, 0.001])
    free = limit_fit(P, y, 1 / 3)
    assert free[0] < 0
    y0, c = limit_fit(P, y, 1 / 3, floor=0.0)
    assert y0 == 0.0 and c == pytest.approx(np.dot(y, x) / np.dot(x, x))
    # and it is the minimizer on the boundary: any other c leaves a larger residual
    for dc in (-1e-3, 1e-3):
        assert np.sum((y - c * x) ** 2) < np.sum((y - (c + dc) * x) ** 2)
    # a NaN entry is left out, fewer than two points give NaN
    assert np.isnan(limit_fit(P, np.array([np.nan, 0.1, np.nan, np.nan]), 1 / 3, floor=0.0)[0])


def test_a_shift_not_measured_is_not_a_shift_of_zero():
    from jamrepro.analysis.checks import largest_shift
    est = np.array([0.5, 0.4, np.nan])
    # the largest shift over the rules that apply (None: a rule not run)
    assert largest_shift(est, [np.array([0.52, 0.41, 0.3]), None, np.array([0.45, 0.40, 0.3])]) == \
        pytest.approx([0.05, 0.01, 0.0])
    # a rule with no finite estimate leaves that part unmeasured (NaN), whatever the others say
    out = largest_shift(est, [np.array([np.nan, 0.41, 0.3]), np.array([0.45, 0.40, 0.3])])
    assert np.isnan(out[0]) and out[1] == pytest.approx(0.01) and out[2] == 0.0
    assert float(largest_shift(0.5, [])) == 0.0 and np.isnan(largest_shift(0.5, [np.nan]))
