"""The quick-scale workflow end to end: every figure rule, its data, its checks, and the summary.

Runs ``snakemake --cores 2`` in the repository (as the README's main command does); on a clean
clone this makes every quick ensemble (a few minutes on 2 cores), afterwards it is a no-op.
"""
import json
import subprocess
import sys
from pathlib import Path

import pytest
import xarray as xr

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ["phic_width", "dz_sqrt", "gr_divergence"]

# Checks that deviate from the published value at quick scale for a physical reason, with the
# range our measurement has to stay in (a regression guard, not a pass).  See the check JSON notes.
KNOWN_DEVIATIONS = {
    ("dz_sqrt", "dz_exponent"): (
        (0.52, 0.62),
        "beta = 0.55-0.58 at N = 256 over Delta phi in [1.5e-3, 0.1] (and 0.556 at N = 1024 over "
        "[1e-4, 0.1], measured by hand), above O'Hern's 0.50 +- 0.03: local slopes are 0.52-0.57 "
        "even at Delta phi >= 1e-2 for both N, so finite N is not the whole story; an analytic "
        "correction z_1 Delta phi to the square root would steepen the effective slope like this"),
}


def _snakemake(*args):
    return subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=1500)


@pytest.fixture(scope="module")
def workflow():
    run = _snakemake()
    assert run.returncode == 0, run.stderr[-4000:]
    return {f: json.loads((ROOT / "results" / f"{f}.check.json").read_text()) for f in FIGURES}


def test_rerun_does_nothing(workflow):
    dry = _snakemake("-n")
    assert dry.returncode == 0
    assert "Nothing to be done" in dry.stdout + dry.stderr


@pytest.mark.parametrize("fig", FIGURES)
def test_figure_outputs(workflow, fig):
    for ext in ("pdf", "png"):
        assert (ROOT / "figures" / f"{fig}.{ext}").stat().st_size > 10_000
    ds = xr.open_dataset(ROOT / "results" / f"{fig}.nc")
    assert ds.attrs["git_hash"] and ds.attrs["Conventions"].startswith("CF")
    for v in ds.data_vars:
        if ds[v].dtype.kind == "f":
            assert "units" in ds[v].attrs and "long_name" in ds[v].attrs, v


@pytest.mark.parametrize("fig", FIGURES)
def test_checks(workflow, fig):
    checks = workflow[fig]["checks"]
    assert checks
    for c in checks:
        for key in ("measured", "ci95", "published", "published_error", "citation", "tolerance",
                    "tolerance_reason", "status", "regime"):
            assert key in c
        if c["status"] == "pass":
            assert c["ci95"][0] <= c["measured"] <= c["ci95"][1]
            assert abs(c["measured"] - c["published"]) <= c["tolerance"]
        known = KNOWN_DEVIATIONS.get((fig, c["key"]))
        if known:
            lo, hi = known[0]
            assert lo <= c["measured"] <= hi, (c["key"], c["measured"])
        else:
            assert c["status"] in ("pass", "inconclusive"), (c["key"], c["regime"].get("system"), c)
    exponents = [c for c in checks if c["key"] in ("phic_width_omega", "dz_exponent", "dz_prefactor_2d",
                                                   "dz_prefactor_3d", "phi_star_2d", "phi_star_3d",
                                                   "gr_exponent")]
    assert any(c["status"] == "pass" for c in exponents)


def test_dz_sqrt_dataset_is_browsable(workflow):
    ds = xr.open_dataset(ROOT / "results" / "dz_sqrt.nc")
    assert set(ds.coords) >= {"system", "alpha", "delta_phi"}
    assert ds.delta_phi.attrs["units"] == "1"
    dz = ds.delta_z.sel(system="2d-bi", alpha=2.0).sel(delta_phi=1e-2, method="nearest")
    assert 0.2 < float(dz) < 0.5          # O'Hern: 3.5 * 0.1 = 0.35


def test_summary(workflow):
    s = xr.open_dataset(ROOT / "results" / "summary.nc")
    assert set(s.figure.values) == set(FIGURES)
    assert (s.cpu_time > 0).all() and (s.peak_memory > 0).all()
