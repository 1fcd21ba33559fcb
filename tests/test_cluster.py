"""The workflow really distributes: part of the DAG through Snakemake's generic cluster executor,
each job started as a separate local process, gives results identical to a local run."""
import subprocess
import sys
from pathlib import Path

import numpy as np

from jamrepro.io.netcdf import open_dataset

ROOT = Path(__file__).resolve().parents[1]
TARGETS = ["results/quick/ensembles/phic/2d-bi_a2_N16_s0-100.nc",        # two independent jobs and a chain
           "results/quick/ensembles/dphi/2d-bi_a2_N256_s0-16.nc",        # of dependent ones:
           "results/quick/ensembles/merged/dphi/2d-bi_a2_N256_p16.nc"]   # phic -> dphi -> merge


def _run(workdir: Path, *executor):
    cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "--directory", str(workdir),
           "--cores", "2", "--jobs", "2", *executor, *TARGETS]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stderr[-3000:]
    return out.stdout + out.stderr


def test_cluster_generic_matches_local(tmp_path):
    submit = ROOT / "profiles" / "local-cluster" / "submit.sh"
    log = _run(tmp_path / "cluster", "--executor", "cluster-generic", "--cluster-generic-submit-cmd", str(submit))
    assert "local-" in log                      # the jobs went through the submit script
    _run(tmp_path / "local")
    for t in TARGETS:
        a, b = open_dataset(tmp_path / "cluster" / t), open_dataset(tmp_path / "local" / t)
        assert np.array_equal(a.position.values, b.position.values)
        assert np.array_equal(a.phi_c.values, b.phi_c.values)
        assert np.array_equal(a.z.values, b.z.values)
    assert (tmp_path / "cluster" / "results/quick/ensembles/phic/2d-bi_a2_N256_s0-16.nc").exists()
