"""Rules <figure>_data: analysis of shared ensembles into results/<figure>.nc and .check.json."""
import json
import time
from pathlib import Path

import numpy as np

from jamrepro.analysis.checks import checks_html, write_checks
from jamrepro.io.ensemble import open_lazily, packings_by_target
from jamrepro.io.netcdf import write_atomic
from jamrepro.io.provenance import provenance
from jamrepro.pipeline.common import setup

log = setup(snakemake)  # noqa: F821
sm = snakemake  # noqa: F821
p = sm.params
t0 = time.process_time()
groups = json.loads(p.groups)          # label -> merged ensemble file
settings = json.loads(p.settings)      # the figure's block of the config
ens = {label: open_lazily(path) for label, path in groups.items()}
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
elif p.figure == "accuracy_cost":
    import pandas as pd

    from jamrepro.analysis import accuracy_cost
    from jamrepro.pipeline import plan
    context = json.loads(p.context)
    cpu = {Path(f).stem: float(pd.read_csv(f, sep="\t")["cpu_time"].iloc[0]) for f in sm.input.benchmarks}
    cfg = dict(context["config"])
    cost, share = {}, {}
    for label, path in groups.items():
        kind, system, alpha, n, k = plan.parse_merged(path)
        files = plan.chunks(cfg, kind, system, alpha, n, k)
        own = sum(cpu[plan.chunk_job(f)[1]] for f in files)
        phic = 0.0 if kind == "phic" else sum(cpu[plan.chunk_job(f.replace(f"/{kind}/", "/phic/"))[1]] for f in files)
        n_packings = np.unique(ens[label].seed.values).size
        cost[label] = (own + phic) / n_packings
        cost[f"{label}|phic"] = phic / n_packings
        if kind != "phic":
            w = ens[label].wall_time.groupby(ens[label].delta_phi_target).sum()
            share[label] = {float(t): float(v / w.sum()) for t, v in zip(w.delta_phi_target.values, w.values)}
    quick = {"dz_settings": cfg["dz_sqrt"], "dz_packings": cfg["dz_sqrt"]["systems"][settings["dz"]["system"]]["packings"],
             "dz_n": cfg["dz_sqrt"]["systems"][settings["dz"]["system"]]["n"], "tol": cfg["tol"],
             "moduli_settings": cfg["moduli"],
             "moduli_packings": cfg["moduli"]["systems"][settings["moduli"]["system"]]["packings"]}
    data, checks = accuracy_cost.analyze(ens, cost, share, settings, quick,
                                         lambda ds, t: packings_by_target(ds, [t])[float(t)],
                                         int(settings["n_boot"]), paper=context.get("paper"))
    data["cost_per_packing"] = (("ensemble",), [cost[k] for k in groups],
                                {"long_name": "CPU s per packing (phi_c search included), from benchmark records",
                                 "units": "s"})
    data = data.assign_coords(ensemble=list(groups))
else:
    raise ValueError(f"unknown figure {p.figure!r}")
data.attrs.update(title=f"jamrepro figure {p.figure}", scale=p.scale,
                  **provenance({"figure": p.figure, "groups": groups, "settings": settings,
                                "n_boot": p.n_boot, "scale": p.scale}))
ensemble_wall = sum(float(ds.wall_time.sum()) + float(ds.wall_time_phi_c.groupby(ds.seed).first().sum())
                    for ds in ens.values() if "wall_time_phi_c" in ds)
write_atomic(data, sm.output.nc)
write_checks(checks, sm.output.check, p.figure,
             cost={"analysis_cpu_s": time.process_time() - t0,
                   "ensemble_minimization_wall_s": ensemble_wall, "scale": p.scale})
Path(sm.output.html).write_text(checks_html(checks, p.figure))
for c in checks:
    log.info("%s %s: measured %.4g [%.4g, %.4g] vs %.4g -> %s", c["key"], c["regime"].get("system"),
             c["measured"], c["ci95"][0], c["ci95"][1], c["published"], c["status"])
