"""Are two ensembles the same distribution?  The test every speed-up that changes rounding or
the path must pass (issue 28): such a change moves every seed to another basin, so seeds cannot
be compared one by one; their ensembles are compared as distributions.

Per quantity (phi_c, and z and P at fixed Delta phi), on two samples a, b over the same seeds:

* mean: two one-sided tests (TOST, Schuirmann 1987) with the equivalence margin ``margin``: the
  (1 - 2 alpha) Welch interval of mean(b) - mean(a) must lie inside [-margin, +margin];
* spread: the (1 - 2 alpha) F interval of sd(b)/sd(a) must lie inside [1/ratio, ratio];
* shape: the two-sample Kolmogorov-Smirnov test must not reject at level alpha.

verdict: ``equivalent`` when all three hold; ``different`` when an interval lies wholly outside
its margin or KS rejects; ``undecided`` otherwise (more seeds: :func:`seeds_needed`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats


@dataclass(frozen=True)
class Comparison:
    """Two samples of one quantity compared as distributions (module docstring).

    Args:
        quantity: what was compared (e.g. "phi_c", "z at Delta phi = 1e-4").
        n: (len(a), len(b)) finite samples.
        mean_difference: mean(b) - mean(a), with its (1 - 2 alpha) Welch interval mean_ci.
        margin: the equivalence margin of the mean (units of the quantity).
        sd_ratio: sd(b)/sd(a), with its (1 - 2 alpha) F interval sd_ci; ratio: its margin (> 1).
        ks_p: the two-sample KS p-value.
        verdict: "equivalent", "different" or "undecided".
        seeds_needed: seeds per variant for TOST to decide the mean at power 0.8 if the true
            difference were 0 (:func:`seeds_needed`).
    """

    quantity: str
    n: tuple[int, int]
    mean_difference: float
    mean_ci: tuple[float, float]
    margin: float
    sd_ratio: float
    sd_ci: tuple[float, float]
    ratio: float
    ks_p: float
    verdict: str
    seeds_needed: int

    def line(self) -> str:
        """One printable line."""
        return (f"{self.quantity:<26} n={self.n[0]}/{self.n[1]}  mean diff {self.mean_difference:+.3g} "
                f"[{self.mean_ci[0]:+.3g}, {self.mean_ci[1]:+.3g}] (margin {self.margin:.3g})  sd ratio "
                f"{self.sd_ratio:.3f} [{self.sd_ci[0]:.3f}, {self.sd_ci[1]:.3f}] (margin {self.ratio:g})  KS p "
                f"{self.ks_p:.3f}  -> {self.verdict} (seeds for the mean: {self.seeds_needed})")


def welch_interval(a: np.ndarray, b: np.ndarray, level: float) -> tuple[float, float, float]:
    """mean(b) - mean(a) and its two-sided ``level`` Welch interval (unequal variances).

    Args: a, b, (n,) samples (>= 2 each); level, e.g. 0.90 for TOST at alpha = 0.05.
    """
    va, vb = np.var(a, ddof=1) / a.size, np.var(b, ddof=1) / b.size
    d = float(np.mean(b) - np.mean(a))
    se = float(np.sqrt(va + vb))
    if se == 0.0:
        return d, d, d
    dof = (va + vb) ** 2 / (va ** 2 / (a.size - 1) + vb ** 2 / (b.size - 1))
    t = stats.t.ppf(0.5 + level / 2, dof)
    return d, d - t * se, d + t * se


def sd_ratio_interval(a: np.ndarray, b: np.ndarray, level: float) -> tuple[float, float, float]:
    """sd(b)/sd(a) and its two-sided ``level`` interval from the F distribution (normal samples).

    Args: a, b, (n,) samples (>= 2 each, not both constant); level as :func:`welch_interval`.
    """
    sa, sb = np.std(a, ddof=1), np.std(b, ddof=1)
    if sa == 0.0 or sb == 0.0:
        r = 1.0 if sa == sb else (np.inf if sa == 0.0 else 0.0)
        return r, r, r
    f = (sb / sa) ** 2
    lo, hi = stats.f.ppf([0.5 + level / 2, 0.5 - level / 2], b.size - 1, a.size - 1)
    return float(np.sqrt(f)), float(np.sqrt(f / lo)), float(np.sqrt(f / hi))


def seeds_needed(sd: float, margin: float, alpha: float = 0.05, power: float = 0.8) -> int:
    """Seeds per variant for TOST to show |mean difference| < margin at the given power if the
    true difference is 0: n = 2 (z_(1-alpha) + z_(1-(1-power)/2))^2 sd^2 / margin^2.

    Args: sd, the per-seed standard deviation (units of the quantity); margin (> 0); alpha, the
    level of each one-sided test; power.  Returns: n (>= 2).
    """
    if not margin > 0:
        raise ValueError(f"margin must be > 0, got {margin!r}")
    z = stats.norm.ppf(1 - alpha) + stats.norm.ppf(1 - (1 - power) / 2)
    return max(2, int(np.ceil(2 * z * z * sd * sd / (margin * margin))))


def compare(quantity: str, a, b, margin: float, ratio: float = 1.25, alpha: float = 0.05) -> Comparison:
    """Compare two samples of one quantity as distributions (module docstring).

    Args:
        quantity: its name.
        a, b: (n,) samples of the reference and the variant (non-finite entries left out; >= 3
            finite each, else ValueError).
        margin: equivalence margin of the mean (> 0, units of the quantity).
        ratio: equivalence margin of sd(b)/sd(a) (> 1).
        alpha: level of each one-sided test and of KS (in (0, 0.5)).
    Returns: the :class:`Comparison`.
    """
    if not margin > 0:
        raise ValueError(f"margin must be > 0, got {margin!r}")
    if not ratio > 1:
        raise ValueError(f"ratio must be > 1, got {ratio!r}")
    if not 0 < alpha < 0.5:
        raise ValueError(f"alpha must lie in (0, 0.5), got {alpha!r}")
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    a, b = a[np.isfinite(a)], b[np.isfinite(b)]
    if a.size < 3 or b.size < 3:
        raise ValueError(f"a and b need >= 3 finite samples each, got {a.size} and {b.size}")
    level = 1 - 2 * alpha
    d, lo, hi = welch_interval(a, b, level)
    r, rlo, rhi = sd_ratio_interval(a, b, level)
    ks_p = float(stats.ks_2samp(a, b).pvalue)
    if (-margin < lo and hi < margin) and (1 / ratio < rlo and rhi < ratio) and ks_p >= alpha:
        verdict = "equivalent"
    elif hi <= -margin or lo >= margin or rhi <= 1 / ratio or rlo >= ratio or ks_p < alpha:
        verdict = "different"
    else:
        verdict = "undecided"
    sd = float(np.sqrt(0.5 * (np.var(a, ddof=1) + np.var(b, ddof=1))))
    return Comparison(quantity, (int(a.size), int(b.size)), d, (lo, hi), float(margin), r, (rlo, rhi), float(ratio),
                      ks_p, verdict, seeds_needed(sd, margin, alpha))


def overall(comparisons: list[Comparison]) -> str:
    """The verdict of a set: "different" if any is, "equivalent" if all are, else "undecided"."""
    v = [c.verdict for c in comparisons]
    return "different" if "different" in v else ("equivalent" if v and all(x == "equivalent" for x in v) else "undecided")
