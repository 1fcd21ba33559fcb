"""Figure friction_zc: z_J and phi_J of frictional discs against mu (review Fig. 17a)."""
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from jamrepro.pipeline.common import setup_logging  # noqa: E402

sm = snakemake  # noqa: F821
setup_logging(sm)
ds = xr.open_dataset(sm.input.nc)
mu = ds.mu.values
pos = mu > 0
x0 = mu[pos].min() / 10.0                      # mu = 0 drawn one decade left of the smallest mu
x = np.where(pos, mu, x0)
fig, ax = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
for a, (v, lab) in zip(ax, (("z_j", r"$z_J$"), ("phi_j", r"$\phi_J$"))):
    est = ds[v].values
    err = np.stack([est - ds[f"{v}_low"].values, ds[f"{v}_high"].values - est])
    a.errorbar(x, est, yerr=err, fmt="o-", ms=4, capsize=2, label=f"N = {ds.sizes.get('particle', '')}"
               f"{int(ds.sizes['seed'])} seeds" if False else f"{int(ds.sizes['seed'])} seeds per mu")
    a.set(xscale="log", xlabel=r"$\mu$ (leftmost point: $\mu = 0$)", ylabel=lab)
ax[0].plot(ds.published_mu, ds.published_z_j, "s", mfc="none", color="C3", label="published 2D (approximate)")
ax[0].axhline(4.0, color="0.5", ls=":", lw=1)
ax[0].axhline(3.0, color="k", ls="--", lw=1, label="$d + 1 = 3$")
ax[0].set_title(r"$z_J(\mu)$: from 4 to 3")
ax[1].set_title(r"$\phi_J(\mu)$ decreasing")
for a in ax:
    a.legend(fontsize=7)
fig.savefig(sm.output.pdf)
fig.savefig(sm.output.png, dpi=120)
