"""Figure "gr_divergence": g(r) near jamming (Silbert, Liu, Nagel PRE 73, 041304 (2006); review Fig. 6).

Three features: the delta peak at contact (xi < 1; its weight is the number of contacting pairs
per particle, z/2 with rattlers counted in N), the near-contact tail in the gap h = xi - 1, and
the split second peak at sqrt(3) and 2.  The tail is fitted on the cumulative count

    Z(h) = (2 / N) #{pairs with xi < 1 + h},   Z(h) - Z(0) ~ h^(1 - gamma),

far less noisy than a histogram of g(h), and plotted; the exponent is the maximum-likelihood
gamma of the gap density p(h) ~ h^-gamma truncated to the window (``fits.truncated_power_law_mle``;
gaps pooled over packings, bootstrap over packings), not a least-squares fit of log Z.

Window (pre-registered rule): from ``h_star_factor`` h* (config; default :data:`H_STAR_FACTOR`) to the config's h_max, where h* is the
gap below which a packing holds one gap on average (the n-th smallest of the pooled gaps of n
packings), measured per ensemble and gap set: below a few h* the count is the finite-N
discreteness, not the law.  The config's alternative windows move each end by their ratio to
the config's h_min (lower) and to their own h_max (upper).  gamma is also reported per half decade
of h, so that a crossover shows.

Two hypotheses, each on its own gap set (like with like): gamma = 1/2 (Silbert, Liu, Nagel 2006,
the value the review's Fig. 6 quotes, measured on g(r) of all particles) on the gaps of every pair,
rattlers included; the mean-field 0.41269 (Charbonneau et al. 2014, rattlers removed) on the gaps
between non-rattlers.  A minimized rattler rests touching its cage, which piles gaps at h -> 0.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..observables.contacts import contact_network
from ..observables.pairs import pair_distances
from . import windows
from .checks import make_check
from .fits import bootstrap, truncated_power_law_mle
from .published import CHARBONNEAU_2014, GAMMA_MEAN_FIELD

H_BINS = np.logspace(-10, 0, 41)
#: the default of h_star_factor: the window starts this many h* above the gap where a packing holds one gap
H_STAR_FACTOR = 10.0
#: gamma per half decade of h, from the window's lower end up to this gap
H_LOCAL_MAX = 1e-1
GAP_SETS = {"non_rattler": ("h", "gr_exponent_mean_field"), "all_pairs": ("h_all", "gr_exponent_silbert")}


def one_gap_scale(packs, key: str) -> float:
    """h*: the gap below which the packings hold one gap each on average (the n-th smallest pooled gap).

    Args: packs, per-packing records (``_per_packing``); key, "h" (non-rattler) or "h_all" (every pair).
    """
    pooled = np.sort(np.concatenate([pk[key] for pk in packs]))
    return float(pooled[min(len(packs), pooled.size) - 1]) if pooled.size else float("nan")


def gamma_mle(packs, key: str, lo: float, hi: float) -> float:
    """Maximum-likelihood gamma of the pooled gaps ``key`` of ``packs`` on [lo, hi]."""
    return truncated_power_law_mle(np.concatenate([pk[key] for pk in packs]), lo, hi)


def _per_packing(packings, xi_max: float):
    """Per packing: gaps h of non-contacting non-rattler pairs below xi_max and N' (the tail), contacts
    per particle and xi of all pairs (g(xi) and the delta peak, rattlers counted in N)."""
    out = []
    for p in packings:
        r, xi = pair_distances(p, xi_max)
        backbone = ~contact_network(p).is_rattler
        _, xi_b = pair_distances(p, xi_max, among=backbone)
        out.append(dict(h=np.sort(xi_b[xi_b >= 1.0] - 1.0), h_all=np.sort(xi[xi >= 1.0] - 1.0),
                        n_backbone=int(backbone.sum()),
                        z_contact=2.0 * np.sum(xi < 1.0) / p.n, xi=xi, n=p.n, volume=p.box.volume))
    return out


#: half-decade bands kept per gap set in the dataset (NaN-padded)
LOCAL_BANDS = 16


def _bands(fits: dict) -> np.ndarray:
    """gamma per half decade of each gap set, NaN-padded to LOCAL_BANDS."""
    out = np.full((len(GAP_SETS), LOCAL_BANDS), np.nan)
    for k, g in enumerate(GAP_SETS):
        v = fits[g]["local"][:LOCAL_BANDS]
        out[k, :len(v)] = v
    return out


def cumulative_excess(packs, h):
    """Z(h) - Z(0) averaged over packings: 2/N' times the non-rattler pairs with 0 <= xi - 1 < h.

    Args:
        packs: per-packing records (dicts with "h", the sorted gaps xi - 1 >= 0 of the
            non-contacting non-rattler pairs, and "n_backbone", N'), as made by ``_per_packing``.
        h: (H,) gaps xi - 1 (1).
    Returns: (H,) Z(h) - Z(0) (1).
    """
    return np.mean([2.0 * np.searchsorted(pk["h"], h) / pk["n_backbone"] for pk in packs], axis=0)


def analyze(packings: dict, fit_range: dict, n_boot: int = 1000, xi_max: float = 2.2, alternatives=(),
            h_star_factor: float = H_STAR_FACTOR):
    """g(h), g(xi), the contact weight and the fitted gamma per system (module docstring).

    The exponent is fitted at each system's smallest Delta phi; only 3D systems get a
    gr_exponent_silbert and gr_exponent_mean_field check (the published values are for 3D spheres).

    Args:
        packings: system -> {Delta phi: [jammed Packing, ...]}.
        fit_range: system -> (h_min, h_max), the window in h = xi - 1 (1) of the fit of
            Z(h) - Z(0) ~ h^(1 - gamma).
        n_boot: bootstrap replicas over packings.
        xi_max: largest rescaled distance r/(R_i+R_j) considered (1); g(xi) is binned on
            0.8 <= xi < xi_max.  xi_max times the largest diameter must not exceed half the box.
        alternatives: alternative h windows [{"h_min", "h_max", "reason"}, ...]; the largest shift
            of gamma over them is its measured systematic (:mod:`.windows`).
        h_star_factor: the window's lower end in units of h* (the config's ``h_star_factor``).
    Returns: (dataset over system, delta_phi, h, xi: z_excess_cumulative, g_h, g_xi,
        contact_weight, gamma, fit_h_min, fit_h_max, n_packings (all 1); checks).
    """
    checks, parts = [], []
    g_all = []
    hc = np.sqrt(H_BINS[1:] * H_BINS[:-1])
    edges = np.linspace(0.8, xi_max, 281)
    for system, by_dphi in packings.items():
        delta_phis = sorted(by_dphi, reverse=True)
        first = by_dphi[delta_phis[0]][0]
        d, sig = first.dim, float(np.mean(2 * first.radii))
        cum, gh, gxi, zc, npk = [], [], [], [], []
        for target in delta_phis:
            packs = _per_packing(by_dphi[target], xi_max)
            npk.append(len(packs))
            zc.append(np.mean([pk["z_contact"] for pk in packs]))
            cum.append(cumulative_excess(packs, hc))
            # g(h): pairs per particle per unit gap, normalized by the ideal-gas density of pairs at contact
            counts = np.mean([np.histogram(pk["h"], H_BINS)[0] * 2.0 / pk["n_backbone"] for pk in packs], axis=0)
            rho = np.mean([pk["n"] / pk["volume"] for pk in packs])
            shell = 2 * np.pi if d == 2 else 4 * np.pi
            gh.append(counts / np.diff(H_BINS) / (rho * shell * sig ** d))
            hist = np.mean([np.histogram(pk["xi"], edges)[0] * 2.0 / pk["n"] for pk in packs], axis=0)
            shell_v = (np.pi * ((edges[1:] * sig) ** 2 - (edges[:-1] * sig) ** 2) if d == 2 else
                       4 / 3 * np.pi * ((edges[1:] * sig) ** 3 - (edges[:-1] * sig) ** 3))
            gxi.append(hist / (rho * shell_v))
            if target == min(delta_phis):   # the exponent is fitted at the smallest Delta phi
                cfg_lo, h_hi = fit_range[system]
                fits = {}
                for gset, (key, check_key) in GAP_SETS.items():
                    h_star = one_gap_scale(packs, key)
                    h_lo = h_star_factor * h_star
                    g_est, g_lo, g_hi, _ = bootstrap([np.array(packs, dtype=object)],
                                                     lambda gs, key=key, h_lo=h_lo: gamma_mle(list(gs[0]), key, h_lo,
                                                                                              h_hi), n_boot)
                    shifted = [dict(w, h_min=h_lo * float(w["h_min"]) / cfg_lo) for w in alternatives]
                    # each window fitted on its own exact bounds (the bins only count its points)
                    alt = [r for w in shifted for r in windows.evaluate(
                        [w], lambda w: (hc >= w["h_min"]) & (hc <= w["h_max"]), hc,
                        lambda m, key=key, w=w: {"gamma": gamma_mle(packs, key, float(w["h_min"]), float(w["h_max"]))},
                        central=(hc >= h_lo) & (hc <= h_hi))]
                    bands = h_lo * np.sqrt(10.0) ** np.arange(int(np.floor(2 * np.log10(H_LOCAL_MAX / h_lo))))
                    local = [gamma_mle(packs, key, b, b * np.sqrt(10.0)) for b in bands]
                    fits[gset] = dict(gamma=float(g_est), lo=float(g_lo), hi=float(g_hi), h_star=h_star,
                                      h_lo=h_lo, alt=alt, bands=bands, local=local, check=check_key)
                regime = {"system": system, "dim": d, "alpha": float(first.alpha),
                          "N": int(first.n), "packings": len(packs), "delta_phi": target,
                          "fit_rule": f"h from {h_star_factor:g} h* (h*: one gap per packing below it, measured "
                                      f"per ensemble) to h_max = {h_hi:g} (above, the tail merges into the first "
                                      "shell); maximum likelihood of the truncated gap density"}
                g_all.append(fits)
                if d != 3:
                    continue    # the published exponent is for 3D monodisperse spheres (Silbert 2006);
                    # for 2D bidisperse discs the review only states "a similar divergence" in xi
                for gset, f in fits.items():
                    checks.append(make_check(
                        f["check"], f["gamma"], f["lo"], f["hi"],
                        dict(regime, gaps=gset, fit_h=[f["h_lo"], h_hi], h_star=f["h_star"]),
                        f"maximum-likelihood gamma of the {gset.replace('_', '-')} gap density on the window; "
                        f"gamma per half decade from h = {f['h_lo']:.2g}: "
                        + ", ".join(f"{g:.3f}" for g in f["local"]) + f"; hypothesis "
                        + ("1/2 (Silbert 2006, g(r) of all particles)" if f["check"] == "gr_exponent_silbert" else
                           f"{GAMMA_MEAN_FIELD} ({CHARBONNEAU_2014}, rattlers removed)"),
                        **windows.check_terms(f["alt"], "gamma", f["gamma"])))
        parts.append(xr.Dataset(
            {"z_excess_cumulative": (("delta_phi", "h"), np.array(cum),
                                     {"long_name": "Z(h) - Z(0): pairs per particle with 0 <= xi-1 < h, times 2",
                                      "units": "1"}),
             "g_h": (("delta_phi", "h"), np.array(gh), {"long_name": "g of the gap h = xi - 1 (log bins)",
                                                        "units": "1"}),
             "g_xi": (("delta_phi", "xi"), np.array(gxi), {"long_name": "g(xi), xi = r/(R_i+R_j)", "units": "1"}),
             "contact_weight": (("delta_phi",), np.array(zc) / 2.0,
                                {"long_name": "weight of the contact delta peak: contacting pairs per particle",
                                 "units": "1"}),
             "gamma": (("gaps",), [g_all[-1][k]["gamma"] for k in GAP_SETS],
                       {"long_name": "maximum-likelihood gamma in g(h) ~ h^-gamma", "units": "1"}),
             "h_star": (("gaps",), [g_all[-1][k]["h_star"] for k in GAP_SETS],
                        {"long_name": "gap below which a packing holds one gap on average", "units": "1"}),
             "fit_h_min": (("gaps",), [g_all[-1][k]["h_lo"] for k in GAP_SETS],
                           {"long_name": f"lower end of the fit range in h ({h_star_factor:g} h*)", "units": "1"}),
             "fit_h_max": ((), fit_range[system][1], {"long_name": "upper end of the fit range in h", "units": "1"}),
             "gamma_local": (("gaps", "h_band"), _bands(g_all[-1]),
                             {"long_name": "maximum-likelihood gamma per half decade of h (band lower ends "
                                           "fit_h_min * 10^(k/2))", "units": "1"}),
             "n_packings": (("delta_phi",), npk, {"long_name": "packings", "units": "1"})},
            coords={"delta_phi": delta_phis, "h": hc, "xi": 0.5 * (edges[1:] + edges[:-1]), "gaps": list(GAP_SETS),
                    "h_band": np.arange(LOCAL_BANDS)}
        ).expand_dims(system=[system]))
    ds = xr.concat(parts, dim="system")
    ds["h"].attrs.update(long_name="gap xi - 1 (bin centre)", units="1")
    ds["xi"].attrs.update(long_name="rescaled distance r/(R_i+R_j)", units="1")
    ds["delta_phi"].attrs.update(long_name="excess packing fraction", units="1")
    ds["gaps"].attrs.update(long_name="gap set: between non-rattlers, or between every pair (rattlers included)")
    ds["h_band"].attrs.update(long_name="half decade of h above fit_h_min", units="1")
    return ds, checks
