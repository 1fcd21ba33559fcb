"""Figure "gr_divergence": g(r) near jamming (Silbert, Liu, Nagel PRE 73, 041304 (2006); review Fig. 6).

Three features: the delta peak at contact (xi < 1; its weight is the number of contacting pairs
per particle, z/2 with rattlers counted in N), the near-contact tail in the gap h = xi - 1, and
the split second peak at sqrt(3) and 2.  The tail is fitted on the cumulative count

    Z(h) = (2 / N) #{pairs with xi < 1 + h},   Z(h) - Z(0) ~ h^(1 - gamma),

far less noisy than a histogram of g(h).  The tail counts gaps between non-rattlers only (a
rattler's gaps are set by its cage, not by the jammed network) and is normalized by N', the
non-rattlers.  Two hypotheses are tested separately on the same pre-registered h window:
gamma = 1/2 (Silbert 2006, the value the review quotes) and the mean-field 0.41269
(Charbonneau et al. 2014).
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..observables.contacts import contact_network
from ..observables.pairs import pair_distances
from . import windows
from .checks import make_check
from .fits import bootstrap, power_law
from .published import CHARBONNEAU_2014, GAMMA_MEAN_FIELD

H_BINS = np.logspace(-10, 0, 41)


def _per_packing(packings, xi_max: float):
    """Per packing: gaps h of non-contacting non-rattler pairs below xi_max and N' (the tail), contacts
    per particle and xi of all pairs (g(xi) and the delta peak, rattlers counted in N)."""
    out = []
    for p in packings:
        r, xi = pair_distances(p, xi_max)
        backbone = ~contact_network(p).is_rattler
        _, xi_b = pair_distances(p, xi_max, among=backbone)
        out.append(dict(h=np.sort(xi_b[xi_b >= 1.0] - 1.0), n_backbone=int(backbone.sum()),
                        z_contact=2.0 * np.sum(xi < 1.0) / p.n, xi=xi, n=p.n, volume=p.box.volume))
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


def analyze(packings: dict, fit_range: dict, n_boot: int = 1000, xi_max: float = 2.2, alternatives=()):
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
                h_lo, h_hi = fit_range[system]
                fit = (hc >= h_lo) & (hc <= h_hi)

                def gamma_of(groups, fit=fit):
                    c = cumulative_excess(groups[0], hc)[fit]
                    return 1.0 - power_law(hc[fit], c)[0]

                wrapped = [np.array(packs, dtype=object)]
                g_est, g_lo, g_hi, _ = bootstrap(wrapped, lambda gs: gamma_of([list(gs[0])]), n_boot)
                alt = windows.evaluate(alternatives, lambda w: (hc >= w["h_min"]) & (hc <= w["h_max"]), hc,
                                       lambda m: {"gamma": gamma_of([packs], m)}, central=fit)
                regime = {"system": system, "dim": d, "alpha": float(first.alpha),
                          "N": int(first.n), "packings": len(packs), "delta_phi": target,
                          "fit_h": [h_lo, h_hi],
                          "fit_rule": "h from 100 Delta phi (below, the gaps are set by the compression) "
                                      "to 1e-2 (above, the tail merges into the first-shell background)"}
                g_all.append(float(g_est))
                if d != 3:
                    continue    # the published exponent is for 3D monodisperse spheres (Silbert 2006);
                    # for 2D bidisperse discs the review only states "a similar divergence" in xi
                for key in ("gr_exponent_silbert", "gr_exponent_mean_field"):
                    checks.append(make_check(
                        key, float(g_est), float(g_lo), float(g_hi), regime,
                        "fit of Z(h) - Z(0) ~ h^(1-gamma) over non-rattler gaps; the two hypotheses 1/2 and "
                        f"{GAMMA_MEAN_FIELD} ({CHARBONNEAU_2014}) are judged separately",
                        **windows.check_terms(alt, "gamma", float(g_est))))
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
             "gamma": ((), g_all[-1], {"long_name": "fitted gamma in g(h) ~ h^-gamma", "units": "1"}),
             "fit_h_min": ((), fit_range[system][0], {"long_name": "lower end of the fit range in h", "units": "1"}),
             "fit_h_max": ((), fit_range[system][1], {"long_name": "upper end of the fit range in h", "units": "1"}),
             "n_packings": (("delta_phi",), npk, {"long_name": "packings", "units": "1"})},
            coords={"delta_phi": delta_phis, "h": hc, "xi": 0.5 * (edges[1:] + edges[:-1])}
        ).expand_dims(system=[system]))
    ds = xr.concat(parts, dim="system")
    ds["h"].attrs.update(long_name="gap xi - 1 (bin centre)", units="1")
    ds["xi"].attrs.update(long_name="rescaled distance r/(R_i+R_j)", units="1")
    ds["delta_phi"].attrs.update(long_name="excess packing fraction", units="1")
    return ds, checks
