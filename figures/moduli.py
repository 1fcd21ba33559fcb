"""Figure moduli: top row, packings at fixed square cell: P, K, G (relaxed, open) and affine K, G
(closed) against Delta phi (review Fig. 10), G/K against Delta z, and the fraction with G < 0 per
Delta phi; bottom row, shear-stabilized packings (relaxed cell at fixed pressure): K, G (isotropic
average over every shear) and the lowest shear modulus against p, G/K against Delta Z, and the
finite-size collapse N G against p N^2."""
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
relaxed = "relaxed_G" in ds
ncol = len(alphas) + 2
fig, axes = plt.subplots(2 if relaxed else 1, ncol, figsize=(5 * ncol, 9 if relaxed else 4.5), constrained_layout=True,
                         squeeze=False)
ax = axes[0]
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
        ax[-2].plot(dz[ok], (s.G / s.K).values[ok], "o-", ms=4,
                    label=fr"$\alpha$={alpha:g} (slope {float(s.GK_dz_slope):.2f} in fit)")
        ax[-1].plot(x, s.G_negative.values, "o-", ms=4, label=fr"$\alpha$={alpha:g}")
xx = np.array([1e-2, 2.0])
ax[-2].plot(xx, 0.1 * xx, "k--", lw=1, label="slope 1")
ax[-2].set(xscale="log", yscale="log", xlabel=r"$\Delta Z = z - z_{\rm iso}(N')$", ylabel="G/K",
           title=r"fixed cell: $G/K \sim \Delta Z$")
ax[-2].legend(fontsize=7)
ax[-1].set(xscale="log", ylim=(-0.02, 1.0), xlabel=r"$\Delta\phi$", ylabel="fraction with mean simple-shear G < 0",
           title="fixed cell: residual shear stress (Dagois-Bohy 2012)")
ax[-1].legend(fontsize=7)
if relaxed:
    rx = axes[1]
    for system in ds.system.values:
        for k, alpha in enumerate(ds.relaxed_alpha.values):
            n_main = int(ds.relaxed_n_main) if "relaxed_n_main" in ds else int(ds.n.max())
            s = ds.sel(system=system, relaxed_alpha=alpha, n=n_main)
            p = s.pressure.values
            for q, m, fill, c in (("K", "o", "none", "C0"), ("G", "^", "none", "C3"), ("G_min", "v", None, "C1")):
                y = s[f"relaxed_{q}"].values
                rx[k].errorbar(p, y, yerr=s[f"relaxed_{q}_sem"].values, fmt=m, mfc=fill, color=c, ms=4,
                               label={"K": "K", "G": "G (isotropic average)", "G_min": "lowest G over shears"}[q])
            fit, aff = s.relaxed_in_fit.values == 1, s.relaxed_in_affine_fit.values == 1
            for q, c, f, b in (("G", "C3", fit, float(s.relaxed_G_pressure_exponent)),
                               ("K", "C0", aff, float(s.relaxed_K_pressure_exponent))):
                y = s[f"relaxed_{q}"].values
                if f.sum() >= 2:
                    a0 = np.exp(np.mean(np.log(y[f]) - b * np.log(p[f])))
                    rx[k].plot(p[f], a0 * p[f] ** b, "-", color=c, lw=1, label=f"{q} fit: {b:.3f}")
            rx[k].set(xscale="log", yscale="log", xlabel=r"pressure $p$", ylabel="modulus",
                      title=fr"relaxed cell N={n_main}, $\alpha$={alpha:g}: G ~ p^{(alpha - 1.5) / (alpha - 1):.2f} published")
            rx[k].legend(fontsize=7)
            dz = s.relaxed_dz_iso.values
            ok = dz > 0
            rx[-2].plot(dz[ok], (s.relaxed_G / s.relaxed_K).values[ok], "o-", ms=4, label=fr"$\alpha$={alpha:g}")
        a2 = ds.sel(system=system, relaxed_alpha=2.0) if 2.0 in ds.relaxed_alpha.values else None
        if a2 is not None and "relaxed_collapse_fit" in ds:
            A, beta, B = ds.relaxed_collapse_fit.sel(fit_parameter=["A", "beta", "B"]).values
            for n in ds.n.values:
                s = a2.sel(n=n)
                y = s.relaxed_G.values
                if np.all(np.isnan(y)):
                    continue
                rx[-1].plot(s.pressure.values * n ** 2, n * y, "o", ms=4, label=f"N={int(n)}")
                pp = s.pressure.values
                rx[-1].plot(pp * n ** 2, A * n * pp ** beta + B, "-", lw=0.8, color="gray")
            rx[-1].set(xscale="log", yscale="log", xlabel=r"$p N^2$", ylabel=r"$N G$",
                       title=fr"harmonic collapse: $NG = A N p^\beta + B$, $\beta$ = {beta:.3f}")
            rx[-1].legend(fontsize=7)
    rx[-2].plot(xx, 0.1 * xx, "k--", lw=1, label="slope 1")
    rx[-2].set(xscale="log", yscale="log", xlabel=r"$\Delta Z = z - z_{\rm iso}(N')$", ylabel="G/K",
               title=r"relaxed cell: $G/K \sim \Delta Z$")
    rx[-2].legend(fontsize=7)
fig.suptitle(f"moduli, {ds.attrs.get('scale')} scale (lines: fits; P, K, G_aff on the identity window, G over $\\Delta\\phi N^2 \\geq 100$)")
for out in (sm.output.pdf, sm.output.png):
    fig.savefig(out, dpi=120)
