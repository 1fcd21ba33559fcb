"""Figure accuracy_cost: each check's 95 % half-width and deviation against the CPU seconds spent,
one knob at a time, with the statistical slope cost^(-1/2) and the quick configuration marked."""
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from jamrepro.pipeline.common import setup_logging  # noqa: E402

sm = snakemake  # noqa: F821
setup_logging(sm)
ds = xr.open_dataset(sm.input.nc)
checks = list(dict.fromkeys(ds.check.values))
fig, ax = plt.subplots(2, len(checks), figsize=(5.2 * len(checks), 8), constrained_layout=True, squeeze=False)
markers = {"packings": "o", "N": "s", "smallest_delta_phi": "^", "force_tolerance": "D"}
for j, chk in enumerate(checks):
    sel = ds.where(ds.check == chk, drop=True)
    for knob in dict.fromkeys(sel.knob.values):
        s = sel.where(sel.knob == knob, drop=True)
        order = np.argsort(s.cost.values)
        x = s.cost.values[order]
        lab = f"{knob} ({', '.join(f'{v:g}' for v in s.setting.values[order])})"
        line, = ax[0, j].plot(x, s.halfwidth.values[order], markers[knob] + "-", label=lab)
        ax[1, j].plot(x, np.abs(s.deviation.values[order]), markers[knob] + "-", color=line.get_color())
        if knob == "packings":
            x0, y0 = x[-1], s.halfwidth.values[order][-1]
            xx = np.geomspace(x.min(), x.max() * 10, 20)
            ax[0, j].plot(xx, y0 * (xx / x0) ** -0.5, "k:", lw=1, label=r"$\propto$ cost$^{-1/2}$")
        q = s.quick.values[order] == 1
        ax[0, j].plot(x[q], s.halfwidth.values[order][q], "*", ms=14, mfc="none", mec="k")
    if "check_name" in ds.coords and chk in ds.check_name.values:
        pc, ph = float(ds.paper_cost.sel(check_name=chk)), float(ds.paper_halfwidth.sel(check_name=chk))
        ax[0, j].plot(pc, ph, "*", ms=14, mfc="w", mec="C3", label="paper (extrapolated)")
        if "paper_band" in ds:
            band = float(ds.paper_band.sel(check_name=chk))
            ax[0, j].axhline(band, color="C3", lw=0.8, ls="--", label="band: published error (the interval adds the systematic)")
        ax[0, j].axvline(pc, color="C3", lw=0.6, ls=":")
    ax[0, j].set(xscale="log", yscale="log", xlabel="CPU s", ylabel="95 % half-width", title=chk)
    ax[1, j].set(xscale="log", yscale="log", xlabel="CPU s", ylabel="|measured − published|")
    ax[0, j].legend(fontsize=7)
fig.suptitle(f"accuracy against cost ({ds.attrs.get('scale')} scale; black star: quick configuration; red: paper, extrapolated)")
for out in (sm.output.pdf, sm.output.png):
    fig.savefig(out, dpi=120)
