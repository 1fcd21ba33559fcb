"""Rule ensemble_prelax: bring the phi_c packings of a chunk's seeds, read from the phi_c chunk that
holds them, to every pressure in a relaxed cell."""
from jamrepro.io.ensemble import relax_ensemble, write_ensemble
from jamrepro.io.netcdf import open_dataset
from jamrepro.pipeline.common import progress, setup

log = setup(snakemake)  # noqa: F821
p = snakemake.params  # noqa: F821
prog = progress(log, snakemake.output[0])  # noqa: F821
ds = relax_ensemble(open_dataset(snakemake.input[0]), list(p.pressure), float(p.tol),  # noqa: F821
                    progress=prog,  # noqa: F821
                    seeds=range(int(snakemake.wildcards.seed0), int(snakemake.wildcards.seed1)))  # noqa: F821
write_ensemble(prog.stamp(ds), snakemake.output[0])  # noqa: F821
