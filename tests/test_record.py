"""Paper-scale records (issue 13): a finished run's check summaries are saved with where they came
from, and the README table pairs every quick check with its paper record."""
import json
from pathlib import Path

import xarray as xr
import yaml

from jamrepro.analysis.checks import make_check
from jamrepro.pipeline import plan, record

ROOT = Path(__file__).resolve().parents[1]


def _checks(value):
    c = make_check("dz_exponent", value, value - 0.01, value + 0.01, {"system": "2d-bi", "alpha": 2.0}, "fit",
                   tol_systematic=0.02, windows=[])
    return {"figure": "dz_sqrt", "checks": [c], "all_passed": c["passed"]}


def test_a_saved_record_names_its_commits_and_costs_and_the_table_pairs_the_scales(tmp_path):
    config = yaml.safe_load((ROOT / "config" / "paper.yaml").read_text())
    res = tmp_path / "run" / plan.root(config)
    (res / "ensembles").mkdir(parents=True)
    ens = res / "ensembles" / "e.nc"
    xr.Dataset(attrs={"git_hash": "abc"}).to_netcdf(ens)
    groups = {"g": {"path": str(ens.relative_to(tmp_path / "run"))}}
    ran_with = dict(json.loads(json.dumps(config["dz_sqrt"])), max_dphi=0.02)       # not the current config
    xr.Dataset(attrs={"git_hash": "def", "creation_time": "2026-12-14T10:00:00+00:00",
                      "parameters": json.dumps({"groups": groups, "settings": ran_with})}).to_netcdf(res / "dz_sqrt.nc")
    (res / "dz_sqrt.check.json").write_text(json.dumps(_checks(0.52)))
    rule, job = plan.figure_jobs(config, "dz_sqrt")[0]
    bench = tmp_path / "run" / plan.benchmark_path(config, rule, job)
    bench.parent.mkdir(parents=True)
    bench.write_text("s\th:m:s\tmax_rss\tcpu_time\n12.5\t0:00:12\t100\t12.0\n")
    [path] = record.save(tmp_path / "run", config, ["dz_sqrt"], tmp_path / "paper")
    rec = json.loads(path.read_text())
    assert rec["analysis_commit"] == "def" and rec["ensemble_commits"] == ["abc"] and rec["scale"] == "paper"
    assert rec["job_seconds"] == 12.5 and rec["jobs_missing"] == rec["jobs"] - 1
    assert rec["settings"] == ran_with and not rec["settings_match_config"]
    assert rec["analysis_time"].startswith("2026-12-14") and rec["checks"][0]["measured"] == 0.52

    quick = tmp_path / "quick"
    quick.mkdir()
    (quick / "dz_sqrt.check.json").write_text(json.dumps(_checks(0.47)))
    (quick / "gr_divergence.check.json").write_text(json.dumps(dict(_checks(0.3), figure="gr_divergence")))
    paper_only = dict(_checks(0.51)["checks"][0], key="dz_collapse_exponent")
    rec["checks"].append(paper_only)
    path.write_text(json.dumps(rec))
    rows = record.table(quick, tmp_path / "paper").splitlines()[2:]
    assert len(rows) == 3
    assert next(r for r in rows if "dz_collapse_exponent" in r).split("|")[6].strip() == "—"   # no quick value
    dz = next(r for r in rows if r.startswith("| dz_sqrt"))
    # the interval is the statistical one widened by the systematic 0.02 in quadrature
    assert "0.47 [0.4476, 0.4924] (sys 0.02)" in dz and "0.52 [0.4976, 0.5424]" in dz
    assert next(r for r in rows if r.startswith("| gr_divergence")).endswith("| not yet run |")
