"""Rule summary: every benchmark record and check into results/<scale>/summary.nc and summary.txt."""
import json
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr
from tabulate import tabulate

from jamrepro.analysis.checks import check_rows, counts_text, status_counts
from jamrepro.io.atomic import write_text
from jamrepro.io.netcdf import write_atomic
from jamrepro.io.provenance import provenance
from jamrepro.pipeline.common import setup_logging
from jamrepro.pipeline.plan import job_seconds

sm = snakemake  # noqa: F821
setup_logging(sm)

rows = []
for f in sm.input.benchmarks:
    t = pd.read_csv(f, sep="\t")
    rule = Path(f).parent.name
    rows.append(dict(rule=rule, job=Path(f).stem, cpu_s=job_seconds(t),
                     wall_s=float(t["s"].iloc[0]), max_rss_mb=float(t["max_rss"].iloc[0])))
bench = pd.DataFrame(rows)
checks = {Path(f).name.removesuffix(".check.json"): json.loads(Path(f).read_text()) for f in sm.input.checks}
figs = sorted(checks)
fig_rows, check_table = [], []
fig_cpu, fig_rss, n_pass, n_tot, every = [], [], [], [], []
for fig in figs:
    deps = set(sm.params.deps[fig])
    sel = bench[bench.job.isin(deps)]
    c = checks[fig]["checks"]
    fig_cpu.append(sel.cpu_s.sum())
    fig_rss.append(sel.max_rss_mb.max() if len(sel) else np.nan)
    n_pass.append(sum(x["passed"] for x in c))
    n_tot.append(len(c))
    every += c
    fig_rows.append([fig, counts_text(status_counts(c)), f"{fig_cpu[-1]:.1f}", f"{sel.wall_s.sum():.1f}",
                     f"{fig_rss[-1]:.0f}"])
    check_table += [dict(figure=fig, **{k: v for k, v in row.items() if k not in ("source", "note")})
                    for row in check_rows(c)]
# only kind "published" compares with the literature; identities, sanity counts and consistency checks
# of the contact law are bug detectors (analysis.checks)
lines = [tabulate(fig_rows, headers=["figure", "checks by kind and status", "CPU s", "wall s", "peak MB"]), "",
         "all figures: " + counts_text(status_counts(every)), "",
         tabulate(check_table, headers="keys"), "",
         f"total CPU {bench.cpu_s.sum():.1f} s over {len(bench)} jobs"]
text = "\n".join(lines)
print(text)
write_text(text + "\n", sm.output.txt)
ds = xr.Dataset(
    {"checks_passed": (("figure",), n_pass, {"long_name": "checks passed", "units": "1"}),
     "checks_total": (("figure",), n_tot, {"long_name": "checks made", "units": "1"}),
     "cpu_time": (("figure",), fig_cpu, {"long_name": "CPU time of every job the figure depends on", "units": "s"}),
     "peak_memory": (("figure",), fig_rss, {"long_name": "largest max RSS of those jobs", "units": "MB"}),
     "job_cpu_time": (("job",), bench.cpu_s.values, {"long_name": "CPU time per job", "units": "s"}),
     "job_wall_time": (("job",), bench.wall_s.values, {"long_name": "wall time per job", "units": "s"}),
     "job_max_rss": (("job",), bench.max_rss_mb.values, {"long_name": "max RSS per job", "units": "MB"}),
     "job_rule": (("job",), bench.rule.values.astype(str))},
    coords={"figure": figs, "job": bench.job.values.astype(str)})
ds.attrs.update(title="jamrepro workflow summary", **provenance({"scale": sm.params.scale}))
write_atomic(ds, sm.output.nc)
