import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

from jamrepro.protocols.jamming import find_phi_c, random_packing

ROOT = Path(__file__).resolve().parents[1]
#: the quick workflow, started as soon as the suite is collected (``pytest_collection_modifyitems``)
WORKFLOW = {}


def pytest_collection_modifyitems(session, config, items):
    """Start ``snakemake --cores 2`` (the README's main command) in the background when the
    workflow tests are selected, so that the other tests run beside it instead of before it (on
    2 cores the workflow leaves a core idle at the ends of its DAG).  ``tests/test_workflow.py``
    waits for it; nothing else runs Snakemake in the repository without ``-n``."""
    if config.option.collectonly or not any(item.path.name == "test_workflow.py" for item in items):
        return
    out, err = tempfile.TemporaryFile("w+"), tempfile.TemporaryFile("w+")
    proc = subprocess.Popen([sys.executable, "-m", "snakemake", "--cores", "2"], cwd=ROOT, stdout=out,
                            stderr=err, text=True)
    WORKFLOW.update(proc=proc, stdout=out, stderr=err)


def pytest_unconfigure(config):
    proc = WORKFLOW.get("proc")
    if proc is not None and proc.poll() is None:       # the run was interrupted: stop the workflow too
        proc.terminate()
        proc.wait(60)


def background_workflow(timeout: float) -> subprocess.CompletedProcess | None:
    """The background workflow's result (waits for it up to ``timeout`` s); None if none was started."""
    proc = WORKFLOW.get("proc")
    if proc is None:
        return None
    rc = proc.wait(timeout)
    WORKFLOW["stdout"].seek(0)
    WORKFLOW["stderr"].seek(0)
    return subprocess.CompletedProcess(proc.args, rc, WORKFLOW["stdout"].read(), WORKFLOW["stderr"].read())


@pytest.fixture(scope="session")
def jammed_2d():
    """phi_c packing of a 2D N=256 bidisperse harmonic system (seed 1)."""
    return find_phi_c(random_packing(256, 2, 0.86, 1), "quench_decompress")


@pytest.fixture(scope="session")
def jammed_3d():
    """phi_c packing of a 3D N=256 monodisperse harmonic system (seed 1)."""
    return find_phi_c(random_packing(256, 3, 0.66, 1), "quench_decompress")


def numerical_forces(energy, x, h=1e-6):
    """-dE/dx by central differences."""
    g = np.zeros(x.size)
    for k in range(x.size):
        xp = x.copy().ravel(); xp[k] += h
        xm = x.copy().ravel(); xm[k] -= h
        g[k] = -(energy(xp.reshape(x.shape)) - energy(xm.reshape(x.shape))) / (2 * h)
    return g.reshape(x.shape)


def energy_and_forces(p):
    """Total energy (eps) and forces (N, d) of a model state, from a fresh pair list."""
    from jamrepro.geometry.neighbors import pair_list
    model = p.model
    q = model.coordinates(p)
    x = model.layout(p).translations(q)
    pi, pj = pair_list(x, p.box.lengths, p.box.tilt, model.cutoff(p))
    f = np.empty_like(q)
    e = model.force_kernel(q, model.kernel_args(p, pi, pj), f)
    return e, f.reshape(x.shape) if f.size == x.size else f


def sphere_hessian(n, dim, ci, cj, K):
    """Sparse Hessian of sphere contacts from their blocks K (m, d, d): +K on ii, jj; -K on ij, ji."""
    from jamrepro.model.particle_model import ContactBlocks, DofLayout, assemble_hessian
    return assemble_hessian(DofLayout(n, dim), ci, cj, ContactBlocks(K, -K, K))
