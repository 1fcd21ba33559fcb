"""CPU time and peak memory of every figure at quick and paper scale, from the workflow's own
``benchmark:`` records (results/<scale>/benchmarks/, each scale its own), measured where a record
exists and extrapolated where not.

    python benchmarks/cost_table.py

Run after ``snakemake --cores 2`` (quick) and after any paper-scale jobs you measured, e.g.
``snakemake --configfile config/paper.yaml --cores 2 results/paper/ensembles/phic/2d-bi_a2_N1024_s0-4.nc``.
Extrapolation, per job without a record:
* ensemble chunks: a job's setup (imports, reading its input) plus its packings times the CPU per
  packing (per ladder point for Delta phi and pressure chunks) of the same kind, dimension and
  alpha (aspect excess, mu), measured at that N when any chunk was, else scaled from the nearest
  measured N as N^x, x fitted (least squares in log) over every measured N, or, where one N is
  measured, taken from the nearest alpha of the same kind and dimension that has several (1.5 if
  none has).  Records of both scales count, so a measured paper chunk sets its key at its N.
  The CPU is the chunk's own record (``cpu_seconds``, written by ``pipeline.common.Progress``: the
  process's CPU clock per seed, which counts neither Snakemake's sampling gaps nor waiting on a
  busy machine); a chunk's first seed is left out of the per-packing mean where the chunk has
  more (it carries numba's compilation in a fresh clone, once per run, not per job).  A chunk
  without that record counts its job's seconds (``plan.job_seconds``) per packing, as before;
* figure data jobs: the quick record times (packings ratio) x (N ratio)^y, y = 3 for ``dos``
  (dense diagonalization) and 1 otherwise (sparse solves, pair counts), summed over ensembles;
* merges: the quick record times the data volume ratio;
* peak memory: the largest record; for ``dos`` plus 3 (d N)^2 doubles for the dense eigh.
A figure's cost counts every job it depends on (shared ensembles count for each figure).
Last, every paper chunk with a record is compared with its extrapolation from the quick records
alone (:func:`extrapolation_check`): what the paper column is worth where nothing is measured.
"""
from __future__ import annotations

import json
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

def record(cfg, rule, job):
    """(CPU s, max RSS MB) of a job's benchmark record at the config's own scale, or None."""
    f = ROOT / plan.benchmark_path(cfg, rule, job)
    if not f.exists():
        return None
    t = pd.read_csv(f, sep="\t")
    return plan.job_seconds(t), float(t["max_rss"].iloc[0])


_CHUNKS = {}
WALKS = ("phic", "ellipse-phic")     # chunk kinds that are one phi_c walk per packing (no ladder)


def chunks_by_job(cfg):
    """job name -> ChunkRef of every chunk some figure of ``cfg`` needs (computed once per config)."""
    if id(cfg) not in _CHUNKS:
        _CHUNKS[id(cfg)] = {c.job: c for f in plan.FIGURES for c in plan.figure_chunks(cfg, f)}
    return _CHUNKS[id(cfg)]


def all_chunks(cfgs):
    """Every ensemble chunk of every figure at every scale: (config, ChunkRef)."""
    return [(cfg, c) for cfg in cfgs.values() for f in plan.FIGURES for c in plan.figure_chunks(cfg, f)]


def ladder_len(cfg, kind, system, alpha, n, aspect_excess=None):
    """Points per packing of a chunk: its Delta phi ladder, or its pressure ladder (``prelax``,
    ``ellipse-pressure``; an ellipse chunk's aspect excess is ``aspect_excess``)."""
    if kind == "ellipse-pressure":
        return len(plan.ellipse_pressures(cfg, n, aspect_excess))
    if kind == "friction":
        return len(cfg["friction"]["pressure"])
    if kind == "prelax":
        return len(plan.pressures(cfg, system, alpha, n))
    return len(cfg["dz_sqrt"]["delta_phi"]) if kind.startswith("dphi-tol") else len(plan.ladder(cfg, system, alpha, n))


def chunk_cpu(cfg, c):
    """(setup, seeds) CPU s of a chunk from its own record (``cpu_seconds``), or None where the
    chunk file is missing or was written without one."""
    made = ROOT / c.path
    if not made.exists():
        return None
    with xr.open_dataset(made) as ds:
        rec = ds.attrs.get("cpu_seconds")
    if rec is None:
        return None
    rec = json.loads(rec)
    return float(rec["setup"]), [float(t) for t in rec["seeds"]]


def points_per_packing(c) -> int:
    """Ladder points per packing the chunk file was made with (1 for a phi_c walk)."""
    if c.kind in WALKS:
        return 1
    with xr.open_dataset(ROOT / c.path) as ds:
        return len(json.loads(ds.attrs["parameters"])["values"])


def chunk_model(cfgs):
    """Per (kind, d, alpha, aspect_excess or mu): (log c, x, {N: CPU s per packing and point}, setup
    CPU s of a job) from every measured chunk (each scale's own records; module docstring)."""
    pts, setups = defaultdict(list), defaultdict(list)
    for cfg, c in all_chunks(cfgs):
        key = ("dphi" if c.kind.startswith("dphi") else c.kind, c.dim, c.alpha, _shape(c))
        own = chunk_cpu(cfg, c)
        if own is not None:
            setup, seeds = own
            setups[key].append(setup)
            steady = seeds[1:] if len(seeds) > 1 else seeds     # the first seed compiles
            per = float(np.mean(steady)) / points_per_packing(c)
        else:
            rec = record(cfg, c.rule, c.job)
            if rec is None or not (ROOT / c.path).exists():
                continue
            per = rec[0] / c.packings / points_per_packing(c)
        pts[key].append((c.n, per))
    fitted = {}
    for key, v in pts.items():
        ns, per = np.array(sorted(set(v))).T
        at = {int(n): float(np.mean(per[ns == n])) for n in set(ns)}
        fitted[key] = (np.polyfit(np.log(ns), np.log(per), 1)[0] if len(set(ns)) > 1 else None, at)
    model = {}
    for key, (x, at) in fitted.items():
        if x is None:       # one N measured: the exponent of the nearest alpha with several N
            near = [k for k, (y, _) in fitted.items() if y is not None and k[:2] == key[:2] and k[3] == key[3]]
            x = fitted[min(near, key=lambda k: abs(k[2] - key[2]))][0] if near else 1.5
        n0 = min(at)
        model[key] = (float(np.log(at[n0]) - x * np.log(n0)), float(x), at,
                      float(np.median(setups[key])) if setups[key] else 0.0)
    return model


def _shape(c):
    """The chunk model's fourth key: an ellipse chunk's aspect excess, a frictional one's mu (None: spheres)."""
    return c.aspect_excess if c.aspect_excess is not None else c.mu


def per_packing(model_entry, n):
    """Measured mean at this N if there is one, else the power law through the nearest measured N."""
    lc, x, at, _ = model_entry
    if n in at:
        return at[n]
    near = min(at, key=lambda m: abs(np.log(m / n)))
    return at[near] * (n / near) ** x


def estimate(cfg, model, rule, job, quick_rec, rss_max):
    """(cpu, rss, measured?) of one job at config ``cfg``: its own record at that scale, else an
    extrapolation (ensemble chunks from the chunk model, data and merge jobs from the quick records)."""
    rec = record(cfg, rule, job)
    if rec is not None:
        own = chunk_cpu(cfg, chunks_by_job(cfg)[job]) if is_chunk(rule) else None
        return (rec[0] if own is None else own[0] + sum(own[1])), rec[1], True
    if is_chunk(rule):
        return chunk_estimate(cfg, model, chunks_by_job(cfg)[job]), rss_max, False
    return quick_rec(rule, job)


def is_chunk(rule: str) -> bool:
    return rule.startswith("ensemble") or rule in ("ellipse_phic", "ellipse_pressure", "friction_compression")


def chunk_estimate(cfg, model, c) -> float:
    """CPU s of one ensemble chunk extrapolated by the chunk model (module docstring)."""
    base = "dphi" if c.kind.startswith("dphi") else c.kind
    key = (base, c.dim, c.alpha, _shape(c))
    if key not in model:        # the nearest measured alpha (spheres), aspect excess (ellipses) or mu
        key = min((k for k in model if k[0] == base and k[1] == c.dim),
                  key=lambda k: abs(k[2] - c.alpha) + abs((k[3] or 0) - (_shape(c) or 0)))
    per = per_packing(model[key], c.n) * (1 if base in WALKS else
                                          ladder_len(cfg, c.kind, c.system, c.alpha, c.n, c.aspect_excess))
    return model[key][3] + per * c.packings


def extrapolation_check(cfgs):
    """Every paper chunk with a record of its own: measured CPU s against the extrapolation from
    the quick records alone (what the paper column assumes where nothing is measured)."""
    quick_model = chunk_model({"quick": cfgs["quick"]})
    rows = []
    for c in chunks_by_job(cfgs["paper"]).values():
        rec = record(cfgs["paper"], c.rule, c.job)
        base = "dphi" if c.kind.startswith("dphi") else c.kind
        if rec is not None and any(k[:2] == (base, c.dim) for k in quick_model):
            own = chunk_cpu(cfgs["paper"], c)
            meas = rec[0] if own is None else own[0] + sum(own[1])
            rows.append((c.job, meas, chunk_estimate(cfgs["paper"], quick_model, c)))
    return rows


def figure_cost(cfg, model, fig, quick_cfg, rss_max, only=None):
    """(CPU s, of which measured, peak MB) of a figure at config ``cfg`` (or of the one job ``only``)."""
    def quick_rec(rule, job):
        # scale the quick record of the corresponding job
        if rule in ("merge_ensemble", "merge_friction_ensemble"):
            q = [record(quick_cfg, r, j) for r, j in plan.figure_jobs(quick_cfg, fig) if r == rule]
            q = [x for x in q if x]
            vol = lambda c: sum(r.n * r.packings for r in plan.groups(c)[fig].values())
            return (np.mean([x[0] for x in q]) * vol(cfg) / vol(quick_cfg) / max(1, len(plan.groups(cfg)[fig])),
                    max(x[1] for x in q), False)
        q = record(quick_cfg, f"{fig}_data", f"{fig}_data")
        size = lambda c: sum(r.packings * r.n ** (3 if fig == "dos" else 1) for r in plan.groups(c)[fig].values())
        ratio = size(cfg) / size(quick_cfg)
        rss = q[1]
        if fig == "dos":    # dense eigh: matrix, eigenvectors and workspace, ~3 (d N)^2 doubles
            dof = lambda c: max(r.dim * r.n for r in plan.groups(c)[fig].values())
            rss += 3 * 8 * (dof(cfg) ** 2 - dof(quick_cfg) ** 2) / 2 ** 20
        return q[0] * ratio, rss, False
    tot, meas, rss = 0.0, 0.0, 0.0
    for rule, job in ([only] if only else plan.figure_jobs(cfg, fig)):
        cpu, mem, measured = estimate(cfg, model, rule, job, quick_rec, rss_max)
        tot += cpu
        meas += cpu if measured else 0.0
        rss = max(rss, mem)
    return tot, meas, rss


def main():
    cfgs = {s: yaml.safe_load((ROOT / "config" / f"{s}.yaml").read_text()) for s in ("quick", "paper")}
    model = chunk_model(cfgs)
    recs = [record(cfg, c.rule, c.job) for cfg, c in all_chunks(cfgs)]
    rss_max = max(r[1] for r in recs if r)
    print("chunk cost model, CPU s per packing (and per ladder point) = c N^x:")
    for (kind, d, a, e), (lc, x, at, _) in sorted(model.items(), key=lambda kv: (kv[0][:3], kv[0][3] or 0)):
        shape = "" if e is None else f" eps={e:g}"
        print(f"  {kind:5s} {d}D alpha={a:g}{shape}: x = {x:.2f}; measured at N = {sorted(at)}")
    print()
    print("| figure | quick CPU s | quick peak MB | paper CPU s | of which measured | paper peak MB |")
    print("|---|---|---|---|---|---|")
    for fig in plan.FIGURES:
        q, _, qr = figure_cost(cfgs["quick"], model, fig, cfgs["quick"], rss_max)
        p, pm, pr = figure_cost(cfgs["paper"], model, fig, cfgs["quick"], rss_max)
        print(f"| `{fig}` | {q:.0f} | {qr:.0f} | {p:.3g} | {pm:.3g} | {pr:.0f} |")
    for scale in ("quick", "paper"):
        cfg = cfgs[scale]
        jobs = sorted({rj for f in plan.FIGURES for rj in plan.figure_jobs(cfg, f)})
        tot = 0.0
        for rule, job in jobs:
            fig = rule.removesuffix("_data") if rule.endswith("_data") else next(
                f for f in plan.FIGURES if (rule, job) in plan.figure_jobs(cfg, f))
            tot += figure_cost(cfg, model, fig, cfgs["quick"], rss_max, only=(rule, job))[0]
        print(f"whole workflow, {scale} scale (each job once): {tot:.3g} CPU s over {len(jobs)} jobs")
    rows = extrapolation_check(cfgs)
    if rows:
        print()
        print("paper chunks measured: CPU s against the extrapolation from the quick records alone")
        for job, meas, est in sorted(rows):
            print(f"  {job}: measured {meas:.0f}, extrapolated {est:.0f} (measured / extrapolated {meas / est:.2f})")


if __name__ == "__main__":
    main()
