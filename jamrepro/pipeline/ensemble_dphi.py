"""Rule ensemble_dphi: compress the packings of a chunk's seeds, read from the phi_c chunk that holds
them, to every Delta phi."""
from jamrepro.io.ensemble import compress_ensemble, write_ensemble
from jamrepro.io.netcdf import open_dataset
from jamrepro.pipeline.common import progress, setup

log = setup(snakemake)  # noqa: F821
p = snakemake.params  # noqa: F821
prog = progress(log, snakemake.output[0])  # noqa: F821
ds = compress_ensemble(open_dataset(snakemake.input[0]), list(p.delta_phi), float(p.tol),  # noqa: F821
                       progress=prog,  # noqa: F821
                       alpha=float(snakemake.wildcards.alpha),  # noqa: F821  (alpha < 2: from the harmonic phi_c chunk)
                       seeds=range(int(snakemake.wildcards.seed0), int(snakemake.wildcards.seed1)),  # noqa: F821
                       rejam_unjammed=bool(p.rejam))
write_ensemble(prog.stamp(ds), snakemake.output[0])  # noqa: F821
