"""Rules <figure>_data: analysis of shared ensembles into results/<figure>.nc and .check.json."""
import json
import time
from pathlib import Path

import numpy as np

from jamrepro.analysis.checks import checks_html, write_checks
from jamrepro.io.ensemble import open_ensembles, packings_by_target
from jamrepro.io.netcdf import write_atomic
from jamrepro.io.provenance import provenance
from jamrepro.pipeline.common import setup

log = setup(snakemake)  # noqa: F821
sm = snakemake  # noqa: F821
p = sm.params
t0 = time.process_time()
groups = json.loads(p.groups)          # label -> list of input files (chunks of one ensemble)
settings = json.loads(p.settings)      # the figure's block of the config
ens = {label: open_ensembles(files) for label, files in groups.items()}
if p.figure == "phic_width":
    from jamrepro.analysis import phic_width
    by_system = {}
    for label, ds in ens.items():
        system, n = label.split("|")
        by_system.setdefault(system, {})[int(n)] = ds
    data, checks = phic_width.analyze(by_system, n_boot=int(p.n_boot))
elif p.figure == "gr_divergence":
    from jamrepro.analysis import gr
    fit = {s: (v["h_min"], v["h_max"]) for s, v in settings["systems"].items()}
    from jamrepro.io.ensemble import packing_from_dataset
    packs = {}
    for system, ds in ens.items():
        for t in settings["delta_phi"]:
            sel = np.flatnonzero(np.isclose(ds.delta_phi_target.values, t, rtol=1e-9) & (ds.jammed.values == 1))
            packs.setdefault(system, {})[t] = [packing_from_dataset(ds, int(k)) for k in sel]
    data, checks = gr.analyze(packs, fit, n_boot=int(p.n_boot))
elif p.figure == "dz_sqrt":
    from jamrepro.analysis import dz_sqrt
    keyed = {(label.split("|")[0], float(label.split("|")[1])): ds for label, ds in ens.items()}
    keyed = {k: ds.where(ds.delta_phi_target.isin(settings["delta_phi"]), drop=True) for k, ds in keyed.items()}
    data, checks = dz_sqrt.analyze(keyed, float(settings["min_dphi_n2"]), float(settings["max_dphi"]),
                                   int(p.n_boot))
elif p.figure == "dos":
    from jamrepro.analysis import dos
    packs = {system: packings_by_target(ds, settings["delta_phi"]) for system, ds in ens.items()}
    data, checks = dos.analyze(packs, settings, int(p.n_boot))
elif p.figure == "moduli":
    from jamrepro.analysis import moduli
    packs = {(label.split("|")[0], float(label.split("|")[1])): packings_by_target(ds, settings["delta_phi"])
             for label, ds in ens.items()}
    data, checks = moduli.analyze(packs, float(settings["min_dphi_n2"]), float(settings["max_dphi"]),
                                  float(settings["affine_max_dphi"]), int(p.n_boot))
elif p.figure == "p_alpha":
    from jamrepro.analysis import p_alpha
    packs = {system: packings_by_target(ds, settings["delta_phi"]) for system, ds in ens.items()}
    data, checks = p_alpha.analyze(packs, settings, int(p.n_boot))
else:
    raise ValueError(f"unknown figure {p.figure!r}")
data.attrs.update(title=f"jamrepro figure {p.figure}", scale=p.scale,
                  **provenance({"figure": p.figure, "groups": groups, "settings": settings,
                                "n_boot": p.n_boot, "scale": p.scale}))
ensemble_wall = sum(float(ds.wall_time.sum()) + float(ds.wall_time_phi_c.groupby(ds.seed).first().sum())
                    for ds in ens.values())
write_atomic(data, sm.output.nc)
write_checks(checks, sm.output.check, p.figure,
             cost={"analysis_cpu_s": time.process_time() - t0,
                   "ensemble_minimization_wall_s": ensemble_wall, "scale": p.scale})
Path(sm.output.html).write_text(checks_html(checks, p.figure))
for c in checks:
    log.info("%s %s: measured %.4g [%.4g, %.4g] vs %.4g -> %s", c["key"], c["regime"].get("system"),
             c["measured"], c["ci95"][0], c["ci95"][1], c["published"], c["status"])
