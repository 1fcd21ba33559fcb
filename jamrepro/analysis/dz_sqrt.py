"""Figure "dz_sqrt": excess contact number against excess packing fraction (review Fig. 7a).

Delta z = z - z_c with z_c = 2d (rattlers excluded from z, included in phi), averaged over
packings at each Delta phi, fitted as Delta z = z_0 Delta phi^beta (O'Hern et al. 2003).
Bulk scaling needs Delta phi N^2 >> 1 (Goodrich, Liu, Nagel 2012): below that a finite
packing sits at its finite-size isostatic count N_c = d(N'-1)+1, i.e. z_iso(N') =
2d - 2(d-1)/N', so z - 2d turns negative.  The fit is restricted to
Delta phi N^2 >= ``min_dphi_n2`` and the excess over the finite-size count,
Delta z_iso = 2 (N_c - N_iso) / N', is shown beside it.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from .checks import make_check
from .fits import bootstrap_joint, power_law
from .tables import seed_table, usable


def _table(ds: xr.Dataset, var: str):
    """Rows = seeds, columns = Delta phi targets (only seeds with every packing jammed and converged)."""
    ok = usable(ds)
    seed, target, value = ds.seed.values, ds.delta_phi_target.values, ds[var].values
    per_target = {t: [(int(seed[k]), {var: value[k]}) for k in np.flatnonzero(ok & (target == t))]
                  for t in np.unique(target)}
    targets, _, tab, dropped = seed_table(per_target, [var], seeds=np.unique(seed).tolist())
    return targets, tab[var], dropped


def analyze(ensembles: dict, min_dphi_n2: float = 100.0, max_dphi: float = 0.1,
            n_boot: int = 1000) -> tuple[xr.Dataset, list[dict]]:
    """Delta z against Delta phi per (system, alpha) and the fits of the module docstring.

    Args:
        ensembles: (system, alpha) -> Delta phi ensemble dataset (``io.ensemble`` schema); only
            jammed, converged packings count, and only seeds that have one at every Delta phi.
        min_dphi_n2: lower end of the fit window, Delta phi N^2 >= min_dphi_n2 (1).
        max_dphi: upper end of the fit window (1).
        n_boot: bootstrap replicas over packings.
    Returns: (dataset over system, alpha, delta_phi: z, delta_z, delta_z_sem, delta_z_iso, in_fit,
        beta, z0, z0_half, z0_corrected, z1_corrected (all 1); checks dz_exponent,
        dz_prefactor_<d>d and z_c_<d>d per (system, alpha)).
    """
    checks, parts = [], []
    for (system, alpha), ds in ensembles.items():
        d = int(ds.attrs["dimension"])
        n = ds.sizes["particle"]
        ds = ds.assign(excess_iso=2.0 * ds.isostatic_excess / (n - ds.n_rattlers))
        targets, z, dropped = _table(ds, "z")
        _, ziso, _ = _table(ds, "excess_iso")
        dz = z - 2 * d
        lo_fit = max(min_dphi_n2 / n ** 2, targets.min())
        fit = (targets >= lo_fit * (1 - 1e-9)) & (targets <= max_dphi * (1 + 1e-9))

        def fit_stat(tab):
            m = tab.mean(axis=0)[fit]
            if np.any(m <= 0):
                return np.array([np.nan, np.nan, np.nan])
            beta, z0 = power_law(targets[fit], m)
            z0_half = float(np.exp(np.mean(np.log(m) - 0.5 * np.log(targets[fit]))))
            return np.array([beta, z0, z0_half])

        est, lo, hi, _ = bootstrap_joint(dz, fit_stat, n_boot)
        # correction to scaling: Delta z = z_0 Delta phi^(1/2) + z_1 Delta phi, linear least squares
        xf, mf = targets[fit], dz.mean(axis=0)[fit]
        (c0, c1), *_ = np.linalg.lstsq(np.stack([xf ** 0.5, xf], 1), mf, rcond=None)
        corr_note = (f"with an analytic correction, Delta z = z_0 Delta phi^(1/2) + z_1 Delta phi fits the "
                     f"same points with z_0 = {c0:.3f}, z_1 = {c1:.3f}"
                     + (": a positive z_1 steepens the effective log-log slope above 1/2 at the "
                        "Delta phi a finite N affords" if c1 > 0 else ""))
        zc_est, zc_lo, zc_hi, _ = bootstrap_joint(z, lambda t: t.mean(axis=0)[0], n_boot)
        regime = {"system": system, "dim": d, "alpha": alpha, "N": n, "packings": int(z.shape[0]),
                  "packings_dropped_unjammed_or_unconverged": dropped,
                  "fit_delta_phi": [float(targets[fit].min()), float(targets[fit].max())],
                  "fit_rule": f"Delta phi N^2 >= {min_dphi_n2:g} and Delta phi <= {max_dphi:g}",
                  "z_c": 2 * d}
        checks.append(make_check("dz_exponent", float(est[0]), float(lo[0]), float(hi[0]), regime,
                                 "log-log fit of <z> - 2d against Delta phi; bootstrap over packings; "
                                 + corr_note))
        checks.append(make_check(f"dz_prefactor_{d}d", float(est[2]), float(lo[2]), float(hi[2]), regime,
                                 "z_0 = <(z - 2d) / Delta phi^(1/2)> (geometric mean) over the fit range"))
        zc_note = (f"<z> at the smallest Delta phi = {targets[0]:g}; the finite-size isostatic value "
                   f"2d - 2(d-1)/N' is {2 * d - 2 * (d - 1) / (n - float(ds.n_rattlers.mean())):.4f} here")
        checks.append(make_check(f"z_c_{d}d", float(zc_est), float(zc_lo), float(zc_hi),
                                 dict(regime, delta_phi=float(targets[0])), zc_note))
        parts.append(xr.Dataset(
            {"z": (("delta_phi",), z.mean(0), {"long_name": "mean contact number of non-rattlers", "units": "1"}),
             "delta_z": (("delta_phi",), dz.mean(0), {"long_name": "z - 2d", "units": "1"}),
             "delta_z_sem": (("delta_phi",), dz.std(0, ddof=1) / np.sqrt(len(dz)),
                             {"long_name": "standard error of z - 2d over packings", "units": "1"}),
             "delta_z_iso": (("delta_phi",), ziso.mean(0),
                             {"long_name": "2 (N_c - [d(N'-1)+1]) / N', excess over finite-size isostaticity",
                              "units": "1"}),
             "in_fit": (("delta_phi",), fit.astype(np.int8), {"long_name": "point used in the fit", "units": "1"}),
             "z0_corrected": ((), c0, {"long_name": "z_0 of Delta z = z_0 Delta phi^(1/2) + z_1 Delta phi",
                                       "units": "1"}),
             "z1_corrected": ((), c1, {"long_name": "z_1 of Delta z = z_0 Delta phi^(1/2) + z_1 Delta phi",
                                       "units": "1"}),
             "beta": ((), est[0], {"long_name": "fitted exponent beta", "units": "1"}),
             "z0": ((), est[1], {"long_name": "fitted prefactor z_0 (free exponent)", "units": "1"}),
             "z0_half": ((), est[2], {"long_name": "prefactor z_0 at beta = 1/2", "units": "1"}),
             "n_packings": ((), z.shape[0], {"long_name": "packings averaged", "units": "1"}),
             "N": ((), n, {"long_name": "number of particles", "units": "1"})},
            coords={"delta_phi": targets}).expand_dims(system=[system], alpha=[alpha]))
    ds = xr.merge(parts, join="outer", compat="no_conflicts")
    ds["delta_phi"].attrs.update(long_name="excess packing fraction phi - phi_c", units="1")
    ds["alpha"].attrs.update(long_name="potential exponent", units="1")
    return ds, checks
