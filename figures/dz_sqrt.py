"""Figure dz_sqrt: Delta z = z - 2d against Delta phi (review Fig. 7a), with the finite-size excess."""
import itertools

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from jamrepro.pipeline.common import setup_logging  # noqa: E402

sm = snakemake  # noqa: F821
setup_logging(sm)
ds = xr.open_dataset(sm.input.nc)
fig, ax = plt.subplots(1, 2, figsize=(11, 4.5), constrained_layout=True)
x = ds.delta_phi.values
for system in ds.system.values:
    for alpha in ds.alpha.values:
        s = ds.sel(system=system, alpha=alpha)
        if not np.isfinite(s.beta):
            continue
        lab = f"{system} N={int(s.N)}, alpha={alpha:g}"
        dz = s.delta_z.values
        pos = dz > 0
        line = ax[0].errorbar(x[pos], dz[pos], yerr=s.delta_z_sem.values[pos], fmt="o", ms=4, label=lab)
        fit = s.in_fit.values == 1
        ax[0].plot(x[fit], float(s.z0) * x[fit] ** float(s.beta), "-", color=line[0].get_color(), lw=1,
                   label=fr"  fit $\beta$ = {float(s.beta):.3f}")
        ax[1].plot(x, s.delta_z_iso, "o-", ms=4, label=lab)
        ax[1].axhline(2 / int(s.N), color="gray", lw=0.5)
xx = np.array([x.min(), x.max()])
beta = float(ds.published_beta)
for system, style in zip(ds.system.values, itertools.cycle(("k--", "k:", "k-."))):
    z0, d = float(ds.published_z0.sel(system=system)), int(ds.dimension.sel(system=system))
    ax[0].plot(xx, z0 * xx ** beta, style, lw=1, label=fr"${z0:g}\,\Delta\phi^{{{beta:g}}}$ ({d}D, O'Hern)")
ax[0].set(xscale="log", yscale="log", xlabel=r"$\Delta\phi$", ylabel=r"$\Delta z = z - 2d$",
          title=r"$\Delta z \sim \Delta\phi^{1/2}$ (points with $z > 2d$)")
ax[0].legend(fontsize=7)
ax[1].set(xscale="log", yscale="symlog", xlabel=r"$\Delta\phi$",
          ylabel=r"$2(N_c - [d(N'-1)+1])/N'$",
          title="excess over finite-size isostaticity (Goodrich 2012)")
ax[1].set_ylim(bottom=0)
ax[1].legend(fontsize=7)
fig.suptitle(f"dz_sqrt, {ds.attrs.get('scale')} scale: the low-$\\Delta\\phi$ departure is finite-size isostaticity")
for out in (sm.output.pdf, sm.output.png):
    fig.savefig(out, dpi=120)
