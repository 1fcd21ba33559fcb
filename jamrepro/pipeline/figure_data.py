"""Rules <figure>_data: analysis of shared ensembles into results/<scale>/<figure>.nc and .check.json."""
import json
import time

from jamrepro.analysis.checks import check_packings, checks_html, make_check
from jamrepro.analysis.tables import isostatic_deficit
from jamrepro.io.atomic import write_checks, write_text
from jamrepro.io.ensemble import open_lazily
from jamrepro.io.netcdf import write_atomic
from jamrepro.io.provenance import provenance
from jamrepro.pipeline.analyses import ANALYSES, annotate, protocol_of
from jamrepro.pipeline.common import setup
from jamrepro.pipeline.plan import EnsembleRef, job_seconds

log = setup(snakemake)  # noqa: F821
sm = snakemake  # noqa: F821
p = sm.params
t0 = time.process_time()
refs = {label: EnsembleRef.from_dict(d) for label, d in json.loads(p.groups).items()}
settings = json.loads(p.settings)      # the figure's block of the config
context = dict(json.loads(p.context), benchmarks=list(sm.input.benchmarks))
ens = {label: open_lazily(ref.path) for label, ref in refs.items()}
protocol = protocol_of(p.figure, refs, ens, json.loads(p.protocols))   # a figure never mixes protocols
data, checks = ANALYSES[p.figure](refs, ens, settings, int(p.n_boot), context)
annotate(data, p.figure, refs)
# every jammed sphere ensemble of the figure, counted exactly (a stable minimum has N_c >= d(N'-1)+1),
# also where the analysis counts its own ensembles (dz_sqrt's ladders, not its collapse sizes)
bad, counted, per = isostatic_deficit(ens)
if counted:
    checks.append(make_check("isostatic_deficit_count", float(bad), float(bad), float(bad),
                             {"check": "every ensemble of the figure", "packings": counted,
                              "hypostatic_by_ensemble": per},
                             "jammed, converged sphere packings of every ensemble of this figure with fewer "
                             "than d(N'-1)+1 backbone contacts"))
for c in checks:
    c["regime"].setdefault("phi_c_protocol", protocol)
data.attrs.update(title=f"jamrepro figure {p.figure}", scale=p.scale, phi_c_protocol=protocol,
                  **provenance({"figure": p.figure, "groups": json.loads(p.groups), "settings": settings,
                                "n_boot": p.n_boot, "scale": p.scale},
                               references=[c["citation"] for c in checks]))
ensemble_wall = sum(float(ds.wall_time.sum()) + float(ds.wall_time_phi_c.groupby(ds.seed).first().sum())
                    for ds in ens.values() if "wall_time_phi_c" in ds)
# what it costs to decide a check: the figure's measured CPU scaled by the packings it needs
figure_cpu = sum(job_seconds(f) for f in sm.input.benchmarks)
for c in checks:
    n_now, n_dec = check_packings(c["regime"]), c.get("packings_to_decide")
    c["cpu_s_to_decide"] = (None if n_dec is None or not n_now or not figure_cpu else
                            float(n_dec) / float(n_now) * figure_cpu)
write_atomic(data, sm.output.nc)
write_checks(checks, sm.output.check, p.figure,
             cost={"analysis_cpu_s": time.process_time() - t0,
                   "ensemble_minimization_wall_s": ensemble_wall, "scale": p.scale})
write_text(checks_html(checks, p.figure), sm.output.html)
for c in checks:
    lo, hi = (float("nan") if v is None else v for v in c["ci95"])       # None: unbounded
    log.info("%s %s: measured %.4g [%.4g, %.4g] vs %.4g -> %s", c["key"], c["regime"].get("system"),
             c["measured"], lo, hi, c["published"], c["status"])
