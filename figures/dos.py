"""Figure dos: D(omega) of 3D harmonic packings at several Delta phi, omega* vs Delta z (review Fig. 8),
and the participation ratio against omega (Fig. 9's message)."""
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from jamrepro.pipeline.common import setup_logging  # noqa: E402

sm = snakemake  # noqa: F821
setup_logging(sm)
ds = xr.open_dataset(sm.input.nc)
fig, ax = plt.subplots(1, 3, figsize=(15, 4.5), constrained_layout=True)
for system in ds.system.values:
    s = ds.sel(system=system)
    x = s.delta_phi.values
    cols = plt.cm.viridis(np.linspace(0, 0.9, len(x)))
    for k, t in enumerate(x):
        D = s.dos.values[k]
        ax[0].plot(s.omega, np.where(D > 0, D, np.nan), "-", color=cols[k], lw=1, label=fr"$\Delta\phi$={t:.0e}")
        ax[2].plot(s.omega, s.participation.values[k], "-", color=cols[k], lw=1)
        ws = float(s.omega_star.values[k])
        if np.isfinite(ws):
            ax[0].plot(ws, 0.5 * np.nanmax(D), "v", color=cols[k], ms=4)
    dz, ws = s.delta_z.values, s.omega_star.values
    ok = (dz > 0) & np.isfinite(ws)
    fit = ok & (s.in_fit.values == 1)
    ax[1].plot(dz[ok], ws[ok], "o", mfc="none", label=f"{system} N={int(s.N)}")
    ax[1].plot(dz[fit], ws[fit], "o", color="C0", label="in fit")
    c = np.exp(np.mean(np.log(ws[fit]) - np.log(dz[fit])))
    xx = np.array([dz[ok].min(), dz[ok].max()])
    ax[1].plot(xx, c * xx, "k--", lw=1, label=f"slope 1; fit {float(s.omega_star_slope):.3f}")
ax[0].set(xscale="log", yscale="log", xlabel=r"$\omega$", ylabel=r"$D(\omega)$",
          title=r"density of states ($\triangledown$: $\omega^*$)")
ax[0].legend(fontsize=6, ncol=2)
ax[1].set(xscale="log", yscale="log", xlabel=r"$\Delta z = z - 2d$", ylabel=r"$\omega^*$",
          title=r"$\omega^* \sim \Delta z$")
ax[1].legend(fontsize=7)
ax[2].set(xscale="log", xlabel=r"$\omega$", ylabel=r"participation ratio $\mathcal{P}$",
          title="extended mid band, localized top band")
fig.suptitle(f"dos, {ds.attrs.get('scale')} scale")
for out in (sm.output.pdf, sm.output.png):
    fig.savefig(out, dpi=120)
