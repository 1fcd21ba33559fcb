"""Figure ellipse_z_phi: phi_J and z_J of soft ellipses against the aspect excess (review Fig. 20's message)."""
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from jamrepro.pipeline.common import setup_logging  # noqa: E402

sm = snakemake  # noqa: F821
setup_logging(sm)
ds = xr.open_dataset(sm.input.nc)
e = ds.aspect_excess.values
fig, ax = plt.subplots(1, 3, figsize=(15, 4.5), constrained_layout=True)
ax[0].errorbar(e, ds.phi_j, yerr=ds.phi_j_sem, fmt="o-", ms=4, label=f"N={int(ds.N)}")
ax[0].axvline(float(ds.peak_aspect), color="C3", ls=":", label=f"peak eps = {float(ds.peak_aspect):.2f}")
ax[0].axvspan(0.30, 0.45, color="0.9", label="published maxima 0.30-0.45")
ax[0].set(xlabel=r"$\epsilon = a/b - 1$", ylabel=r"$\phi_J$", title=r"$\phi_J(\epsilon)$: cusp at the discs, a maximum")
ax[0].legend(fontsize=7)
ax[1].errorbar(e, ds.z, yerr=ds.z_sem, fmt="o-", ms=4, label="rattlers removed")
ax[1].plot(e, ds.z_all, "s--", mfc="none", ms=4, label="rattlers included")
ax[1].axhline(6.0, color="k", ls="--", lw=1, label="isostatic 6")
ax[1].axhline(4.0, color="0.5", ls=":", lw=1, label="discs 4")
ax[1].set(xlabel=r"$\epsilon$", ylabel=r"$z_J$", title="hypostatic: $z_J < 6$")
ax[1].legend(fontsize=7)
pos = (e > 0) & (ds.dz_disc.values > 0)
fit = ds.in_onset_fit.values == 1
ax[2].errorbar(e[pos], ds.dz_disc.values[pos], yerr=ds.dz_disc_sem.values[pos], fmt="o", mfc="none", ms=4)
ax[2].plot(e[fit], ds.dz_disc.values[fit], "o", color="C0", ms=4, label="in fit")
b, a = float(ds.onset_exponent), float(ds.onset_prefactor)
ax[2].plot(e[fit], a * e[fit] ** b, "-", color="C3", label=fr"$\propto \epsilon^{{{b:.2f}}}$ (published 1/2)")
ax[2].set(xscale="log", yscale="log", xlabel=r"$\epsilon$", ylabel=r"$\Delta Z = z - z^{\rm disc}_{\rm iso}(N')$",
          title="square-root onset")
ax[2].legend(fontsize=7)
fig.savefig(sm.output.pdf)
fig.savefig(sm.output.png, dpi=120)
