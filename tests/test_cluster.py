"""The workflow really distributes: part of the DAG through Snakemake's generic cluster executor,
each job started as a separate local process, gives results identical to a local run."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import yaml

from jamrepro.io.netcdf import open_dataset

ROOT = Path(__file__).resolve().parents[1]
# the quick config with chunks of 4 packings and a Delta phi ensemble at N = 32: the same rules
# and DAG shape as the quick run at a tenth of its cost (results under results/cluster/)
TARGETS = ["results/cluster/ensembles/phic/ohern/2d-bi_a2_N16_s0-4.nc",          # two independent jobs and a chain
           "results/cluster/ensembles/dphi/ohern/2d-bi_a2_N32_s0-4.nc",          # of dependent ones:
           "results/cluster/ensembles/merged/dphi/ohern/2d-bi_a2_N32_p4.nc"]     # phic -> dphi -> merge


def _config(tmp_path: Path) -> Path:
    cfg = yaml.safe_load((ROOT / "config" / "quick.yaml").read_text())
    cfg.update(scale="cluster", chunk_work=64)
    cfg["dz_sqrt"]["systems"]["2d-bi"] = {"n": 32, "packings": 4}
    path = tmp_path / "cluster.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


def _run(workdir: Path, config: Path, *executor):
    cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "--directory", str(workdir),
           "--configfile", str(config), "--cores", "2", "--jobs", "2", *executor, *TARGETS]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stderr[-3000:]
    return out.stdout + out.stderr


def test_cluster_generic_matches_local(tmp_path):
    submit = ROOT / "profiles" / "local-cluster" / "submit.sh"
    config = _config(tmp_path)
    log = _run(tmp_path / "cluster", config, "--executor", "cluster-generic", "--cluster-generic-submit-cmd",
               str(submit), "--seconds-between-status-checks", "1")
    assert "local-" in log                      # the jobs went through the submit script
    _run(tmp_path / "local", config)
    for t in TARGETS:
        a, b = open_dataset(tmp_path / "cluster" / t), open_dataset(tmp_path / "local" / t)
        assert np.array_equal(a.position.values, b.position.values)
        assert np.array_equal(a.phi_c.values, b.phi_c.values)
        assert np.array_equal(a.z.values, b.z.values)
    assert (tmp_path / "cluster" / "results/cluster/ensembles/phic/ohern/2d-bi_a2_N32_s0-4.nc").exists()
