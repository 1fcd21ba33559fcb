"""Figure gr_divergence: contact peak, near-contact power law and split second peak of g(r)."""
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from jamrepro.pipeline.common import setup_logging  # noqa: E402

sm = snakemake  # noqa: F821
setup_logging(sm)
ds = xr.open_dataset(sm.input.nc)
fig, ax = plt.subplots(len(ds.system), 3, figsize=(14, 4.2 * len(ds.system)), constrained_layout=True,
                       squeeze=False)
for row, system in enumerate(ds.system.values):
    s = ds.sel(system=system)
    label = r"$\xi$" if int(s.dimension) == 2 else r"$r/\sigma$"
    for dp in s.delta_phi.values:
        t = s.sel(delta_phi=dp)
        ax[row, 0].plot(s.h, t.z_excess_cumulative, "o-", ms=3,
                        label=fr"$\Delta\phi$ = {dp:g} (contacts/particle {2 * float(t.contact_weight):.3f})")
        ax[row, 1].plot(s.h, t.g_h, "o-", ms=3, label=fr"$\Delta\phi$ = {dp:g}")
        ax[row, 2].plot(s.xi, t.g_xi, lw=1, label=fr"$\Delta\phi$ = {dp:g}")
    nr = s.sel(gaps="non_rattler")        # the plotted Z(h) and g(h) are the non-rattler gaps
    lo, hi, g = float(nr.fit_h_min), float(s.fit_h_max), float(nr.gamma)
    g_all = float(s.gamma.sel(gaps="all_pairs"))
    hh = np.logspace(np.log10(lo), np.log10(hi), 20)
    low = s.sel(delta_phi=s.delta_phi.min())
    ref = float(low.z_excess_cumulative.interp(h=np.sqrt(lo * hi)))
    ax[row, 0].plot(hh, ref * (hh / np.sqrt(lo * hi)) ** (1 - g), "k-", lw=2,
                    label=fr"ML fit, non-rattler gaps: $\gamma$ = {g:.3f} (mean field "
                          fr"{float(ds.mean_field_gamma):.3f}); every pair: {g_all:.3f} (review "
                          fr"{float(ds.published_gamma):g})")
    ax[row, 0].axvspan(lo, hi, color="0.9")
    ax[row, 0].set(xscale="log", yscale="log", xlabel=r"$h = \xi - 1$", ylabel=r"$Z(h) - Z(0)$",
                   title=f"{system}: cumulative near-contact count")
    ax[row, 1].plot(hh, float(low.g_h.interp(h=np.sqrt(lo * hi))) * (hh / np.sqrt(lo * hi)) ** (-g), "k-", lw=2)
    ax[row, 1].set(xscale="log", yscale="log", xlabel=r"$h$", ylabel=r"$g(h)$", title=r"tail $g \sim h^{-\gamma}$")
    ax[row, 2].axvline(np.sqrt(3), color="gray", ls=":")
    ax[row, 2].axvline(2.0, color="gray", ls=":")
    ax[row, 2].set(xlabel=label, ylabel="g", xlim=(0.9, 2.2), ylim=(0, 8),
                   title=r"contact peak (clipped); second peak: $\sqrt{3}$, 2")
    for a in ax[row]:
        a.legend(fontsize=7)
fig.suptitle(f"gr_divergence, {ds.attrs.get('scale')} scale (Silbert, Liu, Nagel 2006)")
for out in (sm.output.pdf, sm.output.png):
    fig.savefig(out, dpi=120)
