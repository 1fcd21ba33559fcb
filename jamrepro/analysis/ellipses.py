"""Figures "ellipse_z_phi" and "ellipse_bands": soft 2D ellipses near jamming (review Sec. 5,
Figs. 20, 22, 23; Mailman et al. PRL 102, 255501 (2009); Zeravcic et al. EPL 87, 26001 (2009)).

eps = a/b - 1 is the aspect excess.  Counting per backbone of N' ellipses (rattlers: fewer than
3 contacts, removed iteratively) with N_c contacts, the rigidity matrix R of rank r and
N_s = N_c - r self-stresses (N_s = 1, the contact forces, in a generic packing; the counts below
use r, so they stay exact when N_s > 1):

* the disc isostatic count 2N' - 1 sets Delta Z = z - z_iso^disc(N') = 2(N_c - 2N' + 1)/N', which
  vanishes at eps -> 0 at every N (z_J - 4 of the large-N literature);
* the rigidity matrix has 3N' - 2 - r floppy modes beyond the two translations (N'(6 - z)/2 - 1
  for N_s = 1): the quartic band (the review prints its count as (z - 6)/2);
* the rotational band holds r - 2N' + 2 modes (N_c - 2N' + 1 = N'(z - 4)/2 + 1 for N_s = 1) and the
  translational band the remaining 2N' - 2 (the large-N counts N(z - 4)/2 and 2N with their
  finite-size corrections).

Band edges in a spectrum are found by a scale-free rule: consecutive frequencies differing by at
least ``gap_ratio`` (in the spectrum's lower half).  The exact check: every edge lies at one of
the two predicted counts, 3N' - 2 - r (the quartic band's top) or that plus r - 2N' + 2
(the rotational band's top); bands that touch simply show fewer edges (at small eps and higher
pressure the quartic band, omega ~ p^(1/2), merges into the rotational band, omega ~ eps).  omega_s, the rotational band's upper edge, is the (r - 2N' + 2)-th mode
above the rigidity matrix's floppy count, so it is defined where the bands touch too; omega* is
where the translational band's D(omega) falls to half its plateau (review Fig. 8 rule).
Frequencies in (eps/(m d_small^2))^(1/2), rotations per unit l theta (``model.ellipses``).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
import xarray as xr

from ..observables.contacts import contact_network
from ..observables.modes import density_of_states, log_bins, omega_star, vibrational_modes
from ..observables.rigidity import rigidity_count
from . import windows
from .checks import largest_shift, make_check
from .fits import bootstrap, power_law
from .tables import usable

RATTLER_RULE = "fewer than 3 contacts, removed iteratively (Schreck, Xu, O'Hern 2010)"
PROTOCOL = "O'Hern's walk from phi = 0.80 with rotations (FIRE + Newton), band E/N in [1e-16, 2e-16]"


class SpectrumCounts(NamedTuple):
    """The counting and the spectrum of one ellipse backbone.

    Args: n_prime N'; n_contacts N_c (backbone); rank, of the rigidity matrix; n_floppy, its floppy
    modes 3N' - 2 - rank;
    n_below, quartic modes soft enough to be read as zero modes (not in omega); edges, the band
    edges of the spectrum: for each ratio omega_{k+1}/omega_k >= gap_ratio in its lower half, the
    number of non-trivial modes below it; omega (3N' - 2 - n_below,) non-trivial frequencies
    ascending; rotational_weight, of each; omega_s, the rotational band's edge.
    """

    n_prime: int
    n_contacts: int
    rank: int
    n_floppy: int
    n_below: int
    edges: tuple
    omega: np.ndarray
    rotational_weight: np.ndarray
    omega_s: float

    @property
    def dz_disc(self) -> float:
        """Delta Z = 2(N_c - 2N' + 1)/N' (module docstring)."""
        return 2.0 * (self.n_contacts - 2 * self.n_prime + 1) / self.n_prime

    @property
    def n_self_stress(self) -> int:
        """N_s = N_c - rank (1 in a generic packing)."""
        return self.n_contacts - self.rank

    @property
    def rotational_expected(self) -> int:
        """rank - 2N' + 2, the rotational band's exact count (N_c - 2N' + 1 when N_s = 1)."""
        return self.rank - 2 * self.n_prime + 2

    @property
    def translational_start(self) -> int:
        """Index in ``omega`` of the translational band's lowest mode by the exact counts."""
        return self.n_floppy - self.n_below + self.rotational_expected

    @property
    def predicted_edges(self) -> tuple:
        """Mode counts below the quartic band's top and below the rotational band's top."""
        return self.n_floppy, self.n_floppy + self.rotational_expected

    @property
    def misplaced_edges(self) -> tuple:
        """Band edges of the spectrum at a count the exact counting does not predict."""
        return tuple(e for e in self.edges if e not in self.predicted_edges)


def spectrum_counts(p, gap_ratio: float) -> SpectrumCounts:
    """Contacts, rigidity count and the complete spectrum of one ellipse packing, with its band edges.

    Args:
        p: an :class:`~jamrepro.model.ellipses.EllipsePacking` at a minimum.
        gap_ratio: a band edge is a ratio omega_{k+1}/omega_k >= gap_ratio (> 1).
    Returns: :class:`SpectrumCounts`.  Quartic modes soft enough to fall below the zero-mode
    threshold of :func:`~jamrepro.observables.modes.vibrational_modes` count below every edge.
    """
    if not gap_ratio > 1:
        raise ValueError(f"gap_ratio must be > 1, got {gap_ratio!r}")
    net = contact_network(p)
    rc = rigidity_count(p, net)
    m = vibrational_modes(p, net)
    n_prime = p.n - net.n_rattlers
    nc = net.n_backbone_contacts
    below = m.n_zero - rc.n_trivial              # quartic modes read as zero modes
    w, rot = m.omega, m.rotational_weight
    ratio = w[1:] / w[:-1]
    half = max(1, w.size // 2)                   # the quartic and rotational bands lie in the lower half
    edges = tuple(int(below + k + 1) for k in np.flatnonzero(ratio[:half] >= gap_ratio))
    top = rc.n_floppy - below + (rc.rank - 2 * n_prime + 2) - 1
    omega_s = float(w[top]) if 0 <= top < w.size else float("nan")
    return SpectrumCounts(n_prime, nc, rc.rank, rc.n_floppy, below, edges, w, rot, omega_s)


def _regime(ds, n, packings, **extra) -> dict:
    return {"system": "2d-bi ellipses", "model": "2D bidisperse 1:1.4 soft ellipses, V = (eps/alpha)(1 - sqrt F)^alpha", "dim": 2,
            "alpha": float(ds.attrs["alpha"]), "N": int(n), "packings": int(packings), "protocol": PROTOCOL,
            "rattlers": RATTLER_RULE,
            "selection": "converged, jammed, phi_c walk ended in the energy band", **extra}


def analyze_z_phi(ens: dict, packings: dict, settings: dict, n_boot: int = 1000) -> tuple[xr.Dataset, list[dict]]:
    """phi_J and z_J against eps from the band packings (P -> 0) of each ellipse ensemble.

    Args:
        ens: aspect excess eps -> "phi_c" ellipse ensemble dataset (``io.ensemble``).
        packings: eps -> its converged, jammed, in-band packings (EllipsePacking, ``tables.usable``), in dataset order.
        settings: the ``ellipse_z_phi`` config block (onset_min, onset_max, alternative_windows).
        n_boot: bootstrap replicas over packings.
    Returns: (dataset over aspect_excess: phi_j, z, z_all (rattlers included), dz_disc, their sems,
        hypostatic (packings at or above 3N' - 1 contacts), in_onset_fit and the fitted onset_exponent,
        peak_aspect, peak_phi_j; checks ellipse_zj_onset_exponent, ellipse_hypostatic_count,
        ellipse_phi_j_peak_aspect, ellipse_phi_j_peak_height).
    """
    eps = np.array(sorted(ens), float)
    phi, z, z_all, dz, n_hyper = [], [], [], [], []
    n = None
    for e in eps:
        ds = ens[e]
        n = int(ds.sizes["particle"])
        keep = np.flatnonzero(usable(ds, in_band=True))
        phi.append(ds.phi_c.values[keep])
        z.append(ds.z.values[keep])
        n_prime = n - ds.n_rattlers.values[keep]
        nc = ds.n_contacts.values[keep]
        dz.append(2.0 * (nc - 2 * n_prime + 1) / n_prime)
        n_hyper.append(int(np.sum(nc >= 3 * n_prime - 1)) if e > 0 else 0)
        z_all.append(np.array([2.0 * contact_network(p).contacts.size / n for p in packings[e]]))
    mean = lambda a: np.array([np.mean(x) for x in a])                     # noqa: E731
    sem = lambda a: np.array([np.std(x, ddof=1) / np.sqrt(x.size) if x.size > 1 else np.nan for x in a])  # noqa: E731

    def onset_mask(w):
        return (eps > w["onset_min"]) & (eps <= w["onset_max"]) & (eps > 0)

    central = onset_mask(settings)
    idx = np.flatnonzero(central)

    def onset(samples, mask=central):
        sel = np.flatnonzero(mask)
        y = np.array([np.mean(samples[i]) for i in range(len(samples))])[sel]
        if np.any(y <= 0) or sel.size < 2:
            raise ValueError("Delta Z must be > 0 to fit a power law")
        return power_law(eps[sel], y)[0]

    beta, lo, hi, _ = bootstrap(dz, onset, n_boot)
    alt = windows.evaluate(settings["alternative_windows"], onset_mask, np.where(eps > 0, eps, np.nan),
                           lambda m: {"beta": onset(dz, m)}, central)

    pf = settings["peak_fit"]
    in_peak = (eps >= pf["eps_min"] * (1 - 1e-9)) & (eps <= pf["eps_max"] * (1 + 1e-9))
    grid = np.linspace(pf["eps_min"], pf["eps_max"], 2001)

    def peak(samples, degree=int(pf["degree"])):
        """(eps, phi_J) at the maximum of a degree-``degree`` polynomial in eps fitted to the mean
        phi_J over [eps_min, eps_max]; NaN where the maximum lies at an end of the range."""
        y = np.array([np.mean(s) for s in samples])[in_peak]
        c = np.polyfit(eps[in_peak], y, degree)
        f = np.polyval(c, grid)
        k = int(np.argmax(f))
        if k in (0, grid.size - 1):
            return np.array([np.nan, np.nan])
        return np.array([grid[k], f[k]])

    pk, pk_lo, pk_hi, pk_reps = bootstrap(phi, peak, n_boot)
    at_edge = float(np.mean(np.isnan(pk_reps[:, 0])))
    pk_alt = {d: peak(phi, int(d)) for d in pf["degree_alternatives"]}
    pk_sys = largest_shift(pk, list(pk_alt.values()))     # NaN (unmeasured) where a degree has no interior maximum
    peak_rule = (f"maximum of a degree-{pf['degree']} polynomial in eps fitted to the mean phi_J over "
                 f"{pf['eps_min']:g} <= eps <= {pf['eps_max']:g} ({int(in_peak.sum())} eps); degrees "
                 f"{pf['degree_alternatives']} as the estimator's systematic")
    peak_note = (f"{at_edge:.1%} of the bootstrap replicas put the maximum at an end of the range (left out of the "
                 "interval); other degrees: " + ", ".join(f"{d}: eps {v[0]:.3f}, phi_J {v[1]:.4f}"
                                                           for d, v in pk_alt.items()))
    packs = min(x.size for x in phi)
    reg = _regime(ens[eps[0]], n, packs, aspect_excess=eps.tolist())
    disc = float(np.mean(phi[0])) if eps[0] == 0 else float("nan")
    checks = [
        make_check("ellipse_zj_onset_exponent", float(beta), float(lo), float(hi),
                   dict(reg, fit_window=f"{settings['onset_min']:g} < eps <= {settings['onset_max']:g}",
                        fitted_eps=eps[idx].tolist(), variable="Delta Z = 2(N_c - 2N' + 1)/N' of the band packings"),
                   note="log-log least squares of the mean Delta Z per eps; bootstrap over packings within each eps",
                   **windows.check_terms(alt, "beta", float(beta))),
        make_check("ellipse_hypostatic_count", float(sum(n_hyper)), float(sum(n_hyper)), float(sum(n_hyper)),
                   dict(reg, rule="N_c >= 3N' - 1 counted over every packing with eps > 0"),
                   note="per eps: " + ", ".join(f"{e:g}: {h}" for e, h in zip(eps, n_hyper))),
        make_check("ellipse_phi_j_peak_aspect", float(pk[0]), float(pk_lo[0]), float(pk_hi[0]),
                   dict(reg, rule=peak_rule, window_reason=pf["reason"]),
                   note=f"phi_J of the discs by the same code and protocol: {disc:.4f}; " + peak_note,
                   systematic={"estimator": float(pk_sys[0])}),
        make_check("ellipse_phi_j_peak_height", float(pk[1]), float(pk_lo[1]), float(pk_hi[1]),
                   dict(reg, rule=peak_rule),
                   note=f"rise from the same code's disc phi_J ({disc:.4f}): {pk[1] - disc:.4f}; the published rise "
                        f"from the large-N disc value 0.842 is 0.049-0.055",
                   systematic={"estimator": float(pk_sys[1])}),
    ]
    data = xr.Dataset(
        {"phi_j": ("aspect_excess", mean(phi), {"long_name": "phi_J (band phi minus its Delta phi estimate)", "units": "1"}),
         "phi_j_sem": ("aspect_excess", sem(phi), {"long_name": "standard error of phi_J over packings", "units": "1"}),
         "z": ("aspect_excess", mean(z), {"long_name": "z_J of non-rattlers (" + RATTLER_RULE + ")", "units": "1"}),
         "z_sem": ("aspect_excess", sem(z), {"long_name": "standard error of z_J over packings", "units": "1"}),
         "z_all": ("aspect_excess", mean(z_all), {"long_name": "z_J with rattlers (2 N_c / N)", "units": "1"}),
         "dz_disc": ("aspect_excess", mean(dz), {"long_name": "Delta Z = 2(N_c - 2N' + 1)/N'", "units": "1"}),
         "dz_disc_sem": ("aspect_excess", sem(dz), {"long_name": "standard error of Delta Z over packings", "units": "1"}),
         "hypostatic_violations": ("aspect_excess", np.array(n_hyper), {"long_name": "packings with N_c >= 3N' - 1", "units": "1"}),
         "packings": ("aspect_excess", np.array([x.size for x in phi]), {"units": "1"}),
         "in_onset_fit": ("aspect_excess", central.astype(np.int8), {"units": "1"}),
         "onset_exponent": ((), float(beta), {"long_name": "beta in Delta Z ~ eps^beta", "units": "1"}),
         "onset_prefactor": ((), power_law(eps[idx], mean(dz)[idx])[1],
                             {"long_name": "A in Delta Z = A eps^beta (the onset fit)", "units": "1"}),
         "peak_aspect": ((), float(pk[0]), {"long_name": "eps at the maximum of phi_J", "units": "1"}),
         "peak_phi_j": ((), float(pk[1]), {"long_name": "phi_J at its maximum over eps", "units": "1"}),
         "N": ((), n, {"units": "1"})},
        coords={"aspect_excess": ("aspect_excess", eps, {"long_name": "a/b - 1", "units": "1"})})
    return data, checks


def analyze_bands(ens: dict, packings: dict, settings: dict, n_boot: int = 1000) -> tuple[xr.Dataset, list[dict]]:
    """The three bands of the ellipse DOS at each (eps, pressure), their exact counts, omega_s and omega*.

    Args:
        ens: aspect excess eps -> "pressure" ellipse ensemble dataset.
        packings: eps -> {pressure target: [(seed, EllipsePacking), ...]} of the converged, jammed, in-band ones.
        settings: the ``ellipse_bands`` config block (pressure, gap_ratio, omega_range,
            bins_per_decade, omega_s_pressure, omega_s_min, omega_s_max, alternative_windows).
        n_boot: bootstrap replicas over packings.
    Returns: (dataset over aspect_excess, pressure, omega: dos and its mean rotational_weight per
        bin, omega_s, omega_star, z, dz_disc, counts of resolved and misplaced band edges; checks
        ellipse_band_edge_mismatch, ellipse_omega_s_exponent,
        ellipse_omega_s_pressure_slope, ellipse_omega_star_dz_slope).
    """
    eps = np.array(sorted(ens), float)
    pressures = np.array(sorted(float(p) for p in settings["pressure"]))
    edges = log_bins(*settings["omega_range"], int(settings["bins_per_decade"]))
    ratio = float(settings["gap_ratio"])
    E, P, B = eps.size, pressures.size, edges.size - 1
    dos = np.full((E, P, B), np.nan)
    rotw = np.full((E, P, B), np.nan)
    shape = (E, P)
    omega_s_samples = [[None] * P for _ in range(E)]
    z, dz, w_star = np.full(shape, np.nan), np.full(shape, np.nan), np.full(shape, np.nan)
    q_res, r_res, bad = (np.zeros(shape, int) for _ in range(3))
    mismatches, multi_stress = [], 0
    n = None
    for a, e in enumerate(eps):
        ds = ens[e]
        n = int(ds.sizes["particle"])
        for b, pt in enumerate(pressures):
            sel = packings[e].get(float(pt), [])
            counts = [spectrum_counts(p, ratio) for _, p in sel]
            if not counts:
                continue
            for (seed, _), c in zip(sel, counts):
                multi_stress += c.n_self_stress != 1
                q_res[a, b] += c.predicted_edges[0] in c.edges
                r_res[a, b] += c.predicted_edges[1] in c.edges
                if c.misplaced_edges:
                    bad[a, b] += 1
                    mismatches.append((float(e), float(pt), seed, c.misplaced_edges, c.predicted_edges))
            allw = np.concatenate([c.omega for c in counts])
            allr = np.concatenate([c.rotational_weight for c in counts])
            dos[a, b] = density_of_states([c.omega for c in counts], edges)
            hit = np.digitize(allw, edges) - 1
            for j in range(B):
                m = hit == j
                rotw[a, b, j] = allr[m].mean() if m.any() else np.nan
            trans = [c.omega[c.translational_start:] for c in counts]
            w_star[a, b] = omega_star(edges, density_of_states(trans, edges))
            omega_s_samples[a][b] = np.array([c.omega_s for c in counts])
            z[a, b] = np.mean([2.0 * c.n_contacts / c.n_prime for c in counts])
            dz[a, b] = np.mean([c.dz_disc for c in counts])
    packs = int(min(len(s) for row in omega_s_samples for s in row if s is not None))
    reg = _regime(ens[eps[0]], n, packs, aspect_excess=eps.tolist(), pressure=pressures.tolist(), gap_ratio=ratio)
    total = int(sum(len(x) for row in omega_s_samples for x in row if x is not None))
    checks = [make_check("ellipse_band_edge_mismatch", float(bad.sum()), float(bad.sum()), float(bad.sum()),
                         dict(reg, packings_total=total, packings_with_more_than_one_self_stress=int(multi_stress),
                              quartic_edge_resolved=int(q_res.sum()),
                              rotational_edge_resolved=int(r_res.sum()),
                              rotational_edge_resolved_by_eps={f"{e:g}": int(r_res[a].sum()) for a, e in enumerate(eps)}),
                         note="misplaced (eps, p, seed, edges, predicted): " + repr(mismatches))]
    # omega_s ~ eps^s at the fit pressure, bootstrap over packings within each eps
    b0 = int(np.argmin(np.abs(np.log(pressures / float(settings["omega_s_pressure"])))))

    def s_mask(w):
        return (eps > w["omega_s_min"]) & (eps <= w["omega_s_max"])

    central = s_mask(settings)
    samples = [omega_s_samples[a][b0] for a in range(E)]

    def s_fit(smp, mask=central):
        sel = np.flatnonzero(mask)
        return power_law(eps[sel], np.array([np.mean(smp[i]) for i in sel]))[0]

    s, s_lo, s_hi, _ = bootstrap(samples, s_fit, n_boot)
    alt = windows.evaluate(settings["alternative_windows"], s_mask, eps, lambda m: {"s": s_fit(samples, m)}, central)
    checks.append(make_check("ellipse_omega_s_exponent", float(s), float(s_lo), float(s_hi),
                             dict(reg, fit_pressure=float(pressures[b0]),
                                  fit_window=f"{settings['omega_s_min']:g} < eps <= {settings['omega_s_max']:g}"),
                             note="omega_s: the (rank - 2N' + 2)-th mode above the floppy count (N_c - 2N' + 1 for one self-stress)",
                             **windows.check_terms(alt, "s", float(s))))
    # pressure dependence of omega_s: the mean over the eps of the window of d log omega_s / d log p,
    # bootstrap over packings within each (eps, p)
    ws = np.array([[np.mean(omega_s_samples[a][b]) for b in range(P)] for a in range(E)])
    cells = [(a, b) for a in np.flatnonzero(central) for b in range(P)]

    def p_slope(smp):
        y = {c: np.mean(v) for c, v in zip(cells, smp)}
        return np.mean([power_law(pressures, np.array([y[(a, b)] for b in range(P)]))[0]
                        for a in np.flatnonzero(central)])

    slopes = [power_law(pressures, ws[a])[0] for a in np.flatnonzero(central)]
    ps, ps_lo, ps_hi, _ = bootstrap([omega_s_samples[a][b] for a, b in cells], p_slope, n_boot)
    checks.append(make_check("ellipse_omega_s_pressure_slope", float(ps), float(ps_lo), float(ps_hi),
                             dict(reg, rule="d log omega_s / d log p over the pressures, mean over the eps of the "
                                            "omega_s window; bootstrap over packings within each (eps, p)"),
                             note="per eps: " + ", ".join(f"{e:g}: {v:.3f}" for e, v in zip(eps[central], slopes))))
    # omega* against Delta Z over every (eps, p): bootstrap over the (eps, p) points (not packings: omega* pools them)
    ok = np.isfinite(w_star) & (dz > 0)
    x, y = dz[ok], w_star[ok]
    slope, lo, hi, _ = bootstrap([np.column_stack([x, y])], lambda t: power_law(t[0][:, 0], t[0][:, 1])[0], n_boot)
    checks.append(make_check("ellipse_omega_star_dz_slope", float(slope), float(lo), float(hi),
                             dict(reg, points=int(ok.sum()), rule="omega*: half plateau of the translational band's "
                                  "DOS (modes above the rotational band's exact count); bootstrap over (eps, p) points"),
                             note=f"against 6 - z instead: slope {power_law(6.0 - z[ok], y)[0]:.3f} (the sign along z: "
                                  "ellipse_omega_star_z_sign)"))
    eq_data, eq_checks = _omega_star_equal_z(eps, packings, settings, edges, ratio, n_boot, reg)
    checks.extend(eq_checks)
    centres = np.sqrt(edges[1:] * edges[:-1])
    data = xr.Dataset(
        {"dos": (("aspect_excess", "pressure", "omega"), dos, {"long_name": "D(omega) per mode", "units": "omega^-1"}),
         "rotational_weight": (("aspect_excess", "pressure", "omega"), rotw,
                               {"long_name": "mean rotational weight of the modes in the bin", "units": "1"}),
         "omega_s": (("aspect_excess", "pressure"), ws, {"long_name": "rotational band's upper edge", "units": "omega"}),
         "omega_star": (("aspect_excess", "pressure"), w_star, {"long_name": "translational band's omega*", "units": "omega"}),
         "z": (("aspect_excess", "pressure"), z, {"long_name": "z of non-rattlers", "units": "1"}),
         "dz_disc": (("aspect_excess", "pressure"), dz, {"long_name": "Delta Z = 2(N_c - 2N' + 1)/N'", "units": "1"}),
         "quartic_edge_resolved": (("aspect_excess", "pressure"), q_res,
                                   {"long_name": "packings with a band edge at 3N' - 2 - rank modes", "units": "1"}),
         "rotational_edge_resolved": (("aspect_excess", "pressure"), r_res,
                                      {"long_name": "packings with a band edge at N' modes (the quartic and rotational bands together)", "units": "1"}),
         "misplaced_edges": (("aspect_excess", "pressure"), bad,
                             {"long_name": "packings with a band edge at another count", "units": "1"}),
         "in_omega_s_fit": ("aspect_excess", central.astype(np.int8), {"units": "1"}),
         "omega_s_exponent": ((), float(s), {"long_name": "s in omega_s ~ eps^s", "units": "1"}),
         "omega_star_dz_slope": ((), float(slope), {"long_name": "slope of log omega* against log Delta Z", "units": "1"}),
         "omega_edges": ("omega_edge", edges, {"long_name": "frequency bin edges of the DOS", "units": "omega"}), "N": ((), n, {"units": "1"})},
        coords={"aspect_excess": ("aspect_excess", eps, {"long_name": "a/b - 1", "units": "1"}),
                "pressure": ("pressure", pressures, {"long_name": "target pressure", "units": "eps d_small^-2"}),
                "omega": ("omega", centres, {"long_name": "frequency (bin centre)", "units": "(eps/(m d_small^2))^(1/2)"})})
    return xr.merge([data, eq_data]), checks


def _omega_star_equal_z(eps, packings, settings, edges, ratio, n_boot, reg):
    """Does omega* depend on z alone (Zeravcic 2009)?  At each eps, z and omega* of the translational
    band over the union of the band pressures and ``equal_z_pressure`` (higher pressures raise z at
    small eps into the z range of larger eps); for each pair of eps whose z ranges overlap, ln omega*
    of each, interpolated linearly in z to the middle of the overlap, and their difference (larger
    eps minus smaller); the check is the largest |difference| over the pairs, bootstrap over packings
    within each (eps, p) (the pairs and their z fixed on the full sample).

    Returns: (dataset over aspect_excess, z_pressure: z_equal_z, omega_star_equal_z,
    omega_star_z_slope; the checks ellipse_omega_star_equal_z (the worst pair) and
    ellipse_omega_star_z_sign (d ln omega*/dz > 0 at every eps: z - z_iso(sphere), not z_iso(ellipse) - z)).
    """
    pz = np.array(sorted({float(p) for p in settings["pressure"]} | {float(p) for p in settings["equal_z_pressure"]}))
    cells, index = [], {}
    for a, e in enumerate(eps):
        for b, pt in enumerate(pz):
            sel = packings[e].get(float(pt), [])
            if not sel:
                continue
            counts = [spectrum_counts(p, ratio) for _, p in sel]
            index[a, b] = len(cells)
            cell = np.empty(len(counts), dtype=object)          # (z, translational frequencies) per packing
            cell[:] = [(2.0 * c.n_contacts / c.n_prime, c.omega[c.translational_start:]) for c in counts]
            cells.append(cell)

    def tables(samples):
        z = np.full((eps.size, pz.size), np.nan)
        w = np.full((eps.size, pz.size), np.nan)
        for (a, b), k in index.items():
            z[a, b] = np.mean([x[0] for x in samples[k]])
            w[a, b] = omega_star(edges, density_of_states([x[1] for x in samples[k]], edges))
        return z, w

    def pairs(z, w):
        out = []
        for a in range(eps.size):
            for c in range(a + 1, eps.size):
                ok_a, ok_c = np.isfinite(z[a]) & np.isfinite(w[a]), np.isfinite(z[c]) & np.isfinite(w[c])
                if ok_a.sum() < 2 or ok_c.sum() < 2:
                    continue
                lo, hi = max(z[a, ok_a].min(), z[c, ok_c].min()), min(z[a, ok_a].max(), z[c, ok_c].max())
                if hi <= lo:
                    continue
                zm = 0.5 * (lo + hi)
                la = np.interp(zm, *_sorted(z[a, ok_a], np.log(w[a, ok_a])))
                lc = np.interp(zm, *_sorted(z[c, ok_c], np.log(w[c, ok_c])))
                out.append((a, c, zm, lc - la))
        return out

    def at_pairs(z, w, found):
        """ln omega* differences of the pairs ``found`` (their eps and z fixed), each at its z."""
        out = []
        for a, c, zm, _ in found:
            ok_a, ok_c = np.isfinite(z[a]) & np.isfinite(w[a]), np.isfinite(z[c]) & np.isfinite(w[c])
            if ok_a.sum() < 2 or ok_c.sum() < 2:
                out.append(np.nan)
                continue
            out.append(np.interp(zm, *_sorted(z[c, ok_c], np.log(w[c, ok_c])))
                       - np.interp(zm, *_sorted(z[a, ok_a], np.log(w[a, ok_a]))))
        return np.array(out)

    def z_slopes(z, w):
        """d ln omega* / dz along pressure at each eps (least squares over its finite points)."""
        out = np.full(eps.size, np.nan)
        for a in range(eps.size):
            ok = np.isfinite(z[a]) & np.isfinite(w[a]) & (w[a] > 0)
            if ok.sum() >= 2 and np.ptp(z[a, ok]) > 0:
                out[a] = np.polyfit(z[a, ok], np.log(w[a, ok]), 1)[0]
        return out

    z0, w0 = tables(cells)
    found = pairs(z0, w0)

    def stat(samples):
        z, w = tables(samples)
        d = at_pairs(z, w, found)
        worst = float(np.max(np.abs(d))) if d.size and np.all(np.isfinite(d)) else np.nan
        return np.concatenate([[worst, float(np.mean(d)) if d.size else np.nan], d, z_slopes(z, w)])

    est, lo, hi, _ = bootstrap(cells, stat, n_boot)
    k = len(found)
    d_est, d_lo, d_hi = est[2:2 + k], lo[2:2 + k], hi[2:2 + k]
    sl, sl_lo, sl_hi = est[2 + k:], lo[2 + k:], hi[2 + k:]
    reg_eq = dict(reg, pressure=pz.tolist(), pairs=[[float(eps[a]), float(eps[c]), round(float(zm), 4)]
                                                    for a, c, zm, _ in found])
    check = make_check("ellipse_omega_star_equal_z", float(est[0]), float(lo[0]), float(hi[0]),
                       dict(reg_eq, rule="the largest |ln omega*(larger eps) - ln omega*(smaller eps)| over the pairs "
                                         "at equal z (the middle of the overlap of their z ranges over pressure, "
                                         "linear in z): every pair must lie in the band, so a mean cannot hide two "
                                         "opposite ones; omega* by the half-plateau rule on the translational band; "
                                         "bootstrap over packings"),
                       note=f"mean over the pairs {est[1]:+.3f} [{lo[1]:+.3f}, {hi[1]:+.3f}]; per pair (eps, eps, z: "
                            "difference [95 %]): " + ", ".join(
                                f"({eps[a]:g}, {eps[c]:g}, {zm:.3f}: {d_est[j]:+.3f} [{d_lo[j]:+.3f}, {d_hi[j]:+.3f}])"
                                for j, (a, c, zm, _) in enumerate(found)))
    # the count of eps whose omega* falls with z, with its interval: at least those resolved below 0,
    # at most those not resolved above 0
    falls = int(np.sum(~(sl > 0)))
    surely = int(np.sum(np.isfinite(sl_hi) & (sl_hi < 0)))
    maybe = int(np.sum(~(np.isfinite(sl_lo) & (sl_lo > 0))))
    sign = make_check("ellipse_omega_star_z_sign", float(falls), float(surely), float(maybe),
                      dict(reg_eq, rule="per eps, d ln omega*/dz along pressure (least squares over the pressures, "
                                        "bootstrap over packings); counted: the eps whose slope is <= 0, its interval "
                                        "from those whose 95 % interval lies wholly below 0 to those whose interval "
                                        "does not lie wholly above 0. omega* ~ z - z_iso(sphere) rises with z; "
                                        "~ z_iso(ellipse) - z would fall"),
                      note="d ln omega*/dz per eps: " + ", ".join(
                          f"{e:g}: {sl[j]:+.2f} [{sl_lo[j]:+.2f}, {sl_hi[j]:+.2f}]" for j, e in enumerate(eps)))
    data = xr.Dataset({"z_equal_z": (("aspect_excess", "z_pressure"), z0, {"long_name": "mean z of non-rattlers",
                                                                          "units": "1"}),
                       "omega_star_equal_z": (("aspect_excess", "z_pressure"), w0,
                                              {"long_name": "translational band's omega*", "units": "omega"}),
                       "omega_star_z_slope": (("aspect_excess",), sl, {"long_name": "d ln omega* / dz along pressure",
                                                                        "units": "1"}),
                       "omega_star_z_slope_ci95": (("aspect_excess", "bound"), np.stack([sl_lo, sl_hi], axis=-1),
                                                   {"long_name": "95 % bootstrap interval of omega_star_z_slope",
                                                    "units": "1"})},
                      coords={"z_pressure": ("z_pressure", pz, {"long_name": "target pressure of the equal-z "
                                                                             "comparison", "units": "eps d_small^-2"})})
    return data, [check, sign]


def _sorted(x, y):
    """(x, y) sorted by x (for np.interp)."""
    k = np.argsort(x)
    return x[k], y[k]
