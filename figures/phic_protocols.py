"""Figure phic_protocols: phi_c distributions, paired shifts, z and pressure for each phi_c protocol."""
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from jamrepro.pipeline.common import setup_logging  # noqa: E402

sm = snakemake  # noqa: F821
setup_logging(sm)
ds = xr.open_dataset(sm.input.nc)
ref = ds.attrs["reference_protocol"]
protocols = [str(p) for p in ds.protocol.values]
sizes = [int(n) for n in ds.N.values]
COLOR = {p: f"C{k}" for k, p in enumerate(protocols)}      # one colour per protocol in every panel
fig, ax = plt.subplots(2, 3, figsize=(13, 7.5), constrained_layout=True)
n_big = sizes[-1]


def errorbars(a, v, k, count, spread, **kw):
    """Plot v (dims N, ci) against N with its interval; sizes offset by k so protocols do not overlap."""
    e, lo, hi = (v.sel(ci=c).values for c in ("estimate", "low", "high"))
    nn = np.array(sizes) * (1 + spread * (k - count / 2))
    a.errorbar(nn, e, yerr=[e - lo, hi - e], ms=4, **kw)


for proto in protocols:
    x = ds.phi_c.sel(protocol=proto, N=n_big).values
    x = np.sort(x[np.isfinite(x)])
    ax[0, 0].step(x, np.arange(1, x.size + 1) / x.size, where="post", label=proto, color=COLOR[proto])
ax[0, 0].set(xlabel=r"$\phi_c$", ylabel="cumulative fraction", title=f"P($\\phi_c$), N = {n_big}")
ax[0, 0].legend(fontsize=7)
for name, a, label in (("phi_c_mean", ax[0, 1], r"mean $\phi_c$"), ("phi_c_sd", ax[0, 2], r"sd of $\phi_c$")):
    for k, proto in enumerate(protocols):
        errorbars(a, ds[name].sel(protocol=proto), k, len(protocols), 0.03, fmt="o-", label=proto, color=COLOR[proto])
    a.set(xscale="log", xlabel="N", ylabel=label, title=label + " against N")
ax[0, 2].set(yscale="log")
ax[0, 1].legend(fontsize=7)
others = [p for p in protocols if p != ref]
for k, proto in enumerate(others):
    errorbars(ax[1, 0], ds.phi_c_shift.sel(protocol=proto), k, len(others), 0.04, fmt="o-", label=proto,
              color=COLOR[proto])
ax[1, 0].axhspan(-1e-3, 1e-3, color="0.85", label=r"$\pm$0.001 (O'Hern's $\phi^*$ error)")
ax[1, 0].axhline(0, color="k", lw=0.8)
ax[1, 0].set(xscale="log", xlabel="N", ylabel=rf"$\langle \phi_c - \phi_c^{{\rm {ref}}} \rangle$ (same seeds)",
             title=f"paired shift against {ref}")
ax[1, 0].legend(fontsize=7)
for col, (name, ylabel) in enumerate((("z_shift", r"paired $\Delta z$"), ("pressure_ratio", "paired P ratio")), start=1):
    for k, proto in enumerate(others):
        for t, marker in zip(ds.delta_phi.values, ("o", "s", "^")):
            errorbars(ax[1, col], ds[name].sel(protocol=proto, delta_phi=t), k, len(others), 0.04,
                      fmt=marker + "-", color=COLOR[proto], label=f"{proto}, $\\Delta\\phi$={t:g}")
    ax[1, col].axhline(0 if name == "z_shift" else 1, color="k", lw=0.8)
    ax[1, col].set(xscale="log", xlabel="N", ylabel=ylabel, title=f"{ylabel} against {ref} at fixed $\\Delta\\phi$")
ax[1, 1].legend(fontsize=6, ncol=2)
fig.suptitle(f"Does history matter? phi_c protocols on the same seeds (review Sec. 3.1 footnote), "
             f"{ds.attrs.get('scale')} scale")
for out in (sm.output.pdf, sm.output.png):
    fig.savefig(out, dpi=120)
