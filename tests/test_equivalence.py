"""Equivalence of ensembles as distributions (issue 28): the statistics and the harness."""
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from jamrepro.analysis.equivalence import compare, overall, sd_ratio_interval, seeds_needed, welch_interval


def test_the_welch_interval_is_the_textbook_one_and_covers_at_its_level():
    rng = np.random.default_rng(1)
    a, b = rng.normal(0.0, 1.0, 12), rng.normal(0.3, 2.0, 20)
    d, lo, hi = welch_interval(a, b, 0.90)
    res = stats.ttest_ind(b, a, equal_var=False)
    ci = res.confidence_interval(0.90)
    assert d == pytest.approx(b.mean() - a.mean()) and (lo, hi) == pytest.approx((ci.low, ci.high))
    # coverage of the true difference over many draws: 90 % within its binomial error
    cover = 0
    for _ in range(2000):
        a, b = rng.normal(0.0, 1.0, 10), rng.normal(0.5, 1.5, 14)
        _, lo, hi = welch_interval(a, b, 0.90)
        cover += lo <= 0.5 <= hi
    assert abs(cover / 2000 - 0.90) < 3 * np.sqrt(0.09 / 2000)


def test_the_sd_ratio_interval_covers_at_its_level():
    rng = np.random.default_rng(2)
    cover = 0
    for _ in range(2000):
        a, b = rng.normal(0, 1.0, 16), rng.normal(0, 1.3, 16)
        r, lo, hi = sd_ratio_interval(a, b, 0.90)
        assert lo < r < hi
        cover += lo <= 1.3 <= hi
    assert abs(cover / 2000 - 0.90) < 3 * np.sqrt(0.09 / 2000)


def test_seeds_needed_is_the_tost_sample_size_and_shrinks_with_the_margin():
    z = stats.norm.ppf(0.95) + stats.norm.ppf(0.9)
    assert seeds_needed(1.0, 0.5) == int(np.ceil(2 * z * z / 0.25))
    assert seeds_needed(1.0, 1.0) < seeds_needed(1.0, 0.5) < seeds_needed(2.0, 0.5)
    with pytest.raises(ValueError, match="margin"):
        seeds_needed(1.0, 0.0)


def test_same_distribution_is_equivalent_a_shift_beyond_the_margin_is_different():
    rng = np.random.default_rng(3)
    a, b = rng.normal(0.84, 3e-3, 400), rng.normal(0.84, 3e-3, 400)
    assert compare("phi_c", a, b, 1e-3).verdict == "equivalent"
    # a shift of twice the margin: the whole interval lies outside
    far = compare("phi_c", a, rng.normal(0.842, 3e-3, 400), 1e-3)
    assert far.verdict == "different" and far.mean_ci[0] > 1e-3
    # the same mean, twice the spread: the sd test calls it
    wide = compare("phi_c", a, rng.normal(0.84, 6e-3, 400), 1e-3)
    assert wide.verdict == "different" and wide.sd_ci[0] > 1.25
    # too few seeds to decide: undecided, and the seeds it needs are more than it has
    few = compare("phi_c", a[:6], b[:6], 1e-3)
    assert few.verdict == "undecided" and few.seeds_needed > 6
    assert overall([compare("phi_c", a, b, 1e-3), few]) == "undecided"
    assert overall([far, few]) == "different"


def test_bad_input_names_the_parameter():
    with pytest.raises(ValueError, match="margin"):
        compare("x", [1, 2, 3], [1, 2, 3], -1.0)
    with pytest.raises(ValueError, match="ratio"):
        compare("x", [1, 2, 3], [1, 2, 3], 1.0, ratio=0.9)
    with pytest.raises(ValueError, match=">= 3 finite"):
        compare("x", [1, np.nan, 3], [1, 2, 3], 1.0)


@pytest.mark.slow
def test_the_harness_calls_a_history_effect_different_and_a_path_change_not_different():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import equivalence as eq
    seeds = range(48)
    ohern = eq.walks("ohern", 64, 2, seeds)
    ref = eq.sample(eq.VARIANTS["reference"], ohern)
    path = eq.judge(ref, eq.sample(eq.VARIANTS["descent_first"], ohern))
    print("\n".join(c.line() for c in path))
    # phi_c is the same walk in both (descent first acts on the compressions only): the same bits,
    # yet at N = 64 (sd ~ 6e-3) 48 seeds cannot show |mean shift| < 1e-3: undecided, and it says
    # how many seeds would
    assert path[0].mean_difference == 0.0 and path[0].ks_p == 1.0
    assert path[0].verdict == "undecided" and path[0].seeds_needed > 48
    # the compressions took another path: nothing may come out different
    assert eq.overall(path) != "different"
    hist = eq.judge(ref, eq.sample(eq.VARIANTS["quench_decompress"], eq.walks("quench_decompress", 64, 2, seeds)))
    print("\n".join(c.line() for c in hist))
    # the control: quench-decompress raises phi_c by ~7e-3 at N = 64 (phic_protocols), beyond the margin
    assert hist[0].verdict == "different" and hist[0].mean_ci[0] > eq.PHI_C_MARGIN, hist[0].line()
