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
