"""Per-packing observables arranged as tables: rows = seeds, columns = Delta phi targets.

Fits bootstrap over rows (packings), so a row must hold every column: seeds missing a target
(unjammed or unconverged compression) are dropped and counted.
"""
from __future__ import annotations

import numpy as np

from .checks import largest_shift


def at_targets(ds, targets) -> np.ndarray:
    """Mask (packing,) of the entries of an ensemble dataset whose requested Delta phi is one of
    ``targets`` (relative tolerance 1e-9, no absolute tolerance: 1e-8 and 3e-9 stay apart)."""
    t = np.asarray(ds.delta_phi_target.values, dtype=float)
    return np.any([np.isclose(t, v, rtol=1e-9, atol=0.0) for v in targets], axis=0)


def usable(ds, targets=None, in_band: bool = False) -> np.ndarray:
    """The one packing selector of every figure: mask (packing,) of the jammed, converged entries of
    an ensemble dataset, at the requested Delta phi ``targets`` (all when None).

    Args:
        ds: an ensemble dataset (``io.ensemble``).
        targets: Delta phi targets to keep, or None for every entry.
        in_band: also require that the entry's phi_c walk ended in the energy band (``in_band``;
            entries compressed or pressed from a band packing carry its flag).
    Returns: (packing,) bool mask.
    """
    ok = (ds.jammed.values == 1) & (ds.converged.values == 1)
    if in_band:
        ok &= ds.in_band.values == 1
    return ok if targets is None else ok & at_targets(ds, targets)


def seed_table(per_target: dict, keys, seeds=None, complete: bool = True) -> tuple[np.ndarray, np.ndarray, dict, int]:
    """Per-packing values arranged as rows = seeds, columns = Delta phi targets.

    Args:
        per_target: Delta phi -> [(seed, {key: value}), ...].
        keys: the value names to tabulate.
        seeds: candidate rows (default: every seed that appears).
        complete: keep only the seeds with a value at every target (the seed-complete selection);
            False keeps every seed, NaN where it has none (every packing per rung).
    Returns: (targets (T,), seeds kept (S,), {key: (S, T) array}, number of seeds dropped).
    """
    targets = np.array(sorted(per_target))
    if seeds is None:
        seeds = {s for rows in per_target.values() for s, _ in rows}
    seeds = sorted(seeds)
    index = {s: k for k, s in enumerate(seeds)}
    tab = {key: np.full((len(seeds), len(targets)), np.nan) for key in keys}
    for t_i, t in enumerate(targets):
        for s, row in per_target[t]:
            for key in keys:
                tab[key][index[s], t_i] = row[key]
    good = np.all([~np.isnan(v).any(axis=1) for v in tab.values()], axis=0)
    if not complete:
        good = np.ones(len(seeds), bool)
    return targets, np.array(seeds)[good], {k: v[good] for k, v in tab.items()}, int((~good).sum())


#: the selection rule of every ladder fit, and how its systematic is measured (issue 27)
SELECTION_RULE = ("seeds with a usable packing at every rung (seed-complete, paired over rungs); systematic "
                  "'selection': the larger shift of the same fit to the per-rung means over every usable packing "
                  "and (Delta phi ladders made with re-jamming) over every usable packing with the unjammed rungs "
                  "re-jammed with their own phi_c")


def selection_shift(statistic, full: np.ndarray, estimate, rejammed: np.ndarray | None = None) -> np.ndarray:
    """The selection systematic of a ladder fit: the largest shift of the statistic on the per-rung
    means over every usable packing (and, where given, with the unjammed rungs re-jammed) from the
    seed-complete estimate (:func:`~.checks.largest_shift`: NaN where a rule's statistic is not
    finite).

    Args: statistic, the fit of a (S, T, ...) table that averages over axis 0 (``t.mean(axis=0)``);
    full, the (S, T, ...) table of every seed with NaN where a rung has no usable packing;
    estimate, the statistic on the seed-complete table; rejammed, ``full`` with the re-jammed
    rungs filled in (:func:`rejam_rows`), or None where the ladder was made without re-jamming.
    Returns: (shape of estimate) >= 0 or NaN.
    """
    import warnings
    alts = []
    for t in (full, rejammed):
        if t is None:
            alts.append(None)
            continue
        with np.errstate(invalid="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            alts.append(np.asarray(statistic(np.nanmean(t, axis=0)[None]), float))
    return largest_shift(estimate, alts)


def rejam_rows(rows: dict, by_target_rejammed: dict | None, observable) -> tuple[dict | None, int]:
    """Per-packing rows with the re-jammed rungs added: ({Delta phi: rows + the re-jammed packings'
    rows}, packings the observable refused), or (None, 0) without re-jammed packings (the
    ensemble was made without re-jamming).

    Args: rows, :func:`per_packing_rows` of the usable packings; by_target_rejammed,
    ``io.ensemble.rejammed_by_target`` (None: none); observable, as :func:`per_packing_rows`.
    """
    if by_target_rejammed is None:
        return None, 0
    extra, skipped = per_packing_rows(by_target_rejammed, observable)
    return {t: list(rows[t]) + list(extra.get(t, [])) for t in rows}, skipped


def fit_mask(targets: np.ndarray, n: int, min_dphi_n2: float, max_dphi: float) -> np.ndarray:
    """Delta phi in the bulk-scaling window: Delta phi N^2 >= min_dphi_n2 and Delta phi <= max_dphi
    (Goodrich, Liu, Nagel PRL 109, 095704 (2012)).

    Args:
        targets: (T,) Delta phi (1).
        n: number of particles N.
        min_dphi_n2: lower bound of Delta phi N^2 (1).
        max_dphi: upper bound of Delta phi (1).
    Returns: (T,) bool mask (both ends with a relative slack of 1e-9).
    """
    return (targets >= min_dphi_n2 / n ** 2 * (1 - 1e-9)) & (targets <= max_dphi * (1 + 1e-9))


def slope(x: np.ndarray, y: np.ndarray) -> float:
    """Log-log least-squares slope; NaN unless every y > 0 (and x > 0).

    Args:
        x, y: (n,) samples (any units); fewer than two points give NaN.
    Returns: d log y / d log x (1).
    """
    if np.any(y <= 0) or np.any(x <= 0) or len(x) < 2:
        return float("nan")
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def per_packing_rows(by_target: dict, observable) -> tuple[dict, int]:
    """An observable evaluated on every packing, keyed like the input.

    Args:
        by_target: Delta phi -> [(seed, Packing), ...].
        observable: Packing -> {key: value} or None (a backbone with extra zero modes).
    Returns: ({Delta phi: [(seed, observable(packing)), ...]} without the None results, number
        of packings for which ``observable`` returned None).
    """
    rows, skipped = {}, 0
    for t, lst in by_target.items():
        rows[t] = []
        for s, p in lst:
            r = observable(p)
            if r is None:
                skipped += 1
            else:
                rows[t].append((s, r))
    return rows, skipped


def isostatic_deficit(ensembles: dict) -> tuple[int, int, dict]:
    """Jammed, converged frictionless-sphere packings below the isostatic count d(N'-1)+1, over
    every ensemble given (Goodrich, Liu, Nagel PRL 109, 095704 (2012)): an exact count that a
    stable minimum cannot violate.  Ellipse (``theta``) and frictional (``n_mobilized``) ensembles
    have counting rules of their own and are skipped.

    Args: ensembles, label -> ensemble dataset (``io.ensemble`` schema).
    Returns: (hypostatic packings, packings counted, {label: hypostatic} for the ensembles counted).
    """
    bad, total, per = 0, 0, {}
    for label, ds in ensembles.items():
        if "isostatic_excess" not in ds or "theta" in ds or "n_mobilized" in ds or "jammed" not in ds:
            continue
        ok = usable(ds)
        k = int(np.sum(ok & (np.rint(ds.isostatic_excess.values) < 0)))
        bad, total, per[str(label)] = bad + k, total + int(ok.sum()), k
    return bad, total, per
