"""Rules <figure>_data: analysis of shared ensembles into results/<scale>/<figure>.nc and .check.json."""
import json
import time

from jamrepro.analysis.checks import checks_html
from jamrepro.io.atomic import write_checks, write_text
from jamrepro.io.ensemble import open_lazily
from jamrepro.io.netcdf import write_atomic
from jamrepro.io.provenance import provenance
from jamrepro.pipeline.analyses import ANALYSES, annotate, protocol_of
from jamrepro.pipeline.common import setup
from jamrepro.pipeline.plan import EnsembleRef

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
for c in checks:
    c["regime"].setdefault("phi_c_protocol", protocol)
data.attrs.update(title=f"jamrepro figure {p.figure}", scale=p.scale, phi_c_protocol=protocol,
                  **provenance({"figure": p.figure, "groups": json.loads(p.groups), "settings": settings,
                                "n_boot": p.n_boot, "scale": p.scale},
                               references=[c["citation"] for c in checks]))
ensemble_wall = sum(float(ds.wall_time.sum()) + float(ds.wall_time_phi_c.groupby(ds.seed).first().sum())
                    for ds in ens.values() if "wall_time_phi_c" in ds)
write_atomic(data, sm.output.nc)
write_checks(checks, sm.output.check, p.figure,
             cost={"analysis_cpu_s": time.process_time() - t0,
                   "ensemble_minimization_wall_s": ensemble_wall, "scale": p.scale})
write_text(checks_html(checks, p.figure), sm.output.html)
for c in checks:
    lo, hi = (float("nan") if v is None else v for v in c["ci95"])       # None: unbounded
    log.info("%s %s: measured %.4g [%.4g, %.4g] vs %.4g -> %s", c["key"], c["regime"].get("system"),
             c["measured"], lo, hi, c["published"], c["status"])
