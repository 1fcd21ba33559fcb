"""Rule ellipse_phic: one chunk (seed range) of soft-ellipse phi_c band packings (O'Hern's walk with rotations)."""
from jamrepro.io.ensemble import make_ensemble, write_ensemble
from jamrepro.pipeline.common import progress, setup

log = setup(snakemake)  # noqa: F821
p = snakemake.params  # noqa: F821
prog = progress(log, snakemake.output[0])  # noqa: F821
ds = make_ensemble(int(p.n), 2, range(int(p.seed0), int(p.seed1)), "phi_c", (), float(p.alpha), p.size_distribution,
                   None, float(p.tol), progress=prog,  # noqa: F821
                   phi_c_protocol=dict(p.phi_c_protocol), aspect_excess=float(p.aspect_excess))
write_ensemble(prog.stamp(ds), snakemake.output[0])  # noqa: F821
