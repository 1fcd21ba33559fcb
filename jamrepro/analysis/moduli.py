"""Figure "moduli": pressure, bulk and shear moduli, affine and relaxed, against Delta phi
(review Fig. 10; O'Hern et al. PRE 68, 011306 (2003)).

Per packing: P, K, G (mean over the simple shears xy, yx), K_affine, G_affine and z, by exact
linear response (:mod:`jamrepro.observables.moduli`).  Exponents are log-log slopes of the
ensemble means (over all packings, negative G included), in two windows:

* P, K, G_affine are set by the contact stiffness (affine-dominated) and need no Delta phi N^2
  condition; they are fitted from the smallest Delta phi up to ``affine_max_dphi``, where their
  corrections of relative order Delta phi stay small (their local slopes drift upward beyond it);
* G and G/K against Delta z need the bulk window Delta phi N^2 >= ``min_dphi_n2`` (Goodrich, Liu,
  Nagel PRL 109, 095704 (2012)), up to ``max_dphi``.

Published: P ~ Delta phi^(alpha-1), K and G_affine ~ Delta phi^(alpha-2), G ~ Delta phi^(alpha-3/2),
G/K ~ Delta z.  Packings are made at fixed (square) box, so some carry a residual shear stress
and have G < 0 near jamming (Dagois-Bohy et al. PRL 109, 095703 (2012)); their fraction is stored.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..observables.contacts import contact_network
from ..observables.hessian import SingularResponseError
from ..observables.moduli import elastic_moduli
from . import windows
from .checks import few_points_reason, make_check
from .fits import bootstrap_joint
from .tables import SELECTION_RULE, fit_mask, per_packing_rows, rejam_rows, seed_table, selection_shift, slope

QUANTITIES = ("P", "K", "G", "K_affine", "G_affine", "z", "dz_iso", "G_negative")
EXPONENT = {"P": lambda a: a - 1.0, "K": lambda a: a - 2.0, "G": lambda a: a - 1.5,
            "G_affine": lambda a: a - 2.0}
ATTRS = {"P": ("pressure", "eps d_small^-d"), "K": ("bulk modulus, relaxed", "eps d_small^-d"),
         "G": ("shear modulus, relaxed (mean over simple shears)", "eps d_small^-d"),
         "K_affine": ("bulk modulus, affine", "eps d_small^-d"),
         "G_affine": ("shear modulus, affine", "eps d_small^-d"), "z": ("contact number of non-rattlers", "1"),
         "dz_iso": ("Delta Z = z - z_iso(N'), excess over the finite-size isostatic count", "1"),
         "G_negative": ("fraction of packings with G < 0 (residual shear stress at fixed box)", "1")}


def per_packing(p) -> dict | None:
    """Moduli and z of one packing; None when its backbone has extra zero modes.

    Args:
        p: a jammed Packing.
    Returns: {"P", "K", "G", "K_affine", "G_affine" (eps/d_small^d), "z", "dz_iso" (1), "G_negative"
        (1.0 where G < 0, else 0.0)}, or None (the response raised ``SingularResponseError``).
    """
    net = contact_network(p)
    try:
        m = elastic_moduli(p, net)
    except SingularResponseError:
        return None
    return dict(m, z=net.z, dz_iso=2.0 * net.isostatic_excess / max(p.n - net.n_rattlers, 1),
                G_negative=float(m["G"] < 0))


AFFINE_LIKE = ("P", "K", "G_affine")


def analyze(packings: dict, min_dphi_n2: float = 100.0, max_dphi: float = 0.1, affine_max_dphi: float = 0.01,
            n_boot: int = 1000, observable=per_packing, alternatives=(),
            rejammed: dict | None = None) -> tuple[xr.Dataset, list[dict]]:
    """Ensemble means of the moduli against Delta phi, their exponents and G/K against Delta z.

    Windows as in the module docstring; each check's note gives the exponent fitted in the other
    window too, and the local slopes between neighbouring Delta phi are stored.

    Args:
        packings: (system, alpha) -> {Delta phi: [(seed, Packing), ...]}.
        min_dphi_n2, max_dphi: the bulk window Delta phi N^2 >= min_dphi_n2, Delta phi <= max_dphi
            (fits of G and of G/K against Delta z).
        affine_max_dphi: upper end of the window of P, K and G_affine (from the smallest Delta phi).
        n_boot: bootstrap replicas over packings.
        observable: Packing -> dict of :data:`QUANTITIES` or None (default :func:`per_packing`);
            lets a caller reuse per-packing results across calls.
        alternatives: alternative bulk windows [{"min_dphi_n2", "max_dphi", "reason"}, ...]; the
            largest shift of the G and G/K slopes over them is their measured systematic
            (:mod:`.windows`).  P, K and G_affine are identities on a fixed window: no alternatives.
        rejammed: (system, alpha) -> the re-jammed rungs' packings ({Delta phi: [(seed, Packing)]},
            ``io.ensemble.rejammed_by_target``; None or absent: the ladder was not re-jammed), the
            third selection rule of the systematic.
    Returns: (dataset over system, alpha, delta_phi (delta_phi_mid for the local slopes): means and
        standard errors of :data:`QUANTITIES` (units in :data:`ATTRS`), fitted exponents (1),
        in_fit, in_affine_fit; checks moduli_<q>_exponent_a<alpha> and moduli_GK_dz_slope_a<alpha>).
    """
    checks, parts = [], []
    for (system, alpha), by_t in packings.items():
        rows, singular = per_packing_rows(by_t, observable)
        p0 = next(iter(by_t.values()))[0][1]
        n, d = p0.n, p0.dim
        targets, seeds, tab, dropped = seed_table(rows, QUANTITIES)
        bulk = fit_mask(targets, n, min_dphi_n2, max_dphi)                # G, G/K
        affine = targets <= affine_max_dphi * (1 + 1e-9)                   # P, K, G_affine
        stack = np.stack([tab[q] for q in QUANTITIES], axis=-1)          # (seeds, targets, quantities)
        qi = {q: k for k, q in enumerate(QUANTITIES)}

        def stat(t, swap=False, bulk=bulk):
            m = t.mean(axis=0)
            out = []
            for q in EXPONENT:
                f = (q in AFFINE_LIKE) != swap
                out.append(slope(targets[affine if f else bulk], m[affine if f else bulk, qi[q]]))
            f = bulk if not swap else affine & (m[:, qi["dz_iso"]] > 0)
            out.append(slope(m[f, qi["dz_iso"]], m[f, qi["G"]] / m[f, qi["K"]]))
            return np.array(out)

        est, lo, hi, _ = bootstrap_joint(stack, stat, n_boot)
        w_est, w_lo, w_hi, _ = bootstrap_joint(stack, lambda t: stat(t, True), n_boot)
        full = seed_table(rows, QUANTITIES, complete=False)[2]
        rj_rows, rj_singular = rejam_rows(rows, (rejammed or {}).get((system, alpha)), observable)
        rj = seed_table(rj_rows, QUANTITIES, complete=False)[2] if rj_rows is not None else None
        selection = selection_shift(stat, np.stack([full[q] for q in QUANTITIES], axis=-1), est,
                                    np.stack([rj[q] for q in QUANTITIES], axis=-1) if rj is not None else None)
        names = [f"{q}_exponent" for q in EXPONENT] + ["GK_dz_slope"]
        alt = windows.evaluate(
            alternatives, lambda w: fit_mask(targets, n, float(w["min_dphi_n2"]), float(w["max_dphi"])), targets,
            lambda f: {k: v for k, v, q in zip(names, stat(stack, bulk=f), list(EXPONENT) + ["GK"])
                       if q not in AFFINE_LIKE}, central=bulk)

        def window(q):
            f = affine if q in AFFINE_LIKE else bulk
            return [float(targets[f].min()), float(targets[f].max())]

        def other_note(k, q):
            where = "in the bulk window" if q in AFFINE_LIKE else f"over Delta phi <= {affine_max_dphi:g}"
            return f"; {where} instead: {w_est[k]:.3f} [{w_lo[k]:.3f}, {w_hi[k]:.3f}]"

        regime = {"system": system, "dim": d, "alpha": alpha, "N": n, "packings": int(len(seeds)),
                  "packings_dropped": dropped + singular, "selection": SELECTION_RULE,
                  "rejammed_packings": None if rj_rows is None else
                  int(sum(len(v) for v in rj_rows.values()) - sum(len(v) for v in rows.values())),
                  "G_negative_fraction_in_window": float(tab["G_negative"][:, bulk].mean())}
        rules = {True: f"Delta phi <= {affine_max_dphi:g} (affine-dominated: no Delta phi N^2 condition)",
                 False: f"Delta phi N^2 >= {min_dphi_n2:g} and Delta phi <= {max_dphi:g} (bulk window)"}
        for k, q in enumerate(EXPONENT):
            r = dict(regime, fit_delta_phi=window(q), fit_rule=rules[q in AFFINE_LIKE])
            terms = {} if q in AFFINE_LIKE else windows.check_terms(alt, names[k], float(est[k]))
            checks.append(make_check(f"moduli_{q}_exponent_a{alpha:g}", float(est[k]), float(lo[k]), float(hi[k]),
                                     r, f"log-log slope of <{q}> against Delta phi; bootstrap over packings"
                                     + other_note(k, q), **terms, systematic={"selection": float(selection[k])},
                                     report_reason=few_points_reason(int((affine if q in AFFINE_LIKE else bulk).sum()))))
        checks.append(make_check(f"moduli_GK_dz_slope_a{alpha:g}", float(est[-1]), float(lo[-1]), float(hi[-1]),
                                 dict(regime, fit_delta_phi=window("G"), fit_rule=rules[False]),
                                 "log-log slope of <G>/<K> against Delta Z = <z - z_iso(N')>" + other_note(-1, "G"),
                                 **windows.check_terms(alt, "GK_dz_slope", float(est[-1])),
                                 systematic={"selection": float(selection[-1])},
                                 report_reason=few_points_reason(int(bulk.sum()))))
        mean, sem = stack.mean(0), stack.std(0, ddof=1) / np.sqrt(len(seeds))
        vars_ = {q: (("delta_phi",), mean[:, qi[q]], {"long_name": ATTRS[q][0], "units": ATTRS[q][1]})
                 for q in QUANTITIES}
        vars_.update({f"{q}_sem": (("delta_phi",), sem[:, qi[q]],
                                   {"long_name": f"standard error of {q} over packings", "units": ATTRS[q][1]})
                      for q in QUANTITIES})
        vars_.update({f"{q}_exponent": ((), est[k], {"long_name": f"fitted exponent of {q}", "units": "1"})
                      for k, q in enumerate(EXPONENT)})
        # published values and intervals as variables along (system, alpha), like the measured ones
        vars_.update({f"{q}_exponent_published": ((), EXPONENT[q](alpha),
                                                  {"long_name": f"published exponent of {q} at this alpha",
                                                   "units": "1"}) for q in EXPONENT})
        vars_.update({f"{q}_exponent_ci95": (("bound",), [lo[k], hi[k]],
                                             {"long_name": f"95 % bootstrap interval of the {q} exponent",
                                              "units": "1"}) for k, q in enumerate(EXPONENT)})
        vars_["GK_dz_slope"] = ((), est[-1], {"long_name": "slope of G/K against Delta z", "units": "1"})
        vars_["GK_dz_slope_ci95"] = (("bound",), [lo[-1], hi[-1]],
                                     {"long_name": "95 % bootstrap interval of the G/K slope", "units": "1"})
        with np.errstate(invalid="ignore", divide="ignore"):
            local = np.diff(np.log(mean), axis=0) / np.diff(np.log(targets))[:, None]
        vars_.update({f"{q}_local_slope": (("delta_phi_mid",), local[:, qi[q]],
                                           {"long_name": f"d log {q} / d log Delta phi between neighbours",
                                            "units": "1"}) for q in EXPONENT})
        vars_["in_fit"] = (("delta_phi",), bulk.astype(np.int8),
                           {"long_name": "point in the bulk window (fits of G, G/K)", "units": "1"})
        vars_["in_affine_fit"] = (("delta_phi",), affine.astype(np.int8),
                                  {"long_name": "point in the fits of P, K, G_affine", "units": "1"})
        vars_["n_packings"] = ((), len(seeds), {"long_name": "packings averaged", "units": "1"})
        vars_["N"] = ((), n, {"long_name": "number of particles", "units": "1"})
        parts.append(xr.Dataset(vars_, coords={"delta_phi": targets, "bound": ["low", "high"],
                                              "delta_phi_mid": np.sqrt(targets[1:] * targets[:-1])}).expand_dims(system=[system], alpha=[alpha]))
    ds = xr.merge(parts, join="outer", compat="no_conflicts")
    ds["delta_phi"].attrs.update(long_name="excess packing fraction phi - phi_c", units="1")
    ds["alpha"].attrs.update(long_name="potential exponent", units="1")
    return ds, checks
