"""CPU time and peak memory of every figure at quick and paper scale, from the workflow's own
``benchmark:`` records (results/benchmarks/), measured where a record exists and extrapolated
where not.

    python benchmarks/cost_table.py

Run after ``snakemake --cores 2`` (quick) and after any paper-scale jobs you measured, e.g.
``snakemake --configfile config/paper.yaml --cores 2 results/ensembles/phic/2d-bi_a2_N1024_s0-4.nc``.
Extrapolation, per job without a record:
* ensemble chunks: CPU per packing (per ladder point for Delta phi chunks) of the same kind,
  dimension and alpha, measured at that N when any chunk was, else scaled from the nearest
  measured N as N^x, x fitted (least squares in log) over every measured N (1.5 if only one);
* figure data jobs: the quick record times (packings ratio) x (N ratio)^y, y = 3 for ``dos``
  (dense diagonalization) and 1 otherwise (sparse solves, pair counts), summed over ensembles;
* merges: the quick record times the data volume ratio;
* peak memory: the largest record; for ``dos`` plus 3 (d N)^2 doubles for the dense eigh.
A figure's cost counts every job it depends on (shared ensembles count for each figure).
"""
from __future__ import annotations

import json
import re
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr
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


def _records():
    return [record(f.parent.name, f.stem) for f in (ROOT / "results" / "benchmarks").glob("ensemble_*/*.tsv")]


def ladder_len(cfg, kind, system, alpha, n):
    return len(cfg["dz_sqrt"]["delta_phi"]) if kind.startswith("dphi-tol") else len(plan.ladder(cfg, system, alpha, n))


def chunk_model():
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
        if kind != "phic":            # per packing and ladder point: the ladder the file was made with
            made = ROOT / "results" / "ensembles" / kind / f"{f.stem.split('_', 1)[1]}.nc"
            if not made.exists():
                continue
            with xr.open_dataset(made) as ds:
                per /= len(json.loads(ds.attrs["parameters"])["values"])
        pts[(kind.split("-")[0] if kind.startswith("dphi-tol") else kind, d, alpha)].append((n, per))
    model = {}
    for key, v in pts.items():
        ns, per = np.array(v).T
        if len(set(ns)) > 1:
            x, lc = np.polyfit(np.log(ns), np.log(per), 1)
        else:
            x, lc = 1.5, float(np.mean(np.log(per)) - 1.5 * np.log(ns[0]))
        at = {int(n): float(np.mean(per[ns == n])) for n in set(ns)}
        model[key] = (lc, x, at)
    return model


def per_packing(model_entry, n):
    """Measured mean at this N if there is one, else the power law through the nearest measured N."""
    lc, x, at = model_entry
    if n in at:
        return at[n]
    near = min(at, key=lambda m: abs(np.log(m / n)))
    return at[near] * (n / near) ** x


def estimate(cfg, model, rule, job, quick_rec, paper):
    """(cpu, rss, measured?) of one job at config ``cfg``.  Chunk files are named by seeds, so a
    record is that job's measurement at either scale; data and merge jobs share names across
    scales, so at paper scale they are always extrapolated from the quick records."""
    rec = record(rule, job)
    if rec is not None and (rule.startswith("ensemble") or not paper):
        return rec[0], rec[1], True
    if rule.startswith("ensemble"):
        m = CHUNK.match(job)
        kind, system, alpha, n = m["kind"], m["system"], float(m["alpha"]), int(m["n"])
        base = "dphi" if kind.startswith("dphi") else kind
        key = (base, int(system[0]), alpha)
        if key not in model:
            key = min((k for k in model if k[0] == base and k[1] == int(system[0])), key=lambda k: abs(k[2] - alpha))
        per = per_packing(model[key], n) * (ladder_len(cfg, kind, system, alpha, n) if base != "phic" else 1)
        return per * (int(m["b"]) - int(m["a"])), max(r[1] for r in _records()), False
    return quick_rec(rule, job)


def figure_cost_job(cfg, cfgs, model, fig, quick_cfg, rule, job, paper):
    """CPU s of one job (as costed for figure ``fig``)."""
    return _figure_cost(cfg, cfgs, model, fig, quick_cfg, paper, only=(rule, job))[0]


def figure_cost(cfg, cfgs, model, fig, quick_cfg, paper=False):
    return _figure_cost(cfg, cfgs, model, fig, quick_cfg, paper)


def _figure_cost(cfg, cfgs, model, fig, quick_cfg, paper=False, only=None):
    def quick_rec(rule, job):
        # scale the quick record of the corresponding job
        if rule == "merge_ensemble":
            q = [record(r, j) for r, j in plan.figure_jobs(quick_cfg, fig) if r == rule]
            q = [x for x in q if x]
            vol = lambda c: sum(r.n * r.packings for r in plan.groups(c)[fig].values())
            return (np.mean([x[0] for x in q]) * vol(cfg) / vol(quick_cfg) / max(1, len(plan.groups(cfg)[fig])),
                    max(x[1] for x in q), False)
        q = record(rule, job)
        q = q or record(f"{fig}_data", f"{fig}_data")
        size = lambda c: sum(r.packings * r.n ** (3 if fig == "dos" else 1) for r in plan.groups(c)[fig].values())
        ratio = size(cfg) / size(quick_cfg)
        rss = q[1]
        if fig == "dos":    # dense eigh: matrix, eigenvectors and workspace, ~3 (d N)^2 doubles
            dof = lambda c: max(r.dim * r.n for r in plan.groups(c)[fig].values())
            rss += 3 * 8 * (dof(cfg) ** 2 - dof(quick_cfg) ** 2) / 2 ** 20
        return q[0] * ratio, rss, False
    tot, meas, rss = 0.0, 0.0, 0.0
    for rule, job in ([only] if only else plan.figure_jobs(cfg, fig)):
        cpu, mem, measured = estimate(cfg, model, rule, job, quick_rec, paper)
        tot += cpu
        meas += cpu if measured else 0.0
        rss = max(rss, mem)
    return tot, meas, rss


def main():
    cfgs = {s: yaml.safe_load((ROOT / "config" / f"{s}.yaml").read_text()) for s in ("quick", "paper")}
    model = chunk_model()
    print("chunk cost model, CPU s per packing (and per ladder point) = c N^x:")
    for (kind, d, a), (lc, x, at) in sorted(model.items()):
        print(f"  {kind:5s} {d}D alpha={a:g}: x = {x:.2f}; measured at N = {sorted(at)}")
    print()
    print("| figure | quick CPU s | quick peak MB | paper CPU s | of which measured | paper peak MB |")
    print("|---|---|---|---|---|---|")
    for fig in plan.FIGURES:
        q, _, qr = figure_cost(cfgs["quick"], cfgs, model, fig, cfgs["quick"])
        p, pm, pr = figure_cost(cfgs["paper"], cfgs, model, fig, cfgs["quick"], paper=True)
        print(f"| `{fig}` | {q:.0f} | {qr:.0f} | {p:.3g} | {pm:.3g} | {pr:.0f} |")
    for scale in ("quick", "paper"):
        cfg = cfgs[scale]
        jobs = sorted({rj for f in plan.FIGURES for rj in plan.figure_jobs(cfg, f)})
        tot = 0.0
        for rule, job in jobs:
            fig = rule.removesuffix("_data") if rule.endswith("_data") else next(
                f for f in plan.FIGURES if (rule, job) in plan.figure_jobs(cfg, f))
            tot += figure_cost_job(cfg, cfgs, model, fig, cfgs["quick"], rule, job, scale == "paper")
        print(f"whole workflow, {scale} scale (each job once): {tot:.3g} CPU s over {len(jobs)} jobs")


if __name__ == "__main__":
    main()
