"""Rule ensemble_dphi: compress a chunk of phi_c packings to every Delta phi."""
from jamrepro.io.ensemble import compress_ensemble, write_ensemble
from jamrepro.io.netcdf import open_dataset
from jamrepro.pipeline.common import progress, setup

log = setup(snakemake)  # noqa: F821
p = snakemake.params  # noqa: F821
ds = compress_ensemble(open_dataset(snakemake.input[0]), list(p.delta_phi), float(p.tol),  # noqa: F821
                       progress=progress(log, snakemake.output[0]),  # noqa: F821
                       alpha=float(snakemake.wildcards.alpha))  # noqa: F821  (alpha < 2: from the harmonic phi_c chunk)
write_ensemble(ds, snakemake.output[0])  # noqa: F821
