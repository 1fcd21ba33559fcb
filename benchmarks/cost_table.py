"""CPU time and peak memory of every figure at quick and paper scale, from the workflow's own
``benchmark:`` records (results/<scale>/benchmarks/, each scale its own), measured where a record
exists and extrapolated where not.

    python benchmarks/cost_table.py

Run after ``snakemake --cores 2`` (quick) and after any paper-scale jobs you measured, e.g.
``snakemake --configfile config/paper.yaml --cores 2 results/paper/ensembles/phic/2d-bi_a2_N1024_s0-4.nc``.
Extrapolation, per job without a record:
* ensemble chunks: a job's setup (imports, reading its input) plus its packings times the CPU per
  packing (per ladder point for Delta phi and pressure chunks) of the same kind, dimension,
  alpha (aspect excess, mu) and phi_c protocol (:func:`chunk_key`: the nearest where that one
  is not measured), measured at that N when any chunk was, else scaled from the nearest
  measured N as N^x, x fitted (least squares in log) over every measured N, or assumed 1.5 where
  one N is measured (printed as assumed: the exponent differs by law, e.g. the 2D phi_c walk
  measured 1.29 at alpha = 2 and 1.84 at alpha = 5/2 between N = 256 and 1024, 2026-12-25, so no
  other law's stands in).  Records of both scales count, so a measured paper chunk sets its key
  at its N.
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
alone (:func:`extrapolation_check`), with the 95 % interval of the ratio from the seed-to-seed
spread and the exponent's error: what the paper column is worth where nothing is measured.
"""
from __future__ import annotations

import json
import os
import sys
from collections import defaultdict
from dataclasses import dataclass, replace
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


_MEMO: dict = {}


def figure_jobs(cfg, fig):
    """``plan.figure_jobs``, computed once per (config, figure)."""
    key = ("jobs", id(cfg), fig)
    if key not in _MEMO:
        _MEMO[key] = plan.figure_jobs(cfg, fig)
    return _MEMO[key]


def groups(cfg):
    """``plan.groups``, computed once per config."""
    key = ("groups", id(cfg))
    if key not in _MEMO:
        _MEMO[key] = plan.groups(cfg)
    return _MEMO[key]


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


def config_points(cfg, c) -> int:
    """Ladder points per packing of chunk ``c`` as config ``cfg`` asks (1 for a phi_c walk)."""
    return 1 if c.kind in WALKS else ladder_len(cfg, c.kind, c.system, c.alpha, c.n, c.aspect_excess)


def file_points(ds, c) -> int:
    """Ladder points per packing the chunk file ``ds`` of ``c`` was made with (1 for a phi_c walk)."""
    return 1 if c.kind in WALKS else len(json.loads(ds.attrs["parameters"])["values"])


#: paper chunks measured on this machine (``--record``), which a fresh clone's cost model counts
#: as measured where the chunk itself is not in results/paper
PAPER_RECORDS = ROOT / "benchmarks" / "paper_chunks.json"
_CPU: dict = {}           # chunk file -> its ChunkCPU (or None)
_STORED: dict = {}        # "records" -> path -> the stored record


@dataclass(frozen=True)
class ChunkCPU:
    """A chunk's own CPU record: setup and per-seed CPU s (``pipeline.common.Progress``) and the
    ladder points per packing it was made with; source, "file" or the date of a stored record."""

    setup: float
    seeds: list
    points: int
    source: str

    @property
    def total(self) -> float:
        return self.setup + sum(self.seeds)


def chunk_cpu(cfg, c) -> ChunkCPU | None:
    """The CPU record of chunk ``c``: from its file's ``cpu_seconds``, else (paper scale) from
    :data:`PAPER_RECORDS`; None where neither has one."""
    made = ROOT / c.path
    if made not in _CPU:
        _CPU[made] = None
        if made.exists():
            with xr.open_dataset(made) as ds:
                rec = ds.attrs.get("cpu_seconds")
                points = file_points(ds, c)
            if rec is not None:
                rec = json.loads(rec)
                _CPU[made] = ChunkCPU(float(rec["setup"]), [float(t) for t in rec["seeds"]], points, "file")
        elif cfg.get("scale") == "paper":
            stored = stored_records().get(c.path)
            points = config_points(cfg, c)
            # a record of another N or ladder (or more seeds) than the config's chunk of that name is not its
            # record (fewer seeds: some failed and were skipped)
            if stored is not None and (stored["n"], stored["points"]) == (c.n, points) \
                    and len(stored["seeds"]) <= c.packings:
                _CPU[made] = ChunkCPU(stored["setup"], stored["seeds"], stored["points"], stored["date"])
    return _CPU[made]


def stored_records() -> dict:
    """path -> the stored paper chunk record (:data:`PAPER_RECORDS`)."""
    if "records" not in _STORED:
        _STORED["records"] = ({r["path"]: r for r in json.loads(PAPER_RECORDS.read_text())}
                              if PAPER_RECORDS.exists() else {})
    return _STORED["records"]


def save_records(cfgs):
    """Store every paper chunk of results/paper with its own CPU record in :data:`PAPER_RECORDS`
    (with the date and commit the chunk itself records, and the machine; records of other chunks
    kept).  A stored record describes the code of its commit: re-measure after a speed-up."""
    import platform
    out = dict(stored_records())
    for c in chunks_by_job(cfgs["paper"]).values():
        own = chunk_cpu(cfgs["paper"], c)
        if own is not None and own.source == "file":
            with xr.open_dataset(ROOT / c.path) as ds:
                made, commit = str(ds.attrs["creation_time"])[:10], str(ds.attrs["git_hash"])[:12]
            out[c.path] = dict(path=c.path, n=c.n, setup=own.setup, seeds=own.seeds, points=own.points,
                               date=made, commit=commit, machine=f"{platform.machine()}, {os.cpu_count()} cores")
    PAPER_RECORDS.write_text(json.dumps(sorted(out.values(), key=lambda r: r["path"]), indent=1) + "\n")
    print(f"{len(out)} paper chunk records in {PAPER_RECORDS.relative_to(ROOT)}")


@dataclass(frozen=True)
class CostLaw:
    """CPU per packing (and per ladder point) of one chunk kind: c N^x through the measured means.

    Args: x, the exponent; x_se, its standard error (the fit's with three N or more, from the
    seed spread with two, 0.5 / 1.96 where assumed); assumed, x is the default 1.5 (one N
    measured); at, N -> mean CPU s per packing and point; seeds, N -> the steady seeds counted
    at that N; cv, the seed-to-seed coefficient of variation (the mean of each N's; NaN without
    per-seed records); setup, a job's setup CPU s (median over its chunks).
    """

    x: float
    x_se: float
    assumed: bool
    at: dict
    seeds: dict
    cv: float
    setup: float


def chunk_model(cfgs):
    """Per :func:`_key` (kind, d, alpha, aspect excess or mu, protocol): its :class:`CostLaw`
    from every measured chunk (each scale's own records; module docstring)."""
    pts, setups, devs = defaultdict(list), defaultdict(list), defaultdict(list)
    for cfg, c in all_chunks(cfgs):
        key = _key(c)
        own = chunk_cpu(cfg, c)
        if own is not None:
            setups[key].append(own.setup)
            steady = np.array(steady_seeds(own)) / own.points
            pts[key].append((c.n, float(np.mean(steady)), len(steady)))
            devs[(key, c.n)].extend(steady)
        else:
            rec = record(cfg, c.rule, c.job)
            if rec is None or not (ROOT / c.path).exists():
                continue
            with xr.open_dataset(ROOT / c.path) as ds:
                points = file_points(ds, c)
            pts[key].append((c.n, rec[0] / c.packings / points, c.packings))
    model = {}
    for key, v in pts.items():
        ns = np.array([n for n, _, _ in v], float)
        per = np.array([m for _, m, _ in v])
        wts = np.array([k for _, _, k in v], float)
        at = {int(n): float(np.average(per[ns == n], weights=wts[ns == n])) for n in set(ns)}
        seeds = {int(n): int(wts[ns == n].sum()) for n in set(ns)}
        cvs = [np.std(devs[(key, n)], ddof=1) / np.mean(devs[(key, n)]) for n in at if len(devs[(key, n)]) > 2]
        cv = float(np.mean(cvs)) if cvs else float("nan")
        ns_sorted = sorted(at)
        lns, lper = np.log(np.array(ns_sorted, float)), np.log([at[n] for n in ns_sorted])
        if len(at) > 2:
            (x, _), cov = np.polyfit(lns, lper, 1, cov=True)
            x_se = float(np.sqrt(cov[0, 0]))
        elif len(at) == 2:     # the two log means carry cv / sqrt(seeds) each
            x = float(np.polyfit(lns, lper, 1)[0])
            x_se = cv * np.sqrt(sum(1.0 / seeds[n] for n in ns_sorted)) / abs(lns[1] - lns[0])
        else:                  # assumed: x in [1, 2] taken as its 95 % range
            x, x_se = 1.5, 0.5 / 1.96
        model[key] = CostLaw(float(x), float(x_se), len(at) == 1, at, seeds, cv,
                             float(np.median(setups[key])) if setups[key] else 0.0)
    return model


def _key(c):
    """A cost law's key: (kind, d, alpha, aspect excess or mu, phi_c protocol); chunks of one key
    do the same work per packing (a quench costs a tenth of O'Hern's walk, a Delta phi ladder at
    tol 1e-4 less than at 1e-12: none stands in for another where the other is measured)."""
    return (c.kind, c.dim, c.alpha, _shape(c), c.protocol)


def _shape(c):
    """The chunk model's fourth key: an ellipse chunk's aspect excess, a frictional one's mu (None: spheres)."""
    return c.aspect_excess if c.aspect_excess is not None else c.mu


def per_packing(law: CostLaw, n):
    """Measured mean at this N if there is one, else the power law through the nearest measured N."""
    if n in law.at:
        return law.at[n]
    near = nearest_n(law, n)
    return law.at[near] * (n / near) ** law.x


def nearest_n(law: CostLaw, n) -> int:
    """The measured N nearest to ``n`` (in log N)."""
    return min(law.at, key=lambda m: abs(np.log(m / n)))


def estimate(cfg, model, rule, job, quick_rec, rss_max):
    """(cpu, rss, measured?) of one job at config ``cfg``: its own record at that scale, else an
    extrapolation (ensemble chunks from the chunk model, data and merge jobs from the quick records)."""
    rec = record(cfg, rule, job)
    own = chunk_cpu(cfg, chunks_by_job(cfg)[job]) if is_chunk(rule) else None
    if own is not None:
        return own.total, (rec[1] if rec is not None else rss_max), True
    if rec is not None:
        return rec[0], rec[1], True
    if is_chunk(rule):
        return chunk_estimate(cfg, model, chunks_by_job(cfg)[job]), rss_max, False
    return quick_rec(rule, job)


def is_chunk(rule: str) -> bool:
    return rule.startswith("ensemble") or rule in ("ellipse_phic", "ellipse_pressure", "friction_compression")


def chunk_estimate(cfg, model, c) -> float:
    """CPU s of one ensemble chunk extrapolated by the chunk model (module docstring)."""
    key = chunk_key(model, c)
    if key is None:
        raise ValueError(f"no {c.kind} chunk in {c.dim}D is measured: run the quick workflow first "
                         f"(snakemake --cores 2), then this table")
    per = per_packing(model[key], c.n) * config_points(cfg, c)
    return model[key].setup + per * c.packings


def chunk_key(model, c):
    """The chunk model's key for chunk ``c``: its own, else, of the same dimension and kind (a
    Delta phi kind at another tolerance where none is measured), the nearest measured protocol,
    alpha (spheres), aspect excess (ellipses) or mu; None where nothing of that kind and
    dimension is measured."""
    key = _key(c)
    if key in model:
        return key
    base = lambda kind: "dphi" if kind.startswith("dphi") else kind
    same = [k for k in model if k[0] == c.kind and k[1] == c.dim] or \
        [k for k in model if base(k[0]) == base(c.kind) and k[1] == c.dim]
    if not same:
        return None
    return min(same, key=lambda k: (k[4] != c.protocol, k[0] != c.kind,
                                    abs(k[2] - c.alpha) + abs((k[3] or 0) - (_shape(c) or 0))))


def steady_seeds(own: ChunkCPU) -> list:
    """A chunk's seeds but its first (which carries numba's compilation in a fresh clone), or
    its one seed."""
    return own.seeds[1:] if len(own.seeds) > 1 else own.seeds


def extrapolation_check(cfgs):
    """Every paper chunk with a record of its own against its extrapolation from the quick
    records alone (what the paper column assumes where nothing is measured): CPU s per seed
    beyond the setup, the first seed left out on both sides (:func:`steady_seeds`), with the
    95 % interval of their ratio from what was measured: the seed-to-seed spread (the quick
    law's coefficient of variation over the paper chunk's seeds and the quick seeds at the
    nearest N) and the exponent's standard error times ln(N / N_near).  A chunk without its own
    CPU record counts its job's seconds per packing (setup and compilation included).
    Rows: (job, measured per seed, extrapolated per seed, (low, high) of their ratio or None
    where the spread is unknown, notes: "assumed" exponent, "borrowed" law of another key)."""
    quick_model = chunk_model({"quick": cfgs["quick"]})
    rows = []
    for c in chunks_by_job(cfgs["paper"]).values():
        rec = record(cfgs["paper"], c.rule, c.job)
        own = chunk_cpu(cfgs["paper"], c)
        key = chunk_key(quick_model, c)
        if (rec is None and own is None) or key is None:
            continue
        law = quick_model[key]
        est = per_packing(law, c.n) * config_points(cfgs["paper"], c)
        if own is not None:
            steady = steady_seeds(own)
            meas, k = float(np.mean(steady)), len(steady)
        else:
            meas, k = rec[0] / c.packings, c.packings
        near = nearest_n(law, c.n)
        var = law.cv ** 2 * (1.0 / k + 1.0 / law.seeds[near])
        if c.n != near:
            var += (law.x_se * np.log(c.n / near)) ** 2
        r, half = meas / est, 1.96 * np.sqrt(var)
        notes = [w for w, on in (("assumed", law.assumed and c.n != near), ("borrowed", key != _key(c))) if on]
        rows.append((c.job, meas, est, (r * np.exp(-half), r * np.exp(half)) if np.isfinite(half) else None, notes))
    return rows


def figure_cost(cfg, model, fig, quick_cfg, rss_max, only=None):
    """(CPU s, of which measured, peak MB) of a figure at config ``cfg`` (or of the one job ``only``)."""
    def quick_rec(rule, job):
        # scale the quick record of the corresponding job
        if rule in ("merge_ensemble", "merge_friction_ensemble", "merge_ellipse_ensemble"):
            q = [record(quick_cfg, r, j) for r, j in figure_jobs(quick_cfg, fig) if r == rule]
            q = [x for x in q if x]
            vol = lambda c: sum(r.n * r.packings for r in groups(c)[fig].values())
            return (np.mean([x[0] for x in q]) * vol(cfg) / vol(quick_cfg) / max(1, len(groups(cfg)[fig])),
                    max(x[1] for x in q), False)
        q = record(quick_cfg, f"{fig}_data", f"{fig}_data")
        size = lambda c: sum(r.packings * r.n ** (3 if fig == "dos" else 1) for r in groups(c)[fig].values())
        ratio = size(cfg) / size(quick_cfg)
        rss = q[1]
        if fig == "dos":    # dense eigh: matrix, eigenvectors and workspace, ~3 (d N)^2 doubles
            dof = lambda c: max(r.dim * r.n for r in groups(c)[fig].values())
            rss += 3 * 8 * (dof(cfg) ** 2 - dof(quick_cfg) ** 2) / 2 ** 20
        return q[0] * ratio, rss, False
    tot, meas, rss = 0.0, 0.0, 0.0
    for rule, job in ([only] if only else figure_jobs(cfg, fig)):
        cpu, mem, measured = estimate(cfg, model, rule, job, quick_rec, rss_max)
        tot += cpu
        meas += cpu if measured else 0.0
        rss = max(rss, mem)
    return tot, meas, rss


def workflow_cost(cfg, model, quick_cfg, rss_max) -> tuple[float, int]:
    """(CPU s, jobs) of the whole workflow at config ``cfg``, each job counted once."""
    jobs = sorted({rj for f in plan.FIGURES for rj in figure_jobs(cfg, f)})
    tot = 0.0
    for rule, job in jobs:
        fig = rule.removesuffix("_data") if rule.endswith("_data") else next(
            f for f in plan.FIGURES if (rule, job) in figure_jobs(cfg, f))
        tot += figure_cost(cfg, model, fig, quick_cfg, rss_max, only=(rule, job))[0]
    return tot, len(jobs)


def assume(model, x: float):
    """The chunk model with exponent ``x`` on every law whose exponent is assumed (one N)."""
    return {k: replace(law, x=x) if law.assumed else law for k, law in model.items()}


def main():
    cfgs = {s: yaml.safe_load((ROOT / "config" / f"{s}.yaml").read_text()) for s in ("quick", "paper")}
    if "--record" in sys.argv[1:]:
        save_records(cfgs)
    model = chunk_model(cfgs)
    recs = [record(cfg, c.rule, c.job) for cfg, c in all_chunks(cfgs)]
    rss_max = max(r[1] for r in recs if r)
    print("chunk cost model, CPU s per packing (and per ladder point) = c N^x:")
    for (kind, d, a, e, proto), law in sorted(model.items(), key=lambda kv: (kv[0][:3], kv[0][3] or 0, kv[0][4])):
        shape = ("" if e is None else f" eps={e:g}") + f" {proto}"
        x = "1.5 (assumed: one N)" if law.assumed else f"{law.x:.2f} +- {law.x_se:.2f}"
        print(f"  {kind:5s} {d}D alpha={a:g}{shape}: x = {x}; cv {law.cv:.2f}; measured at N = {sorted(law.at)}")
    print()
    print("| figure | quick CPU s | quick peak MB | paper CPU s | of which measured | paper peak MB |")
    print("|---|---|---|---|---|---|")
    for fig in plan.FIGURES:
        q, _, qr = figure_cost(cfgs["quick"], model, fig, cfgs["quick"], rss_max)
        p, pm, pr = figure_cost(cfgs["paper"], model, fig, cfgs["quick"], rss_max)
        print(f"| `{fig}` | {q:.0f} | {qr:.0f} | {p:.3g} | {pm:.3g} | {pr:.0f} |")
    for scale in ("quick", "paper"):
        tot, jobs = workflow_cost(cfgs[scale], model, cfgs["quick"], rss_max)
        line = f"whole workflow, {scale} scale (each job once): {tot:.3g} CPU s over {jobs} jobs"
        if scale == "paper" and any(law.assumed for law in model.values()):
            lo, hi = (workflow_cost(cfgs[scale], assume(model, x), cfgs["quick"], rss_max)[0] for x in (1.0, 2.0))
            line += f" ({lo:.3g} to {hi:.3g} with the assumed exponents at 1 and 2)"
        print(line)
    rows = extrapolation_check(cfgs)
    if rows:
        print()
        print("paper chunks measured: CPU s per seed (the first left out) against the extrapolation from the")
        print("quick records alone, with the 95 % interval of the ratio from the seed-to-seed spread and the")
        print("exponent's error ('assumed': the default 1.5 of a law measured at one N; 'borrowed': another key's law)")
        for job, meas, est, ci, notes in sorted(rows):
            verdict = "no interval" if ci is None else ("consistent" if ci[0] <= 1.0 <= ci[1] else "off")
            interval = "" if ci is None else f" [{ci[0]:.2f}, {ci[1]:.2f}]"
            print(f"  {job}: measured {meas:.1f}, extrapolated {est:.1f}, ratio {meas / est:.2f}{interval} "
                  f"{verdict}{''.join(', ' + w for w in notes)}")


if __name__ == "__main__":
    main()
