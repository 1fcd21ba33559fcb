"""Figure "phic_width": the distribution of phi_c and its finite-size scaling (review Sec. 3.2).

O'Hern et al. (2003): the width of P(phi_c) vanishes as W ~ N^-Omega and its peak moves as
phi* - phi_0(N) = A N^(-1/(nu d)) (A > 0: small systems jam below phi*).  W is the standard
deviation over the packings whose search ended in the band; 2D bidisperse discs do not
crystallize at N >= 32, and in 3D packings with a global bond order Q6 above ``q6_max`` (a
crystallite; random packings give Q6 ~ 1/sqrt(bonds)) are screened out and counted.  The peak
phi_0(N) is the maximum of a Gaussian kernel density estimate (Scott's bandwidth), with the mean
and median beside it.  Sizes below the pre-registered ``n_min`` stay in the dataset, out of the
fits.  phi* comes from two models, reported side by side:

* O'Hern's: phi_0 = phi* - A N^(-1/(nu d)) with nu = 0.71 fixed (the phi_star check);
* Vagberg et al. (PRE 83, 030303 (2011)): nu = 1 with a correction to scaling,
  phi_0 = phi* - A N^(-1/d) (1 + B N^(-1/d)).

The free three-parameter nu is reported (kind "report"), not judged.
"""
from __future__ import annotations

import numpy as np
import xarray as xr
from scipy.optimize import curve_fit
from scipy.stats import gaussian_kde

from . import windows
from .checks import make_check
from .fits import bootstrap, power_law
from .published import published

NU = published("finite_size_nu").value
NU_BOUNDS = (0.2, 5.0)   # search interval of the free fit; an interval reaching it leaves nu unconstrained
KDE_GRID = 256           # evaluation points of the density estimate between the sample's extremes


def width(x) -> float:
    """Standard deviation (ddof = 1) of one size's phi_c: the width W of P(phi_c)."""
    return float(np.std(x, ddof=1))


def kde_peak(x) -> float:
    """phi at the maximum of a Gaussian kernel density estimate of the samples (Scott's bandwidth).

    Args: x, (n,) samples (n >= 3).  Returns: the peak position (units of x).
    """
    x = np.asarray(x, float)
    grid = np.linspace(x.min(), x.max(), KDE_GRID)
    return float(grid[np.argmax(gaussian_kde(x)(grid))])


def _width_slope(groups, sizes):
    return -power_law(sizes, [width(g) for g in groups])[0]


def _phi_star_fixed_nu(groups, sizes, d):
    x = np.asarray(sizes, float) ** (-1.0 / (NU * d))
    slope, icpt = np.polyfit(x, [kde_peak(g) for g in groups], 1)
    return np.array([icpt, -slope])


def _phi_star_corrected(groups, sizes, d):
    """Vagberg's form with nu = 1: phi_0 = phi* - A x - A B x^2, x = N^(-1/d), linear in (phi*, A, AB)."""
    x = np.asarray(sizes, float) ** (-1.0 / d)
    y = np.array([kde_peak(g) for g in groups])
    c2, c1, c0 = np.polyfit(x, y, 2)
    return np.array([c0, -c1])


def _free_fit(groups, sizes, d):
    n = np.asarray(sizes, float)
    y = np.array([kde_peak(g) for g in groups])
    f = lambda n, ps, a, nu: ps - a * n ** (-1.0 / (nu * d))  # noqa: E731
    p, _ = curve_fit(f, n, y, p0=(y[-1] + 0.005, 0.1, NU), bounds=([0.5, 0.0, NU_BOUNDS[0]],
                                                                   [0.95, 5.0, NU_BOUNDS[1]]), maxfev=5000)
    return p


def analyze(ensembles: dict, n_boot: int = 1000, bins: int = 40, n_min: dict | None = None,
            q6: dict | None = None, q6_max: float = 0.2, width_only: bool = False, alternatives=()):
    """Width and peak of P(phi_c) against N and their finite-size fits (module docstring).

    Args:
        ensembles: system name -> {N: phi_c ensemble dataset}; only packings whose phi_c search
            ended in the energy band (in_band == 1) count.
        n_boot: bootstrap replicas over packings (n_boot // 4 for the free three-parameter fit).
        bins: number of histogram bins of P(phi_c), common edges over every N of a system.
        n_min: system -> the smallest N in the fits (pre-registered; default: every size).
        q6: system -> {N: (packings,) global Q6} for the crystallite screen (3D); None: no screen.
        q6_max: packings with Q6 above it are screened out (crystallites).
        width_only: fit the width exponent only (accuracy_cost's repeated subsets).
        alternatives: alternative size windows [{"n_min": {system: N}, "n_max": {system: N},
            "reason"}, ...] (either bound optional; n_min defaults to the central one); the largest
            shift of Omega and phi* over them is their measured systematic (:mod:`.windows`).
    Returns: (dataset over system, N, bin: p_phi_c, phi_bin, width, phi_0 (KDE peak), phi_mean,
        phi_median and 95 % CIs, n_packings, n_crystallites, in_fit, omega, phi_star (nu fixed),
        phi_star_corrected (nu = 1 with a correction), A, nu_free (all 1); checks
        phic_width_omega, phi_star_<d>d, and reported finite_size_A, finite_size_nu).
    """
    checks, parts = [], []
    for system, by_n in ensembles.items():
        sizes_all = sorted(by_n)
        d = int(by_n[sizes_all[0]].attrs["dimension"])
        groups_all, crystals, with_out, out_of_band, failed = [], [], [], 0, 0
        for n in sizes_all:
            ok = by_n[n].in_band.values == 1
            screen = np.zeros_like(ok)
            if q6 is not None and system in q6:
                screen = np.asarray(q6[system][n]) > q6_max
                crystals.append(int((ok & screen).sum()))
            else:
                crystals.append(0)
            groups_all.append(by_n[n].phi_c.values[ok & ~screen])
            with_out.append(by_n[n].phi_c.values[~screen])      # selection sensitivity: out-of-band kept
            out_of_band += int((~ok).sum())
            failed += int(np.atleast_1d(by_n[n].attrs.get("failed_seeds", [])).size)
        lowest = (n_min or {}).get(system, sizes_all[0])
        in_fit = np.array([n >= lowest for n in sizes_all])
        sizes = [n for n, f in zip(sizes_all, in_fit) if f]
        groups = [g for g, f in zip(groups_all, in_fit) if f]
        counts = [len(g) for g in groups_all]
        regime = {"system": system, "dim": d, "alpha": float(by_n[sizes_all[0]].attrs["alpha"]), "N": sizes,
                  "packings": [len(g) for g in groups], "n_min": lowest, "width_estimator": "standard deviation",
                  "peak_estimator": "Gaussian KDE maximum",
                  "crystallites_screened": dict(zip([int(n) for n in sizes_all], crystals)) if q6 else "no screen",
                  "q6_max": q6_max if q6 else None}
        sens_groups = [g for g, f in zip(with_out, in_fit) if f]
        regime["selection"] = {"out_of_band_packings": out_of_band, "failed_search_seeds": failed,
                               "note": "failed searches leave no packing; out-of-band ones keep the phi_c of "
                                       "their last jammed state"}
        om, om_lo, om_hi, _ = bootstrap(groups, lambda gs: _width_slope(gs, sizes), n_boot, seed=1)

        def size_window(w):
            lo_w = (w.get("n_min") or {}).get(system, lowest)
            hi_w = (w.get("n_max") or {}).get(system, np.inf)
            return np.array([lo_w <= n <= hi_w for n in sizes_all])

        def at_sizes(m):
            gs, ns = [g for g, k in zip(groups_all, m) if k], [n for n, k in zip(sizes_all, m) if k]
            out = {"omega": _width_slope(gs, ns)}
            if not width_only:
                out["phi_star"] = _phi_star_fixed_nu(gs, ns, d)[0]
            return out
        alt = windows.evaluate(alternatives, size_window, sizes_all, at_sizes, central=in_fit)
        om_sens = _width_slope(sens_groups, sizes)
        checks.append(make_check("phic_width_omega", float(om), float(om_lo), float(om_hi),
                                 dict(regime, omega_with_out_of_band=om_sens, selection_shift=om_sens - om),
                                 f"fit of log W against log N over N >= {lowest}; with the {out_of_band} "
                                 f"out-of-band packings kept: {om_sens:.4f} ({om_sens - om:+.4f})",
                                 **windows.check_terms(alt, "omega", float(om))))
        if width_only:
            continue
        w_est, w_lo, w_hi, _ = bootstrap(groups_all, lambda gs: np.array([width(g) for g in gs]), n_boot)
        stats = {}
        for name, fn in (("phi_0", kde_peak), ("phi_mean", np.mean), ("phi_median", np.median)):
            stats[name] = bootstrap(groups_all, lambda gs, fn=fn: np.array([fn(g) for g in gs]), n_boot, seed=4)[:3]
        ps, ps_lo, ps_hi, _ = bootstrap(groups, lambda gs: _phi_star_fixed_nu(gs, sizes, d), n_boot, seed=2)
        pc, pc_lo, pc_hi, _ = bootstrap(groups, lambda gs: _phi_star_corrected(gs, sizes, d), n_boot, seed=6)
        key = "phi_star_2d" if d == 2 else "phi_star_3d"
        ps_sens = float(_phi_star_fixed_nu(sens_groups, sizes, d)[0])
        checks.append(make_check(key, float(ps[0]), float(ps_lo[0]), float(ps_hi[0]),
                                 dict(regime, nu_fixed=NU, phi_star_with_out_of_band=ps_sens,
                                      selection_shift=ps_sens - float(ps[0])),
                                 "KDE peaks phi_0(N) linear in N^(-1/(nu d)) with O'Hern's nu fixed; intercept phi*. "
                                 f"Vagberg's nu = 1 with a correction to scaling gives phi* = {pc[0]:.4f} "
                                 f"[{pc_lo[0]:.4f}, {pc_hi[0]:.4f}]", **windows.check_terms(alt, "phi_star", float(ps[0]))))
        checks.append(make_check("finite_size_A", float(ps[1]), float(ps_lo[1]), float(ps_hi[1]),
                                 dict(regime, nu_fixed=NU), "slope A of the same fit"))
        try:
            fr, fr_lo, fr_hi, _ = bootstrap(groups, lambda gs: _free_fit(gs, sizes, d), n_boot // 4, seed=3)
            lo_nu = -np.inf if fr_lo[2] <= NU_BOUNDS[0] * 1.001 else float(fr_lo[2])
            hi_nu = np.inf if fr_hi[2] >= NU_BOUNDS[1] * 0.999 else float(fr_hi[2])
            checks.append(make_check("finite_size_nu", float(fr[2]), lo_nu, hi_nu, regime,
                                     "three-parameter fit (phi*, A, nu), reported as a model comparison: nu is "
                                     "only weakly constrained by sizes spanning about one decade in N (an interval "
                                     f"reaching the search bounds {NU_BOUNDS} is reported as unbounded)"))
        except RuntimeError:
            fr = np.full(3, np.nan)
        edges = np.linspace(min(g.min() for g in groups_all), max(g.max() for g in groups_all), bins + 1)
        hist = np.array([np.histogram(g, edges, density=True)[0] for g in groups_all])
        ci = lambda lo, hi: np.stack([lo, hi], 1)  # noqa: E731
        data = {
            "p_phi_c": (("N", "bin"), hist, {"long_name": "distribution of phi_c (density)", "units": "1"}),
            "phi_bin": (("bin",), 0.5 * (edges[1:] + edges[:-1]), {"long_name": "phi_c bin centre", "units": "1"}),
            "width": (("N",), w_est, {"long_name": "width of P(phi_c), standard deviation", "units": "1"}),
            "width_ci": (("N", "bound"), ci(w_lo, w_hi), {"long_name": "95% CI of width", "units": "1"}),
            "n_packings": (("N",), counts, {"long_name": "packings in the band (crystallites screened)",
                                            "units": "1"}),
            "n_crystallites": (("N",), crystals, {"long_name": f"packings screened out with Q6 > {q6_max:g}",
                                                  "units": "1"}),
            "in_fit": (("N",), in_fit.astype(np.int8), {"long_name": "size used in the fits (N >= n_min)",
                                                        "units": "1"}),
            "omega": ((), om, {"long_name": "fitted Omega in W ~ N^-Omega", "units": "1"}),
            "phi_star": ((), ps[0], {"long_name": "fitted phi* (nu = 0.71 fixed)", "units": "1"}),
            "phi_star_corrected": ((), pc[0], {"long_name": "fitted phi* (nu = 1 with a correction to scaling)",
                                               "units": "1"}),
            "A": ((), ps[1], {"long_name": "fitted A (nu fixed)", "units": "1"}),
            "nu_free": ((), fr[2], {"long_name": "nu of the free three-parameter fit", "units": "1"})}
        for name, what in (("phi_0", "peak (KDE maximum)"), ("phi_mean", "mean"), ("phi_median", "median")):
            est, lo, hi = stats[name]
            data[name] = (("N",), est, {"long_name": f"{what} of P(phi_c)", "units": "1"})
            data[f"{name}_ci"] = (("N", "bound"), ci(lo, hi), {"long_name": f"95% CI of the {what}", "units": "1"})
        parts.append(xr.Dataset(data, coords={"N": sizes_all, "bound": ["low", "high"]}).expand_dims(system=[system]))
    if width_only:
        return None, checks
    ds = xr.concat(parts, dim="system", join="outer").set_coords("phi_bin")   # bin centres: a coordinate
    ds["N"].attrs.update(long_name="number of particles", units="1")
    return ds, checks
