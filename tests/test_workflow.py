"""The quick-scale workflow end to end: every figure rule, its data, its checks, and the summary.

Runs ``snakemake --cores 2`` in the repository (as the README's main command does); on a clean
clone this makes every quick ensemble (a few minutes on 2 cores), afterwards it is a no-op.
"""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ["phic_width", "phic_protocols", "dz_sqrt", "gr_divergence", "dos", "moduli", "p_alpha", "accuracy_cost"]

# Checks that deviate from the published value at quick scale for a physical reason, with the
# range our measurement has to stay in (a regression guard, not a pass).  See the check JSON notes.
# Keys: (figure, check key) or (figure, check key, regime["check"]) where one key has several checks.
KNOWN_DEVIATIONS = {
    ("dz_sqrt", "dz_exponent"): (
        (0.52, 0.62),
        "beta = 0.55-0.58 at N = 256 over Delta phi in [1.5e-3, 0.1] (and 0.556 at N = 1024 over "
        "[1e-4, 0.1], measured by hand), above O'Hern's 0.50 +- 0.03: local slopes are 0.52-0.57 "
        "even at Delta phi >= 1e-2 for both N, so finite N is not the whole story; an analytic "
        "correction z_1 Delta phi to the square root would steepen the effective slope like this"),
    ("moduli", "moduli_G_exponent_a2"): (
        (0.45, 0.95),
        "harmonic G ~ Delta phi^0.58 [0.45, 0.81] at N = 256 over the bulk window [1.5e-3, 0.1] (32 "
        "packings) vs 0.5: packings made at fixed box keep a residual shear stress and 10-29 % of them "
        "have G < 0 at Delta phi <= 1e-2 (Dagois-Bohy et al. PRL 109, 095703 (2012)), which pulls the "
        "mean G down at the low end of the window; the interval is wide, the status inconclusive"),
    ("moduli", "moduli_GK_dz_slope_a2.5"): (
        (0.6, 0.95),
        "Hertzian G/K against Delta z has slope 0.74 [0.64, 0.89] at N = 256 vs 1: the same negative-G "
        "packings (6-26 % at Delta phi <= 1e-2) and a window under two decades in Delta z"),
    ("accuracy_cost", "ci_cost_slope", "phic_width_omega"): (
        (-0.85, -0.5),
        "the phi_c-width exponent's half-width falls faster than cost^(-1/2) (-0.73): W = IQR/1.349 of "
        "groups of 12-50 packings (1/8 of the pool) has a larger small-sample variance than the "
        "asymptotic one, so the curve approaches the central-limit line from above"),
}


def _snakemake(*args):
    return subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=1500)


@pytest.fixture(scope="module")
def workflow():
    run = _snakemake()
    assert run.returncode == 0, run.stderr[-4000:]
    return {f: json.loads((ROOT / "results" / "quick" / f"{f}.check.json").read_text()) for f in FIGURES}


def test_rerun_does_nothing(workflow):
    dry = _snakemake("-n")
    assert dry.returncode == 0
    assert "Nothing to be done" in dry.stdout + dry.stderr


@pytest.mark.parametrize("fig", FIGURES)
def test_figure_outputs(workflow, fig):
    for ext in ("pdf", "png"):
        assert (ROOT / "figures" / "quick" / f"{fig}.{ext}").stat().st_size > 10_000
    ds = xr.open_dataset(ROOT / "results" / "quick" / f"{fig}.nc")
    assert ds.attrs["git_hash"] and ds.attrs["history"] and ds.attrs["source"]
    assert ds.attrs["references"].startswith("M. van Hecke") and "Conventions" not in ds.attrs
    for v in ds.data_vars:
        if ds[v].dtype.kind == "f":
            assert "units" in ds[v].attrs and "long_name" in ds[v].attrs, v
    for c in ds.coords:
        assert "long_name" in ds[c].attrs, c
        if ds[c].dtype.kind in "fiu":
            assert "units" in ds[c].attrs, c
    for v in ("n_packings", "N"):
        if v in ds.variables:
            assert ds[v].encoding.get("dtype", ds[v].dtype).kind == "i", v      # counts are stored as integers
    for v in ds.variables:
        if "angle" in ds[v].attrs.get("long_name", ""):
            assert ds[v].attrs["units"] == "rad", v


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
        known = KNOWN_DEVIATIONS.get((fig, c["key"], c["regime"].get("check"))) or \
            KNOWN_DEVIATIONS.get((fig, c["key"]))
        if known:
            lo, hi = known[0]
            assert lo <= c["measured"] <= hi, (c["key"], c["measured"])
        else:
            assert c["status"] in ("pass", "inconclusive"), (c["key"], c["regime"].get("system"), c)
    # every figure passes at least one real exponent (or critical value) check
    exponents = [c for c in checks if any(w in c["key"] for w in ("exponent", "slope", "omega", "phi_star", "prefactor", "z_c"))]
    assert any(c["status"] == "pass" for c in exponents)


def test_dz_sqrt_dataset_is_browsable(workflow):
    ds = xr.open_dataset(ROOT / "results" / "quick" / "dz_sqrt.nc")
    assert set(ds.coords) >= {"system", "alpha", "delta_phi"}
    assert ds.delta_phi.attrs["units"] == "1"
    dz = ds.delta_z.sel(system="2d-bi", alpha=2.0).sel(delta_phi=1e-2, method="nearest")
    assert 0.2 < float(dz) < 0.5          # O'Hern: 3.5 * 0.1 = 0.35


def test_linear_response_datasets_are_browsable(workflow):
    dos = xr.open_dataset(ROOT / "results" / "quick" / "dos.nc").sel(system="3d-mono")
    d = dos.dos.sel(delta_phi=1e-8, method="nearest")
    assert float((d * (dos.omega_edges.diff("omega_edge").values)).sum()) == pytest.approx(1.0, abs=0.02)
    assert float(dos.omega_star.sel(delta_phi=1e-1)) > 10 * float(dos.omega_star.sel(delta_phi=1e-4))
    mod = xr.open_dataset(ROOT / "results" / "quick" / "moduli.nc").sel(system="2d-bi")
    g_over_k = (mod.G / mod.K).sel(alpha=2.0)
    assert float(g_over_k.sel(delta_phi=1e-1)) > 3 * float(g_over_k.sel(delta_phi=1e-3))  # G/K -> 0 at J
    pa = xr.open_dataset(ROOT / "results" / "quick" / "p_alpha.nc").sel(system="2d-bi")
    assert int(pa.shown.sum()) == 3
    assert float(pa.z.where(pa.shown == 1).max()) > 5.8       # the review's z ~ 6.0 panel


def test_summary(workflow):
    s = xr.open_dataset(ROOT / "results" / "quick" / "summary.nc")
    assert set(s.figure.values) == set(FIGURES)
    assert (s.cpu_time > 0).all() and (s.peak_memory > 0).all()


def test_accuracy_cost_uses_benchmark_records(workflow):
    """The accuracy_cost figure turns at least three knobs, its costs come from the benchmark
    records (the phi_c packings knob at fraction 1 costs exactly the phi_c chunk jobs' CPU), and
    more packings cost proportionally more."""
    from jamrepro.pipeline import plan
    ds = xr.open_dataset(ROOT / "results" / "quick" / "accuracy_cost.nc")
    dz = ds.where(ds.check == "dz_exponent", drop=True)
    assert len(set(dz.knob.values)) >= 3
    pk = dz.where(dz.knob == "packings", drop=True)
    per = pk.cost.values / pk.setting.values
    assert np.allclose(per, per[0], rtol=1e-12)
    full_at = (ds.check.values == "phic_width_omega") & (ds.knob.values == "packings") & (ds.setting.values == 1.0)
    full_cost = float(ds.cost.values[full_at][0])
    cpu = sum(plan.job_seconds(f)
              for f in (ROOT / "results" / "quick" / "benchmarks" / "ensemble_phic").glob("phic_2d-bi_a2_N*_s*.tsv")
              if int(f.stem.split("_N")[1].split("_")[0]) in (16, 32, 64, 128, 256))
    assert full_cost == pytest.approx(cpu, rel=1e-9)
