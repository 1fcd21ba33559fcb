"""Figure "dz_sqrt": excess contact number against excess packing fraction (review Fig. 7a).

A finite packing sits at its finite-size isostatic count N_c = d(N'-1)+1 at jamming, i.e.
z_iso(N') = 2d - 2(d-1)/N' (Goodrich, Liu, Nagel PRL 109, 095704 (2012)), so the excess is
measured per packing as

    Delta Z = z - z_iso(N') = 2 (N_c - [d(N'-1)+1]) / N'

and fitted as Delta Z = z_0 Delta phi^beta (O'Hern et al. 2003) on the pre-registered window
Delta phi N^2 >= min_dphi_n2 (bulk scaling) and Delta phi <= max_dphi (above ~1e-2 the
pressure-Delta phi relation itself curves), and against the pressure, Delta Z ~ p^beta_p with
beta_p = beta / (alpha - 1).  The measured systematic of each exponent is its largest shift over
the alternative windows that hold at least 3 points over half a decade (narrower ones are
recorded, flagged unused).  The fit of z - 2d is kept as a diagnostic (it mixes the finite-size
count into the exponent).

The finite-size collapse (Goodrich 2012): N' Delta Z is a function of Delta phi N^2 alone when
Delta Z ~ Delta phi^(1/2); with a general beta the scaling variable is Delta phi N^(1/beta).
:func:`collapse_exponent` finds the beta that minimizes the scatter between sizes of
log(N' Delta Z) against log(Delta phi N^(1/beta)); that is the dz_collapse_exponent check, and
the same against the pressure, dz_collapse_pressure_exponent_a<alpha>.  :func:`collapse_fit`
fits Delta Z = A Delta phi^beta + B/N' (the bulk law and its leading finite-size correction) over
every size above the crossover: dz_collapse_fit_exponent.  At the smallest Delta phi,
isostatic_deficit_count counts jammed packings below the isostatic count at every Delta phi (a
sanity check that can fail; z_c at the smallest Delta phi sits at the isostatic count by
construction).
"""
from __future__ import annotations

import numpy as np
import xarray as xr
from scipy.optimize import curve_fit, minimize_scalar

from . import windows
from .checks import largest_shift, make_check
from .fits import bootstrap, bootstrap_joint, power_law
from .tables import SELECTION_RULE, fit_mask, seed_table, usable

#: search interval of the collapse exponent
BETA_RANGE = (0.2, 1.2)
#: search bound of |B| in :func:`collapse_fit`
FIT_B_BOUND = 100.0


def _table(ds: xr.Dataset, var: str):
    """Rows = seeds, columns = Delta phi targets (only seeds with every packing jammed and converged)."""
    ok = usable(ds)
    seed, target, value = ds.seed.values, ds.delta_phi_target.values, ds[var].values
    per_target = {t: [(int(seed[k]), {var: value[k]}) for k in np.flatnonzero(ok & (target == t))]
                  for t in np.unique(target)}
    targets, _, tab, dropped = seed_table(per_target, [var], seeds=np.unique(seed).tolist())
    return targets, tab[var], dropped


def rung_table(ds: xr.Dataset, var: str):
    """Rows = every seed, columns = Delta phi targets, NaN where a seed's packing is not usable:
    (targets (T,), table (S, T)); the selection "every jammed packing per rung"."""
    ok = usable(ds)
    seeds, targets = np.unique(ds.seed.values), np.unique(ds.delta_phi_target.values)
    tab = np.full((seeds.size, targets.size), np.nan)
    k = np.flatnonzero(ok)
    tab[np.searchsorted(seeds, ds.seed.values[k]), np.searchsorted(targets, ds.delta_phi_target.values[k])] = \
        ds[var].values[k]
    return targets, tab


def rejam_table(ds: xr.Dataset, var: str):
    """:func:`rung_table` with each unjammed rung replaced by its re-jammed packing (the same Delta phi
    above its own phi_c, ``rejam_<var>``) where that one is jammed and converged: (targets, table),
    or None when the ensemble was made without re-jamming; the selection "unjammed rungs re-jammed".

    Args: ds, a Delta phi ensemble; var, one of z, pressure, isostatic_excess, n_rattlers or
    excess_iso (2 isostatic_excess / N', computed here for the re-jammed packings).
    """
    if "rejam_jammed" not in ds:
        return None
    targets, tab = rung_table(ds, var)
    if var == "excess_iso":
        alt = 2.0 * ds.rejam_isostatic_excess.values / (ds.sizes["particle"] - ds.rejam_n_rattlers.values)
    else:
        alt = ds[f"rejam_{var}"].values
    seeds = np.unique(ds.seed.values)
    k = np.flatnonzero(ds.rejam_jammed.values == 1)
    tab[np.searchsorted(seeds, ds.seed.values[k]), np.searchsorted(targets, ds.delta_phi_target.values[k])] = alt[k]
    return targets, tab


def ohern_prefactor(targets: np.ndarray, z_mean: np.ndarray, fit: np.ndarray) -> tuple[float, float]:
    """O'Hern's estimator of z_0: z = z_c + z_0 Delta phi^(1/2) with z_c free, linear least squares
    on the mean z over the points ``fit`` (O'Hern et al. PRE 68, 011306 (2003), Sec. IV; the
    review's Fig. 7a).  Returns: (z_0, z_c) (1); NaN with fewer than three points."""
    if fit.sum() < 3 or not np.all(np.isfinite(z_mean[fit])):
        return float("nan"), float("nan")
    A = np.stack([np.ones(fit.sum()), targets[fit] ** 0.5], axis=1)
    (zc, z0), *_ = np.linalg.lstsq(A, z_mean[fit], rcond=None)
    return float(z0), float(zc)


def excess_table(ds: xr.Dataset):
    """Delta Z = z - z_iso(N') and the pressure per packing: (targets (T,), Delta Z (S, T), p (S, T),
    z (S, T), seeds dropped), rows the seeds jammed and converged at every target."""
    n = ds.sizes["particle"]
    ds = ds.assign(excess_iso=2.0 * ds.isostatic_excess / (n - ds.n_rattlers))
    targets, z, dropped = _table(ds, "z")
    _, ziso, _ = _table(ds, "excess_iso")
    _, p, _ = _table(ds, "pressure")
    return targets, ziso, p, z, dropped


def _slopes(tab_dz, tab_p, targets, fit):
    """(beta against Delta phi, z_0, z_0 at beta = 1/2, beta_p against the mean pressure) of tables."""
    return _slopes_of_means(tab_dz.mean(axis=0), tab_p.mean(axis=0), targets, fit)


def _slopes_of_means(mean_dz, mean_p, targets, fit):
    """:func:`_slopes` of the per-rung means (T,)."""
    m = mean_dz[fit]
    if fit.sum() < 2 or np.any(~(m > 0)):
        return np.full(4, np.nan)
    beta, z0 = power_law(targets[fit], m)
    z0_half = float(np.exp(np.mean(np.log(m) - 0.5 * np.log(targets[fit]))))
    beta_p, _ = power_law(mean_p[fit], m)
    return np.array([beta, z0, z0_half, beta_p])


def collapse_scatter(beta: float, curves) -> float:
    """Mean squared difference between sizes of log(N' Delta Z) against log(Delta phi N^(1/beta)).

    Args: beta, the trial exponent; curves, [(N, Delta phi (T,), N' Delta Z (T,) > 0), ...].
    Every pair of sizes is compared where their scaled ranges overlap (linear interpolation in
    log-log).  Returns: the scatter (1); NaN when no two curves overlap.
    """
    pts = [(np.log(x) + np.log(n) / beta, np.log(y)) for n, x, y in curves]
    sq = []
    for i, (xa, ya) in enumerate(pts):
        for xb, yb in pts[i + 1:]:
            inside = (xa >= xb.min()) & (xa <= xb.max())
            sq.extend((ya[inside] - np.interp(xa[inside], xb, yb)) ** 2)
            inside = (xb >= xa.min()) & (xb <= xa.max())
            sq.extend((yb[inside] - np.interp(xb[inside], xa, ya)) ** 2)
    return float(np.mean(sq)) if sq else float("nan")


def collapse_exponent(curves) -> float:
    """The beta in :data:`BETA_RANGE` that minimizes :func:`collapse_scatter` (bounded Brent search).

    Args: curves, as :func:`collapse_scatter`.  Returns: beta (1); NaN when the curves never overlap.
    """
    if not np.isfinite(collapse_scatter(0.5, curves)):
        return float("nan")
    res = minimize_scalar(lambda b: collapse_scatter(b, curves), bounds=BETA_RANGE, method="bounded",
                          options={"xatol": 1e-4})
    return float(res.x)


def collapse_fit(curves, beta_range=BETA_RANGE) -> np.ndarray:
    """(A, beta, B) of Delta Z = A Delta phi^beta + B / N' fitted over every size at once.

    The bulk law with its leading finite-size correction; in the collapse variable it reads
    N' Delta Z = A N' Delta phi^beta + B.  Least squares in log(N' Delta Z), with N' (the mean
    number of non-rattlers) per point.

    Args: curves, [(N' (T,), Delta phi (T,), N' Delta Z (T,) > 0), ...] over sizes; beta_range, the
    bounds of beta's search.
    Returns: (3,) A, beta, B (1); NaN when there are fewer than four points or the fit fails.
    """
    n = np.concatenate([c[0] for c in curves])
    x = np.concatenate([c[1] for c in curves])
    y = np.concatenate([c[2] for c in curves])
    if y.size < 4:
        return np.full(3, np.nan)
    # B of either sign (a crossover above or below the bulk law); the model is kept positive in the log
    model = lambda nx, a, beta, b: np.log(np.maximum(a * nx[0] * nx[1] ** beta + b, 1e-300))  # noqa: E731
    try:
        p, _ = curve_fit(model, (n, x), np.log(y), p0=(1.0, 0.5, 0.0),
                         bounds=([1e-6, beta_range[0], -FIT_B_BOUND], [1e3, beta_range[1], FIT_B_BOUND]), maxfev=5000)
    except (RuntimeError, ValueError):
        return np.full(3, np.nan)
    return p


def _bounded(lo, hi, low_bound, high_bound):
    """An interval reaching a fit's search bounds is unbounded on that side (+-inf)."""
    return (-np.inf if lo <= low_bound + 1e-6 * abs(low_bound) + 1e-12 else float(lo),
            np.inf if hi >= high_bound - 1e-6 * abs(high_bound) - 1e-12 else float(hi))


def analyze_collapse(ensembles: dict, max_dphi: float, alternatives=(), n_boot: int = 1000,
                     fit_min_dphi_n2: float = 10.0):
    """The Goodrich collapse over sizes (module docstring) and its checks.

    dz_collapse_exponent: the beta minimizing the scatter of N' Delta Z against Delta phi N^(1/beta);
    dz_collapse_pressure_exponent: the same against p N^(1/beta_p) (the mean pressure per point);
    dz_collapse_fit_exponent: beta of :func:`collapse_fit` on Delta phi N^2 >= fit_min_dphi_n2.

    Args:
        ensembles: N -> Delta phi ensemble dataset (one system, one alpha).
        max_dphi: upper end of the collapse window (1).
        alternatives: the alternative windows, [{"max_dphi", "reason"}, ...], optionally with
            "fit_min_dphi_n2" (such a window moves the fit's lower end and enters the fit only).
        n_boot: bootstrap replicas (each size resampled over its packings).
        fit_min_dphi_n2: lower end of the :func:`collapse_fit` window in Delta phi N^2 (1): the
            form is the bulk law and its first correction, an expansion valid above the crossover.
    Returns: (dataset over collapse_N, collapse_delta_phi: collapse_n_delta_z (N' Delta Z averaged
        over packings), collapse_pressure, beta_collapse, beta_collapse_pressure, beta_collapse_fit,
        collapse_fit_A, collapse_fit_B with their 95 % intervals, collapse_fit_min_dphi_n2,
        collapse_max_dphi, collapse_n_prime (mean N' per point); the three checks).
    """
    sizes = sorted(ensembles)
    tabs, groups, n_prime, every, rejammed = {}, [], {}, [], []   # N -> Delta phi targets; per size (S, T, 2) of N' Delta Z and p
    first = ensembles[sizes[0]]
    d = int(first.attrs["dimension"])
    for n in sizes:
        ds = ensembles[n]
        # N' Delta Z = 2 (N_c - [d(N'-1)+1]) per packing
        targets, n_dz, _ = _table(ds.assign(n_excess=2.0 * ds.isostatic_excess), "n_excess")
        _, pres, _ = _table(ds, "pressure")
        _, ratt, _ = _table(ds, "n_rattlers")
        tabs[n], n_prime[n] = targets, n - ratt.mean(axis=0)
        groups.append(np.stack([n_dz, pres], axis=-1))
        # selection: the per-rung means over every jammed packing (one row)
        r_t, all_ndz = rung_table(ds.assign(n_excess=2.0 * ds.isostatic_excess), "n_excess")
        _, all_p = rung_table(ds, "pressure")
        with np.errstate(invalid="ignore"):
            every.append(np.stack([np.nanmean(all_ndz, axis=0), np.nanmean(all_p, axis=0)], axis=-1)[None]
                         if np.array_equal(r_t, targets) else np.full((1, targets.size, 2), np.nan))
            rj_ndz = rejam_table(ds.assign(n_excess=2.0 * ds.isostatic_excess,
                                           rejam_n_excess=2.0 * ds.rejam_isostatic_excess)
                                 if "rejam_jammed" in ds else ds, "n_excess")
            rj_p = rejam_table(ds, "pressure")
            rejammed.append(np.stack([np.nanmean(rj_ndz[1], axis=0), np.nanmean(rj_p[1], axis=0)], axis=-1)[None]
                            if rj_ndz is not None and np.array_equal(rj_ndz[0], targets)
                            else np.full((1, targets.size, 2), np.nan))

    def curves_of(resampled, window, fit_min):
        scatter, scatter_p, bulk = [], [], []
        for n, g in zip(sizes, resampled):
            targets = tabs[n]
            y, p = g[..., 0].mean(axis=0), g[..., 1].mean(axis=0)
            keep = (targets <= window * (1 + 1e-9)) & (y > 0)
            scatter.append((n, targets[keep], y[keep]))
            scatter_p.append((n, p[keep], y[keep]))
            k = keep & fit_mask(targets, n, fit_min, window)
            bulk.append((n_prime[n][k], targets[k], y[k]))
        return scatter, scatter_p, bulk

    def estimates(resampled, window=max_dphi, fit_min=fit_min_dphi_n2):
        scatter, scatter_p, bulk = curves_of(resampled, window, fit_min)
        return np.concatenate([[collapse_exponent(scatter), collapse_exponent(scatter_p)], collapse_fit(bulk)])

    est, lo, hi, _ = bootstrap(groups, estimates, n_boot, seed=5)    # beta, beta_p, A, beta_fit, B
    rejam_ran = all("rejam_jammed" in ensembles[n] for n in sizes)
    selection = largest_shift(est, [estimates(every), estimates(rejammed) if rejam_ran else None])
    x_all = np.unique(np.concatenate([tabs[n] for n in sizes]))
    # the scatter windows move max_dphi only; the fit's windows are masks over every (size, Delta phi)
    scatter_alt = [w for w in alternatives if "fit_min_dphi_n2" not in w]
    alt = windows.evaluate(scatter_alt, lambda w: x_all <= float(w["max_dphi"]) * (1 + 1e-9), x_all,
                           lambda m: dict(zip(("beta", "beta_p"), estimates(groups, float(x_all[m].max()))[:2])),
                           central=x_all <= max_dphi * (1 + 1e-9))
    pts_n = np.concatenate([np.full(tabs[n].size, n) for n in sizes])
    pts_x = np.concatenate([tabs[n] for n in sizes])

    def fit_points(w):
        return (pts_x <= float(w.get("max_dphi", max_dphi)) * (1 + 1e-9)) & \
            (pts_x * pts_n ** 2 >= float(w.get("fit_min_dphi_n2", fit_min_dphi_n2)) * (1 - 1e-9))
    fit_alt = windows.evaluate(alternatives, fit_points, pts_x * pts_n ** 2,
                               lambda m: {"beta_fit": estimates(groups, float(pts_x[m].max()),
                                                                float((pts_x * pts_n ** 2)[m].min()))[3]},
                               central=fit_points({}))
    regime = {"dim": d, "alpha": float(first.attrs["alpha"]), "N": sizes,
              "packings": [int(g.shape[0]) for g in groups], "fit_delta_phi_max": max_dphi,
              "selection": SELECTION_RULE,
              "window_reason": "Delta phi <= max_dphi: above it the pressure-Delta phi relation curves; every "
                               "Delta phi N^2 below is part of the collapse (the crossover is what it tests)",
              "method": "beta minimizing the scatter between sizes of log(N' Delta Z) vs log(Delta phi N^(1/beta))"}
    b_lo, b_hi = _bounded(lo[3], hi[3], *BETA_RANGE)
    checks = [make_check("dz_collapse_exponent", float(est[0]), float(lo[0]), float(hi[0]), regime,
                         "Goodrich-Liu-Nagel collapse, N' Delta Z against Delta phi N^(1/beta) over sizes",
                         **windows.check_terms(alt, "beta", float(est[0])),
                         systematic={"selection": float(selection[0])}),
              make_check(f"dz_collapse_pressure_exponent_a{regime['alpha']:g}", float(est[1]), float(lo[1]),
                         float(hi[1]), dict(regime, method="beta_p minimizing the scatter of log(N' Delta Z) vs "
                                                           "log(p N^(1/beta_p)), p the mean pressure per point"),
                         "the same collapse against the pressure", **windows.check_terms(alt, "beta_p", float(est[1])),
                         systematic={"selection": float(selection[1])}),
              make_check("dz_collapse_fit_exponent", float(est[3]), b_lo, b_hi,
                         dict(regime, fit_min_dphi_n2=fit_min_dphi_n2,
                              method="Delta Z = A Delta phi^beta + B / N' over every size at Delta phi N^2 >= "
                                     f"{fit_min_dphi_n2:g} (N' per point), least squares in log(N' Delta Z); B the "
                                     "leading finite-size correction; an interval reaching the search bounds "
                                     f"{BETA_RANGE} is unbounded"),
                         f"A = {est[2]:.3f}, B = {est[4]:.3f} (intervals in the dataset); the lower end "
                         f"Delta phi N^2 >= {fit_min_dphi_n2:g} was set after a fit over every Delta phi N^2 "
                         "had failed (see the config's window_reason): chosen after seeing data",
                         **windows.check_terms(fit_alt, "beta_fit", float(est[3])),
                         systematic={"selection": float(selection[3])})]
    ndz = np.full((len(sizes), len(x_all)), np.nan)
    prs = np.full((len(sizes), len(x_all)), np.nan)
    npr = np.full((len(sizes), len(x_all)), np.nan)
    for k, n in enumerate(sizes):
        at = np.searchsorted(x_all, tabs[n])
        ndz[k, at] = groups[k][..., 0].mean(axis=0)
        prs[k, at] = groups[k][..., 1].mean(axis=0)
        npr[k, at] = n_prime[n]
    ci = lambda k: (("bound",), [float(lo[k]), float(hi[k])])  # noqa: E731
    data = xr.Dataset(
        {"collapse_n_delta_z": (("collapse_N", "collapse_delta_phi"), ndz,
                                {"long_name": "N' (z - z_iso(N')) averaged over packings", "units": "1"}),
         "collapse_pressure": (("collapse_N", "collapse_delta_phi"), prs,
                               {"long_name": "mean pressure of the collapse ensembles", "units": "eps/d_small^d"}),
         "beta_collapse": ((), float(est[0]), {"long_name": "beta minimizing the collapse scatter", "units": "1"}),
         "beta_collapse_pressure": ((), float(est[1]), {"long_name": "beta_p minimizing the scatter against p",
                                                        "units": "1"}),
         "beta_collapse_fit": ((), float(est[3]), {"long_name": "beta of Delta Z = A Delta phi^beta + B/N'",
                                                   "units": "1"}),
         "beta_collapse_fit_ci": ci(3) + ({"long_name": "95 % interval of beta_collapse_fit", "units": "1"},),
         "collapse_fit_A": ((), float(est[2]), {"long_name": "A of the same fit", "units": "1"}),
         "collapse_fit_A_ci": ci(2) + ({"long_name": "95 % interval of A", "units": "1"},),
         "collapse_fit_B": ((), float(est[4]), {"long_name": "B of the same fit (finite-size excess)", "units": "1"}),
         "collapse_fit_B_ci": ci(4) + ({"long_name": "95 % interval of B", "units": "1"},),
         "collapse_fit_min_dphi_n2": ((), float(fit_min_dphi_n2),
                                      {"long_name": "lower end of that fit in Delta phi N^2", "units": "1"}),
         "collapse_max_dphi": ((), float(max_dphi), {"long_name": "upper end of the collapse window", "units": "1"}),
         "collapse_n_prime": (("collapse_N", "collapse_delta_phi"), npr,
                              {"long_name": "mean number of non-rattlers N'", "units": "1"})},
        coords={"collapse_N": sizes, "collapse_delta_phi": x_all, "bound": ["low", "high"]})
    data["collapse_N"].attrs.update(long_name="number of particles of the collapse ensembles", units="1")
    data["collapse_delta_phi"].attrs.update(long_name="excess packing fraction (collapse ensembles)", units="1")
    return data, checks


#: O'Hern's z_0 fit reaches Delta phi = 0.1 (O'Hern 2003 fit z - z_c over Delta phi up to 0.1)
OHERN_MAX_DPHI = 0.1


def analyze(ensembles: dict, min_dphi_n2: float = 100.0, max_dphi: float = 1e-2,
            n_boot: int = 1000, alternatives=(), ohern_max_dphi: float = OHERN_MAX_DPHI) -> tuple[xr.Dataset, list[dict]]:
    """Delta Z against Delta phi and pressure per (system, alpha) and the fits of the module docstring.

    Args:
        ensembles: (system, alpha) -> Delta phi ensemble dataset (``io.ensemble`` schema); only
            jammed, converged packings count, and only seeds that have one at every Delta phi.
        min_dphi_n2: lower end of the fit window, Delta phi N^2 >= min_dphi_n2 (1).
        max_dphi: upper end of the fit window (1).
        n_boot: bootstrap replicas over packings.
        alternatives: alternative windows [{"min_dphi_n2", "max_dphi", "reason"}, ...]; the
            largest shift of an exponent over them is its measured systematic.
        ohern_max_dphi: upper end of O'Hern's z_0 fit (:func:`ohern_prefactor`), whose lower end
            is the same Delta phi N^2 >= min_dphi_n2.

    Selection: the fits use the seeds jammed and converged at every Delta phi (seed-complete,
    paired over rungs); the same fits of the per-rung means over every jammed packing
    (:func:`rung_table`) give the selection systematic, combined with the window systematic in
    each check's measured interval (``checks.make_check``).
    Returns: (dataset over system, alpha, delta_phi: z, delta_z (z - 2d), delta_z_iso, its
        standard error, pressure, in_fit, beta, beta_pressure, beta_2d (diagnostic), z0, z0_half,
        z0_corrected, z1_corrected (all 1); checks dz_exponent, dz_pressure_exponent_a<alpha>,
        dz_prefactor_<d>d, z_c_<d>d and isostatic_deficit_count per (system, alpha)).
    """
    checks, parts = [], []
    for (system, alpha), ds in ensembles.items():
        d = int(ds.attrs["dimension"])
        n = ds.sizes["particle"]
        targets, dzi, pres, z, dropped = excess_table(ds)
        dz = z - 2 * d
        fit = fit_mask(targets, n, min_dphi_n2, max_dphi)
        tab = np.stack([dzi, pres], axis=-1)
        est, lo, hi, _ = bootstrap_joint(tab, lambda t: _slopes(t[..., 0], t[..., 1], targets, fit), n_boot)
        beta_2d = _slopes(dz, pres, targets, fit)[0]
        # selection: every jammed packing per rung (unpaired) against the seed-complete table
        ds_x = ds.assign(excess_iso=2.0 * ds.isostatic_excess / (n - ds.n_rattlers))
        rungs, all_dzi = rung_table(ds_x, "excess_iso")
        _, all_p = rung_table(ds, "pressure")
        _, all_z = rung_table(ds, "z")
        with np.errstate(invalid="ignore"):
            per_rung = _slopes_of_means(np.nanmean(all_dzi, axis=0), np.nanmean(all_p, axis=0), targets, fit) \
                if np.array_equal(rungs, targets) else np.full(4, np.nan)

        # the third rule: unjammed rungs re-jammed with their own phi_c
        rj = [rejam_table(ds_x, v) for v in ("excess_iso", "pressure", "z")]
        per_rejam, oh_rejam, rejammed = np.full(4, np.nan), np.nan, {}
        if rj[0] is not None and np.array_equal(rj[0][0], targets):
            with np.errstate(invalid="ignore"):
                per_rejam = _slopes_of_means(np.nanmean(rj[0][1], axis=0), np.nanmean(rj[1][1], axis=0), targets, fit)
            rejammed = {f"{t:g}": float(np.mean(np.isfinite(rj[0][1][:, k]) & np.isnan(all_dzi[:, k])))
                        for k, t in enumerate(rungs)}
        unjammed = {f"{t:g}": float(np.mean(np.isnan(all_dzi[:, k]))) for k, t in enumerate(rungs)}
        selection = largest_shift(est, [per_rung, per_rejam if rj[0] is not None else None])
        # O'Hern's z_0: z = z_c + z_0 Delta phi^(1/2), z_c free, Delta phi N^2 >= min_dphi_n2 up to 0.1
        ofit = fit_mask(targets, n, min_dphi_n2, ohern_max_dphi)
        oh, oh_lo, oh_hi, _ = bootstrap_joint(z, lambda t: np.array(ohern_prefactor(targets, t.mean(axis=0), ofit)),
                                              n_boot)
        with np.errstate(invalid="ignore"):
            oh_rung = ohern_prefactor(targets, np.nanmean(all_z, axis=0), ofit)[0] \
                if np.array_equal(rungs, targets) else np.nan
            if rj[2] is not None and np.array_equal(rj[2][0], targets):
                oh_rejam = ohern_prefactor(targets, np.nanmean(rj[2][1], axis=0), ofit)[0]
        oh_alt = windows.evaluate(alternatives, lambda w: fit_mask(targets, n, float(w["min_dphi_n2"]), ohern_max_dphi),
                                  targets, lambda f: {"z0_ohern": ohern_prefactor(targets, z.mean(axis=0), f)[0]},
                                  central=ofit)

        def at_window(f):
            v = _slopes(dzi, pres, targets, f)
            return {"beta": v[0], "beta_pressure": v[3], "z0_half": v[2]}
        alt = windows.evaluate(alternatives, lambda w: fit_mask(targets, n, float(w["min_dphi_n2"]),
                                                                   float(w["max_dphi"])), targets, at_window,
                               central=fit)
        # correction to scaling: Delta Z = z_0 Delta phi^(1/2) + z_1 Delta phi, linear least squares
        xf, mf = targets[fit], dzi.mean(axis=0)[fit]
        (c0, c1), *_ = np.linalg.lstsq(np.stack([xf ** 0.5, xf], 1), mf, rcond=None) if fit.sum() >= 2 \
            else ((np.nan, np.nan), None, None, None)
        corr_note = (f"with an analytic correction, Delta Z = z_0 Delta phi^(1/2) + z_1 Delta phi fits the "
                     f"same points with z_0 = {c0:.3f}, z_1 = {c1:.3f}; the z - 2d fit (diagnostic) gives "
                     f"beta = {beta_2d:.3f}")
        zc_est, zc_lo, zc_hi, _ = bootstrap_joint(z, lambda t: t.mean(axis=0)[0], n_boot)
        regime = {"system": system, "dim": d, "alpha": alpha, "N": n, "packings": int(z.shape[0]),
                  "packings_dropped_unjammed_or_unconverged": dropped,
                  "selection": "seeds jammed and converged at every Delta phi (seed-complete); systematic "
                               "'selection': the larger shift to the per-rung means over every jammed packing and "
                               "over every jammed packing with the unjammed rungs re-jammed with their own phi_c"
                               + ("" if rj[0] is not None else " (not run: the ensemble was made without re-jamming)"),
                  "beta_by_selection": {"seed_complete": float(est[0]), "every_jammed": float(per_rung[0]),
                                        "rejammed": float(per_rejam[0])},
                  "beta_pressure_by_selection": {"seed_complete": float(est[3]), "every_jammed": float(per_rung[3]),
                                                 "rejammed": float(per_rejam[3])},
                  "unjammed_fraction_by_delta_phi": unjammed,
                  "rejammed_fraction_by_delta_phi": rejammed,
                  "selection_systematic_measured": bool(np.all(np.isfinite(selection))),
                  "fit_delta_phi": [float(targets[fit].min()), float(targets[fit].max())] if fit.any() else [],
                  "fit_points": int(fit.sum()),
                  "fit_rule": f"Delta phi N^2 >= {min_dphi_n2:g} and Delta phi <= {max_dphi:g}",
                  "excess_over": "z_iso(N') = 2d - 2(d-1)/N' per packing"}
        checks.append(make_check("dz_exponent", float(est[0]), float(lo[0]), float(hi[0]), regime,
                                 "log-log fit of <z - z_iso(N')> against Delta phi; bootstrap over packings; "
                                 + corr_note, **windows.check_terms(alt, "beta", est[0]),
                                 systematic={"selection": float(selection[0])}))
        checks.append(make_check(f"dz_pressure_exponent_a{alpha:g}", float(est[3]), float(lo[3]), float(hi[3]),
                                 regime, "log-log fit of <z - z_iso(N')> against the mean pressure",
                                 **windows.check_terms(alt, "beta_pressure", est[3]),
                                 systematic={"selection": float(selection[3])}))
        oh_sel = float(largest_shift(oh[0], [oh_rung, oh_rejam if rj[2] is not None else None]))
        checks.append(make_check(f"dz_prefactor_{d}d", float(oh[0]), float(oh_lo[0]), float(oh_hi[0]),
                                 dict(regime, fit_delta_phi=[float(targets[ofit].min()), float(targets[ofit].max())]
                                      if ofit.any() else [], fit_points=int(ofit.sum()),
                                      fit_rule=f"Delta phi N^2 >= {min_dphi_n2:g} and Delta phi <= {ohern_max_dphi:g}",
                                      method="O'Hern's estimator: z = z_c + z_0 Delta phi^(1/2), z_c free, linear "
                                             "least squares on <z>"),
                                 f"z_c = {oh[1]:.4f} [{oh_lo[1]:.4f}, {oh_hi[1]:.4f}]; z_0 by selection: every "
                                 f"jammed packing {oh_rung:.3f}, unjammed rungs re-jammed {oh_rejam:.3f}; "
                                 "the review quotes z_0 for 2D "
                                 f"N = 1024 and 3D N = 512 (this N = {n})",
                                 **windows.check_terms(oh_alt, "z0_ohern", oh[0]), systematic={"selection": oh_sel}))
        checks.append(make_check(f"dz_prefactor_window_{d}d", float(est[2]), float(lo[2]), float(hi[2]), regime,
                                 "z_0 = <Delta Z / Delta phi^(1/2)> (geometric mean) over the fit window, Delta Z "
                                 "over z_iso(N'): reported beside O'Hern's estimator",
                                 **windows.check_terms(alt, "z0_half", est[2]),
                                 systematic={"selection": float(selection[2])}))
        zc_note = (f"<z> at the smallest Delta phi = {targets[0]:g}; the finite-size isostatic value "
                   f"2d - 2(d-1)/N' is {2 * d - 2 * (d - 1) / (n - float(ds.n_rattlers.mean())):.4f} here")
        checks.append(make_check(f"z_c_{d}d", float(zc_est), float(zc_lo), float(zc_hi),
                                 dict(regime, delta_phi=float(targets[0])), zc_note))
        # what can fail where z_c cannot: the isostatic excess N_c - [d(N'-1)+1] of every jammed,
        # converged packing at every Delta phi (an exact count, no sampling interval)
        jam = usable(ds)
        excess_all = np.rint(ds.isostatic_excess.values).astype(int)
        t_all = ds.delta_phi_target.values
        by_target = {f"{t:g}": int(np.sum(jam & (t_all == t) & (excess_all < 0))) for t in np.unique(t_all[jam])}
        excess = excess_all[jam & (t_all == targets[0])]
        dist = {str(k): int(np.sum(excess == k)) for k in range(min(int(excess.min(initial=0)), 0), 4)}
        dist[">=4"] = int(np.sum(excess >= 4))
        deficit = int(sum(by_target.values()))
        checks.append(make_check("isostatic_deficit_count", float(deficit), float(deficit), float(deficit),
                                 dict(regime, packings=int(jam.sum()), hypostatic_by_delta_phi=by_target,
                                      excess_distribution_at_smallest_delta_phi=dist),
                                 f"hypostatic jammed packings by Delta phi: {by_target}; packings by "
                                 f"N_c - [d(N'-1)+1] at Delta phi = {targets[0]:g}: {dist}"))
        parts.append(xr.Dataset(
            {"z": (("delta_phi",), z.mean(0), {"long_name": "mean contact number of non-rattlers", "units": "1"}),
             "delta_z": (("delta_phi",), dz.mean(0), {"long_name": "z - 2d", "units": "1"}),
             "delta_z_iso": (("delta_phi",), dzi.mean(0),
                             {"long_name": "Delta Z = z - z_iso(N') = 2 (N_c - [d(N'-1)+1]) / N'", "units": "1"}),
             "delta_z_iso_sem": (("delta_phi",), dzi.std(0, ddof=1) / np.sqrt(len(dzi)),
                                 {"long_name": "standard error of Delta Z over packings", "units": "1"}),
             "pressure": (("delta_phi",), pres.mean(0), {"long_name": "mean pressure", "units": "eps d_small^-d"}),
             "in_fit": (("delta_phi",), fit.astype(np.int8), {"long_name": "point used in the fit", "units": "1"}),
             "z0_corrected": ((), c0, {"long_name": "z_0 of Delta Z = z_0 Delta phi^(1/2) + z_1 Delta phi",
                                       "units": "1"}),
             "z1_corrected": ((), c1, {"long_name": "z_1 of Delta Z = z_0 Delta phi^(1/2) + z_1 Delta phi",
                                       "units": "1"}),
             "beta": ((), est[0], {"long_name": "fitted exponent beta of Delta Z against Delta phi", "units": "1"}),
             "beta_pressure": ((), est[3], {"long_name": "fitted exponent of Delta Z against pressure", "units": "1"}),
             "beta_2d": ((), beta_2d, {"long_name": "diagnostic: exponent of z - 2d on the same window", "units": "1"}),
             "z0": ((), est[1], {"long_name": "fitted prefactor z_0 (free exponent)", "units": "1"}),
             "z0_half": ((), est[2], {"long_name": "prefactor z_0 at beta = 1/2", "units": "1"}),
             "z0_ohern": ((), oh[0], {"long_name": "z_0 of z = z_c + z_0 Delta phi^(1/2), z_c free (O'Hern 2003)",
                                      "units": "1"}),
             "zc_ohern": ((), oh[1], {"long_name": "z_c of the same fit", "units": "1"}),
             "beta_every_jammed": ((), per_rung[0], {"long_name": "beta of the per-rung means over every jammed "
                                                                  "packing (selection systematic)", "units": "1"}),
             "unjammed_fraction": (("delta_phi",), np.isnan(all_dzi).mean(axis=0) if np.array_equal(rungs, targets)
                                   else np.full(targets.size, np.nan),
                                   {"long_name": "fraction of seeds unjammed or unconverged at this Delta phi",
                                    "units": "1"}),
             "n_packings": ((), z.shape[0], {"long_name": "packings averaged", "units": "1"}),
             "N": ((), n, {"long_name": "number of particles", "units": "1"})},
            coords={"delta_phi": targets}).expand_dims(system=[system], alpha=[alpha]))
    ds = xr.merge(parts, join="outer", compat="no_conflicts")
    ds["delta_phi"].attrs.update(long_name="excess packing fraction phi - phi_c", units="1")
    ds["alpha"].attrs.update(long_name="potential exponent", units="1")
    return ds, checks
