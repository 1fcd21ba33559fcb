"""Figure "moduli", shear-stabilized panel: K and G of packings relaxed at fixed pressure in a
deformable cell, against p and Delta Z (review Sec. 3.5.3, Fig. 10; Dagois-Bohy et al. PRL 109,
095703 (2012); Goodrich et al. PRE 90, 022138 (2014)).

Per packing the full elastic tensor B by exact linear response (``observables.moduli.elastic_tensor``,
pre-stress terms included): K, G as the isotropic average over every shear direction (2D: simple and
pure; 3D: the five), its lowest eigenvalue G_min on the shear subspace, and z.  Fits of the ensemble
means, on pre-registered windows of the config block ``moduli.relaxed``:

* G ~ p^((alpha - 3/2)/(alpha - 1)) and G/K ~ Delta Z on the bulk window N' Delta Z >= ``min_dz_n``,
  p <= ``max_pressure`` (N' Delta Z is Goodrich 2012's collapse variable, ~ (Delta phi N^2)^(1/2));
* K ~ p^((alpha - 2)/(alpha - 1)), an identity of the contact law, for p <= ``affine_max_pressure``;
* the finite-size collapse (harmonic, every size): G = A p^beta + B / N, i.e. N G = A N p^beta + B,
  the bulk law with its first finite-size correction in Goodrich 2014's collapse of N G against
  p N^2, fitted on p N^2 >= ``collapse.min_pn2``, p <= ``max_pressure``; beta is the main check;
  and G/K = a Delta Z^s + c / N on the same points (N G/K = a N Delta Z^s + c), s against 1;
* G without the O(p) pre-stress terms (G_bare, the energy's D alone) beside G, its exponent reported;
* the count of packings with G_min < -1e-9 K (0 at an enthalpy minimum over the cell) and of
  packings with fewer than d(N' - 1) + d(d+1)/2 contacts (the count a packing rigid to every cell
  deformation needs, Dagois-Bohy 2012, Goodrich 2014): sanity checks over every size.

The collapse form N G = A N p^beta + B assumes a pressure-independent floor G ~ B / N, as the
harmonic law gives (Goodrich 2014); for Hertzian contacts the floor scales with the contact
stiffness, ~ p^(1/3) / N, so the form does not apply and alpha = 5/2 has the single-N fit only.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..observables.contacts import contact_network
from ..observables.hessian import SingularResponseError
from ..observables.moduli import elastic_tensor
from . import windows
from .checks import few_points_reason, largest_shift, make_check
from .dz_sqrt import BETA_RANGE, _bounded, collapse_fit
from .fits import bootstrap, bootstrap_joint
from .tables import SELECTION_RULE, per_packing_rows, seed_table, selection_shift, slope

QUANTITIES = ("P", "K", "G", "G_bare", "G_simple", "G_pure", "G_min", "z", "dz_iso", "ndz_iso", "dz_relaxed",
              "G_negative", "deficit")
ATTRS = {"P": ("pressure", "eps d_small^-d"), "K": ("bulk modulus, relaxed", "eps d_small^-d"),
         "G": ("shear modulus, isotropic average over every shear direction", "eps d_small^-d"),
         "G_bare": ("shear modulus without the O(p) pre-stress terms (the energy's D alone), isotropic average",
                    "eps d_small^-d"),
         "G_simple": ("shear modulus, mean over the simple shears", "eps d_small^-d"),
         "G_pure": ("shear modulus, mean over the pure shears", "eps d_small^-d"),
         "G_min": ("lowest shear modulus over every shear direction", "eps d_small^-d"),
         "z": ("contact number of non-rattlers", "1"),
         "dz_iso": ("Delta Z = z - z_iso(N'), excess over the fixed-cell isostatic count d(N'-1)+1", "1"),
         "ndz_iso": ("N' Delta Z = 2 (N_c - d(N'-1) - 1), the window variable", "1"),
         "dz_relaxed": ("z - z_iso over the relaxed-cell count d(N'-1) + d(d+1)/2", "1"),
         "G_negative": ("fraction of packings with G_min < -1e-9 K", "1"),
         "deficit": ("fraction of packings with N_c < d(N'-1) + d(d+1)/2, the count a relaxed cell needs", "1")}
#: bounds of the search for s in G/K = a Delta Z^s + c/N (wide around the published 1)
GK_SLOPE_RANGE = (0.2, 2.5)
#: round-off allowance of the sign test of G_min, relative to K
NEGATIVE_TOL = 1e-9
#: what Delta Z counts, recorded with every check
DZ_DEFINITION = ("Delta Z = z - z_iso(N'), z_iso from the fixed-cell count d(N'-1)+1 (Goodrich 2012); a packing "
                 "rigid to every deformation of its cell needs d(d+1)/2 - 1 contacts more, so N' Delta Z >= {floor} "
                 "at every pressure of a relaxed ensemble")


def per_packing(p) -> dict | None:
    """The moduli of one relaxed packing; None when its backbone has extra zero modes.

    Args: p, a jammed Packing (any cell).
    Returns: {:data:`QUANTITIES`: value} (moduli in eps/d_small^d), or None.
    """
    net = contact_network(p)
    try:
        T = elastic_tensor(p, net)
    except SingularResponseError:
        return None
    g = T.shear_moduli()
    d = p.dim
    simple = g[: d * (d - 1) // 2] if d == 3 else g[:1]
    pure = g[d * (d - 1) // 2:] if d == 3 else g[1:]
    K = T.bulk()
    n_prime = p.n - net.n_rattlers
    return {"P": T.pressure, "K": K, "G": float(np.mean(g)), "G_bare": float(np.mean(T.shear_moduli(prestress=False))),
            "G_simple": float(np.mean(simple)),
            "G_pure": float(np.mean(pure)), "G_min": T.shear_minimum(), "z": net.z,
            "dz_iso": 2.0 * net.isostatic_excess / max(n_prime, 1), "ndz_iso": 2.0 * net.isostatic_excess,
            "dz_relaxed": 2.0 * (net.isostatic_excess - (d * (d + 1) // 2 - 1)) / max(n_prime, 1),
            "G_negative": float(T.shear_minimum() < -NEGATIVE_TOL * K),
            "deficit": float(net.n_backbone_contacts < d * (n_prime - 1) + d * (d + 1) // 2)}


def bulk_mask(targets, nprime_dz, min_dz_n, max_pressure):
    """The bulk window: N' Delta Z >= min_dz_n (the rung's mean of each packing's N' Delta Z) and
    p <= max_pressure.

    Args: targets (T,) pressures; nprime_dz (T,) mean N' Delta Z per rung; min_dz_n, max_pressure,
    the window.  Returns: (T,) bool.
    """
    return (np.asarray(nprime_dz) >= min_dz_n * (1 - 1e-9)) & (np.asarray(targets) <= max_pressure * (1 + 1e-9))


def analyze(packings: dict, settings: dict, n_boot: int = 1000, observable=per_packing) -> tuple[xr.Dataset, list[dict]]:
    """Relaxed-cell moduli against pressure: means, fits and checks (module docstring).

    Args:
        packings: (system, alpha, N) -> {P0: [(seed, Packing), ...]}.
        settings: the ``moduli.relaxed`` config block: n (the size of the main fits), min_dz_n,
            max_pressure, affine_max_pressure, alternative_windows, collapse {alpha, min_pn2,
            alternative_windows}.
        n_boot: bootstrap replicas over packings.
        observable: Packing -> dict or None (default :func:`per_packing`).
    Returns: (dataset over system, alpha, n, pressure; checks moduli_relaxed_*).
    """
    checks, parts = [], []
    qi = {q: k for k, q in enumerate(QUANTITIES)}
    tables = {}
    for (system, alpha, n), by_t in packings.items():
        rows, singular = per_packing_rows(by_t, observable)
        targets, seeds, tab, dropped = seed_table(rows, QUANTITIES)
        stack = np.stack([tab[q] for q in QUANTITIES], axis=-1)
        dim = next(iter(by_t.values()))[0][1].dim
        full = seed_table(rows, QUANTITIES, complete=False)[2]
        tables[system, alpha, n] = (targets, seeds, stack, dropped + singular, dim,
                                    np.stack([full[q] for q in QUANTITIES], axis=-1))
        mean = stack.mean(0)
        sem = stack.std(0, ddof=1) / np.sqrt(max(len(seeds), 2))
        v = {q: (("pressure",), mean[:, qi[q]], {"long_name": ATTRS[q][0], "units": ATTRS[q][1]}) for q in QUANTITIES}
        v.update({f"{q}_sem": (("pressure",), sem[:, qi[q]], {"long_name": f"standard error of {q} over packings",
                                                             "units": ATTRS[q][1]}) for q in QUANTITIES})
        v["n_packings"] = ((), len(seeds), {"long_name": "packings averaged", "units": "1"})
        parts.append(xr.Dataset(v, coords={"pressure": targets}).expand_dims(system=[system], alpha=[alpha], n=[n]))
    n_main = int(settings["n"])
    for (system, alpha, n), (targets, seeds, stack, dropped, d, full) in tables.items():
        if n != n_main:
            continue
        mean = stack.mean(0)
        ndz = mean[:, qi["ndz_iso"]]
        bulk = bulk_mask(targets, ndz, float(settings["min_dz_n"]), float(settings["max_pressure"]))
        affine_max = float(settings["affine_max_pressure"][list(settings["alphas"]).index(alpha)])
        affine = targets <= affine_max * (1 + 1e-9)

        def stat(t, bulk=bulk):
            m = t.mean(axis=0)
            return np.array([slope(targets[bulk], m[bulk, qi["G"]]), slope(targets[affine], m[affine, qi["K"]]),
                             slope(m[bulk, qi["dz_iso"]], m[bulk, qi["G"]] / m[bulk, qi["K"]]),
                             slope(m[bulk, qi["dz_iso"]], m[bulk, qi["G"]]),
                             slope(m[bulk, qi["dz_relaxed"]], m[bulk, qi["G"]] / m[bulk, qi["K"]]),
                             slope(targets[bulk], m[bulk, qi["G_bare"]])])

        est, lo, hi, _ = bootstrap_joint(stack, stat, n_boot)
        selection = selection_shift(stat, full, est)
        names = ["G_pressure_exponent", "K_pressure_exponent", "GK_dz_slope", "G_dz_exponent", "GK_dz_relaxed_slope",
                 "G_bare_pressure_exponent"]
        alt = windows.evaluate(
            settings["alternative_windows"],
            lambda w: bulk_mask(targets, ndz, float(w["min_dz_n"]), float(w["max_pressure"])), targets,
            lambda f: {k: val for k, val in zip(names, stat(stack, f)) if k in ("G_pressure_exponent", "GK_dz_slope")},
            central=bulk)
        fit_p = [float(targets[bulk].min()), float(targets[bulk].max())] if bulk.any() else None
        regime = {"system": system, "dim": d, "alpha": alpha, "N": n, "packings": int(len(seeds)),
                  "packings_dropped": dropped, "protocol": "pressure_relaxed (shear-stabilized, relaxed cell)",
                  "selection": SELECTION_RULE, "fit_pressure": fit_p,
                  "fit_rule": f"N' Delta Z >= {settings['min_dz_n']:g} and p <= {settings['max_pressure']:g}",
                  "window_reason": settings["window_reason"],
                  "dz_definition": DZ_DEFINITION.format(floor=d * (d + 1) - 2),
                  "ndz_min_per_pressure": [float(v) for v in stack[:, :, qi["ndz_iso"]].min(axis=0)]}
        checks.append(make_check(f"moduli_relaxed_G_pressure_exponent_a{alpha:g}", float(est[0]), float(lo[0]),
                                 float(hi[0]), regime, "log-log slope of <G> (isotropic average over every shear) "
                                 f"against p; against Delta Z: {est[3]:.3f} [{lo[3]:.3f}, {hi[3]:.3f}]; G without the "
                                 f"O(p) pre-stress terms: {est[5]:.3f} [{lo[5]:.3f}, {hi[5]:.3f}]",
                                 **windows.check_terms(alt, "G_pressure_exponent", float(est[0])),
                                 systematic={"selection": float(selection[0])},
                                 report_reason=few_points_reason(int(bulk.sum()))))
        checks.append(make_check(f"moduli_relaxed_K_pressure_exponent_a{alpha:g}", float(est[1]), float(lo[1]),
                                 float(hi[1]), dict(regime, fit_pressure=[float(targets[affine].min()),
                                                                          float(targets[affine].max())],
                                                    fit_rule=f"p <= {affine_max:g} (affine-dominated)"),
                                 "log-log slope of <K> against p (fixed window)",
                                 systematic={"selection": float(selection[1])}))
        checks.append(make_check(f"moduli_relaxed_GK_dz_slope_a{alpha:g}", float(est[2]), float(lo[2]), float(hi[2]),
                                 regime, "log-log slope of <G>/<K> against Delta Z = <z - z_iso(N')>; against Delta Z "
                                 f"over the relaxed-cell count d(N'-1) + d(d+1)/2 instead: {est[4]:.3f} "
                                 f"[{lo[4]:.3f}, {hi[4]:.3f}]",
                                 **windows.check_terms(alt, "GK_dz_slope", float(est[2])),
                                 systematic={"selection": float(selection[2])},
                                 report_reason=few_points_reason(int(bulk.sum()))))
        fits = {f"{k}": ((), float(val), {"long_name": f"fitted {k.replace('_', ' ')}", "units": "1"})
                for k, val in zip(names, est)}
        fits["in_fit"] = (("pressure",), bulk.astype(np.int8), {"long_name": "point in the bulk window (G, G/K)",
                                                               "units": "1"})
        fits["in_affine_fit"] = (("pressure",), affine.astype(np.int8), {"long_name": "point in the fit of K",
                                                                        "units": "1"})
        parts.append(xr.Dataset(fits, coords={"pressure": targets}).expand_dims(system=[system], alpha=[alpha]))
    for alpha in {a for (_, a, _) in tables}:
        # every size made at this alpha: each packing at each pressure, the collapse sizes included
        here = {k: v for k, v in tables.items() if k[1] == alpha}
        system = next(iter(here))[0]
        total = sum(v[2].shape[0] * v[2].shape[1] for v in here.values())
        dropped = sum(v[3] for v in here.values())
        lowest = min(float(np.min(v[2][:, :, qi["G_min"]] / v[2][:, :, qi["K"]])) for v in here.values())
        regime = {"system": system, "dim": d, "alpha": alpha, "N": sorted(n for (_, _, n) in here),
                  "packings": [int(here[k][2].shape[0]) for k in sorted(here, key=lambda k: k[2])],
                  "packings_dropped": dropped, "protocol": "pressure_relaxed (shear-stabilized, relaxed cell)",
                  "fit_pressure": [float(min(v[0].min() for v in here.values())), float(max(v[0].max() for v in here.values()))],
                  "fit_rule": "every converged, jammed packing at every pressure and size"}
        for key, q, what in (("G_negative", "G_negative", f"G_min < -{NEGATIVE_TOL:g} K"),
                             ("isostatic_deficit", "deficit", "N_c < d(N'-1) + d(d+1)/2")):
            count = int(round(sum(v[2][:, :, qi[q]].sum() for v in here.values())))
            checks.append(make_check(f"moduli_relaxed_{key}_count_a{alpha:g}", float(count), float(count), float(count),
                                     regime, f"packings with {what} out of {total} (N = {regime['N']}); lowest "
                                     f"G_min / K: {lowest:.3g}; {dropped} packings left out (unjammed, unconverged, "
                                     "or a backbone with extra zero modes, where the tensor is singular)"))
    col = settings["collapse"]
    sizes = {n: tables[s, a, n] for (s, a, n) in tables if a == float(col["alpha"])}
    if len(sizes) >= 2:
        cdata, cchecks = _collapse(sizes, col, float(settings["max_pressure"]), n_boot, qi)
        system = next(s for (s, a, n) in tables if a == float(col["alpha"]))
        for c in cchecks:
            c["regime"].update(system=system, window_reason=col["window_reason"])
        checks += cchecks
        parts.append(cdata)
    parts.append(xr.Dataset({"n_main": ((), n_main, {"long_name": "N of the main fits (the collapse uses every n)",
                                                      "units": "1"})}))
    ds = xr.merge(parts, join="outer", compat="no_conflicts")
    ds["pressure"].attrs.update(long_name="target pressure P0 of the relaxed cell", units="eps d_small^-d")
    ds["alpha"].attrs.update(long_name="potential exponent", units="1")
    ds["n"].attrs.update(long_name="number of particles N", units="1")
    return ds, checks


def _collapse(sizes: dict, col: dict, max_pressure: float, n_boot: int, qi: dict):
    """beta of G = A p^beta + B / N over every size (each size resampled over its own packings)."""
    ns = sorted(sizes)
    groups = [sizes[n][2] for n in ns]

    def curves(samples, min_pn2):
        out = []
        for n, t in zip(ns, samples):
            p = sizes[n][0]
            m = t.mean(axis=0)
            keep = (p * n ** 2 >= min_pn2 * (1 - 1e-9)) & (p <= max_pressure * (1 + 1e-9)) & (m[:, qi["G"]] > 0)
            out.append((np.full(keep.sum(), float(n)), p[keep], n * m[keep, qi["G"]]))
        return out

    def gk_curves(samples, min_pn2):
        out = []
        for n, t in zip(ns, samples):
            p = sizes[n][0]
            m = t.mean(axis=0)
            keep = (p * n ** 2 >= min_pn2 * (1 - 1e-9)) & (p <= max_pressure * (1 + 1e-9)) & (m[:, qi["G"]] > 0) \
                & (m[:, qi["dz_iso"]] > 0)
            out.append((np.full(keep.sum(), float(n)), m[keep, qi["dz_iso"]], n * m[keep, qi["G"]] / m[keep, qi["K"]]))
        return out

    def estimate(samples, min_pn2=float(col["min_pn2"])):
        return np.concatenate([collapse_fit(curves(samples, min_pn2)),
                               collapse_fit(gk_curves(samples, min_pn2), beta_range=GK_SLOPE_RANGE)])

    est, lo, hi, _ = bootstrap(groups, estimate, n_boot, seed=7)
    with np.errstate(invalid="ignore"):
        import warnings
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            every = estimate([np.nanmean(sizes[n][5], axis=0)[None] for n in ns])
    selection = largest_shift(est, [every])
    alt = []
    for w in col["alternative_windows"]:
        pts = sum(c[1].size for c in curves(groups, float(w["min_pn2"])))
        central = sum(c[1].size for c in curves(groups, float(col["min_pn2"])))
        val = estimate(groups, float(w["min_pn2"])) if pts >= 4 else np.full(6, np.nan)
        alt.append(windows.WindowResult(dict(w), {"beta": float(val[1]), "s": float(val[4])}, pts, float("inf"),
                                        bool(pts >= 4 and pts != central), bool(pts == central)))
    b_lo, b_hi = _bounded(lo[1], hi[1], *BETA_RANGE)
    s_lo, s_hi = _bounded(lo[4], hi[4], *GK_SLOPE_RANGE)
    dim = int(sizes[ns[0]][4])
    regime = {"dim": dim, "alpha": float(col["alpha"]), "N": ns, "packings": [int(g.shape[0]) for g in groups],
              "protocol": "pressure_relaxed (shear-stabilized, relaxed cell)", "selection": SELECTION_RULE,
              "fit_rule": f"p N^2 >= {col['min_pn2']:g} and p <= {max_pressure:g}, every size at once"}
    check = make_check(f"moduli_relaxed_G_collapse_exponent_a{float(col['alpha']):g}", float(est[1]), b_lo, b_hi,
                       regime, f"N G = A N p^beta + B fitted over every size (least squares in log N G): A = "
                       f"{est[0]:.3f}, B = {est[2]:.3f}; bootstrap over packings per size",
                       **windows.check_terms(alt, "beta", float(est[1])), systematic={"selection": float(selection[1])})
    gk = make_check(f"moduli_relaxed_GK_collapse_slope_a{float(col['alpha']):g}", float(est[4]), s_lo, s_hi,
                    dict(regime), f"N G/K = a N Delta Z^s + c fitted over every size (least squares in log N G/K), "
                    f"Delta Z = z - z_iso(N'): a = {est[3]:.3f}, c = {est[5]:.3f}; bootstrap over packings per size",
                    **windows.check_terms(alt, "s", float(est[4])), systematic={"selection": float(selection[4])})
    data = xr.Dataset({"collapse_fit": (("fit_parameter",), est,
                                        {"long_name": "A, beta, B of N G = A N p^beta + B; a, s, c of N G/K = a N "
                                                      "Delta Z^s + c", "units": "1"}),
                       "collapse_fit_ci95": (("fit_parameter", "bound"), np.stack([lo, hi], axis=-1),
                                             {"long_name": "95 % bootstrap intervals of the collapse fits", "units": "1"})},
                      coords={"fit_parameter": ["A", "beta", "B", "a", "s", "c"], "bound": ["low", "high"]})
    return data, [check, gk]
