"""Figure ellipse_bands: the three bands of the soft-ellipse DOS coloured by rotational weight
(review Figs. 22-23), the rotational band edge omega_s against eps and omega* against Delta Z."""
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from jamrepro.pipeline.common import setup_logging  # noqa: E402

sm = snakemake  # noqa: F821
setup_logging(sm)
ds = xr.open_dataset(sm.input.nc)
e, p, w = ds.aspect_excess.values, ds.pressure.values, ds.omega.values
mid = int(np.argmin(np.abs(np.log(p / 1e-4))))
fig, ax = plt.subplots(1, 4, figsize=(20, 4.5), constrained_layout=True)
cmap = plt.cm.coolwarm
for k, x in enumerate(e):                      # every eps at one pressure
    D, r = ds.dos.values[k, mid], ds.rotational_weight.values[k, mid]
    ax[0].plot(w, np.where(D > 0, D, np.nan) * 3.0 ** k, "-", color="0.7", lw=0.8)
    ax[0].scatter(w, np.where(D > 0, D, np.nan) * 3.0 ** k, c=r, cmap=cmap, vmin=0, vmax=1, s=10)
    ax[0].annotate(f"eps={x:g}", (w[-1], np.nanmax(D) * 3.0 ** k), fontsize=7, ha="right")
ax[0].set(xscale="log", yscale="log", xlabel=r"$\omega$", ylabel=r"$D(\omega)$ (offset)",
          title=f"p = {p[mid]:.0e}: colour = rotational weight")
k = int(np.argmin(np.abs(e - 0.1)))             # one eps at every pressure
for j, pt in enumerate(p):
    D, r = ds.dos.values[k, j], ds.rotational_weight.values[k, j]
    ax[1].plot(w, np.where(D > 0, D, np.nan) * 3.0 ** j, "-", color="0.7", lw=0.8)
    sc = ax[1].scatter(w, np.where(D > 0, D, np.nan) * 3.0 ** j, c=r, cmap=cmap, vmin=0, vmax=1, s=10)
    ax[1].annotate(f"p={pt:.0e}", (w[-1], np.nanmax(D) * 3.0 ** j), fontsize=7, ha="right")
ax[1].set(xscale="log", yscale="log", xlabel=r"$\omega$", title=f"eps = {e[k]:g} at every pressure")
fig.colorbar(sc, ax=ax[1], label="rotational weight")
fit = ds.in_omega_s_fit.values == 1
for j, pt in enumerate(p):
    ax[2].plot(e, ds.omega_s.values[:, j], "o-", ms=4, label=f"p={pt:.0e}")
xx = e[fit]
ax[2].plot(xx, ds.omega_s.values[fit, mid][0] * xx / xx[0], "k--", lw=1, label="slope 1")
ax[2].set(xscale="log", yscale="log", xlabel=r"$\epsilon$", ylabel=r"$\omega_s$",
          title=f"rotational band edge (slope {float(ds.omega_s_exponent):.2f})")
ax[2].legend(fontsize=7)
dz, ws = ds.dz_disc.values.ravel(), ds.omega_star.values.ravel()
ok = np.isfinite(ws) & (dz > 0)
ax[3].plot(dz[ok], ws[ok], "o", ms=4)
ax[3].plot(np.sort(dz[ok]), np.sort(dz[ok]) * np.nanmedian(ws[ok] / dz[ok]), "k--", lw=1, label="slope 1")
ax[3].set(xscale="log", yscale="log", xlabel=r"$\Delta Z = z - z^{\rm disc}_{\rm iso}(N')$", ylabel=r"$\omega^*$",
          title=f"translational band: slope {float(ds.omega_star_dz_slope):.2f}")
ax[3].legend(fontsize=7)
fig.savefig(sm.output.pdf)
fig.savefig(sm.output.png, dpi=120)
