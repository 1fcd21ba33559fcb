"""Figure "phic_protocols": does preparation history matter for frictionless packings?

The review (Sec. 3.1) is "not aware of significant differences" between packings made by
different protocols and leaves open, in a footnote, whether repeated decompression and
recompression reach other ensembles.  Here every protocol starts from the same random seeds, so
each seed gives a *paired* comparison with the reference protocol (O'Hern's walk):

    shift = < phi_c(protocol, seed) - phi_c(reference, seed) >_seeds

with a bootstrap 95 % interval over seeds, the fraction of seeds that land on the same packing
(|difference| < 1e-7, the band's width in phi), and a two-sample Kolmogorov-Smirnov test of the
two phi_c distributions.  No paper publishes "no shift" for a pair of these protocols, so the shifts
are reported, with their size dependence: each protocol's shift extrapolated to N -> infinity by
the finite-size form of phi_c itself (O'Hern 2003: phi_c(N) = phi* - a N^(-1/(d nu))), so

    shift(N) = shift_inf + b N^(-1/(d nu)),

and whether shift_inf excludes zero (a protocol dependence that survives the thermodynamic limit,
as Chaudhuri, Berthier, Sastry PRL 104, 165701 (2010) find in 3D).  Beside phi_c: its mean, standard deviation and skewness per protocol
and N, and z and the pressure at fixed Delta phi (paired shifts as well).  Only seeds whose
search ended in the band (and, at fixed Delta phi, jammed and converged packings) count.
"""
from __future__ import annotations

import json

import numpy as np
import xarray as xr
from scipy import stats

from .checks import largest_shift, make_check
from .fits import bootstrap
from .tables import usable

SAME_PACKING = 1e-7     # |phi_c difference| below which two protocols found the same packing


def _by_seed(ds: xr.Dataset, values: np.ndarray, seeds: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """values of ``ds`` placed at their seeds' positions in ``seeds`` (NaN where absent or masked)."""
    out = np.full(len(seeds), np.nan)
    pos = np.searchsorted(seeds, ds.seed.values)
    ok = mask & (pos < len(seeds))
    ok[ok] &= seeds[pos[ok]] == ds.seed.values[ok]
    out[pos[ok]] = values[ok]
    return out


def _skew(x):
    return float(stats.skew(x)) if len(x) > 2 else np.nan


def shift_limit(sizes, replicas, estimates, x: float) -> tuple[float, np.ndarray]:
    """shift_inf of shift(N) = shift_inf + b N^(-x), weighted least squares over the sizes.

    Args: sizes (K,) N; replicas (K, B) bootstrap replicas of each size's mean shift (independent
    seeds per N, so replicas of different sizes pair freely); estimates (K,) the shifts; x, the
    finite-size exponent 1/(d nu).  Returns: (shift_inf, its (B,) replicas); NaN with < 2 sizes.
    """
    n = np.asarray(sizes, float)
    ok = np.isfinite(estimates) & np.all(np.isfinite(replicas), axis=1)
    if ok.sum() < 2:
        return np.nan, np.full(replicas.shape[1], np.nan)
    w = 1.0 / np.maximum(np.var(replicas[ok], axis=1, ddof=1), 1e-300) ** 0.5
    A = np.stack([np.ones(ok.sum()), n[ok] ** -x], axis=1) * w[:, None]

    def fit(y):
        return np.linalg.lstsq(A, y * w, rcond=None)[0][0]
    return float(fit(np.asarray(estimates)[ok])), np.array([fit(replicas[ok, b]) for b in range(replicas.shape[1])])


def analyze(phic: dict, dphi: dict, reference: str, delta_phi, n_boot: int = 1000, system: str = "",
            extrapolation: dict | None = None):
    """phi_c statistics per protocol and N, paired shifts against ``reference`` and their checks.

    Args:
        phic: (protocol, N) -> phi_c ensemble dataset (the same seeds for every protocol).
        dphi: (protocol, N) -> Delta phi ensemble dataset made from those phi_c packings.
        reference: the protocol the others are compared with.
        delta_phi: the fixed Delta phi (1) at which z and the pressure are compared.
        n_boot: bootstrap replicas over seeds.
        system: the system's name, for the checks' regime.
        extrapolation: {"nu": nu, "nu_alternatives": [...], "reason": ...}: the finite-size form
            of the shift's N -> infinity limit (None: no limit).
    Returns: (dataset over protocol, N, seed, delta_phi; reports phic_history_shift per protocol
        other than the reference and per N, phic_history_shift_limit per protocol, and the
        identity phic_cycle_shift for O'Hern's walk with a decompress-recompress cycle).
    """
    protocols = [reference] + sorted({p for p, _ in phic} - {reference})
    sizes = sorted({n for _, n in phic})
    if reference not in protocols:
        raise ValueError(f"reference protocol {reference!r} is not among {protocols}")
    targets = [float(t) for t in delta_phi]
    seeds = np.unique(np.concatenate([ds.seed.values for ds in phic.values()]))
    P, N, S, T = len(protocols), len(sizes), len(seeds), len(targets)
    phi_c = np.full((P, N, S), np.nan)
    z = np.full((P, N, T, S), np.nan)
    pressure = np.full((P, N, T, S), np.nan)
    for i, proto in enumerate(protocols):
        for j, n in enumerate(sizes):
            ds = phic[proto, n]
            phi_c[i, j] = _by_seed(ds, ds.phi_c.values, seeds, ds.in_band.values == 1)
            dd = dphi[proto, n]
            for k, t in enumerate(targets):
                sel = usable(dd, [t]) & (dd.in_band.values == 1)
                z[i, j, k] = _by_seed(dd, dd.z.values, seeds, sel)
                pressure[i, j, k] = _by_seed(dd, dd.pressure.values, seeds, sel)
    stat = {name: np.full((P, N, 3), np.nan) for name in ("mean", "sd", "skew")}
    shift = np.full((P, N, 3), np.nan)
    same = np.full((P, N), np.nan)
    ks = np.full((P, N, 2), np.nan)
    z_shift = np.full((P, N, T, 3), np.nan)
    p_ratio = np.full((P, N, T, 3), np.nan)
    n_pairs = np.zeros((P, N), int)
    shift_reps = np.full((P, N, n_boot), np.nan)
    limit = np.full((P, 3), np.nan)
    checks = []
    r = protocols.index(reference)
    fns = {"mean": np.mean, "sd": lambda x: np.std(x, ddof=1), "skew": _skew}
    for i, proto in enumerate(protocols):
        for j, n in enumerate(sizes):
            x = phi_c[i, j][np.isfinite(phi_c[i, j])]
            for name, fn in fns.items():
                est, lo, hi, _ = bootstrap([x], lambda g: fn(g[0]), n_boot, seed=10 * i + j)
                stat[name][i, j] = est, lo, hi
    for i, proto in enumerate(protocols):
        for j, n in enumerate(sizes):
            if i == r:
                continue
            both = np.isfinite(phi_c[i, j]) & np.isfinite(phi_c[r, j])
            diff = phi_c[i, j][both] - phi_c[r, j][both]
            n_pairs[i, j] = diff.size
            if diff.size < 4:
                continue
            est, lo, hi, reps = bootstrap([diff], lambda g: np.mean(g[0]), n_boot, seed=100 + 10 * i + j)
            shift[i, j] = est, lo, hi
            shift_reps[i, j] = reps
            same[i, j] = float(np.mean(np.abs(diff) < SAME_PACKING))
            res = stats.ks_2samp(phi_c[i, j][np.isfinite(phi_c[i, j])], phi_c[r, j][np.isfinite(phi_c[r, j])])
            ks[i, j] = res.statistic, res.pvalue
            for k in range(T):
                ok = np.isfinite(z[i, j, k]) & np.isfinite(z[r, j, k])
                if ok.sum() >= 4:
                    dz = z[i, j, k][ok] - z[r, j, k][ok]
                    z_shift[i, j, k] = bootstrap([dz], lambda g: np.mean(g[0]), n_boot, seed=7)[:3]
                    lr = np.log(pressure[i, j, k][ok] / pressure[r, j, k][ok])
                    p_ratio[i, j, k] = np.exp(bootstrap([lr], lambda g: np.mean(g[0]), n_boot, seed=8)[:3])
            regime = {"system": system, "dim": int(phic[proto, n].attrs["dimension"]), "alpha": float(phic[proto, n].attrs["alpha"]),
                      "N": int(n), "packings": int(diff.size), "protocol": proto, "reference": reference,
                      "check": f"{proto} vs {reference}, N={n}",
                      "protocol_parameters": phic[proto, n].attrs["phi_c_protocol_parameters"],
                      "reference_parameters": phic[reference, n].attrs["phi_c_protocol_parameters"]}
            fields = json.loads(phic[proto, n].attrs["phi_c_protocol_parameters"])
            # a decompress-recompress cycle of O'Hern's walk is the identity by construction (the
            # affine decompression removes every overlap, so nothing moves until the walk is back
            # at phi_band): a sanity check of the walk, not a test of history
            key = "phic_cycle_shift" if fields.get("cycle_depth") and fields["name"] == "ohern" else \
                "phic_history_shift"
            checks.append(make_check(
                key, float(est), float(lo), float(hi), regime,
                f"paired over {diff.size} seeds; same packing (|diff| < {SAME_PACKING:g}) for "
                f"{same[i, j]:.0%}; phi_c sd {stat['sd'][i, j, 0]:.4f} vs {stat['sd'][r, j, 0]:.4f}; "
                f"two-sample KS D = {ks[i, j, 0]:.3f}, p = {ks[i, j, 1]:.2g}"))
    dim = int(phic[reference, sizes[0]].attrs["dimension"])
    for i, proto in enumerate(protocols):
        fields = json.loads(phic[proto, sizes[0]].attrs["phi_c_protocol_parameters"])
        if i == r or extrapolation is None or N < 2 or (fields.get("cycle_depth") and fields["name"] == "ohern"):
            continue
        x = 1.0 / (dim * extrapolation["nu"])
        est, reps = shift_limit(sizes, shift_reps[i], shift[i, :, 0], x)
        if not np.isfinite(est):
            continue
        lo, hi = np.nanquantile(reps, [0.025, 0.975])
        limit[i] = est, lo, hi
        alts = [shift_limit(sizes, shift_reps[i], shift[i, :, 0], 1.0 / (dim * nu))[0]
                for nu in extrapolation.get("nu_alternatives", [])]
        sys_nu = float(largest_shift(est, alts))     # NaN: unmeasured (the interval is then unbounded)
        half = float(np.hypot(0.5 * (hi - lo), sys_nu)) if np.isfinite(sys_nu) else np.inf
        verdict = ("excludes zero: a protocol dependence that survives N -> infinity" if abs(est) > half else
                   "does not exclude zero")
        regime = {"system": system, "dim": dim, "alpha": float(phic[proto, sizes[0]].attrs["alpha"]),
                  "N": [int(n) for n in sizes], "packings": int(n_pairs[i].sum()), "protocol": proto,
                  "reference": reference, "check": f"{proto} vs {reference}, N -> infinity",
                  "fit": f"shift(N) = shift_inf + b N^(-1/(d nu)), nu = {extrapolation['nu']:g}, weighted least "
                         "squares over the sizes", "window_reason": extrapolation.get("reason", "")}
        checks.append(make_check(
            "phic_history_shift_limit", float(est), float(lo), float(hi), regime,
            "shift per N: " + ", ".join(f"{n}: {v:.4f} [{a:.4f}, {b:.4f}]" for n, (v, a, b) in zip(sizes, shift[i]))
            + f"; nu alternatives {extrapolation.get('nu_alternatives', [])}: "
            + ", ".join(f"{a:.4f}" for a in alts) + f"; the combined interval {verdict}",
            systematic={"finite_size_exponent": float(sys_nu)}))
    ci = ("estimate", "low", "high")
    ds = xr.Dataset(
        {"phi_c": (("protocol", "N", "seed"), phi_c, {"long_name": "phi_c of each seed (NaN: not in the band)",
                                                       "units": "1"}),
         "phi_c_mean": (("protocol", "N", "ci"), stat["mean"], {"long_name": "mean phi_c, 95 % CI", "units": "1"}),
         "phi_c_sd": (("protocol", "N", "ci"), stat["sd"], {"long_name": "standard deviation of phi_c, 95 % CI",
                                                            "units": "1"}),
         "phi_c_skew": (("protocol", "N", "ci"), stat["skew"], {"long_name": "skewness of P(phi_c), 95 % CI",
                                                                "units": "1"}),
         "phi_c_shift": (("protocol", "N", "ci"), shift, {"long_name": "paired phi_c shift against the reference, 95 % CI",
                                                    "units": "1"}),
         "phi_c_shift_limit": (("protocol", "ci"), limit,
                               {"long_name": "N -> infinity limit of the paired phi_c shift, shift(N) = shift_inf "
                                             "+ b N^(-1/(d nu)), 95 % CI", "units": "1"}),
         "same_packing_fraction": (("protocol", "N"), same, {"long_name": "fraction of seeds with the reference's "
                                                             f"phi_c to {SAME_PACKING:g}", "units": "1"}),
         "ks_statistic": (("protocol", "N"), ks[..., 0], {"long_name": "two-sample Kolmogorov-Smirnov D against "
                                                          "the reference", "units": "1"}),
         "ks_pvalue": (("protocol", "N"), ks[..., 1], {"long_name": "p-value of the two-sample KS test", "units": "1"}),
         "n_pairs": (("protocol", "N"), n_pairs, {"long_name": "seeds in the band for both protocols", "units": "1"}),
         "z": (("protocol", "N", "delta_phi", "seed"), z, {"long_name": "z of non-rattlers at fixed Delta phi",
                                                           "units": "1"}),
         "pressure": (("protocol", "N", "delta_phi", "seed"), pressure,
                      {"long_name": "pressure at fixed Delta phi", "units": "eps d_small^-d"}),
         "z_shift": (("protocol", "N", "delta_phi", "ci"), z_shift,
                     {"long_name": "paired z shift against the reference, 95 % CI", "units": "1"}),
         "pressure_ratio": (("protocol", "N", "delta_phi", "ci"), p_ratio,
                            {"long_name": "paired geometric-mean pressure ratio to the reference, 95 % CI",
                             "units": "1"})},
        coords={"protocol": protocols, "N": sizes, "seed": seeds, "delta_phi": targets, "ci": list(ci)})
    ds["protocol"].attrs.update(long_name="phi_c protocol (config phi_c_protocols)")
    ds["N"].attrs.update(long_name="number of particles", units="1")
    ds["seed"].attrs.update(long_name="random seed of the start", units="1")
    ds["delta_phi"].attrs.update(long_name="excess packing fraction", units="1")
    ds["ci"].attrs.update(long_name="estimate and 95 % bootstrap interval")
    ds["protocol_parameters"] = (("protocol",), [phic[p, sizes[0]].attrs["phi_c_protocol_parameters"] for p in protocols],
                                 {"long_name": "the protocol's fields (JSON, as the ensembles record them)"})
    ds.attrs["reference_protocol"] = reference
    return ds, checks
