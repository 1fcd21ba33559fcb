"""Figure dz_sqrt: Delta Z = z - z_iso(N') against Delta phi and pressure (review Fig. 7a), and the
finite-size collapse N' Delta Z against Delta phi N^2 (Goodrich, Liu, Nagel 2012)."""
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
fig, ax = plt.subplots(1, 3, figsize=(15, 4.6), constrained_layout=True)
x = ds.delta_phi.values
for system in ds.system.values:
    for alpha in ds.alpha.values:
        s = ds.sel(system=system, alpha=alpha)
        if not np.isfinite(s.beta):
            continue
        lab = f"{system} N={int(s.N)}, alpha={alpha:g}"
        dz = s.delta_z_iso.values
        pos = dz > 0
        line = ax[0].errorbar(x[pos], dz[pos], yerr=s.delta_z_iso_sem.values[pos], fmt="o", ms=4, label=lab)
        fit = s.in_fit.values == 1
        ax[0].plot(x[fit], float(s.z0) * x[fit] ** float(s.beta), "-", color=line[0].get_color(), lw=1.5,
                   label=fr"  fit $\beta$ = {float(s.beta):.3f}")
        ax[1].plot(s.pressure.values[pos], dz[pos], "o-", ms=4, color=line[0].get_color(),
                   label=fr"{lab}: $\beta_p$ = {float(s.beta_pressure):.3f}")
xx = np.array([x.min(), x.max()])
beta = float(ds.published_beta)
for system, style in zip(ds.system.values, itertools.cycle(("k--", "k:", "k-."))):
    z0, d = float(ds.published_z0.sel(system=system)), int(ds.dimension.sel(system=system))
    ax[0].plot(xx, z0 * xx ** beta, style, lw=1, label=fr"${z0:g}\,\Delta\phi^{{{beta:g}}}$ ({d}D, O'Hern)")
ax[0].set(xscale="log", yscale="log", xlabel=r"$\Delta\phi$", ylabel=r"$\Delta Z = z - z_{\rm iso}(N')$",
          title=r"$\Delta Z \sim \Delta\phi^{1/2}$ (fit lines: the pre-registered window)")
ax[0].legend(fontsize=6)
ax[1].set(xscale="log", yscale="log", xlabel="pressure p", ylabel=r"$\Delta Z$",
          title=r"against pressure: $\Delta Z \sim p^{1/(2(\alpha-1))}$")
ax[1].legend(fontsize=6)
for n in ds.collapse_N.values:
    y = ds.collapse_n_delta_z.sel(collapse_N=n).values
    xc = ds.collapse_delta_phi.values
    ok = np.isfinite(y) & (y > 0)
    ax[2].plot(xc[ok] * float(n) ** 2, y[ok], "o-", ms=4, label=f"N = {int(n)}")
xs = np.logspace(0, 4, 20)
ax[2].plot(xs, xs ** 0.5, "k--", lw=1, label=r"$(\Delta\phi N^2)^{1/2}$")
a_fit, b_fit, beta_fit = (float(ds[v]) for v in ("collapse_fit_A", "collapse_fit_B", "beta_collapse_fit"))
for n in ds.collapse_N.values:     # the fit A N' dphi^beta + B drawn for each size over its own window
    xc = ds.collapse_delta_phi.values
    n_prime = ds.collapse_n_prime.sel(collapse_N=n).values
    keep = (xc * float(n) ** 2 >= float(ds.collapse_fit_min_dphi_n2)) & (xc <= float(ds.collapse_max_dphi) * (1 + 1e-9)) \
        & np.isfinite(n_prime)
    xc, n_prime = xc[keep], n_prime[keep]
    ax[2].plot(xc * float(n) ** 2, a_fit * n_prime * xc ** beta_fit + b_fit, ":", lw=0.8, color="gray")
ax[2].set(xscale="log", yscale="log", xlabel=r"$\Delta\phi\,N^2$", ylabel=r"$N'\,\Delta Z$",
          title=fr"collapse (Goodrich 2012): $\beta$ = {float(ds.beta_collapse):.3f} (scatter)" "\n"
                fr"fit $A N' \Delta\phi^\beta + B$ (dotted): $\beta$ = {beta_fit:.3f}, $B$ = {b_fit:.2f}")
ax[2].legend(fontsize=7)
fig.suptitle(f"dz_sqrt, {ds.attrs.get('scale')} scale, phi_c protocol {ds.attrs.get('phi_c_protocol')}")
for out in (sm.output.pdf, sm.output.png):
    fig.savefig(out, dpi=120)
