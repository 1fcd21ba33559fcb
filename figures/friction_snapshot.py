"""Figure friction_snapshot: part of a low-pressure frictional packing (review Fig. 16)."""
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
from matplotlib.collections import LineCollection, PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

from jamrepro.pipeline.common import setup_logging  # noqa: E402

sm = snakemake  # noqa: F821
setup_logging(sm)
ds = xr.open_dataset(sm.input.nc)
x, R, L = ds.position.values, ds.radius.values, ds.box_length.values
z = ds.contacts_per_disc.values
ratt = ds.is_rattler.values == 1
fig, ax = plt.subplots(figsize=(7, 7), constrained_layout=True)
cmap = plt.get_cmap("viridis", 7)
discs = [Circle(p, r) for p, r in zip(x, R)]
pc = PatchCollection(discs, cmap=cmap, alpha=0.6, edgecolor="k", linewidth=0.3)
pc.set_array(np.where(ratt, np.nan, z).astype(float))
pc.set_clim(-0.5, 6.5)
ax.add_collection(pc)
ax.add_collection(PatchCollection([Circle(p, r) for p, r in zip(x[ratt], R[ratt])], facecolor="none",
                                  edgecolor="C3", linewidth=1.0, linestyle="--"))
i, j = ds.contact_i.values, ds.contact_j.values
d = x[j] - x[i]
d -= L * np.round(d / L)                        # minimum image: draw from i toward j
seg = np.stack([x[i], x[i] + d], axis=1)
fn = ds.f_n.values
lc = LineCollection(seg, linewidths=4.0 * fn / fn.max(), colors="k")
ax.add_collection(lc)
mob = ds.mobilized.values == 1
mid = x[i] + 0.5 * d
ax.plot(mid[mob, 0], mid[mob, 1], "r*", ms=8, label=f"fully mobilized ({int(mob.sum())})")
half = 0.5 * L
ax.set(xlim=(0, half[0]), ylim=(0, half[1]), aspect="equal",
       title=fr"$\mu = {ds.attrs['mu']:g}$, $P = {ds.attrs['pressure']:.1e}$ (a quarter of the box)")
fig.colorbar(pc, ax=ax, label="contacts per disc (rattlers dashed red)")
ax.legend(loc="upper right", fontsize=8)
fig.savefig(sm.output.pdf)
fig.savefig(sm.output.png, dpi=120)
