"""Rule merge_ensemble: stream the chunks of one ensemble into one file."""
from jamrepro.io.ensemble import merge_chunks
from jamrepro.pipeline.common import setup

log = setup(snakemake)  # noqa: F821
merge_chunks(list(snakemake.input), snakemake.output[0])  # noqa: F821
log.info("merged %d chunks into %s", len(snakemake.input), snakemake.output[0])  # noqa: F821
