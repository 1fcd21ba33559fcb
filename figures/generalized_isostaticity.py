"""Figure generalized_isostaticity: n_m against z with the line n_m = z - 3 (review Fig. 18)."""
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from jamrepro.pipeline.common import setup_logging  # noqa: E402

sm = snakemake  # noqa: F821
setup_logging(sm)
ds = xr.open_dataset(sm.input.nc)
fig, ax = plt.subplots(1, 3, figsize=(16, 4.6), constrained_layout=True, gridspec_kw={"width_ratios": [1, 1, 1.2]})
for k, mu in enumerate(ds.mu.values):
    if mu == 0:
        continue
    z, nm = ds.z.values[:, k], ds.n_m.values[:, k]
    ax[0].plot(z.ravel(), nm.ravel(), "o", ms=3, alpha=0.4, color=f"C{k}")
    ax[0].plot(np.nanmean(z, axis=0), np.nanmean(nm, axis=0), "-", color=f"C{k}", label=fr"$\mu = {mu:g}$")
if "z_slow" in ds:                                   # the slow preparation on the same seeds (issue 27)
    zs, ns = ds.z_slow.values, ds.n_m_slow.values
    ax[0].plot(np.nanmean(zs, axis=0), np.nanmean(ns, axis=0), "k^-", ms=5, lw=1,
               label=f"slow preparation, $\\mu$ = {float(ds.attrs.get('slow_mu', np.nan)):g}")
zz = np.linspace(3.0, 4.2, 10)
ax[0].plot(zz, zz - 3.0, "k--", lw=1, label="$n_m = z - 3$")
ax[0].set(xlabel="$z$", ylabel="$n_m$ (mobilized contacts per disc)", title="no stable packing above the line")
ax[0].legend(fontsize=7)
centres = 0.5 * (ds.log_bin_edges.values[1:] + ds.log_bin_edges.values[:-1])
for k, mu in enumerate(ds.mu.values):
    if mu > 0:
        ax[1].step(centres, ds.log_unmobilization_count.values[k], where="mid", label=fr"$\mu = {mu:g}$", color=f"C{k}")
ax[1].axvline(-6.0, color="k", ls=":", label="threshold $10^{-6}$")
ax[1].set(yscale="log", xlabel=r"$\log_{10}(1 - |f_t|/\mu f_n)$", ylabel="contacts", title="mobilization")
ax[1].legend(fontsize=7)
# Appendix Table 1 for real packings: seed means at the lowest pressure
low = int(np.argmin(ds.pressure.values))
rows = []
for k, mu in enumerate(ds.mu.values):
    m = lambda v: float(np.nanmean(ds[v].values[:, k, low]))
    n1, nc, nm = m("n_prime"), m("n_contacts"), m("n_mobilized")
    if mu == 0:
        rows.append([f"{mu:g}", "2N'", f"{2 * n1:.0f}", f"N_c {nc:.0f}", f"{m('rank_frictionless'):.0f}",
                     f"{nc - m('rank_frictionless'):.1f}"])
    else:
        rows.append([f"{mu:g}", "3N'", f"{3 * n1:.0f}", f"2N_c {2 * nc:.0f}", f"{m('rank_frictional'):.0f}",
                     f"{2 * nc - m('rank_frictional'):.0f}"])
        rows.append(["", "3N'", f"{3 * n1:.0f}", f"2N_c-N_m {2 * nc - nm:.0f}", f"{m('rank_generalized'):.0f}",
                     f"{2 * nc - nm - m('rank_generalized'):.0f}"])
ax[2].axis("off")
tab = ax[2].table(cellText=rows, colLabels=["mu", "equations", "#", "force unknowns", "rank", "self-stresses"],
                  loc="center", cellLoc="center")
tab.auto_set_font_size(False)
tab.set_fontsize(7)
ax[2].set_title(f"Appendix Table 1, real packings (P = {ds.pressure.values[low]:.0e}, seed means;\n"
                "mu = 0: normal forces only; mu > 0: with f_t, then with mobilized f_t = ±mu f_n)", fontsize=8)
fig.savefig(sm.output.pdf)
fig.savefig(sm.output.png, dpi=120)
