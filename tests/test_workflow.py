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
from conftest import background_workflow

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ["phic_width", "phic_protocols", "dz_sqrt", "gr_divergence", "dos", "moduli", "p_alpha", "accuracy_cost",
           "ellipse_z_phi", "ellipse_bands", "friction_zc", "generalized_isostaticity", "friction_scaling",
           "friction_snapshot"]

# Checks that deviate from the published value at quick scale for a physical reason, with the
# range our measurement has to stay in (a regression guard, not a pass).  See the check JSON notes.
# Keys: (figure, check key) or (figure, check key, regime["check"]) where one key has several checks.
KNOWN_DEVIATIONS = {
    ("dz_sqrt", "dz_prefactor_3d"): (
        (8.3, 9.8),
        "3D z_0 by O'Hern's estimator (z = z_c + z_0 Delta phi^(1/2), z_c free, Delta phi N^2 >= 100 up to 0.1) "
        "9.03 [8.76, 9.29] at N = 256 against 7.9 +- 0.5, which the review quotes for N = 512 (an independent "
        "reanalysis of the same quick data found 8.5-8.9): not like with like in N, the paper scale (N = 512) "
        "decides; the 2D value, 3.80 [3.66, 3.94] at N = 256 against 3.5 +- 0.3 at N = 1024, is inconclusive"),
    ("dz_sqrt", "dz_pressure_exponent_a2.5"): (
        (0.33, 0.47),
        "Hertzian 2D Delta Z ~ p^0.41 [0.37, 0.44] at N = 256 against beta/(alpha-1) = 1/3: the same "
        "packings give beta_eff = 0.59 against Delta phi (inconclusive there only through its wider "
        "interval), and 0.59 / 1.5 = 0.39 (3D Hertzian ladders run at paper scale only since 2026-12-20; at quick "
        "scale they gave 0.38, inconclusive)"),
    ("gr_divergence", "gr_exponent_silbert"): (
        (0.33, 0.47),
        "gamma = 0.417 [0.375, 0.451] by maximum likelihood over the gaps of every pair (rattlers included, as "
        "Silbert's g(r) of all particles) at N = 256, Delta phi = 1e-8 (16 packings), window 10 h* = 2e-8 to "
        "1e-2: below 1/2; per half decade it reads 0.43-0.67 between 1e-7 and 1e-5 and 0.33-0.39 above 3e-4, a "
        "crossover the single window averages over (rattlers resting on their cages put h* at 2e-9). The "
        "non-rattler gaps (the mean-field hypothesis) give 0.367 [0.240, 0.490]: inconclusive"),
    ("moduli", "moduli_relaxed_G_pressure_exponent_a2.5"): (
        (0.50, 0.66),
        "Hertzian G ~ p^0.575 [0.560, 0.590] on shear-stabilized packings at N = 256 against 2/3: G keeps a "
        "finite-size floor (G N -> const at p N^2 << 1, Goodrich 2014; at alpha = 2 the collapse with its B / N "
        "term gives 0.506 [0.460, 0.553]) and the window N' Delta Z >= 20 starts at p = 1e-5 where the floor "
        "still counts"),
    ("moduli", "moduli_relaxed_K_pressure_exponent_a2.5"): (
        (0.33, 0.36),
        "Hertzian K ~ p^0.346 [0.344, 0.349] on shear-stabilized packings at N = 256 (the 2026-12-18 install; 0.3445 "
        "[0.341, 0.347] before) against 1/3 +- 0.01: not an exact identity of the contact law once z changes along the "
        "window (K ~ z k(delta), p ~ z f(delta): z from 4.0x to about 4.2 over p = 1e-6..3e-5 tilts the slope by about "
        "(2/3) d ln z / d ln p ~ 0.01); the fixed-cell K and P exponents pass (0.504, 1.5015)"),
    ("moduli", "moduli_relaxed_GK_dz_slope_a2"): (
        (0.55, 0.95),
        "G/K ~ Delta Z^0.72 on shear-stabilized harmonic packings at N = 256 against 1: the finite-size floor of G "
        "(G ~ 1/N at p N^2 << 1; the bottom-right collapse) flattens G/K at the small Delta Z of the window"),
    ("moduli", "moduli_relaxed_GK_dz_slope_a2.5"): (
        (0.45, 0.8),
        "G/K ~ Delta Z^0.60 (Hertzian, N = 256): the same finite-size floor of G"),
    ("p_alpha", "p_alpha_relaxed_width_slope"): (
        (0.6, 0.9),
        "w ~ Delta Z^0.76 on shear-stabilized packings against 1: w ~ u_par / u_perp, u_par ~ Delta Z^0.51 passes and "
        "u_perp ~ Delta Z^-0.28 falls short of -1/2 (below), so the width slope is about 0.51 + 0.28"),
    ("p_alpha", "u_perp_shear_relaxed_dz_exponent"): (
        (-0.42, -0.15),
        "u_perp ~ Delta Z^-0.28 [-0.38, -0.19] under shear on shear-stabilized packings at N = 256 against -1/2; the "
        "fixed-cell packings show the same shortfall against Delta phi (-0.20 against -1/4); not explained yet beyond "
        "the suspicion of finite size (the paper scale, N = 1024, will tell)"),
    ("accuracy_cost", "ci_cost_slope", "moduli_G_exponent_a2.5"): (
        (-0.35, 0.4),
        "the bootstrap half-width of the fixed-cell Hertzian G exponent (N = 256) does not fall as cost^(-1/2): 0.175, "
        "0.284, 0.268, 0.192 at 4, 8, 16, 32 packings (the 2026-12-18 install). A 4-packing bootstrap underestimates the "
        "spread of a heavy-tailed mean, and the fixed-cell G is dominated by the few packings with small or negative G "
        "(the reason for shear-stabilized packings, issue 14); from 8 to 32 packings the slope is -0.28"),
    ("ellipse_bands", "ellipse_band_edge_mismatch"): (
        (0, 2),
        "1 of the 60 N = 64 spectra (eps = 0.02, p = 1e-4, seed 3) has its lowest quartic mode 2.04 times below the "
        "next: a ratio of gap_ratio = 2 at the sparse bottom of the quartic band (~50 modes spread over a decade), "
        "read as an edge at count 1; every other gap of the 60 spectra lies at a predicted count (the quartic "
        "band's top at N'(6 - z)/2 - 1, the rotational band's top N_c - 2N' + 1 above it). The rule was changed "
        "once after seeing data (from the largest gap, which read merged bands as mismatches) and is not changed again"),
    ("friction_scaling", "friction_g_over_k_exponent"): (
        (0.65, 0.9),
        "G/K ~ (z - 3)^0.78 [0.74, 0.83] over every (mu > 0, P) point at N = 128 with the 6 quick seeds (0.76 [0.73, "
        "0.80] with 12, 0.82 [0.78, 0.87] with 9) against 1: G/K / (z - 3) "
        "falls from ~1.1 at z - 3 ~ 0.1 to 0.5 at z - 3 = 1.5 (G/K saturates near 0.7 at mu = 1e-3), and at large mu "
        "alone the slope is 0.78 over z - 3 = 0.07 ... 0.46, where N' (z - 3) is 8 ... 55 contacts: the finite-size "
        "floor of G that flattens the frictionless relaxed-cell G/K too (moduli_relaxed_GK_dz_slope); with 3 seeds it "
        "read 0.86 [0.72, 1.04], inconclusive. The paper scale (N = 512) decides; the window is not moved after the fact"),
    ("generalized_isostaticity", "friction_gi_distance_slow"): (
        (0.4, 1.2),
        "the slow preparation (compression steps ten times smaller, the first 3 seeds, mu = 0.1, N = 128) lies "
        "further from n_m = z - 3 as P -> 0 than the workflow's compression: d_0 = 0.74 [0.55, 1.03] against 0.52 on "
        "the same seeds (paired shift fast - slow -0.22 [-0.74, 0.12]; 0.48 [0.28, 0.68] over all 6 fast seeds), "
        "against Shundyak's approach to the line (0 as P -> 0). So smaller steps of this quasi-static protocol do "
        "not bring the packings to the line. Counting contacts within 1e-3 or 1e-2 of their cone as mobilized "
        "lowers the fast lowest-pressure distance only from 0.48 to 0.37 or 0.29: unloaded slid contacts are part "
        "of the gap, not all of it. At mu >= 1 the fast limits lie on the line (0.02, -0.03, -0.04). What "
        "preparation Shundyak's packings had that these lack is not identified (a known deviation)"),
    ("phic_protocols", "phic_history_shift"): (
        (-0.002, 0.015),
        "history matters at N <= 256: quenches from above jamming jam 0.0025-0.010 higher than O'Hern's "
        "walk from below on the same seeds (the shift falls with N and grows with the starting phi)"),
}


def _snakemake(*args):
    return subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=2400)


@pytest.fixture(scope="module")
def workflow():
    run = background_workflow(timeout=2400) or _snakemake()     # started at collection (conftest)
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
        for key in ("measured", "ci95", "ci95_stat", "systematic", "published", "published_error", "citation",
                    "tolerance", "tol_published", "tol_systematic", "windows", "kind", "tolerance_reason", "status",
                    "regime"):
            assert key in c
        assert c["regime"]["phi_c_protocol"]                 # every check names its preparation
        assert (c["status"] == "report") == (c["kind"] == "report" or bool(c["report_reason"]))
        if c["kind"] == "published" and c["status"] != "report" and c["ci_halfwidth"] is not None \
                and np.isfinite(c["measured"]):
            # what it costs to decide: recorded for every published comparison with a finite interval
            assert c["packings_to_decide"] is not None and c["packings_to_decide"] >= 0, c["key"]
            assert c["cpu_s_to_decide"] is not None, c["key"]
        assert c["tolerance"] == c["tol_published"]          # the band is the published error, never widened
        # the measured interval holds the statistical one, widened by the systematic
        s_tot = c["systematic"]["total"]
        if c["systematic"]["unmeasured"]:                   # a shift not measured leaves the interval open
            assert s_tot is None and c["ci95"] == [None, None] and c["status"] in ("inconclusive", "fail", "report")
            assert all(c["systematic"]["parts"][k] is None for k in c["systematic"]["unmeasured"])
            s_tot = np.inf
        else:
            assert s_tot >= (c["tol_systematic"] or 0.0) and s_tot == pytest.approx(
                np.sqrt(sum(v * v for v in c["systematic"]["parts"].values())))
        from jamrepro.analysis.checks import combined_interval
        stat = [v if v is not None else s * np.inf for v, s in zip(c["ci95_stat"], (-1, 1))]
        if np.isfinite(c["measured"]):
            want = combined_interval(c["measured"], stat[0], stat[1], s_tot)
            for comb, w in zip(c["ci95"], want):
                assert (comb is None and not np.isfinite(w)) or comb == pytest.approx(w, abs=1e-12)
        lo, hi = (v if v is not None else s * np.inf for v, s in zip(c["ci95"], (-1, 1)))
        band = (c["published"] - c["tolerance"], c["published"] + c["tolerance"])
        if c["status"] == "pass":                            # the whole interval inside the band
            assert band[0] <= lo <= c["measured"] <= hi <= band[1]
        elif c["status"] == "fail":                          # the whole interval outside it
            assert hi < band[0] or lo > band[1] or not np.isfinite(c["measured"])
        known = KNOWN_DEVIATIONS.get((fig, c["key"], c["regime"].get("check"))) or \
            KNOWN_DEVIATIONS.get((fig, c["key"]))
        if known:
            lo, hi = known[0]
            assert lo <= c["measured"] <= hi, (c["key"], c["measured"])
        elif c["kind"] == "report" or c["report_reason"]:    # reported, not judged (e.g. a two-point slope)
            assert c["status"] == "report"
        elif c["kind"] in ("consistency", "sanity", "identity"):   # identities and necessities never fail,
            assert c["status"] in ("pass", "inconclusive"), c   # and most of them pass
        else:
            assert c["status"] in ("pass", "inconclusive"), (c["key"], c["regime"].get("system"), c)
    # every figure runs at least one real comparison with a published value (accuracy_cost: with
    # the central-limit slope, its diagnostic), with a finite interval
    # (friction_snapshot draws one packing: its check is that the packing is static, an identity;
    # phic_protocols has no published number to meet, issue 27: its shifts and their N -> infinity
    # limit are reports with finite intervals)
    kinds = {"accuracy_cost": ("diagnostic",), "friction_snapshot": ("identity",),
             "phic_protocols": ("report",)}.get(fig, ("published",))
    assert [c for c in checks if c["kind"] in kinds and None not in c["ci95"]]
    identities = [c for c in checks if c["kind"] in ("consistency", "sanity", "identity") and not
                  (KNOWN_DEVIATIONS.get((fig, c["key"], c["regime"].get("check"))) or KNOWN_DEVIATIONS.get((fig, c["key"])))]
    if identities:                                           # those not listed as known deviations
        assert sum(c["status"] == "pass" for c in identities) > len(identities) / 2


#: published checks fitted over a window: each carries the shift over its alternative windows
FITTED = {"phic_width": ("phic_width_omega", "phi_star_2d", "phi_star_3d"),
          "dz_sqrt": ("dz_exponent", "dz_pressure_exponent_a2", "dz_pressure_exponent_a2.5", "dz_collapse_exponent",
                      "dz_collapse_fit_exponent", "dz_collapse_pressure_exponent_a2"),
          "gr_divergence": ("gr_exponent_silbert", "gr_exponent_mean_field"),
          "dos": ("dos_omega_star_slope",),
          "moduli": ("moduli_G_exponent_a2", "moduli_G_exponent_a2.5",
                     "moduli_GK_dz_slope_a2", "moduli_GK_dz_slope_a2.5", "moduli_relaxed_G_pressure_exponent_a2",
                     "moduli_relaxed_G_pressure_exponent_a2.5", "moduli_relaxed_GK_dz_slope_a2",
                     "moduli_relaxed_GK_dz_slope_a2.5", "moduli_relaxed_G_collapse_exponent_a2"),
          "p_alpha": ("p_alpha_width_slope", "u_par_shear_exponent", "u_perp_shear_exponent",
                      "u_perp_compression_shear_difference", "p_alpha_relaxed_width_slope",
                      "u_par_shear_relaxed_dz_exponent", "u_perp_shear_relaxed_dz_exponent"),
          "ellipse_z_phi": ("ellipse_zj_onset_exponent",),
          "ellipse_bands": ("ellipse_omega_s_exponent",),
          "friction_zc": ("friction_zj_small_mu", "friction_zj_large_mu"),
          "friction_scaling": ("friction_dz_exponent_hertz", "friction_dz_exponent_linear")}
WINDOW_FIELDS = {"reason", "points", "used", "same_as_central", "min_dphi_n2", "max_dphi", "fit_min_dphi_n2",
                 "h_min", "h_max", "n_min", "n_max", "min_dz_n", "max_pressure", "min_pressure", "min_pn2", "onset_min", "onset_max", "omega_s_min", "omega_s_max"}


@pytest.mark.parametrize("fig", sorted(FITTED))
def test_fitted_checks_carry_the_systematic_of_their_alternative_windows(workflow, fig):
    seen = set()
    for c in workflow[fig]["checks"]:
        if c["key"] not in FITTED[fig]:
            continue
        seen.add(c["key"])
        used = [w for w in c["windows"] if w["used"]]
        assert used and all(w["points"] >= 3 and w["reason"] for w in used), c["key"]
        shifts = [abs(v - c["measured"]) for w in used for k, v in w.items() if k not in WINDOW_FIELDS]
        assert len(shifts) == len(used)
        if not np.isfinite(c["measured"]):                # no estimate, no shift: the check fails on its value
            assert c["tol_systematic"] == 0.0 and c["status"] in ("fail", "report"), c["key"]
            continue
        if not all(np.isfinite(shifts)):                 # a window that counts gave no estimate: unmeasured
            assert c["tol_systematic"] is None and "windows" in c["systematic"]["unmeasured"], c["key"]
            assert c["ci95"] == [None, None] and c["status"] != "pass", c["key"]
        else:
            assert c["tol_systematic"] == pytest.approx(max(shifts), rel=1e-9, abs=1e-15), c["key"]
    assert seen == set(FITTED[fig])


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
              for f in (ROOT / "results" / "quick" / "benchmarks" / "ensemble_phic").glob("phic_ohern_2d-bi_a2_N*_s*.tsv")
              if int(f.stem.split("_N")[1].split("_")[0]) in (16, 32, 64, 128, 256))
    assert full_cost == pytest.approx(cpu, rel=1e-9)
