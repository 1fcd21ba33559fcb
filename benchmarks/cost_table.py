"""CPU time and peak memory of every figure at quick and paper scale, from the workflow's own
``benchmark:`` records (results/benchmarks/), measured where a record exists and extrapolated
where not.

    python benchmarks/cost_table.py

Run after ``snakemake --cores 2`` (quick) and after any paper-scale jobs you measured, e.g.
``snakemake --configfile config/paper.yaml --cores 2 results/ensembles/phic/2d-bi_a2_N1024_s0-4.nc``.
Extrapolation, per job without a record:
* ensemble chunks: CPU per packing c(kind, d, alpha) N^x, with x fitted (least squares in log)
  over every measured N of that kind, dimension and alpha (x = 1.5 if only one N is measured),
  times the packings in the chunk and, for Delta phi ladders, the ladder length ratio;
* figure data jobs: the quick record times (packings ratio) x (N ratio)^y, y = 3 for ``dos``
  (dense diagonalization) and 1 otherwise (sparse solves, pair counts), summed over ensembles;
* merges: the quick record times the data volume ratio;
* peak memory: the largest record; for ``dos`` plus 3 (d N)^2 doubles for the dense eigh.
A figure's cost counts every job it depends on (shared ensembles count for each figure).
"""
from __future__ import annotations

import re
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from jamrepro.pipeline import plan  # noqa: E402

CHUNK = re.compile(r"(?P<kind>[a-z0-9.e+-]+?)_(?P<system>[a-z0-9]+-[a-z]+)_a(?P<alpha>[0-9.]+)_N(?P<n>[0-9]+)"
                   r"_s(?P<a>[0-9]+)-(?P<b>[0-9]+)$")


def record(rule, job):
    f = ROOT / plan.benchmark_path(rule, job)
    if not f.exists():
        return None
    t = pd.read_csv(f, sep="\t")
    return float(t["cpu_time"].iloc[0]), float(t["max_rss"].iloc[0])


def ladder_len(cfg, kind, system, alpha, n):
    return len(cfg["dz_sqrt"]["delta_phi"]) if kind.startswith("dphi-tol") else len(plan.ladder(cfg, system, alpha, n))


def chunk_model(cfgs):
    """Per (kind, d, alpha): (log c, x) from every measured chunk record (quick and paper)."""
    pts = defaultdict(list)
    for f in (ROOT / "results" / "benchmarks").glob("ensemble_*/*.tsv"):
        m = CHUNK.match(f.stem)
        if not m:
            continue
        kind, system, alpha, n = m["kind"], m["system"], float(m["alpha"]), int(m["n"])
        packings = int(m["b"]) - int(m["a"])
        cpu = float(pd.read_csv(f, sep="\t")["cpu_time"].iloc[0])
        d = int(system[0])
        per = cpu / packings
        if kind != "phic":
            lens = [ladder_len(c, kind, system, alpha, n) for c in cfgs.values()]
            per /= max(lens)          # per packing and ladder point (the longer ladder made the file)
        pts[(kind.split("-")[0] if kind.startswith("dphi-tol") else kind, d, alpha)].append((n, per))
    model = {}
    for key, v in pts.items():
        ns, per = np.array(v).T
        if len(set(ns)) > 1:
            x, lc = np.polyfit(np.log(ns), np.log(per), 1)
        else:
            x, lc = 1.5, float(np.mean(np.log(per)) - 1.5 * np.log(ns[0]))
        model[key] = (lc, x)
    return model


def estimate(cfg, cfgs, model, rule, job, quick_rec):
    """(cpu, rss, measured?) of one job at config ``cfg``."""
    rec = record(rule, job)
    if rec is not None:
        return rec[0], rec[1], True
    if rule.startswith("ensemble"):
        m = CHUNK.match(job)
        kind, system, alpha, n = m["kind"], m["system"], float(m["alpha"]), int(m["n"])
        base = "dphi" if kind.startswith("dphi") else kind
        key = (base, int(system[0]), alpha)
        if key not in model:
            key = min((k for k in model if k[0] == base and k[1] == int(system[0])), key=lambda k: abs(k[2] - alpha))
        lc, x = model[key]
        per = np.exp(lc) * n ** x * (ladder_len(cfg, kind, system, alpha, n) if base != "phic" else 1)
        return per * (int(m["b"]) - int(m["a"])), 300.0, False
    return quick_rec(rule, job)


def figure_cost(cfg, cfgs, model, fig, quick_cfg):
    def quick_rec(rule, job):
        # scale the quick record of the corresponding job
        if rule == "merge_ensemble":
            q = [record(r, j) for r, j in plan.figure_jobs(quick_cfg, fig) if r == rule]
            q = [x for x in q if x]
            vol = lambda c: sum(plan.parse_merged(p)[3] * plan.parse_merged(p)[4] for p in plan.groups(c)[fig].values())
            return (np.mean([x[0] for x in q]) * vol(cfg) / vol(quick_cfg) / max(1, len(plan.groups(cfg)[fig])),
                    max(x[1] for x in q), False)
        q = record(rule, job)
        q = q or record(f"{fig}_data", f"{fig}_data")
        size = lambda c: sum(plan.parse_merged(p)[4] * plan.parse_merged(p)[3] ** (3 if fig == "dos" else 1)
                             for p in plan.groups(c)[fig].values())
        ratio = size(cfg) / size(quick_cfg)
        rss = q[1]
        if fig == "dos":    # dense eigh: matrix, eigenvectors and workspace, ~3 (d N)^2 doubles
            dof = lambda c: max(3 * plan.parse_merged(p)[3] for p in plan.groups(c)[fig].values())
            rss += 3 * 8 * (dof(cfg) ** 2 - dof(quick_cfg) ** 2) / 2 ** 20
        return q[0] * ratio, rss, False
    tot, meas, rss = 0.0, 0.0, 0.0
    for rule, job in plan.figure_jobs(cfg, fig):
        cpu, mem, measured = estimate(cfg, cfgs, model, rule, job, quick_rec)
        tot += cpu
        meas += cpu if measured else 0.0
        rss = max(rss, mem)
    return tot, meas, rss


def main():
    cfgs = {s: yaml.safe_load((ROOT / "config" / f"{s}.yaml").read_text()) for s in ("quick", "paper")}
    model = chunk_model(cfgs)
    print("chunk cost model, CPU s per packing (and per ladder point) = c N^x:")
    for (kind, d, a), (lc, x) in sorted(model.items()):
        print(f"  {kind:5s} {d}D alpha={a:g}: c = {np.exp(lc):.3g}, x = {x:.2f}")
    print()
    print("| figure | quick CPU s | quick peak MB | paper CPU s | of which measured | paper peak MB |")
    print("|---|---|---|---|---|---|")
    for fig in plan.FIGURES:
        q, _, qr = figure_cost(cfgs["quick"], cfgs, model, fig, cfgs["quick"])
        p, pm, pr = figure_cost(cfgs["paper"], cfgs, model, fig, cfgs["quick"])
        print(f"| `{fig}` | {q:.0f} | {qr:.0f} | {p:.3g} | {pm:.3g} | {pr:.0f} |")


if __name__ == "__main__":
    main()
