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
fig, ax = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
for k, mu in enumerate(ds.mu.values):
    if mu == 0:
        continue
    z, nm = ds.z.values[:, k], ds.n_m.values[:, k]
    ax[0].plot(z.ravel(), nm.ravel(), "o", ms=3, alpha=0.4, color=f"C{k}")
    ax[0].plot(np.nanmean(z, axis=0), np.nanmean(nm, axis=0), "-", color=f"C{k}", label=fr"$\mu = {mu:g}$")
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
fig.savefig(sm.output.pdf)
fig.savefig(sm.output.png, dpi=120)
