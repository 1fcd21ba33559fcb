"""Figures "friction_zc", "generalized_isostaticity", "friction_scaling" and "friction_snapshot":
frictional discs near jamming (review Sec. 4, Figs. 16-19, 21 and the Appendix's Table 1).

Every ensemble is one (alpha, mu) of the protocol "frictional_compression" (``protocols.frictional``):
a quasi-static compression from a dilute random state through a pressure ladder, the same seeds for
every mu, so tables are (seed, mu, pressure) and bootstraps resample seeds whole (paired across mu).
Only packings that reached their target and are static by every criterion enter; how many were left
out is recorded.  z is counted on the backbone with the frictional rattler rule (< 2 contacts), at
mu = 0 with the frictionless one (< 3: a frictionless disc needs three contacts).

z_J(mu) is the P -> 0 limit of the frictional counterpart of the finite-size collapse (Goodrich 2012):
Delta Z_mu = z - z_iso(N') = A P^beta + B / N', with z_iso(N') = (3N' - 1)/N' for mu > 0 and
2(2N' - 1)/N' for mu = 0 (the isostatic counts every static packing respects), one beta free for
every mu; so z_J(N) = z_iso(N') + B/N' at the lowest pressure's N'.  The same fit with beta fixed at
the law's value (1/3 Hertz, 1/2 linear: z - z_J ~ Delta phi^(1/2), P ~ Delta phi^(alpha-1)) is the
estimator alternative that enters the systematic.  phi_J(mu) is the limit of phi = phi_J + c P^(1/(alpha-1)).
"""
from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from .checks import largest_shift, make_check
from .fits import bootstrap_joint
from .tables import slope

#: the force and torque imbalance |A f| / |f| above which a packing's contact forces are no self-stress
#: (a static packing has ~1e-10; a sign error in the equilibrium matrix gives O(1))
RESIDUAL_MAX = 1e-6
RATTLER_RULE = "fewer than 2 force-carrying contacts, removed iteratively (mu = 0: fewer than 3)"
PROTOCOL = ("frictional_compression: random start at phi = 0.70, affine steps <= 2e-3 (cut tenfold after an "
            "overshoot, grown 1.5x after a static trial), FIRE-damped relaxation of translations, rotations and "
            "tangential springs at fixed box, decompression to within 5 % of each target")


#: long names and units of the coordinates the frictional datasets use
COORDS = {"seed": ("random seed of the start", "1"), "mu": ("friction coefficient", "1"),
          "pressure": ("target pressure", "eps/d_small^2"), "mu_friction": ("friction coefficient (mu > 0)", "1"),
          "mu_hertz": ("friction coefficient, Hertzian ensembles", "1"),
          "mu_linear": ("friction coefficient, linear ensembles", "1"),
          "seed_hertz": ("random seed, Hertzian ensembles", "1"), "seed_linear": ("random seed, linear ensembles", "1"),
          "seed_slow": ("random seed, slow preparation (the first seeds of the other ensembles)", "1")}


def _labelled(data: xr.Dataset) -> xr.Dataset:
    """``data`` with long names and units on every coordinate of :data:`COORDS` it has."""
    for c in data.coords:
        if c in COORDS:
            data[c].attrs.update(long_name=COORDS[c][0], units=COORDS[c][1])
    return data


def law_beta(alpha: float) -> float:
    """The P exponent of z - z_J for the normal law F_n ~ delta^(alpha - 1): (1/2)/(alpha - 1).

    Args: alpha, the normal law's exponent (> 1).
    """
    return 0.5 / (alpha - 1.0)


def isostatic_count(n_prime: np.ndarray, mu: float) -> np.ndarray:
    """The finite-N' isostatic contact number of 2D discs in a periodic box: with friction 2 N_c force
    components balance 3N' degrees of freedom less the 2 translations, plus one for the pressure, so
    z = (3N' - 1)/N'; without, N_c = 2(N' - 1) + 1, z = 2(2N' - 1)/N' (Goodrich 2012's count).

    Args: n_prime, backbone particle counts (any shape); mu, the friction coefficient (0: frictionless).
    """
    n_prime = np.asarray(n_prime, float)
    return (3.0 * n_prime - 1.0) / n_prime if mu > 0 else 2.0 * (2.0 * n_prime - 1.0) / n_prime


def _table(ds: xr.Dataset, var: str, seeds: np.ndarray, pressures: np.ndarray) -> np.ndarray:
    """(seed, pressure) table of ``var`` over usable packings (NaN where a packing is left out)."""
    out = np.full((seeds.size, pressures.size), np.nan)
    ok = (ds["reached"].values == 1) & (ds["static"].values == 1)
    s = ds["seed"].values
    t = ds["target_pressure"].values
    v = ds[var].values
    for k in np.flatnonzero(ok):
        a = np.searchsorted(seeds, s[k])
        b = int(np.argmin(np.abs(np.log(pressures / t[k]))))
        if a < seeds.size and seeds[a] == s[k]:
            out[a, b] = v[k]
    return out


def tables(ens: dict, meta: dict, pressures, var_of=None) -> dict:
    """Per-ensemble (seed, pressure) tables of z, phi, P, n_m and the rest.

    Args: ens, label -> merged friction ensemble; meta, label -> (alpha, mu); pressures, the ladder;
    var_of, optional label -> {name: variable} overrides (z at mu = 0 uses the frictionless rule).
    Returns: {label: {name: (S, T) array}}, the common seeds, and the count of packings left out.
    """
    pressures = np.asarray(pressures, float)
    seeds = np.unique(np.concatenate([ds["seed"].values for ds in ens.values()]))
    out = {}
    left_out = 0
    names = ("z", "phi", "pressure", "n_m", "n_prime", "n_contacts", "n_mobilized", "isostatic_excess",
             "rank_frictional", "rank_generalized", "rank_frictionless", "K_elastic", "G_elastic", "K_slipping",
             "G_slipping", "z_frictionless_rule", "equilibrium_residual", "n_prime_frictionless_rule")
    for label, ds in ens.items():
        alpha, mu = meta[label]
        tab = {n: _table(ds, n, seeds, pressures) for n in names}
        if mu == 0.0:
            tab["z"] = tab["z_frictionless_rule"]
            tab["n_prime"] = tab["n_prime_frictionless_rule"]
        out[label] = tab
        left_out += int(np.sum((ds["reached"].values != 1) | (ds["static"].values != 1)))
    return out, seeds, left_out


def limit_fit(P: np.ndarray, y: np.ndarray, beta: float, floor: float | None = None) -> tuple[float, float]:
    """(y_0, c) of y = y_0 + c P^beta by least squares over the finite entries (NaN if < 2 points),
    with y_0 >= floor where a floor is given (the bound active: y_0 = floor, c refitted alone).

    Args: P (T,) pressures; y (T,) values; beta, the exponent; floor, a lower bound of y_0 that
    every sample respects (e.g. 0 for Delta Z_mu: no static packing lies below its count) or None.
    """
    ok = np.isfinite(y)
    if ok.sum() < 2:
        return np.nan, np.nan
    x = P[ok] ** beta
    coef, *_ = np.linalg.lstsq(np.stack([np.ones(ok.sum()), x], axis=1), y[ok], rcond=None)
    if floor is not None and coef[0] < floor:
        return float(floor), float(np.dot(y[ok] - floor, x) / np.dot(x, x))
    return float(coef[0]), float(coef[1])


def _mean(t: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore"):
        return np.nanmean(t, axis=0) if np.any(np.isfinite(t)) else np.full(t.shape[1], np.nan)


def _limits(stack: np.ndarray, P: np.ndarray, mask: np.ndarray, beta: np.ndarray,
            floor: float | None = None) -> np.ndarray:
    """P -> 0 limits of every mu of a (S, M, T) stack over the pressures in ``mask``; beta (M,);
    floor as :func:`limit_fit`."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        m = np.nanmean(stack, axis=0)
    return np.array([limit_fit(P[mask], m[k, mask], beta[k], floor)[0] for k in range(m.shape[0])])


def _finite_pressures(stack: np.ndarray) -> np.ndarray:
    """(T,) bool: the pressures where the seed mean of every mu of a (S, [M,] T) stack is finite."""
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        m = np.nanmean(stack, axis=0)
    return np.all(np.isfinite(m.reshape(-1, m.shape[-1])), axis=0)


def _mean_step(ds) -> float | None:
    """The mean affine compression step in phi over every target of an ensemble (None where it was
    made before the step was recorded)."""
    if "mean_phi_step" not in ds:
        return None
    v = ds["mean_phi_step"].values
    return float(np.mean(v[np.isfinite(v)])) if np.isfinite(v).any() else None


def _windowed(settings: dict, P: np.ndarray, estimate, central: np.ndarray, key: str, finite: np.ndarray):
    """Point estimates on each alternative pressure window: (window records, the estimates of those
    that count; the systematic is :func:`~.checks.largest_shift` of them, NaN where one is not finite).

    Args: settings (alternative_windows); P (T,) pressures; estimate, mask -> value; central, the
    central window (T,) bool; key, the record's name for the value; finite, (T,) the pressures
    with data (:func:`_finite_pressures`): a window's points are the pressures it holds with data,
    and it counts toward the systematic with >= 3 of them and a set other than the central one's.
    """
    recs, shifts = [], []
    for w in settings.get("alternative_windows", []):
        mask = (P <= w["max_pressure"] * (1 + 1e-9)) & (P >= w.get("min_pressure", 0.0) * (1 - 1e-9))
        pts = int((mask & finite).sum())
        used = pts >= 3 and not np.array_equal(mask & finite, central & finite)
        val = float(estimate(mask)) if pts >= 2 else np.nan
        recs.append({**w, key: val, "points": pts, "used": bool(used)})   # a NaN here leaves the part unmeasured
        if recs[-1]["used"]:
            shifts.append(val)
    return recs, shifts


def _increases(est: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float:
    """Adjacent pairs (in increasing mu) where the next value's interval lies wholly above the last's
    (NaN where any value or interval is missing: a count over missing data must not pass)."""
    if not (np.all(np.isfinite(est)) and np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        return np.nan
    return float(sum(lo[k + 1] > hi[k] for k in range(est.size - 1)))


def analyze_zc(ens: dict, meta: dict, settings: dict, n_boot: int, pressures) -> tuple[xr.Dataset, list[dict]]:
    """Figure friction_zc (review Fig. 17a): z_J and phi_J against mu.

    Args: ens, label -> merged ensemble; meta, label -> (alpha, mu) (one alpha); settings, the
    ``friction_zc`` block (fit_max_pressure, alternative_windows, small_mu, large_mu); n_boot;
    pressures, the ladder.  Returns: (dataset over mu, pressure, seed; checks friction_zj_small_mu,
    friction_zj_large_mu, friction_zj_increases, friction_phij_increases).
    """
    labels = sorted(ens, key=lambda k: meta[k][1])
    alpha = meta[labels[0]][0]
    mus = np.array([meta[k][1] for k in labels])
    P = np.asarray(pressures, float)
    tabs, seeds, left_out = tables({k: ens[k] for k in labels}, meta, P)
    z = np.stack([tabs[k]["z"] for k in labels], axis=1)          # (S, M, T)
    phi = np.stack([tabs[k]["phi"] for k in labels], axis=1)
    n_prime = np.stack([tabs[k]["n_prime"] for k in labels], axis=1)
    dz = np.stack([z[:, k] - isostatic_count(n_prime[:, k], u) for k, u in enumerate(mus)], axis=1)
    mask = P <= settings["fit_max_pressure"] * (1 + 1e-9)
    b_law = np.full(mus.size, law_beta(alpha))
    bphi = np.full(mus.size, 1.0 / (alpha - 1.0))
    lowest = int(np.argmin(P))

    def z_limits(dz_t, n_t, w, law=False, floor=0.0):
        """z_J per mu: z_iso(N' at the lowest P) + the P -> 0 limit of Delta Z_mu = A P^beta + B/N',
        B/N' >= floor (0: every static packing holds at least its count; None: unconstrained)."""
        beta = b_law if law else np.full(mus.size, _free_beta(dz_t, P, w))
        with np.errstate(invalid="ignore"):
            n_low = np.nanmean(n_t[:, :, lowest], axis=0)
        count = np.array([isostatic_count(n, u) for n, u in zip(n_low, mus)])
        return count + _limits(dz_t, P, w, beta, floor)

    def stat(t):
        return np.concatenate([z_limits(t[:, 0], t[:, 2], mask), _limits(t[:, 1], P, mask, bphi),
                               z_limits(t[:, 0], t[:, 2], mask, floor=None)])

    both = np.stack([dz, phi, n_prime], axis=1)                     # (S, 3, M, T)
    est, lo, hi, _ = bootstrap_joint(both, stat, n_boot)
    m = mus.size
    zj, zlo, zhi = est[:m], lo[:m], hi[:m]
    pj, plo, phi_hi = est[m:2 * m], lo[m:2 * m], hi[m:2 * m]
    zf, zflo, zfhi = est[2 * m:], lo[2 * m:], hi[2 * m:]         # B/N' unconstrained: the bound check's data
    zj_law = z_limits(dz, n_prime, mask, law=True)
    beta_free = _free_beta(dz, P, mask)
    regime = {"system": "2d-bi frictional discs", "dim": 2, "alpha": alpha, "N": int(ens[labels[0]].sizes["particle"]),
              "packings_per_mu": int(seeds.size), "fit": "Delta Z_mu = z - z_iso(N') = A P^beta + B/N' with B >= 0 (no static packing lies "
              "below its count; where the free fit's B < 0 the bound is active and A is refitted alone), one free beta "
              f"for every mu (here {beta_free:.3f}), over P <= {settings['fit_max_pressure']:g}; estimator alternatives: "
              f"beta = {law_beta(alpha):.4g} (the law's) and B unconstrained", "rattlers": RATTLER_RULE, "protocol": PROTOCOL,
              "packings_left_out": left_out}
    checks = []
    k0, k1 = int(np.flatnonzero(mus == 0.0)[0]), int(np.argmin(np.abs(np.log(np.maximum(mus, 1e-300) / settings["small_mu"]))))

    def diff_stat(t):
        lim = z_limits(t[:, 0], t[:, 1], mask)
        return lim[k1] - lim[k0]
    zn = np.stack([dz, n_prime], axis=1)
    d_est, d_lo, d_hi, _ = bootstrap_joint(zn, diff_stat, n_boot)
    recs, shifts = _windowed(settings, P, lambda w: np.subtract(*z_limits(dz, n_prime, w)[[k1, k0]]), mask, "difference",
                             _finite_pressures(dz[:, [k0, k1]]))
    sys_d = float(largest_shift(d_est, shifts))
    # estimator alternatives: the law's beta, and B unconstrained (the choice of the bound enters the budget)
    est_d = float(largest_shift(d_est, [zj_law[k1] - zj_law[k0], zf[k1] - zf[k0]]))
    checks.append(make_check("friction_zj_small_mu", float(d_est), float(d_lo), float(d_hi),
                             {**regime, "mu": float(mus[k1]), "reference_mu": 0.0}, tol_systematic=sys_d, windows=recs,
                             systematic={"estimator": est_d},
                             note=f"z_J(mu={mus[k1]:g}) = {zj[k1]:.4f} [{zlo[k1]:.4f}, {zhi[k1]:.4f}], z_c(mu=0) = "
                                  f"{zj[k0]:.4f} [{zlo[k0]:.4f}, {zhi[k0]:.4f}]; paired seeds; with the law's beta "
                                  f"{zj_law[k1] - zj_law[k0]:.4f}, with B unconstrained {zf[k1] - zf[k0]:.4f}"))
    kl = int(np.argmin(np.abs(np.log(np.maximum(mus, 1e-300) / settings["large_mu"]))))
    recs, shifts = _windowed(settings, P, lambda w: z_limits(dz, n_prime, w)[kl], mask, "z_J",
                             _finite_pressures(dz[:, kl]))
    with np.errstate(invalid="ignore"):
        z_low = np.nanmean(z[:, :, int(np.argmin(P))], axis=0)
        n_low = np.nanmean(np.stack([tabs[k]["n_prime"] for k in labels], axis=1)[:, :, int(np.argmin(P))], axis=0)
    checks.append(make_check("friction_zj_large_mu", float(zj[kl]), float(zlo[kl]), float(zhi[kl]),
                             {**regime, "mu": float(mus[kl])},
                             tol_systematic=float(largest_shift(zj[kl], shifts)), windows=recs,
                             systematic={"estimator": float(largest_shift(zj[kl], [zj_law[kl], zf[kl]]))},
                             note=f"with the law's beta {zj_law[kl]:.4f}, with B unconstrained {zf[kl]:.4f}; "
                                  f"z at the lowest pressure {P.min():g}: {z_low[kl]:.4f} against the finite-N' "
                                  f"isostatic count {(3.0 * n_low[kl] - 1.0) / n_low[kl]:.4f} "
                                  "(friction_zj_isostatic_bound)"))
    # the finite-N' isostatic counts z_J cannot lie below: frictionless 2(2N' - 1)/N', frictional (3N' - 1)/N'
    bound = np.where(mus == 0.0, 2.0 * (2.0 * n_low - 1.0) / n_low, (3.0 * n_low - 1.0) / n_low)
    below = [f"{u:g}: {v:.4f} [{a:.4f}, {b:.4f}] < {c:.4f}" for u, v, a, b, c in zip(mus, zf, zflo, zfhi, bound) if b < c]
    n_below = float(len(below)) if np.all(np.isfinite(zfhi)) else np.nan
    checks.append(make_check("friction_zj_isostatic_bound", n_below, n_below, n_below,
                             {**regime, "mu": list(mus), "fit": regime["fit"] + "; here B unconstrained (with B >= 0 "
                              "the bound would hold by construction)"},
                             note="z_J (B unconstrained) whose whole interval lies below the finite-N' isostatic count: " +
                                  ("; ".join(below) or "none") + f"; z at P = {P.min():g}: " +
                                  ", ".join(f"{u:g}: {v:.4f}" for u, v in zip(mus, z_low))))
    nz, nphi = _increases(zj, zlo, zhi), _increases(pj, plo, phi_hi)
    checks.append(make_check("friction_zj_increases", float(nz), float(nz), float(nz), {**regime, "mu": list(mus)},
                             note="z_J over mu: " + ", ".join(f"{u:g}: {v:.3f}" for u, v in zip(mus, zj))))
    checks.append(make_check("friction_phij_increases", float(nphi), float(nphi), float(nphi),
                             {**regime, "mu": list(mus)},
                             note="phi_J over mu: " + ", ".join(f"{u:g}: {v:.4f}" for u, v in zip(mus, pj))))
    data = xr.Dataset(
        {"z": (("seed", "mu", "pressure"), z, {"long_name": "backbone contact number", "units": "1"}),
         "phi": (("seed", "mu", "pressure"), phi, {"long_name": "packing fraction, rattlers included", "units": "1"}),
         "delta_z_mu": (("seed", "mu", "pressure"), dz,
                        {"long_name": "Delta Z_mu = z - z_iso(N'), the contacts above the finite-N' isostatic count",
                         "units": "1"}),
         "z_j": (("mu",), zj, {"long_name": "z_J, the P -> 0 limit of z_iso(N') + Delta Z_mu", "units": "1"}),
         "z_j_unconstrained": (("mu",), zf, {"long_name": "z_J with B/N' unconstrained (may fall below the count)",
                                              "units": "1"}),
         "z_j_unconstrained_ci95": (("mu", "bound"), np.stack([zflo, zfhi], axis=-1),
                                    {"long_name": "95 % bootstrap interval of z_j_unconstrained", "units": "1"}),
         "z_j_law_beta": (("mu",), zj_law, {"long_name": "z_J with beta fixed at the law's value (estimator "
                                                         "alternative)", "units": "1"}),
         "z_j_low": (("mu",), zlo, {"long_name": "z_J, 2.5 % bootstrap quantile", "units": "1"}),
         "z_j_high": (("mu",), zhi, {"long_name": "z_J, 97.5 % bootstrap quantile", "units": "1"}),
         "phi_j": (("mu",), pj, {"long_name": "phi_J, the P -> 0 limit of phi", "units": "1"}),
         "phi_j_low": (("mu",), plo, {"long_name": "phi_J, 2.5 % bootstrap quantile", "units": "1"}),
         "phi_j_high": (("mu",), phi_hi, {"long_name": "phi_J, 97.5 % bootstrap quantile", "units": "1"}),
         "in_fit": (("pressure",), mask, {"long_name": "pressure inside the P -> 0 fit window", "units": "1"}),
         "z_lowest_pressure": (("mu",), z_low, {"long_name": "seed-mean z at the lowest pressure", "units": "1"}),
         "published_mu": (("published_point",), [0.1, 0.5, 1.0],
                          {"long_name": "mu of the published 2D z_J points (approximate)", "units": "1"}),
         "published_z_j": (("published_point",), [3.5, 3.2, 3.1],
                           {"long_name": "published 2D z_J(mu), approximate (Somfai 2007; Shundyak 2007; status M?)",
                            "units": "1"})},
        coords={"seed": seeds, "mu": mus, "pressure": P, "bound": ["low", "high"]})
    data.attrs.update(protocol=PROTOCOL, rattler_rule=RATTLER_RULE, alpha=alpha, beta_free=beta_free)
    return _labelled(data), checks


def analyze_gi(ens: dict, meta: dict, settings: dict, n_boot: int, pressures,
               slow: tuple[dict, dict] | None = None) -> tuple[xr.Dataset, list[dict]]:
    """Figure generalized_isostaticity (review Fig. 18, Appendix Table 1): n_m against z per mu and
    pressure, the line n_m = z - 3, and the equilibrium matrix's ranks.

    Args as :func:`analyze_zc`; settings, the ``generalized_isostaticity`` block (reference_mu, the
    P -> 0 fit); slow, (ensembles, meta) of the slow preparation on the same seeds (None: none).
    Returns: (dataset over mu, pressure, seed; checks friction_gi_violations,
    friction_self_stress_missing, friction_gi_distance (this protocol's P -> 0 distance to the line,
    a report when a slow preparation exists), friction_gi_distance_slow (the like-with-like
    comparison: Shundyak's slowly compressed packings) and friction_gi_slow_shift (paired, report)).
    """
    labels = sorted(ens, key=lambda k: meta[k][1])
    alpha = meta[labels[0]][0]
    mus = np.array([meta[k][1] for k in labels])
    P = np.asarray(pressures, float)
    tabs, seeds, left_out = tables({k: ens[k] for k in labels}, meta, P)

    def stack(name):
        return np.stack([tabs[k][name] for k in labels], axis=1)
    z, nm = stack("z"), stack("n_m")
    excess = stack("isostatic_excess")
    n1, nc, nmob = stack("n_prime"), stack("n_contacts"), stack("n_mobilized")
    r_f, r_g, r_0 = stack("rank_frictional"), stack("rank_generalized"), stack("rank_frictionless")
    ss_gen = 2 * nc - nmob - r_g
    friction = mus > 0
    ok = np.isfinite(excess[:, friction])
    violations = float(np.sum(excess[:, friction][ok] < 0)) if ok.any() else np.nan
    resid = stack("equilibrium_residual")[:, friction][ok]
    unbalanced = float(np.sum(resid > RESIDUAL_MAX)) if ok.any() else np.nan
    regime = {"system": "2d-bi frictional discs", "dim": 2, "alpha": alpha, "N": int(ens[labels[0]].sizes["particle"]),
              "packings": int(ok.sum()), "mu": [float(m) for m in mus[friction]], "rattlers": RATTLER_RULE,
              "protocol": PROTOCOL, "packings_left_out": left_out}
    checks = [make_check("friction_gi_violations", violations, violations, violations, regime,
                         note="per packing: 2 N_c - N_m >= 3 N' - 1 on the backbone (smallest excess "
                              f"{np.nanmin(excess[:, friction]) if ok.any() else np.nan:.0f})"),
              make_check("friction_self_stress_missing", unbalanced, unbalanced, unbalanced, regime,
                         note=f"packings whose measured contact forces leave |A f| / |f| > {RESIDUAL_MAX:g} (largest "
                              f"{np.max(resid) if resid.size else np.nan:.2e}); generalized self-stresses "
                              f"2 N_c - N_m - rank >= {np.nanmin(ss_gen[:, friction]) if ok.any() else np.nan:.0f}; "
                              f"rank of the frictional matrix equals 3N' - 2 in "
                              f"{int(np.sum(r_f[:, friction][ok] == 3 * n1[:, friction][ok] - 2))} of {int(ok.sum())}")]
    kr = int(np.argmin(np.abs(np.log(np.maximum(mus, 1e-300) / settings["reference_mu"]))))
    low = int(np.argmin(P))
    dist = (z - 3.0) - nm                                               # (S, M, T)
    mask = P <= settings["fit_max_pressure"] * (1 + 1e-9)
    beta = float(settings["beta"])

    def d0(t, w=mask, b=beta):
        """d_0 of (z - 3) - n_m = d_0 + c P^beta over the seed means of a (S, T) table."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            m = np.nanmean(t, axis=0)
        return limit_fit(P[w], m[w], b)[0]

    def d_limit(t, w=mask, b=beta):
        """d_0 at the reference mu of a (S, M, T) stack."""
        return d0(t[:, kr, :], w, b)
    d_est, d_lo, d_hi, _ = bootstrap_joint(dist, d_limit, n_boot)
    recs, shifts = _windowed(settings, P, lambda w: d_limit(dist, w), mask, "distance", _finite_pressures(dist[:, kr]))
    alts = [d_limit(dist, mask, float(b)) for b in settings["beta_alternatives"]]
    with np.errstate(invalid="ignore"):
        per_mu = np.nanmean(dist[:, :, low], axis=0)
        limits = [limit_fit(P[mask], np.nanmean(dist[:, k, :], axis=0)[mask], beta)[0] for k in range(mus.size)]
    have_slow = bool(slow and slow[0])
    checks.append(make_check("friction_gi_distance_fast" if have_slow else "friction_gi_distance",
                             float(d_est), float(d_lo), float(d_hi),
                             {**regime, "mu": float(mus[kr]), "fit": f"(z - 3) - n_m = d_0 + c P^{beta:.4g} over P <= "
                              f"{settings['fit_max_pressure']:g}, seed means; estimator alternatives beta = "
                              f"{settings['beta_alternatives']}", "window_reason": settings["window_reason"]},
                             tol_systematic=float(largest_shift(d_est, shifts)), windows=recs,
                             systematic={"estimator": float(largest_shift(d_est, alts))},
                             note="P -> 0 limit d_0 per mu: " + ", ".join(f"{u:g}: {v:.3f}" for u, v in zip(mus, limits)
                                                                       if u > 0)
                                  + "; with the other beta: " + ", ".join(f"{v:.3f}" for v in alts)
                                  + f"; at the lowest pressure {P[low]:g}: " +
                                  ", ".join(f"{u:g}: {v:.3f}" for u, v in zip(mus, per_mu) if u > 0)))
    slow_vars = {}
    if have_slow:
        s_ens, s_meta = slow
        s_label = next(k for k in s_ens if np.isclose(s_meta[k][1], mus[kr]))
        s_tab, s_seeds, s_left = tables({s_label: s_ens[s_label]}, s_meta, P)
        s_dist = (s_tab[s_label]["z"] - 3.0) - s_tab[s_label]["n_m"]                     # (S', T)
        # the slow seeds' fast packings, for the paired shift (the slow seeds are the first fast ones)
        pair = np.stack([dist[np.searchsorted(seeds, s_seeds)][:, kr, :], s_dist], axis=1)   # (S', 2, T)
        s_est, s_lo, s_hi, _ = bootstrap_joint(s_dist, d0, n_boot)
        s_recs, s_shifts = _windowed(settings, P, lambda w: d0(s_dist, w), mask, "distance", _finite_pressures(s_dist))
        s_alts = [d0(s_dist, mask, float(b)) for b in settings["beta_alternatives"]]
        f_est, f_lo, f_hi, _ = bootstrap_joint(pair, lambda t: d0(t[:, 0]) - d0(t[:, 1]), n_boot)
        s_regime = {**regime, "mu": float(mus[kr]), "packings": int(s_seeds.size), "packings_left_out": s_left,
                    "protocol": PROTOCOL + "; slow preparation: " + str(s_ens[s_label].attrs.get("phi_c_protocol_parameters")),
                    "fit": checks[-1]["regime"]["fit"], "window_reason": settings["window_reason"],
                    "reached_and_static_fraction_by_pressure": {f"{t:g}": float(v) for t, v in
                                                                zip(P, np.mean(np.isfinite(s_dist), axis=0))},
                    "mean_phi_step": {"fast": _mean_step(ens[labels[kr]]), "slow": _mean_step(s_ens[s_label])}}
        checks.append(make_check("friction_gi_distance_slow", float(s_est), float(s_lo), float(s_hi), s_regime,
                                 tol_systematic=float(largest_shift(s_est, s_shifts)), windows=s_recs,
                                 systematic={"estimator": float(largest_shift(s_est, s_alts))},
                                 note=f"the slow preparation's P -> 0 limit d_0 at mu = {mus[kr]:g} on seeds "
                                      f"{s_seeds.tolist()}; with the other beta: " + ", ".join(f"{v:.3f}" for v in s_alts)
                                      + f"; the same seeds' fast limit {d0(pair[:, 0]):.3f}"))
        checks.append(make_check("friction_gi_slow_shift", float(f_est), float(f_lo), float(f_hi), s_regime,
                                 note="d_0 (fast) - d_0 (slow), paired over the slow seeds"))
        slow_vars = {"z_slow": (("seed_slow", "pressure"), s_tab[s_label]["z"],
                                {"long_name": f"backbone contact number, slow preparation, mu = {mus[kr]:g}", "units": "1"}),
                     "n_m_slow": (("seed_slow", "pressure"), s_tab[s_label]["n_m"],
                                  {"long_name": f"fully mobilized contacts per non-rattler, slow preparation, mu = "
                                                f"{mus[kr]:g}", "units": "1"}),
                     "gi_distance_limit_slow": ((), float(s_est), {"long_name": "P -> 0 limit of (z - 3) - n_m, slow "
                                                                                 "preparation", "units": "1"})}
    lu = []
    for k in labels:
        ds = ens[k]
        use = (ds["reached"].values == 1) & (ds["static"].values == 1)
        mob = ds["mobilization"].values[use]
        back = (ds["contact_i"].values[use] >= 0)
        lu.append(mob[back])
    edges = np.linspace(-17.0, 0.0, 69)
    logs = [np.log10(np.maximum(1.0 - x[np.isfinite(x)], 1e-17)) for x in lu]
    hist = np.stack([np.histogram(v, edges)[0] for v in logs])
    # the gap Shundyak 2007 see (a delta peak at xi = 1): contacts within 1e-9 ... 1e-3 of the cone
    near = [np.mean((v > -9.0) & (v < -3.0)) if v.size else np.nan for v in logs]
    kg = int(np.argmin(np.abs(np.log(np.maximum(mus, 1e-300) / settings["reference_mu"]))))
    checks.append(make_check("friction_mobilization_gap", float(near[kg]), float(near[kg]), float(near[kg]),
                             {**regime, "mu": float(mus[kg])},
                             note="fraction of contacts with 1e-9 < 1 - xi < 1e-3 per mu: " +
                                  ", ".join(f"{u:g}: {v:.3f}" for u, v in zip(mus, near) if u > 0) +
                                  "; FIRE's last steps unload contacts that slid by a little (no gap at 1e-6 with this "
                                  "protocol at small mu)"))
    data = xr.Dataset(
        {"z": (("seed", "mu", "pressure"), z, {"long_name": "backbone contact number", "units": "1"}),
         "n_m": (("seed", "mu", "pressure"), nm, {"long_name": "fully mobilized contacts per non-rattler", "units": "1"}),
         "isostatic_excess": (("seed", "mu", "pressure"), excess,
                              {"long_name": "2 N_c - N_m - (3 N' - 2)", "units": "1"}),
         "n_prime": (("seed", "mu", "pressure"), n1, {"long_name": "non-rattlers N'", "units": "1"}),
         "n_contacts": (("seed", "mu", "pressure"), nc, {"long_name": "backbone contacts N_c", "units": "1"}),
         "n_mobilized": (("seed", "mu", "pressure"), nmob, {"long_name": "mobilized backbone contacts N_m", "units": "1"}),
         "rank_frictionless": (("seed", "mu", "pressure"), r_0,
                               {"long_name": "rank of the 2N' x N_c equilibrium matrix (normal forces)", "units": "1"}),
         "rank_frictional": (("seed", "mu", "pressure"), r_f,
                             {"long_name": "rank of the 3N' x 2N_c equilibrium matrix (forces and torques)", "units": "1"}),
         "rank_generalized": (("seed", "mu", "pressure"), r_g,
                              {"long_name": "rank with mobilized f_t = +-mu f_n", "units": "1"}),
         "gi_distance": (("mu",), per_mu, {"long_name": "(z - 3) - n_m at the lowest pressure, seed mean", "units": "1"}),
         "gi_distance_limit": (("mu",), np.array(limits), {"long_name": "P -> 0 limit d_0 of (z - 3) - n_m = d_0 + c "
                                                                        "P^beta, seed means", "units": "1"}),
         "log_unmobilization_count": (("mu", "log_bin"), hist,
                                      {"long_name": "histogram of log10(1 - |f_t|/(mu f_n)) over contacts", "units": "1"}),
         "log_bin_edges": (("log_edge",), edges, {"long_name": "log10(1 - xi) bin edges", "units": "1"}),
         **slow_vars},
        coords={"seed": seeds, "mu": mus, "pressure": P, **({"seed_slow": s_seeds} if have_slow else {})})
    data.attrs.update(protocol=PROTOCOL, rattler_rule=RATTLER_RULE, alpha=alpha, mobilized_threshold=1e-6,
                      **({"slow_mu": float(mus[kr])} if have_slow else {}))
    return _labelled(data), checks


def _free_beta(z: np.ndarray, P: np.ndarray, mask: np.ndarray) -> float:
    """beta of z = z_J(mu) + c(mu) P^beta, one beta for every mu of a (S, M, T) stack: the beta that
    minimizes the summed residual of the per-mu linear fits (golden search on [0.05, 1.5])."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        m = np.nanmean(z, axis=0)[:, mask]
    x = P[mask]

    def cost(beta):
        s = 0.0
        for row in m:
            ok = np.isfinite(row)
            if ok.sum() < 3:
                continue
            A = np.stack([np.ones(ok.sum()), x[ok] ** beta], axis=1)
            res = np.linalg.lstsq(A, row[ok], rcond=None)[1]
            s += float(res[0]) if res.size else 0.0
        return s
    if not any(np.isfinite(row).sum() >= 3 for row in m):
        return np.nan
    from scipy.optimize import minimize_scalar
    r = minimize_scalar(cost, bounds=(0.05, 1.5), method="bounded", options={"xatol": 1e-5})
    return float(r.x)


def _omega_star(ens: dict, labels, seeds, P, kind: str, edges) -> np.ndarray:
    """omega* (review Fig. 8 rule) of the pooled spectra of each (mu, pressure), usable packings only."""
    from ..observables.modes import density_of_states, omega_star
    out = np.full((len(labels), P.size), np.nan)
    for a, k in enumerate(labels):
        ds = ens[k]
        ok = (ds["reached"].values == 1) & (ds["static"].values == 1)
        t = ds["target_pressure"].values
        w = ds[f"omega_{kind}"].values
        for b, p in enumerate(P):
            rows = np.flatnonzero(ok & np.isclose(t, p, rtol=1e-6))
            if rows.size:
                spec = [x[np.isfinite(x)] for x in w[rows]]
                out[a, b] = omega_star(edges, density_of_states(spec, edges))
    return out


def analyze_scaling(ens: dict, meta: dict, settings: dict, n_boot: int, pressures) -> tuple[xr.Dataset, list[dict]]:
    """Figure friction_scaling (review Figs. 17b, 19): z - z_J against P for Hertzian and linear
    contacts, omega* against z - 3 (mobilized contacts elastic) and against (z - 3) - n_m (slipping),
    G/K against z - 3.

    Args as :func:`analyze_zc` (both alphas); settings, the ``friction_scaling`` block (alpha,
    linear_alpha, fit_max_pressure, omega_range, bins_per_decade, min_excess, alternative_windows).
    Returns: (dataset; checks friction_dz_exponent_hertz, friction_dz_exponent_linear,
    friction_omega_star_elastic, friction_omega_star_slipping, friction_g_over_k_exponent).
    """
    P = np.asarray(pressures, float)
    mask = P <= settings["fit_max_pressure"] * (1 + 1e-9)
    checks, data_vars = [], {}
    N = int(next(iter(ens.values())).sizes["particle"])
    for alpha, key in ((settings["alpha"], "friction_dz_exponent_hertz"),
                       (settings["linear_alpha"], "friction_dz_exponent_linear")):
        labels = sorted((k for k in ens if meta[k][0] == alpha), key=lambda k: meta[k][1])
        mus = np.array([meta[k][1] for k in labels])
        tabs, seeds, left_out = tables({k: ens[k] for k in labels}, meta, P)
        z = np.stack([tabs[k]["z"] for k in labels], axis=1)
        est, lo, hi, _ = bootstrap_joint(z, lambda t: _free_beta(t, P, mask), n_boot)
        recs, shifts = _windowed(settings, P, lambda w: _free_beta(z, P, w), mask, "beta", _finite_pressures(z))
        regime = {"system": "2d-bi frictional discs", "dim": 2, "alpha": alpha, "N": N, "packings_per_mu": int(seeds.size),
                  "mu": [float(m) for m in mus], "fit": f"z = z_J(mu) + c(mu) P^beta, one beta, P <= "
                  f"{settings['fit_max_pressure']:g}", "protocol": PROTOCOL, "packings_left_out": left_out}
        checks.append(make_check(key, est, float(lo), float(hi), regime,
                                 tol_systematic=float(largest_shift(est, shifts)), windows=recs))
        tag = "hertz" if alpha == settings["alpha"] else "linear"
        data_vars[f"z_{tag}"] = ((f"seed_{tag}", f"mu_{tag}", "pressure"), z,
                                 {"long_name": f"backbone contact number, alpha = {alpha:g}", "units": "1"})
        data_vars[f"beta_{tag}"] = ((), est, {"long_name": f"fitted beta of z - z_J ~ P^beta, alpha = {alpha:g}",
                                              "units": "1"})
        zj = _limits(z, P, mask, np.full(mus.size, est))
        data_vars[f"z_j_{tag}"] = ((f"mu_{tag}",), zj, {"long_name": "z_J of the free-beta fit", "units": "1"})
        data_vars[f"mu_{tag}"] = ((f"mu_{tag}",), mus, {"long_name": "friction coefficient", "units": "1"})
        if tag == "hertz":
            h_labels, h_mus, h_tabs, h_seeds = labels, mus, tabs, seeds
    # omega* and G/K on the Hertzian ensembles, mu > 0
    fr = [k for k, m in zip(h_labels, h_mus) if m > 0]
    edges = np.geomspace(*settings["omega_range"], int(round(settings["bins_per_decade"] *
                                                              np.log10(settings["omega_range"][1] /
                                                                       settings["omega_range"][0]))) + 1)
    z = np.stack([h_tabs[k]["z"] for k in fr], axis=1)
    nm = np.stack([h_tabs[k]["n_m"] for k in fr], axis=1)
    gk = np.stack([h_tabs[k]["G_elastic"] / h_tabs[k]["K_elastic"] for k in fr], axis=1)
    with np.errstate(invalid="ignore"):
        zbar, nbar, gkbar = np.nanmean(z, axis=0), np.nanmean(nm, axis=0), np.nanmean(gk, axis=0)
    w_el = _omega_star(ens, fr, h_seeds, P, "elastic", edges)
    w_sl = _omega_star(ens, fr, h_seeds, P, "slipping", edges)
    regime = {"system": "2d-bi frictional discs", "dim": 2, "alpha": settings["alpha"], "N": N,
              "mu": [float(meta[k][1]) for k in fr], "protocol": PROTOCOL, "packings_per_mu": int(len(h_seeds)),
              "omega_star_rule": "D falls to half its maximum, scanning down (review Fig. 8), spectra pooled per (mu, P)",
              "min_excess": settings["min_excess"]}

    def loglog(x, y, key, note):
        ok = np.isfinite(x) & np.isfinite(y) & (x > settings["min_excess"]) & (y > 0)
        pts = np.stack([np.log(x[ok]), np.log(y[ok])], axis=1)
        if ok.sum() < 3:
            checks.append(make_check(key, np.nan, np.nan, np.nan, {**regime, "points": int(ok.sum())}, note=note))
            return np.nan
        est, lo, hi, _ = bootstrap_joint(pts, lambda t: slope(np.exp(t[:, 0]), np.exp(t[:, 1])), n_boot)
        checks.append(make_check(key, float(est), float(lo), float(hi), {**regime, "points": int(ok.sum())},
                                 note=note + "; the interval resamples (mu, P) points, which share packings"))
        return est
    loglog(zbar - 3.0, w_el, "friction_omega_star_elastic", "omega* of the elastic matrix against z - 3")
    loglog(zbar - 3.0 - nbar, w_sl, "friction_omega_star_slipping",
           "omega* of the slipping matrix against the distance (z - 3) - n_m to the generalized isostaticity line")
    loglog(zbar - 3.0, gkbar, "friction_g_over_k_exponent", "G/K (elastic) against z - 3, seed means per (mu, P)")
    mu_f = np.array([meta[k][1] for k in fr])
    data_vars.update({
        "z_mean": (("mu_friction", "pressure"), zbar, {"long_name": "seed-mean z, Hertz, mu > 0", "units": "1"}),
        "n_m_mean": (("mu_friction", "pressure"), nbar, {"long_name": "seed-mean n_m", "units": "1"}),
        "g_over_k": (("mu_friction", "pressure"), gkbar, {"long_name": "seed-mean G/K, mobilized contacts elastic",
                                                          "units": "1"}),
        "omega_star_elastic": (("mu_friction", "pressure"), w_el,
                               {"long_name": "omega*, mobilized contacts elastic", "units": "sqrt(eps/m)/d_small"}),
        "omega_star_slipping": (("mu_friction", "pressure"), w_sl,
                                {"long_name": "omega*, mobilized contacts slipping", "units": "sqrt(eps/m)/d_small"}),
        "mu_friction": (("mu_friction",), mu_f, {"long_name": "friction coefficient", "units": "1"}),
        "in_fit": (("pressure",), mask, {"long_name": "pressure inside the fit window", "units": "1"})})
    data = xr.Dataset(data_vars, coords={"pressure": P})
    for tag, sd in (("hertz", h_seeds), ("linear", seeds)):
        data = data.assign_coords({f"seed_{tag}": sd})
    data.attrs.update(protocol=PROTOCOL, rattler_rule=RATTLER_RULE)
    return _labelled(data), checks


def analyze_snapshot(ens: dict, meta: dict, settings: dict, n_boot: int, pressures) -> tuple[xr.Dataset, list[dict]]:
    """Figure friction_snapshot (review Fig. 16): one low-pressure packing at the figure's mu.

    Args as :func:`analyze_zc`; settings, the ``friction_snapshot`` block (mu, pressure, seed).
    Returns: (the packing's discs and contacts; check friction_snapshot_static).
    """
    (label,) = list(ens)
    ds = ens[label]
    alpha, mu = meta[label]
    t = ds["target_pressure"].values
    rows = np.flatnonzero((ds["seed"].values == settings["seed"]) & np.isclose(t, settings["pressure"], rtol=1e-6))
    if not rows.size:
        raise ValueError(f"friction_snapshot: no packing of seed {settings['seed']} at P = {settings['pressure']:g}")
    e = ds.isel(packing=int(rows[0]))
    ci, cj = e["contact_i"].values, e["contact_j"].values
    keep = ci >= 0
    n = ds.sizes["particle"]
    contacts_per = np.bincount(ci[keep], minlength=n) + np.bincount(cj[keep], minlength=n)
    mob = (1.0 - e["mobilization"].values[keep]) < 1e-6
    failed = int(e["static"].values != 1) + int(e["reached"].values != 1)
    regime = {"system": "2d-bi frictional discs", "dim": 2, "alpha": alpha, "N": n, "mu": mu,
              "pressure": float(e["pressure"].values), "seed": int(settings["seed"]), "protocol": PROTOCOL}
    checks = [make_check("friction_snapshot_static", float(failed), float(failed), float(failed), regime,
                         note=f"max |F|/<f_n> {float(e['static_force'].values):.2e}, max |T|/(R <f_n>) "
                              f"{float(e['static_torque'].values):.2e} (target {float(e['static_target'].values):.2e}), "
                              f"KE/N {float(e['kinetic_energy'].values):.1e}, z {float(e['z'].values):.3f}, "
                              f"{int(mob.sum())} mobilized contacts")]
    zs = float(e["z"].values)
    checks.append(make_check("friction_snapshot_z", zs, zs, zs, regime,
                             note="z of the one packing drawn (backbone, frictional rattler rule), beside d + 1 = 3"))
    data = xr.Dataset(
        {"position": (("particle", "dim"), e["position"].values, {"long_name": "disc centres", "units": "d_small"}),
         "radius": (("particle",), ds["radius"].values, {"long_name": "disc radii", "units": "d_small"}),
         "is_rattler": (("particle",), e["is_rattler"].values, {"long_name": "rattler (< 2 contacts)", "units": "1"}),
         "contacts_per_disc": (("particle",), contacts_per, {"long_name": "force-carrying contacts", "units": "1"}),
         "contact_i": (("contact",), ci[keep], {"long_name": "first disc", "units": "1"}),
         "contact_j": (("contact",), cj[keep], {"long_name": "second disc", "units": "1"}),
         "f_n": (("contact",), e["f_n"].values[keep], {"long_name": "normal force", "units": "eps/d_small"}),
         "mobilized": (("contact",), mob.astype(np.int8), {"long_name": "fully mobilized (1 - xi < 1e-6)", "units": "1"}),
         "box_length": (("dim",), e["box_length"].values, {"long_name": "box edges", "units": "d_small"})})
    data.attrs.update(protocol=PROTOCOL, mu=mu, alpha=alpha, pressure=float(e["pressure"].values),
                      seed=int(settings["seed"]))
    return data, checks
