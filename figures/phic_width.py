"""Figure phic_width: P(phi_c) for several N, and the finite-size scaling of its width and peak."""
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from jamrepro.pipeline.common import setup_logging  # noqa: E402

sm = snakemake  # noqa: F821
setup_logging(sm)
ds = xr.open_dataset(sm.input.nc)
fig, ax = plt.subplots(2, 3, figsize=(12, 7), constrained_layout=True)
for row, system in enumerate(ds.system.values):
    s = ds.sel(system=system)
    d = int(s.dimension)
    sizes = [int(n) for n in s.N.values if np.isfinite(s.width.sel(N=n))]
    for n in sizes:
        ax[row, 0].plot(s.phi_bin, s.p_phi_c.sel(N=n), label=f"N = {n}")
    ax[row, 0].set(xlabel=r"$\phi_c$", ylabel=r"$P(\phi_c)$", title=f"{system}: distribution of $\\phi_c$")
    ax[row, 0].legend(fontsize=8)
    w = s.width.sel(N=sizes).values
    ci = s.width_ci.sel(N=sizes)
    ax[row, 1].errorbar(sizes, w, yerr=[w - ci.sel(bound="low").values, ci.sel(bound="high").values - w], fmt="o")
    nn = np.array(sizes, float)
    om = float(s.omega)
    ax[row, 1].plot(nn, w[0] * (nn / nn[0]) ** (-om), "-", label=fr"fit $\Omega$ = {om:.3f}")
    om_pub = float(ds.published_omega)
    ax[row, 1].plot(nn, w[0] * (nn / nn[0]) ** (-om_pub), "k--", label=fr"$N^{{-{om_pub:g}}}$ (O'Hern)")
    ax[row, 1].set(xscale="log", yscale="log", xlabel="N", ylabel="W (standard deviation)",
                   title=f"width (fits: N >= {int(s.N.values[s.in_fit.values == 1].min())})")
    ax[row, 1].legend(fontsize=8)
    x = nn ** (-1 / (float(ds.published_nu) * d))
    p0 = s.phi_0.sel(N=sizes).values
    pci = s.phi_0_ci.sel(N=sizes)
    ax[row, 2].errorbar(x, p0, yerr=[p0 - pci.sel(bound="low").values, pci.sel(bound="high").values - p0],
                        fmt="o")
    xx = np.linspace(0, x.max() * 1.05, 50)
    ax[row, 2].plot(xx, float(s.phi_star) - float(s.A) * xx, "-",
                    label=fr"$\phi^*$ = {float(s.phi_star):.4f}, A = {float(s.A):.3f}")
    ax[row, 2].plot(x, s.phi_mean.sel(N=sizes).values, "s", mfc="none", ms=4, label="mean")
    xn = np.linspace(nn.min() * 0.8, nn.max() * 4, 60)
    pc = float(s.phi_star_corrected)
    ax[row, 2].plot(xn ** (-1 / (float(ds.published_nu) * d)), np.full_like(xn, pc), ":", color="C3",
                    label=fr"$\phi^*$ = {pc:.4f} ($\nu$ = 1 + correction)")
    ax[row, 2].set(xlabel=fr"$N^{{-1/(\nu d)}}$, $\nu$ = {float(ds.published_nu):g}",
                   ylabel=r"$\phi_0$ (KDE peak)", title="peak")
    ax[row, 2].legend(fontsize=8)
fig.suptitle(f"phi_c finite-size width (O'Hern et al. 2003; review Sec. 3.2), {ds.attrs.get('scale')} scale")
for out in (sm.output.pdf, sm.output.png):
    fig.savefig(out, dpi=120)
