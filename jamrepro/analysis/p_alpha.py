"""Figure "p_alpha": displacement angle distributions P(alpha) under compression and shear
(review Sec. 3.5.4, Fig. 14; Ellenbroek et al. PRL 97, 258001 (2006), PRE 80, 061307 (2009)).

Per packing and strain (compression; simple shears xy and yx pooled) the backbone contacts give
u_par, u_perp and alpha = atan2(u_perp, u_par) in [0, pi] (:mod:`jamrepro.observables.nonaffine`).
Typical values are means over contacts of |u_par| and u_perp, per unit strain; the u_perp exponents
under shear are fitted on the non-affine part u_j - u_i (the part that diverges near J: the affine
e r_ij adds an O(1) background per unit strain that flattens the slope where u_perp is not yet
large), the full u_perp reported beside them (under compression the affine part is radial, so
both are the same).  The width of
the peak at pi/2 is w = median over contacts of |alpha - pi/2| (near J |alpha - pi/2| ~ u_par/u_perp,
so w ~ Delta z is the review's Eq. (15)).  Fits over the bulk window: u against Delta phi (the
published exponents) and against Delta Z = z - z_iso(N') (the review's own variable; u_par ~
Delta Z^(1/2), u_perp ~ Delta Z^(-1/2) under shear), w against Delta Z (z - 2d as a note).  Whether
compression differs from shear is tested on the difference of the two u_perp exponents (the
review: ~ -0.3 under compression against -1/4 under shear).  The figure shows the Delta phi whose mean z is closest to each of
``z_show`` (the review's 6.0, 4.5, 4.1).
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..observables.contacts import contact_network
from ..observables.hessian import SingularResponseError
from ..observables.moduli import strain_responses
from ..observables.nonaffine import contact_displacements
from . import windows
from .checks import few_points_reason, make_check
from .fits import bootstrap_joint
from .tables import SELECTION_RULE, fit_mask, per_packing_rows, rejam_rows, seed_table, selection_shift, slope

ANGLE_BINS = 91          # odd: one bin is centred on pi/2
EDGES = np.linspace(0.0, np.pi, ANGLE_BINS + 1)
SCALARS = ("z", "dz_iso", "ndz_iso", "u_par_shear", "u_perp_shear", "w_shear", "u_par_compression", "u_perp_compression",
           "w_compression", "u_perp_shear_nonaffine")


def per_packing(p) -> dict | None:
    """Typical contact displacements, peak widths and angle histograms of one packing.

    Args:
        p: a jammed Packing (2D).
    Returns: {"z", "dz_iso" (z - z_iso(N')), "ndz_iso" (N' Delta Z) (1); "u_par_shear", "u_perp_shear", "u_par_compression", "u_perp_compression":
        means over backbone contacts of |u_par| and u_perp (d_small per unit strain); "w_shear",
        "w_compression": median over contacts of |alpha - pi/2| (rad); "hs<b>", "hc<b>": counts of
        alpha in bin b of :data:`EDGES` under shear (xy and yx pooled) and compression}, or None
        when the backbone has extra zero modes.
    """
    net = contact_network(p)
    try:
        resp = strain_responses(p, net=net)
    except SingularResponseError:
        return None
    shear = [contact_displacements(p, net, r) for k, r in resp.items() if k.startswith("shear_")]
    shear_na = [contact_displacements(p, net, r, affine=False) for k, r in resp.items() if k.startswith("shear_")]
    comp = contact_displacements(p, net, resp["compression"], sign=-1.0)
    a_s = np.concatenate([c.angle for c in shear])
    out = {"z": net.z, "dz_iso": 2.0 * net.isostatic_excess / max(p.n - net.n_rattlers, 1),
           "ndz_iso": 2.0 * net.isostatic_excess,
           "u_par_shear": float(np.mean(np.abs(np.concatenate([c.u_par for c in shear])))),
           "u_perp_shear": float(np.mean(np.concatenate([c.u_perp for c in shear]))),
           "w_shear": float(np.median(np.abs(a_s - np.pi / 2))),
           "u_par_compression": float(np.mean(np.abs(comp.u_par))),
           "u_perp_compression": float(np.mean(comp.u_perp)),
           "w_compression": float(np.median(np.abs(comp.angle - np.pi / 2))),
           "u_perp_shear_nonaffine": float(np.mean(np.concatenate([c.u_perp for c in shear_na])))}
    hs, _ = np.histogram(a_s, EDGES)
    hc, _ = np.histogram(comp.angle, EDGES)
    out.update({f"hs{b}": float(hs[b]) for b in range(ANGLE_BINS)})
    out.update({f"hc{b}": float(hc[b]) for b in range(ANGLE_BINS)})
    return out


def analyze(packings: dict, settings: dict, n_boot: int = 1000,
            rejammed: dict | None = None) -> tuple[xr.Dataset, list[dict]]:
    """P(alpha), typical displacements and widths against Delta phi per system, with their fits.

    Args:
        packings: system -> {Delta phi: [(seed, Packing), ...]} (2D Hertzian).
        settings: the ``p_alpha`` config block: min_dphi_n2 and max_dphi (bulk fit window) and its
            alternative_windows (the systematic of every slope, :mod:`.windows`);
            z_show, the mean z whose closest Delta phi are shown (the smallest also picks the
            Delta phi of the shear-peak check).
        n_boot: bootstrap replicas over packings.
        rejammed: system -> the re-jammed rungs' packings (``io.ensemble.rejammed_by_target``; None
            or absent: not re-jammed), the third selection rule of the systematic.
    Returns: (dataset over system, delta_phi, angle: the :data:`SCALARS`, p_alpha_shear and
        p_alpha_compression (rad^-1), shown, in_fit, fitted slopes and exponents (1); checks
        p_alpha_width_slope, p_alpha_shear_peak and the four u exponents per system).
    """
    keys = SCALARS + tuple(f"h{s}{b}" for s in "sc" for b in range(ANGLE_BINS))
    centres = 0.5 * (EDGES[1:] + EDGES[:-1])
    checks, parts = [], []
    for system, by_t in packings.items():
        rows, singular = per_packing_rows(by_t, per_packing)
        p0 = next(iter(by_t.values()))[0][1]
        n, d, alpha = p0.n, p0.dim, p0.alpha
        targets, seeds, tab, dropped = seed_table(rows, keys)
        fit = fit_mask(targets, n, float(settings["min_dphi_n2"]), float(settings["max_dphi"]))
        zmean = tab["z"].mean(0)
        shown = [int(np.argmin(np.abs(zmean - zt))) for zt in settings["z_show"]]
        peak_t = shown[int(np.argmin(settings["z_show"]))]
        hs = np.stack([tab[f"hs{b}"] for b in range(ANGLE_BINS)], axis=-1)     # (S, T, bins)
        hc = np.stack([tab[f"hc{b}"] for b in range(ANGLE_BINS)], axis=-1)
        sc = np.stack([tab[k] for k in SCALARS], axis=-1)
        qi = {k: i for i, k in enumerate(SCALARS)}
        S = len(seeds)
        flat = np.concatenate([sc.reshape(S, -1), hs[:, peak_t, :]], axis=1)   # rows = packings
        nsc = sc.shape[1] * sc.shape[2]

        U = ("u_par_shear", "u_perp_shear_nonaffine", "u_par_compression", "u_perp_compression")

        def stat(t, fit=fit):
            m = t[:, :nsc].reshape(-1, sc.shape[1], sc.shape[2]).mean(0)
            dz = m[:, qi["dz_iso"]]
            peak = centres[int(np.argmax(t[:, nsc:].sum(0)))]
            u_dphi = [slope(targets[fit], m[fit, qi[k]]) for k in U]
            return np.array([slope(dz[fit], m[fit, qi["w_shear"]]), peak] + u_dphi
                            + [slope(dz[fit], m[fit, qi["w_compression"]]), u_dphi[3] - u_dphi[1],
                               slope(m[fit, qi["z"]] - 2 * d, m[fit, qi["w_shear"]])]
                            + [slope(dz[fit], m[fit, qi[k]]) for k in U]
                            + [slope(targets[fit], m[fit, qi["u_perp_shear"]]), slope(dz[fit], m[fit, qi["u_perp_shear"]])])

        est, lo, hi, _ = bootstrap_joint(flat, stat, n_boot)
        def flat_full(r):
            fa = seed_table(r, keys, complete=False)[2]
            return np.concatenate([np.stack([fa[k] for k in SCALARS], axis=-1).reshape(len(fa["z"]), -1),
                                   np.stack([fa[f"hs{b}"] for b in range(ANGLE_BINS)], axis=-1)[:, peak_t, :]], axis=1)
        rj_rows, _ = rejam_rows(rows, (rejammed or {}).get(system), per_packing)
        selection = selection_shift(stat, flat_full(rows), est, flat_full(rj_rows) if rj_rows is not None else None)
        names = ["width_slope", "peak", "u_par_shear", "u_perp_shear", "u_par_compression", "u_perp_compression",
                 "width_slope_compression", "u_perp_difference"]
        alt = windows.evaluate(settings["alternative_windows"],
                               lambda w: fit_mask(targets, n, float(w["min_dphi_n2"]), float(w["max_dphi"])),
                               targets, lambda f: dict(zip(names, stat(flat, f))), central=fit)
        regime = {"system": system, "dim": d, "alpha": alpha, "N": n, "packings": S,
                  "packings_dropped": dropped + singular, "selection": SELECTION_RULE,
                  "rejammed_packings": None if rj_rows is None else
                  int(sum(len(v) for v in rj_rows.values()) - sum(len(v) for v in rows.values())),
                  "fit_delta_phi": [float(targets[fit].min()), float(targets[fit].max())],
                  "fit_rule": f"Delta phi N^2 >= {settings['min_dphi_n2']:g} and Delta phi <= "
                              f"{settings['max_dphi']:g}"}
        checks.append(make_check("p_alpha_width_slope", float(est[0]), float(lo[0]), float(hi[0]), regime,
                                 "log-log slope of w = <median |alpha - pi/2|> (shear) against Delta Z = "
                                 f"z - z_iso(N'); against z - 2d {est[8]:.3f}; the compression slope is "
                                 f"{est[6]:.3f} [{lo[6]:.3f}, {hi[6]:.3f}]",
                                 **windows.check_terms(alt, "width_slope", float(est[0])),
                                 systematic={"selection": float(selection[0])}))
        checks.append(make_check("p_alpha_shear_peak", float(est[1]), float(lo[1]), float(hi[1]),
                                 dict(regime, delta_phi=float(targets[peak_t]), z=float(zmean[peak_t])),
                                 f"centre of the highest of {ANGLE_BINS} bins of the pooled shear P(alpha)"))
        for k, key in enumerate(("u_par_shear_exponent", "u_perp_shear_exponent", "u_par_compression_exponent",
                                 "u_perp_compression_exponent")):
            full = (f"; u_perp with the affine part: {est[13]:.3f} [{lo[13]:.3f}, {hi[13]:.3f}] against Delta phi, "
                    f"{est[14]:.3f} against Delta Z") if key == "u_perp_shear_exponent" else ""
            checks.append(make_check(key, float(est[2 + k]), float(lo[2 + k]), float(hi[2 + k]), regime,
                                     "log-log slope against Delta phi of the mean over contacts, per unit strain"
                                     + (" (u_perp: its non-affine part)" if key == "u_perp_shear_exponent" else "")
                                     + f"; against Delta Z: {est[9 + k]:.3f} [{lo[9 + k]:.3f}, {hi[9 + k]:.3f}]" + full,
                                     **windows.check_terms(alt, names[2 + k], float(est[2 + k])),
                                     systematic={"selection": float(selection[2 + k])}))
        checks.append(make_check("u_perp_compression_shear_difference", float(est[7]), float(lo[7]), float(hi[7]),
                                 regime, "u_perp exponent under compression minus under shear, same packings "
                                 "(bootstrap over packings keeps the pairing)",
                                 **windows.check_terms(alt, "u_perp_difference", float(est[7])),
                                 systematic={"selection": float(selection[7])}))
        m = sc.mean(0)

        def pdf(h):
            tot = h.sum(0)
            return tot / (tot.sum(axis=-1, keepdims=True) * np.diff(EDGES))

        v = {k: (("delta_phi",), m[:, qi[k]], {"long_name": k.replace("_", " "),
                                                  "units": "1" if k.startswith(("z", "w", "dz", "ndz"))
                                                  else "d_small per unit strain"}) for k in SCALARS}
        v["p_alpha_shear"] = (("delta_phi", "angle"), pdf(hs), {"long_name": "P(alpha) under simple shear",
                                                                "units": "rad^-1"})
        v["p_alpha_compression"] = (("delta_phi", "angle"), pdf(hc), {"long_name": "P(alpha) under compression",
                                                                      "units": "rad^-1"})
        v["shown"] = (("delta_phi",), np.isin(np.arange(len(targets)), shown).astype(np.int8),
                      {"long_name": "Delta phi shown in the figure (z closest to z_show)", "units": "1"})
        v["in_fit"] = (("delta_phi",), fit.astype(np.int8), {"long_name": "point used in the fits", "units": "1"})
        for k, name in enumerate(("w_slope", "shear_peak", "u_par_shear_exponent", "u_perp_shear_exponent",
                                  "u_par_compression_exponent", "u_perp_compression_exponent",
                                  "w_compression_slope", "u_perp_compression_shear_difference", "w_slope_z_minus_2d",
                                  "u_par_shear_dz_exponent", "u_perp_shear_dz_exponent",
                                  "u_par_compression_dz_exponent", "u_perp_compression_dz_exponent",
                                  "u_perp_shear_full_exponent", "u_perp_shear_full_dz_exponent")):
            v[name] = ((), est[k], {"long_name": name.replace("_", " "), "units": "1"})
        v["n_packings"] = ((), S, {"long_name": "packings averaged", "units": "1"})
        v["N"] = ((), n, {"long_name": "number of particles", "units": "1"})
        parts.append(xr.Dataset(v, coords={"delta_phi": targets, "angle": centres}).expand_dims(system=[system]))
    ds = xr.merge(parts, join="outer", compat="no_conflicts")
    ds["delta_phi"].attrs.update(long_name="excess packing fraction phi - phi_c", units="1")
    ds["angle"].attrs.update(long_name="displacement angle alpha (bin centre)", units="rad")
    return ds, checks


def analyze_relaxed(packings: dict, settings: dict, n_boot: int = 1000) -> tuple[xr.Dataset, list[dict]]:
    """The shear observables on shear-stabilized packings (relaxed cell at fixed pressure): w, u_par
    and u_perp under shear against Delta Z, on the window N' Delta Z >= ``min_dz_n``, p <= ``max_pressure``.

    Args:
        packings: system -> {P0: [(seed, Packing), ...]} (2D Hertzian, relaxed cells).
        settings: the ``p_alpha.relaxed`` config block (min_dz_n, max_pressure, window_reason,
            alternative_windows).
        n_boot: bootstrap replicas over packings.
    Returns: (dataset over system, pressure: relaxed_<scalar> means and the fitted slopes (1);
        checks p_alpha_relaxed_width_slope, u_par_shear_relaxed_dz_exponent, u_perp_shear_relaxed_dz_exponent).
    """
    from .moduli_relaxed import DZ_DEFINITION, bulk_mask

    checks, parts = [], []
    names = ("width_slope", "u_par", "u_perp")
    keys = ("p_alpha_relaxed_width_slope", "u_par_shear_relaxed_dz_exponent", "u_perp_shear_relaxed_dz_exponent")
    qi = {k: i for i, k in enumerate(SCALARS)}
    for system, by_t in packings.items():
        rows, singular = per_packing_rows(by_t, per_packing)
        p0 = next(iter(by_t.values()))[0][1]
        n, d, alpha = p0.n, p0.dim, p0.alpha
        targets, seeds, tab, dropped = seed_table(rows, SCALARS)
        sc = np.stack([tab[k] for k in SCALARS], axis=-1)
        ndz = sc.mean(0)[:, qi["ndz_iso"]]
        fit = bulk_mask(targets, ndz, float(settings["min_dz_n"]), float(settings["max_pressure"]))

        def stat(t, fit=fit):
            m = t.mean(0)
            dz = m[fit, qi["dz_iso"]]
            return np.array([slope(dz, m[fit, qi["w_shear"]]), slope(dz, m[fit, qi["u_par_shear"]]),
                             slope(dz, m[fit, qi["u_perp_shear_nonaffine"]]), slope(dz, m[fit, qi["u_perp_shear"]])])

        est, lo, hi, _ = bootstrap_joint(sc, stat, n_boot)
        fa = seed_table(rows, SCALARS, complete=False)[2]
        selection = selection_shift(stat, np.stack([fa[k] for k in SCALARS], axis=-1), est)
        alt = windows.evaluate(settings["alternative_windows"],
                               lambda w: bulk_mask(targets, ndz, float(w["min_dz_n"]), float(w["max_pressure"])),
                               targets, lambda f: dict(zip(names, stat(sc, f))), central=fit)
        regime = {"system": system, "dim": d, "alpha": alpha, "N": n, "packings": int(len(seeds)),
                  "packings_dropped": dropped + singular, "protocol": "pressure_relaxed (shear-stabilized, relaxed cell)",
                  "selection": SELECTION_RULE,
                  "fit_pressure": [float(targets[fit].min()), float(targets[fit].max())] if fit.any() else None,
                  "fit_rule": f"N' Delta Z >= {settings['min_dz_n']:g} and p <= {settings['max_pressure']:g}",
                  "window_reason": settings["window_reason"], "dz_definition": DZ_DEFINITION.format(floor=d * (d + 1) - 2)}
        for k, (key, name) in enumerate(zip(keys, names)):
            full = (f"; u_perp of the non-affine part (with the affine part: {est[3]:.3f} [{lo[3]:.3f}, {hi[3]:.3f}])"
                    if name == "u_perp" else "")
            checks.append(make_check(key, float(est[k]), float(lo[k]), float(hi[k]), regime,
                                     "log-log slope against Delta Z = <z - z_iso(N')> of the mean over contacts "
                                     "(w: median |alpha - pi/2|), simple shears xy and yx pooled; bootstrap over packings"
                                     + full,
                                     **windows.check_terms(alt, name, float(est[k])),
                                     systematic={"selection": float(selection[k])},
                                     report_reason=few_points_reason(int(fit.sum()))))
        m = sc.mean(0)
        v = {f"relaxed_{k}": (("pressure",), m[:, qi[k]],
                              {"long_name": f"{k.replace('_', ' ')} (relaxed cell)",
                               "units": "1" if k.startswith(("z", "w", "dz", "ndz")) else "d_small per unit strain"})
             for k in SCALARS}
        v["relaxed_in_fit"] = (("pressure",), fit.astype(np.int8), {"long_name": "point in the relaxed-cell fits",
                                                                   "units": "1"})
        for k, name in enumerate(("relaxed_w_slope", "relaxed_u_par_shear_dz_exponent", "relaxed_u_perp_shear_dz_exponent")):
            v[name] = ((), est[k], {"long_name": name.replace("_", " "), "units": "1"})
        parts.append(xr.Dataset(v, coords={"pressure": targets}).expand_dims(system=[system]))
    ds = xr.merge(parts, join="outer", compat="no_conflicts")
    ds["pressure"].attrs.update(long_name="target pressure P0 of the relaxed cell", units="eps d_small^-d")
    return ds, checks
