"""Figure "dos": vibrational density of states near jamming (review Figs. 8-9; Silbert, Liu,
Nagel PRL 95, 098301 (2005)).

Per packing the complete spectrum of the backbone dynamical matrix (unit masses) is binned on
log-spaced frequency bins; D(omega) pools all modes of all packings at one Delta phi.  omega*
is where D falls to half its plateau (:func:`jamrepro.observables.modes.omega_star`:
plateau = maximum of D, crossing interpolated in log omega, scanning down from the maximum),
fitted against Delta z = z - 2d over the bulk window.  Flatness: D averaged over
0.01 < omega < 0.1 divided by D over 0.1 < omega < 1 at the smallest Delta phi (-> 1 at J).
Participation ratios are averaged per bin.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..observables.contacts import contact_network
from ..observables.modes import log_bins, omega_star, vibrational_modes
from . import windows
from .checks import make_check
from .fits import bootstrap_joint
from .tables import fit_mask, slope

LOW, MID = (0.01, 0.1), (0.1, 1.0)


def analyze(packings: dict, settings: dict, n_boot: int = 1000) -> tuple[xr.Dataset, list[dict]]:
    """D(omega), participation ratios and omega* per system; checks of the omega* slope and flatness.

    Args:
        packings: system -> {Delta phi: [(seed, Packing), ...]} (3D harmonic); only seeds present
            at every Delta phi are used.
        settings: the ``dos`` config block: omega_range (omega_min, omega_max), in
            (eps/(m d_small^2))^1/2, and bins_per_decade of the log bins; min_dphi_n2 and
            max_dphi, the bulk fit window (:func:`~.tables.fit_mask`); alternative_windows, its
            alternatives (the systematic of the omega* slope, :mod:`.windows`).
        n_boot: bootstrap replicas over packings.
    Returns: (dataset over system, delta_phi, omega: dos (per mode, (eps/(m d_small^2))^-1/2),
        participation (1), omega_star, delta_z = z - 2d, in_fit, omega_edges, the fitted
        omega_star_slope and plateau_flatness (1); checks dos_omega_star_slope and
        dos_plateau_flatness per system).
    """
    lo_w, hi_w = settings["omega_range"]
    edges = log_bins(lo_w, hi_w, int(settings["bins_per_decade"]))
    centres = np.sqrt(edges[1:] * edges[:-1])
    widths = np.diff(edges)
    low_bins = (centres > LOW[0]) & (centres < LOW[1])
    mid_bins = (centres > MID[0]) & (centres < MID[1])
    checks, parts = [], []
    for system, by_t in packings.items():
        targets = np.array(sorted(by_t))
        seeds = sorted(set.intersection(*[{s for s, _ in by_t[t]} for t in targets]))
        S, T, B = len(seeds), len(targets), len(centres)
        counts = np.zeros((S, T, B))
        pr_sum = np.zeros((S, T, B))
        modes_n = np.zeros((S, T))
        z = np.zeros((S, T))
        extra_zero = 0
        n = d = None
        for ti, t in enumerate(targets):
            for s, p in by_t[t]:
                if s not in seeds:
                    continue
                si = seeds.index(s)
                n, d = p.n, p.dim
                net = contact_network(p)
                m = vibrational_modes(p, net)
                extra_zero += int(m.n_zero != d)
                k = np.searchsorted(edges, m.omega, side="right") - 1
                ok = (k >= 0) & (k < B)
                counts[si, ti] = np.bincount(k[ok], minlength=B)
                pr_sum[si, ti] = np.bincount(k[ok], weights=m.participation[ok], minlength=B)
                modes_n[si, ti] = m.omega.size
                z[si, ti] = net.z
        fit = fit_mask(targets, n, float(settings["min_dphi_n2"]), float(settings["max_dphi"]))
        table = np.concatenate([counts, modes_n[..., None], z[..., None]], axis=-1)   # (S, T, B + 2)

        def summaries(tab):
            c, tot, zz = tab[..., :B].sum(0), tab[..., B].sum(0), tab[..., B + 1].mean(0)
            D = c / (tot[:, None] * widths)
            ws = np.array([omega_star(edges, D[ti]) for ti in range(T)])
            return D, ws, zz - 2 * d

        def stat(tab, fit=fit):
            D, ws, dz = summaries(tab)
            flat = D[0, low_bins].mean() / D[0, mid_bins].mean()
            return np.array([slope(dz[fit], ws[fit]), flat])

        est, lo, hi, _ = bootstrap_joint(table, stat, n_boot)
        alt = windows.evaluate(settings["alternative_windows"],
                               lambda w: fit_mask(targets, n, float(w["min_dphi_n2"]), float(w["max_dphi"])),
                               targets, lambda f: {"slope": stat(table, f)[0]}, central=fit)
        D, ws, dz = summaries(table)
        with np.errstate(invalid="ignore", divide="ignore"):
            pr = pr_sum.sum(0) / counts.sum(0)
        regime = {"system": system, "dim": d, "alpha": 2.0, "N": n, "packings": S,
                  "fit_delta_phi": [float(targets[fit].min()), float(targets[fit].max())],
                  "fit_rule": f"Delta phi N^2 >= {settings['min_dphi_n2']:g} and Delta phi <= "
                              f"{settings['max_dphi']:g}",
                  "omega_star_rule": "D falls to half of its maximum, scanning down from the maximum",
                  "packings_with_extra_zero_modes": extra_zero}
        checks.append(make_check("dos_omega_star_slope", float(est[0]), float(lo[0]), float(hi[0]), regime,
                                 "log-log slope of omega* against <z> - 2d; bootstrap over packings",
                                 **windows.check_terms(alt, "slope", float(est[0]))))
        checks.append(make_check("dos_plateau_flatness", float(est[1]), float(lo[1]), float(hi[1]),
                                 dict(regime, delta_phi=float(targets[0])),
                                 f"D over {LOW} / D over {MID} at Delta phi = {targets[0]:g}; the same ratio at "
                                 f"Delta phi = {targets[-1]:g} is "
                                 f"{D[-1, low_bins].mean() / D[-1, mid_bins].mean():.3f}"))
        parts.append(xr.Dataset(
            {"dos": (("delta_phi", "omega"), D, {"long_name": "density of vibrational states D(omega), "
                                                 "normalized per mode", "units": "(eps/(m d_small^2))^-1/2"}),
             "participation": (("delta_phi", "omega"), pr, {"long_name": "mean participation ratio of the modes "
                                                            "in the bin", "units": "1"}),
             "omega_star": (("delta_phi",), ws, {"long_name": "omega*, D at half its plateau",
                                                 "units": "(eps/(m d_small^2))^1/2"}),
             "delta_z": (("delta_phi",), dz, {"long_name": "z - 2d", "units": "1"}),
             "in_fit": (("delta_phi",), fit.astype(np.int8), {"long_name": "point used in the fit", "units": "1"}),
             "omega_edges": (("omega_edge",), edges, {"long_name": "frequency bin edges",
                                                      "units": "(eps/(m d_small^2))^1/2"}),
             "omega_star_slope": ((), est[0], {"long_name": "slope of omega* against Delta z", "units": "1"}),
             "plateau_flatness": ((), est[1], {"long_name": "D(0.01..0.1) / D(0.1..1) at the smallest Delta phi",
                                               "units": "1"}),
             "n_packings": ((), S, {"long_name": "packings pooled", "units": "1"}),
             "N": ((), n, {"long_name": "number of particles", "units": "1"})},
            coords={"delta_phi": targets, "omega": centres}).expand_dims(system=[system]))
    ds = xr.merge(parts, join="outer", compat="no_conflicts")
    ds["delta_phi"].attrs.update(long_name="excess packing fraction phi - phi_c", units="1")
    ds["omega"].attrs.update(long_name="frequency (bin centre, geometric mean)", units="(eps/(m d_small^2))^1/2")
    return ds, checks
