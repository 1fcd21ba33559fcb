"""Figure "phic_width": the distribution of phi_c and its finite-size scaling (review Sec. 3.2).

O'Hern et al. (2003): the width of P(phi_c) vanishes as W ~ N^-Omega and its peak moves as
phi* - phi_0(N) = A N^(-1/(nu d)).  W is estimated as IQR/1.349 and phi_0 as the median, both
robust against the few ordered (crystallized) packings that small monodisperse systems form.
"""
from __future__ import annotations

import numpy as np
import xarray as xr
from scipy.optimize import curve_fit

from .checks import make_check
from .fits import bootstrap, power_law, robust_width
from .published import published

NU = published("finite_size_nu").value
NU_BOUNDS = (0.2, 5.0)   # search interval of the free fit; an interval reaching it leaves nu unconstrained


def _width_slope(groups, sizes):
    w = [robust_width(g) for g in groups]
    return -power_law(sizes, w)[0]


def _phi_star_fixed_nu(groups, sizes, d):
    x = np.asarray(sizes, float) ** (-1.0 / (NU * d))
    y = [np.median(g) for g in groups]
    slope, icpt = np.polyfit(x, y, 1)
    return np.array([icpt, -slope])


def _free_fit(groups, sizes, d):
    n = np.asarray(sizes, float)
    y = np.array([np.median(g) for g in groups])
    f = lambda n, ps, a, nu: ps - a * n ** (-1.0 / (nu * d))  # noqa: E731
    p, _ = curve_fit(f, n, y, p0=(y[-1] + 0.005, 0.1, NU), bounds=([0.5, 0.0, NU_BOUNDS[0]],
                                                                   [0.95, 5.0, NU_BOUNDS[1]]), maxfev=5000)
    return p


def analyze(ensembles: dict, n_boot: int = 1000, bins: int = 40) -> tuple[xr.Dataset, list[dict]]:
    """Width and peak of P(phi_c) against N and their finite-size fits (module docstring).

    Args:
        ensembles: system name -> {N: phi_c ensemble dataset}; only packings whose phi_c search
            ended in the energy band (in_band == 1) count.
        n_boot: bootstrap replicas over packings (n_boot // 4 for the free three-parameter fit).
        bins: number of histogram bins of P(phi_c), common edges over every N of a system.
    Returns: (dataset over system, N, bin: p_phi_c, phi_bin, width, phi_0 and their 95 % CIs,
        n_packings, omega, phi_star, A, nu_free (all 1); checks phic_width_omega, phi_star_<d>d,
        finite_size_A and, where the free fit succeeds, finite_size_nu).
    """
    checks, parts = [], []
    for system, by_n in ensembles.items():
        sizes = sorted(by_n)
        d = int(by_n[sizes[0]].attrs["dimension"])
        groups = [by_n[n].phi_c.values[by_n[n].in_band.values == 1] for n in sizes]
        counts = [len(g) for g in groups]
        w_est, w_lo, w_hi, _ = bootstrap(groups, lambda gs: np.array([robust_width(g) for g in gs]), n_boot)
        p0_est, p0_lo, p0_hi, _ = bootstrap(groups, lambda gs: np.array([np.median(g) for g in gs]), n_boot)
        om, om_lo, om_hi, _ = bootstrap(groups, lambda gs: _width_slope(gs, sizes), n_boot, seed=1)
        ps, ps_lo, ps_hi, _ = bootstrap(groups, lambda gs: _phi_star_fixed_nu(gs, sizes, d), n_boot, seed=2)
        regime = {"system": system, "dim": d, "alpha": float(by_n[sizes[0]].attrs["alpha"]), "N": sizes,
                  "packings": counts, "width_estimator": "IQR/1.349", "peak_estimator": "median"}
        checks.append(make_check("phic_width_omega", float(om), float(om_lo), float(om_hi), regime,
                                 "fit of log W against log N over all sizes"))
        key = "phi_star_2d" if d == 2 else "phi_star_3d"
        checks.append(make_check(key, float(ps[0]), float(ps_lo[0]), float(ps_hi[0]),
                                 dict(regime, nu_fixed=NU),
                                 "phi_0(N) linear in N^(-1/(nu d)) with O'Hern's nu fixed; intercept phi*"))
        checks.append(make_check("finite_size_A", float(ps[1]), float(ps_lo[1]), float(ps_hi[1]),
                                 dict(regime, nu_fixed=NU), "slope A of the same fit"))
        try:
            fr, fr_lo, fr_hi, _ = bootstrap(groups, lambda gs: _free_fit(gs, sizes, d), n_boot // 4, seed=3)
            lo_nu = -np.inf if fr_lo[2] <= NU_BOUNDS[0] * 1.001 else float(fr_lo[2])
            hi_nu = np.inf if fr_hi[2] >= NU_BOUNDS[1] * 0.999 else float(fr_hi[2])
            checks.append(make_check("finite_size_nu", float(fr[2]), lo_nu, hi_nu, regime,
                                     "three-parameter fit (phi*, A, nu); nu is only weakly constrained by "
                                     "a few sizes spanning about one decade in N (an interval reaching the "
                                     f"search bounds {NU_BOUNDS} is reported as unbounded)"))
        except RuntimeError:
            fr = np.full(3, np.nan)
        edges = np.linspace(min(g.min() for g in groups), max(g.max() for g in groups), bins + 1)
        hist = np.array([np.histogram(g, edges, density=True)[0] for g in groups])
        parts.append(xr.Dataset(
            {"p_phi_c": (("N", "bin"), hist, {"long_name": "distribution of phi_c (density)", "units": "1"}),
             "phi_bin": (("bin",), 0.5 * (edges[1:] + edges[:-1]), {"long_name": "phi_c bin centre", "units": "1"}),
             "width": (("N",), w_est, {"long_name": "width of P(phi_c), IQR/1.349", "units": "1"}),
             "width_ci": (("N", "bound"), np.stack([w_lo, w_hi], 1), {"long_name": "95% CI of width", "units": "1"}),
             "phi_0": (("N",), p0_est, {"long_name": "peak (median) of P(phi_c)", "units": "1"}),
             "phi_0_ci": (("N", "bound"), np.stack([p0_lo, p0_hi], 1), {"long_name": "95% CI of phi_0", "units": "1"}),
             "n_packings": (("N",), counts, {"long_name": "packings in the band", "units": "1"}),
             "omega": ((), om, {"long_name": "fitted Omega in W ~ N^-Omega", "units": "1"}),
             "phi_star": ((), ps[0], {"long_name": "fitted phi* (nu fixed)", "units": "1"}),
             "A": ((), ps[1], {"long_name": "fitted A (nu fixed)", "units": "1"}),
             "nu_free": ((), fr[2], {"long_name": "nu of the free three-parameter fit", "units": "1"})},
            coords={"N": sizes, "bound": ["low", "high"]}).expand_dims(system=[system]))
    ds = xr.concat(parts, dim="system", join="outer").set_coords("phi_bin")   # bin centres: a coordinate
    ds["N"].attrs.update(long_name="number of particles", units="1")
    return ds, checks
