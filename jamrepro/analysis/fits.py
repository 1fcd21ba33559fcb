"""Fits with bootstrap confidence intervals over packings."""
from __future__ import annotations

import numpy as np


def power_law(x, y):
    """Least-squares fit of log y = log a + b log x; returns (b, a)."""
    lx, ly = np.log(np.asarray(x, float)), np.log(np.asarray(y, float))
    b, la = np.polyfit(lx, ly, 1)
    return float(b), float(np.exp(la))


def bootstrap(samples: list[np.ndarray], statistic, n_boot: int = 1000, seed: int = 0, level: float = 0.95):
    """Bootstrap a statistic of several groups of per-packing samples.

    ``samples`` is a list of arrays whose first axis is the packing; each group is resampled
    with replacement independently (groups = system sizes made from different packings).  When
    all values come from the same packings, use :func:`bootstrap_joint`, which resamples rows.
    Returns (estimate, low, high, replicas).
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
    """Bootstrap over rows of ``table`` (rows = packings, i.e. seeds, columns = Delta phi)."""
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
    """
    q1, q3 = np.quantile(x, [0.25, 0.75])
    return float((q3 - q1) / 1.349)
