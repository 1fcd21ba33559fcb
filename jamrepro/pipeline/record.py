"""A run's check summaries on the record, and the quick/paper table of the README.

    python -m jamrepro.pipeline.record save --run <run directory> --scale paper --out paper phic_width dz_sqrt
    python -m jamrepro.pipeline.record table --quick results/quick --paper paper

``save`` copies each figure's check JSON of a finished run (``<run>/results/<scale>/<fig>.check.json``)
into ``<out>/<fig>.check.json`` with where it came from: when the analysis ran and when it was
saved, the commit of the analysis and the commits of the ensembles it read (their ``git_hash``
attributes), the settings the analysis ran with (stored in the figure dataset), whether they
are the current config's, and the seconds of every job the figure depends on (its benchmark
records).  No ensemble is copied.
``table`` prints, check by check, the quick- and paper-scale values side by side (markdown).
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
from pathlib import Path

import xarray as xr

from ..io.atomic import write_text
from . import plan


def _provenance(run: Path, figure_nc: Path) -> dict:
    """Analysis commit and time, the settings it ran with, and the distinct commits of the merged
    ensembles it read, from the figure dataset's attributes (and those ensembles')."""
    with xr.open_dataset(figure_nc) as ds:
        attrs = dict(ds.attrs)
    params = json.loads(attrs.get("parameters", "{}"))
    ens = set()
    for g in params.get("groups", {}).values():
        path = run / g["path"]
        if path.exists():
            with xr.open_dataset(path) as e:
                ens.add(str(e.attrs.get("git_hash", "unknown")))
    return {"analysis_commit": str(attrs.get("git_hash", "unknown")),
            "analysis_time": str(attrs.get("creation_time", "unknown")),
            "settings": params.get("settings"), "ensemble_commits": sorted(ens)}


def figure_record(run: Path, config: dict, fig: str) -> dict:
    """The record of one figure of a finished run (module docstring).

    Args:
        run: the run's working directory (holds ``results/<scale>/``).
        config: the run's workflow config (its scale names the results folder).
        fig: a figure of :data:`plan.FIGURES`.
    Returns: {"figure", "scale", "recorded" (UTC date of the save), "analysis_time",
        "analysis_commit", "ensemble_commits", "settings" (what the analysis ran with; the current
        config block when the dataset does not store them), "settings_match_config" (None when the dataset does not store them), "job_seconds",
        "jobs", "jobs_missing" (jobs of the current config without a benchmark record), "checks"}.
    """
    if fig not in plan.FIGURES:
        raise ValueError(f"figure must be one of {plan.FIGURES}, got {fig!r}")
    res = run / plan.root(config)
    check = json.loads((res / f"{fig}.check.json").read_text())
    prov = _provenance(run, res / f"{fig}.nc")
    block = json.loads(json.dumps(config.get(fig, {})))       # as JSON stores it (string keys)
    settings = prov.pop("settings")
    seconds, missing = 0.0, 0
    jobs = plan.figure_jobs(config, fig)
    for rule, job in jobs:
        rec = run / plan.benchmark_path(config, rule, job)
        if rec.exists():
            seconds += plan.job_seconds(rec)
        else:
            missing += 1
    return {"figure": fig, "scale": config["scale"],
            "recorded": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d"), **prov,
            "settings": settings if settings is not None else block,
            "settings_match_config": None if settings is None else settings == block,
            "job_seconds": round(seconds, 1), "jobs": len(jobs), "jobs_missing": missing,
            "checks": check["checks"]}


def save(run: Path, config: dict, figures, out: Path) -> list[Path]:
    """Write ``<out>/<fig>.check.json`` for each figure (atomic writes).

    Args: run, the run's working directory; config, its workflow config; figures, names of
    :data:`plan.FIGURES`; out, the folder of records.  Returns: the paths written.
    """
    paths = []
    for fig in figures:
        path = out / f"{fig}.check.json"
        write_text(json.dumps(figure_record(run, config, fig), indent=1, sort_keys=True) + "\n", path)
        paths.append(path)
    return paths


def _num(v) -> str:
    if v is None:
        return "∞"
    return "∞" if math.isinf(v) else f"{v:.4g}"


def _cell(c: dict | None) -> str:
    """'value [lo, hi] (sys s), band ±tol: status' of one check (the interval stat + sys), or '—'."""
    if c is None:
        return "—"
    lo, hi = c["ci95"]
    lo = "-∞" if lo is None else _num(lo)
    s = c["systematic"]["total"] if "systematic" in c else c.get("tol_systematic", 0.0)
    sys_ = " (sys unmeasured)" if s is None else (f" (sys {s:.2g})" if s else "")
    return f"{_num(c['measured'])} [{lo}, {_num(hi)}]{sys_}, band ±{c['tolerance']:.2g}: {c['status']}"


def _key(fig: str, c: dict) -> tuple:
    reg = c["regime"]
    return fig, c["key"], str(reg.get("check", "")), str(reg.get("system", "")), str(reg.get("alpha", ""))


def table(quick: Path, paper: Path) -> str:
    """Markdown table of every quick-scale check with its paper-scale record beside it.

    Args:
        quick: a results folder with ``<fig>.check.json`` (e.g. results/quick).
        paper: the folder of saved records (``paper/``).
    Returns: the table text; a check without a paper record shows "not yet run".
    """
    rows = ["| figure | check | system | kind | published | quick scale | paper scale |",
            "|---|---|---|---|---|---|---|"]
    for fig in plan.FIGURES:
        qf = quick / f"{fig}.check.json"
        if not qf.exists():
            continue
        pf = paper / f"{fig}.check.json"
        pc = {_key(fig, c): c for c in json.loads(pf.read_text())["checks"]} if pf.exists() else {}
        quick_checks = json.loads(qf.read_text())["checks"]
        seen = {_key(fig, c) for c in quick_checks}
        paper_only = [c for k, c in pc.items() if k not in seen]
        for c in quick_checks + paper_only:
            k = _key(fig, c)
            reg = c["regime"]
            name = c["key"] + (f" ({reg['check']})" if reg.get("check") else "")
            system = str(reg.get("system", "")) + (f" α={reg['alpha']:g}" if isinstance(reg.get("alpha"), float)
                                                   and fig in ("dz_sqrt", "moduli") else "")
            pub = f"{c['published']:.4g}" + (f" ± {c['published_error']:.2g}" if c["published_error"] else "")
            paper_cell = _cell(pc.get(k)) if pf.exists() else "not yet run"
            quick_cell = _cell(c) if k in seen else "—"
            rows.append(f"| {fig} | {name} | {system} | {c['kind']} | {pub} | {quick_cell} | {paper_cell} |")
    return "\n".join(rows)


def main(argv=None) -> int:
    """The command line (module docstring).  Args: argv, the arguments (default sys.argv).  Returns: 0."""
    import yaml
    ap = argparse.ArgumentParser(prog="python -m jamrepro.pipeline.record", description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("save", help="record a finished run's check summaries")
    s.add_argument("--run", type=Path, required=True, help="the run's working directory")
    s.add_argument("--scale", default="paper", help="config/<scale>.yaml of the run")
    s.add_argument("--out", type=Path, default=Path("paper"))
    s.add_argument("figures", nargs="+", choices=plan.FIGURES)
    t = sub.add_parser("table", help="the quick/paper check table (markdown)")
    t.add_argument("--quick", type=Path, default=Path("results/quick"))
    t.add_argument("--paper", type=Path, default=Path("paper"))
    a = ap.parse_args(argv)
    if a.cmd == "save":
        config = yaml.safe_load((Path(__file__).resolve().parents[2] / "config" / f"{a.scale}.yaml").read_text())
        for p in save(a.run, config, a.figures, a.out):
            print(f"wrote {p}")
    else:
        print(table(a.quick, a.paper))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
