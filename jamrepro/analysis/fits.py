"""Fits with bootstrap confidence intervals over packings."""
from __future__ import annotations

import numpy as np


def power_law(x, y):
    """Least-squares fit of log y = log a + b log x.

    Args:
        x, y: (n,) positive samples (any units).
    Returns: (b, a): exponent (1) and prefactor (units of y / x^b) of y = a x^b.
    """
    lx, ly = np.log(np.asarray(x, float)), np.log(np.asarray(y, float))
    b, la = np.polyfit(lx, ly, 1)
    return float(b), float(np.exp(la))


def bootstrap(samples: list[np.ndarray], statistic, n_boot: int = 1000, seed: int = 0, level: float = 0.95):
    """Bootstrap a statistic of several groups of per-packing samples.

    Each group is resampled with replacement independently (groups = system sizes made from
    different packings).  When all values come from the same packings, use
    :func:`bootstrap_joint`, which resamples rows.

    Args:
        samples: list of arrays whose first axis is the packing.
        statistic: function of such a list -> scalar or array; replicas where it raises
            ValueError, FloatingPointError or LinAlgError are skipped.
        n_boot: number of replicas drawn.
        seed: seed of the resampling generator.
        level: confidence level of the interval (0.95: the 2.5 % and 97.5 % quantiles).
    Returns: (estimate on ``samples``, low, high (quantiles of the replicas, NaN ignored),
        replicas (n_kept, ...)).
    """
    rng = np.random.default_rng(seed)
    est = statistic(samples)
    reps = []
    for _ in range(n_boot):
        res = [s[rng.integers(0, len(s), len(s))] for s in samples]
        try:
            reps.append(statistic(res))
        except (ValueError, FloatingPointError, np.linalg.LinAlgError):
            continue
    reps = np.array(reps, dtype=float)
    q = (1 - level) / 2
    lo, hi = np.nanquantile(reps, [q, 1 - q], axis=0)
    return est, lo, hi, reps


def bootstrap_joint(table: np.ndarray, statistic, n_boot: int = 1000, seed: int = 0, level: float = 0.95):
    """Bootstrap over rows of ``table`` (rows = packings, i.e. seeds, columns = Delta phi).

    Args:
        table: (S, T, ...) array; rows (packings) are resampled whole, so values of one packing
            at every Delta phi stay together.
        statistic: function of a table of the same shape -> scalar or array (not guarded: an
            exception in any replica propagates).
        n_boot: number of replicas.
        seed: seed of the resampling generator.
        level: confidence level of the interval.
    Returns: (estimate on ``table``, low, high (quantiles of the replicas, NaN ignored),
        replicas (n_boot, ...)).
    """
    rng = np.random.default_rng(seed)
    est = statistic(table)
    n = table.shape[0]
    reps = np.array([statistic(table[rng.integers(0, n, n)]) for _ in range(n_boot)], dtype=float)
    q = (1 - level) / 2
    lo, hi = np.nanquantile(reps, [q, 1 - q], axis=0)
    return est, lo, hi, reps


def robust_width(x: np.ndarray) -> float:
    """Width of a distribution as IQR / 1.349 (the standard deviation for a Gaussian).

    Insensitive to the few crystallized outliers that small monodisperse 3D systems produce.

    Args:
        x: (n,) samples (e.g. phi_c of the packings of one N).
    Returns: the width, in the units of x.
    """
    q1, q3 = np.quantile(x, [0.25, 0.75])
    return float((q3 - q1) / 1.349)


def truncated_power_law_mle(h: np.ndarray, lo: float, hi: float) -> float:
    """Maximum-likelihood exponent gamma of a density p(h) ~ h^-gamma on [lo, hi].

    The samples in [lo, hi] are i.i.d. with p(h) = h^-gamma / Z(gamma), Z = (hi^(1-gamma) -
    lo^(1-gamma)) / (1 - gamma) (log(hi/lo) at gamma = 1); the log-likelihood
    -gamma sum log h - n log Z is concave in gamma and maximized by a bounded scalar search on
    (-2, 3) (Clauset, Shalizi, Newman, SIAM Rev. 51, 661 (2009), for the untruncated case).

    Args: h, samples (any positive units); lo < hi, the window (same units).
    Returns: gamma (1); NaN with fewer than 10 samples in the window.
    """
    from scipy.optimize import minimize_scalar
    h = np.asarray(h, float)
    x = np.log(h[(h >= lo) & (h <= hi)] / lo)
    n, ell = x.size, np.log(hi / lo)
    if n < 10:
        return float("nan")
    mean = float(x.mean())

    def nll(g):
        # with u = log(h / lo): p(u) ~ exp((1 - g) u) on [0, ell]; per sample -(1 - g) <u> + log Z
        s = 1.0 - g
        log_z = np.log(ell) if abs(s * ell) < 1e-8 else (np.log(np.expm1(s * ell) / s) if s > 0 else
                                                          np.log(-np.expm1(s * ell) / -s))
        return -s * mean + log_z
    return float(minimize_scalar(nll, bounds=(-2.0, 3.0), method="bounded", options={"xatol": 1e-7}).x)
