"""Figure moduli: P, K, G (relaxed, open) and affine K, G (closed) against Delta phi (review Fig. 10),
and G/K against Delta z."""
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from jamrepro.pipeline.common import setup_logging  # noqa: E402

sm = snakemake  # noqa: F821
setup_logging(sm)
ds = xr.open_dataset(sm.input.nc)
alphas = ds.alpha.values
fig, ax = plt.subplots(1, len(alphas) + 1, figsize=(5 * (len(alphas) + 1), 4.5), constrained_layout=True)
for system in ds.system.values:
    for k, alpha in enumerate(alphas):
        s = ds.sel(system=system, alpha=alpha)
        x = s.delta_phi.values
        bulk, aff = s.in_fit.values == 1, s.in_affine_fit.values == 1
        for q, m, fill, c in (("P", "s", "none", "C2"), ("K", "o", "none", "C0"), ("G", "^", "none", "C3"),
                              ("K_affine", "o", None, "C0"), ("G_affine", "^", None, "C3")):
            y = s[q].values
            ax[k].errorbar(x, y, yerr=s[f"{q}_sem"].values, fmt=m, mfc=fill, color=c, ms=4,
                           label=q.replace("_affine", " affine") + (f" ({float(s[q + '_exponent']):.2f})"
                                                                    if f"{q}_exponent" in s else ""))
            if f"{q}_exponent" in s:
                fit = aff if q in ("P", "K", "G_affine") else bulk
                b = float(s[f"{q}_exponent"])
                a0 = np.exp(np.mean(np.log(y[fit]) - b * np.log(x[fit])))
                ax[k].plot(x[fit], a0 * x[fit] ** b, "-", color=c, lw=1)
        ax[k].set(xscale="log", yscale="log", xlabel=r"$\Delta\phi$", ylabel="modulus, pressure",
                  title=fr"{system} N={int(s.N)}, $\alpha$={alpha:g}: published "
                        + ", ".join(f"{q} {float(s[q + '_exponent_published']):g}" for q in ("P", "K", "G")))
        ax[k].legend(fontsize=7)
        dz = s.dz_iso.values                  # Delta Z = z - z_iso(N'), the fit's variable
        ok = dz > 0
        ax[-1].plot(dz[ok], (s.G / s.K).values[ok], "o-", ms=4,
                    label=fr"$\alpha$={alpha:g} (slope {float(s.GK_dz_slope):.2f} in fit)")
xx = np.array([1e-2, 2.0])
ax[-1].plot(xx, 0.1 * xx, "k--", lw=1, label="slope 1")
ax[-1].set(xscale="log", yscale="log", xlabel=r"$\Delta Z = z - z_{\rm iso}(N')$", ylabel="G/K", title=r"$G/K \sim \Delta Z$")
ax[-1].legend(fontsize=7)
fig.suptitle(f"moduli, {ds.attrs.get('scale')} scale (lines: fits; P, K, G_aff on the identity window, G over $\\Delta\\phi N^2 \\geq 100$)")
for out in (sm.output.pdf, sm.output.png):
    fig.savefig(out, dpi=120)
