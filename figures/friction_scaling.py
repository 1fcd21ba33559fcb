"""Figure friction_scaling: z - z_J against P, omega* and G/K against the distance to isostaticity
(review Figs. 17b, 19)."""
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from jamrepro.pipeline.common import setup_logging  # noqa: E402

sm = snakemake  # noqa: F821
setup_logging(sm)
ds = xr.open_dataset(sm.input.nc)
P = ds.pressure.values
fig, ax = plt.subplots(1, 3, figsize=(15, 4.3), constrained_layout=True)
for tag, mark in (("hertz", "o"), ("linear", "s")):
    z = np.nanmean(ds[f"z_{tag}"].values, axis=0)
    for k, mu in enumerate(ds[f"mu_{tag}"].values):
        dz = z[k] - float(ds[f"z_j_{tag}"].values[k])
        ok = dz > 0
        ax[0].plot(P[ok], dz[ok], mark + "-", ms=4, mfc="none" if tag == "linear" else None,
                   label=fr"{tag} $\mu = {mu:g}$")
    b = float(ds[f"beta_{tag}"])
    ax[0].plot(P, 0.5 * (P / P[-1]) ** b, "k:" if tag == "hertz" else "k--", lw=1, label=fr"$P^{{{b:.2f}}}$ ({tag} fit)")
ax[0].set(xscale="log", yscale="log", xlabel="$P$", ylabel="$z - z_J$", title="published: 1/3 (Hertz), 1/2 (linear)")
ax[0].legend(fontsize=6, ncol=2)
zb, nb = ds.z_mean.values, ds.n_m_mean.values
for k, mu in enumerate(ds.mu_friction.values):
    ax[1].plot(zb[k] - 3, ds.omega_star_elastic.values[k], "o", color=f"C{k}", label=fr"elastic, $\mu = {mu:g}$")
    ax[1].plot(zb[k] - 3 - nb[k], ds.omega_star_slipping.values[k], "x", color=f"C{k}")
    ax[2].plot(zb[k] - 3, ds.g_over_k.values[k], "o-", color=f"C{k}", label=fr"$\mu = {mu:g}$")
xx = np.geomspace(1e-2, 2, 10)
ax[1].plot(xx, 0.5 * xx, "k--", lw=1, label="slope 1")
ax[1].set(xscale="log", yscale="log", xlabel=r"$z - 3$ (o: elastic) or $z - 3 - n_m$ (x: slipping)", ylabel=r"$\omega^*$",
          title=r"$\omega^*$ linear in the distance to isostaticity")
ax[1].legend(fontsize=6)
ax[2].plot(xx, 0.5 * xx, "k--", lw=1, label="slope 1")
ax[2].set(xscale="log", yscale="log", xlabel="$z - 3$", ylabel="$G/K$ (mobilized elastic)", title="$G/K$ against $z - 3$")
ax[2].legend(fontsize=6)
fig.savefig(sm.output.pdf)
fig.savefig(sm.output.png, dpi=120)
