"""Rule friction_compression: one chunk of a frictional ensemble (seeds compressed through the ladder)."""
from jamrepro.io.ensemble import write_ensemble
from jamrepro.io.friction import friction_ensemble
from jamrepro.pipeline.common import progress, setup
from jamrepro.protocols.frictional import CompressionProtocol

log = setup(snakemake)  # noqa: F821
p = snakemake.params  # noqa: F821
prog = progress(log, snakemake.output[0])  # noqa: F821
ds = friction_ensemble(int(p.n), float(p.mu), float(p.alpha), range(int(p.seed0), int(p.seed1)), list(p.pressure),
                       CompressionProtocol(**dict(p.compression)), progress=prog,  # noqa: F821
                       name=str(snakemake.wildcards.fproto))  # noqa: F821
left = int(((ds.reached.values != 1) | (ds.static.values != 1)).sum())
log.info("%d packings, %d not reached or not static", ds.sizes["packing"], left)
write_ensemble(prog.stamp(ds), snakemake.output[0])  # noqa: F821
