"""Rule ellipse_pressure: bring a chunk of soft-ellipse phi_c packings to every pressure (fixed cell)."""
from jamrepro.io.ensemble import press_ensemble, write_ensemble
from jamrepro.io.netcdf import open_dataset
from jamrepro.pipeline.common import progress, setup

log = setup(snakemake)  # noqa: F821
p = snakemake.params  # noqa: F821
prog = progress(log, snakemake.output[0])  # noqa: F821
ds = press_ensemble(open_dataset(snakemake.input[0]), list(p.pressure), float(p.tol),  # noqa: F821
                    progress=prog)  # noqa: F821
write_ensemble(prog.stamp(ds), snakemake.output[0])  # noqa: F821
