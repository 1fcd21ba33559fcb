"""The pass rule of every check (issue 13) and the refusal to mix phi_c protocols."""
import math

import numpy as np
import pytest

from jamrepro.analysis.checks import band_status, make_check
from jamrepro.analysis.published import TABLE, Published


@pytest.mark.parametrize("low,high,status", [
    (0.49, 0.51, "pass"),              # whole interval inside 0.5 +- 0.03
    (0.47, 0.53, "pass"),              # touching both edges still inside
    (0.46, 0.54, "inconclusive"),      # wider than the band: not a pass although centred
    (0.52, 0.60, "inconclusive"),      # straddles the upper edge
    (0.531, 0.60, "fail"),             # entirely above
    (0.30, 0.469, "fail"),             # entirely below
    (0.49, math.inf, "inconclusive"),  # unbounded
])
def test_pass_needs_the_whole_interval_inside_the_band(low, high, status):
    assert band_status(0.5 * (low + min(high, 1.0)), low, high, 0.5, 0.03) == status


def test_a_nonfinite_value_fails():
    assert band_status(float("nan"), 0.4, 0.6, 0.5, 0.1) == "fail"


def test_the_band_is_the_published_error_and_the_systematic_widens_the_measured_interval():
    c = make_check("dz_exponent", 0.51, 0.49, 0.53, {"system": "x"}, tol_systematic=0.04,
                   windows=[{"window": "a", "value": 0.51}, {"window": "b", "value": 0.55}],
                   systematic={"selection": 0.03})
    assert c["tol_published"] == 0.03 and c["tolerance"] == 0.03           # the band is never widened
    assert c["tol_systematic"] == 0.04 and c["systematic"]["parts"] == {"windows": 0.04, "selection": 0.03}
    assert c["systematic"]["total"] == pytest.approx(0.05)
    assert c["ci95_stat"] == [0.49, 0.53]
    assert c["ci95"] == pytest.approx([0.51 - np.hypot(0.02, 0.05), 0.51 + np.hypot(0.02, 0.05)])
    # wider than the band 0.5 +- 0.03: inconclusive, where the old rule (band widened to +-0.058) passed it
    assert c["status"] == "inconclusive" and c["kind"] == "published" and len(c["windows"]) == 2
    assert c["deviation_over_error"] == pytest.approx(0.01 / 0.03)
    # an asymmetric interval keeps its shape: each side widened apart
    a = make_check("dz_exponent", 0.50, 0.49, 0.52, {}, systematic={"estimator": 0.01})
    assert a["ci95"] == pytest.approx([0.50 - np.hypot(0.01, 0.01), 0.50 + np.hypot(0.02, 0.01)])
    assert a["status"] == "pass"
    # without a systematic the interval is the statistical one
    assert make_check("dz_exponent", 0.52, 0.49, 0.54, {})["ci95"] == [0.49, 0.54]
    # an estimate outside its own bootstrap interval: the interval is kept whole, never reflected
    off = make_check("dz_exponent", 0.46, 0.47, 0.471, {})
    assert off["ci95"] == [0.47, 0.471] and off["status"] == "pass"
    assert make_check("dz_exponent", 0.52, 0.535, 0.54, {})["status"] == "fail"
    assert make_check("dz_exponent", 0.46, 0.47, 0.471, {}, tol_systematic=0.02)["ci95"] == \
        pytest.approx([0.45, 0.471 + np.hypot(0.011, 0.02) - 0.011])
    # a systematic can turn a fail into inconclusive but never a fail into a pass
    far = make_check("dz_exponent", 0.60, 0.58, 0.62, {})
    assert far["status"] == "fail"
    assert make_check("dz_exponent", 0.60, 0.58, 0.62, {}, tol_systematic=0.08)["status"] == "inconclusive"
    with pytest.raises(ValueError, match="tol_systematic"):
        make_check("dz_exponent", 0.5, 0.4, 0.6, {}, tol_systematic=-1.0)
    with pytest.raises(ValueError, match="selection"):
        make_check("dz_exponent", 0.5, 0.4, 0.6, {}, systematic={"selection": float("inf")})
    with pytest.raises(ValueError, match="selection"):
        make_check("dz_exponent", 0.5, 0.4, 0.6, {}, systematic={"selection": -0.1})


def test_an_unmeasured_systematic_leaves_the_interval_unbounded():
    # a selection rule whose estimate was not finite: its shift is unknown, not zero
    c = make_check("dz_exponent", 0.50, 0.495, 0.505, {"packings": 16}, tol_systematic=0.001,
                   systematic={"selection": float("nan"), "estimator": 0.002})
    assert c["systematic"]["unmeasured"] == ["selection"] and c["systematic"]["parts"]["selection"] is None
    assert c["systematic"]["total"] is None and c["ci95"] == [None, None] and c["ci95_stat"] == [0.495, 0.505]
    assert c["status"] == "inconclusive"                   # the same numbers with the shift 0 would pass
    assert make_check("dz_exponent", 0.50, 0.495, 0.505, {}, tol_systematic=0.001,
                      systematic={"selection": 0.0, "estimator": 0.002})["status"] == "pass"
    assert c["packings_to_decide"] == float("inf") and "unmeasured" in c["packings_to_decide_reason"]
    assert make_check("dz_exponent", 0.50, 0.495, 0.505, {})["systematic"]["unmeasured"] == []


def test_packings_to_decide_scale_the_statistical_half_width_at_a_fixed_centre():
    from jamrepro.analysis.checks import packings_to_decide
    # 0.52 +- 0.02 (stat) against 0.5 +- 0.03: inside once sqrt(h^2 + s^2) <= 0.01
    n, why = packings_to_decide(0.52, 0.02, 0.0, 0.5, 0.03, 100)
    assert n == pytest.approx(400.0) and "inside" in why
    n, _ = packings_to_decide(0.52, 0.02, 0.006, 0.5, 0.03, 100)
    assert n == pytest.approx(100 * (0.02 / 0.008) ** 2)
    # outside: 0.60 against 0.5 +- 0.03, room 0.07
    assert packings_to_decide(0.60, 0.14, 0.0, 0.5, 0.03, 10)[0] == pytest.approx(40.0)
    # the systematic alone straddles the edge: never
    assert packings_to_decide(0.52, 0.001, 0.02, 0.5, 0.03, 10)[0] == float("inf")
    assert packings_to_decide(0.52, None, 0.0, 0.5, 0.03, 10)[0] is None
    c = make_check("dz_exponent", 0.52, 0.50, 0.54, {"packings": [60, 40]})
    assert c["packings_to_decide"] == pytest.approx(400.0)
    assert make_check("z_c_2d", 3.99, 3.98, 4.0, {"packings": 10})["packings_to_decide"] is None
    # frictional checks count seeds per friction coefficient
    assert make_check("dz_exponent", 0.52, 0.50, 0.54, {"packings_per_mu": 100})["packings_to_decide"] == \
        pytest.approx(400.0)


def test_checks_are_counted_by_kind_and_status():
    from jamrepro.analysis.checks import counts_text, status_counts
    cs = [make_check("dz_exponent", 0.5, 0.49, 0.51, {}), make_check("dz_exponent", 0.9, 0.89, 0.91, {}),
          make_check("z_c_2d", 3.99, 3.99, 3.99, {}), make_check("finite_size_nu", 1.0, 0.9, 1.1, {})]
    counts = status_counts(cs)
    assert counts == {"published": {"pass": 1, "fail": 1}, "identity": {"pass": 1}, "report": {"report": 1}}
    assert counts_text(counts) == "published 1 pass / 1 fail; identity 1 pass; report 1 report"


def test_report_checks_are_never_judged():
    c = make_check("finite_size_nu", 5.0, 4.0, 6.0, {})
    assert c["kind"] == "report" and c["status"] == "report" and not c["passed"]


def test_published_errors_are_the_tolerances_and_kinds_are_known():
    for p in TABLE.values():
        if p.error is not None:
            assert p.tolerance == p.error, p.key
    with pytest.raises(ValueError, match="kind"):
        Published("x", "q", 1.0, None, "s", "c", 0.1, "w", "M", "opinion")
    with pytest.raises(ValueError, match="tolerance is that error"):
        Published("x", "q", 1.0, 0.1, "s", "c", 0.3, "w", "M")
    # identities of the contact law are consistency checks at +-0.01, the shear peak a sanity check
    assert TABLE["moduli_P_exponent_a2"].kind == "consistency" and TABLE["moduli_P_exponent_a2"].tolerance == 0.01
    # fixed-cell G and G/K: reports (their half-width does not fall with packings); relaxed-cell K at
    # alpha = 5/2 is no identity (z changes along the window)
    assert TABLE["moduli_G_exponent_a2"].kind == "report" and TABLE["moduli_GK_dz_slope_a2.5"].kind == "report"
    assert TABLE["moduli_relaxed_K_pressure_exponent_a2.5"].kind == "published"
    assert TABLE["moduli_relaxed_K_pressure_exponent_a2"].kind == "consistency"
    assert TABLE["p_alpha_shear_peak"].kind == "identity" and TABLE["ci_cost_slope"].kind == "diagnostic"
    # checks that hold by construction are identities, never counted as confirmations of physics
    for key in ("z_c_2d", "z_c_3d", "moduli_relaxed_G_negative_count_a2", "friction_self_stress_missing",
                "friction_snapshot_static", "phic_cycle_shift"):
        assert TABLE[key].kind == "identity", key


class _Ds:
    def __init__(self, **fields):
        import json
        self.attrs = {"phi_c_protocol_parameters": json.dumps(fields)}


class _Ref:
    def __init__(self, protocol):
        self.path, self.protocol = f"{protocol}.nc", protocol


PROTOCOLS = {"ohern": {"name": "ohern"}, "quench_decompress": {"name": "quench_decompress"},
             "quench0.84": {"name": "quench_decompress", "phi_start": 0.84}}


def test_figures_refuse_to_mix_protocols():
    from jamrepro.pipeline.analyses import protocol_of
    oh = _Ds(name="ohern", phi_start=0.8, step=1e-3, cycle_depth=0.0)
    qd = _Ds(name="quench_decompress", phi_start=0.86, step=0.01, cycle_depth=0.0)
    q84 = _Ds(name="quench_decompress", phi_start=0.84, step=0.01, cycle_depth=0.0)
    two = {"a": _Ref("ohern"), "b": _Ref("ohern")}
    assert protocol_of("dz_sqrt", two, {"a": oh, "b": oh}, PROTOCOLS) == "ohern"
    mixed = {"a": _Ref("ohern"), "b": _Ref("quench_decompress")}
    with pytest.raises(ValueError, match="would mix phi_c protocols"):
        protocol_of("dz_sqrt", mixed, {"a": oh, "b": qd}, PROTOCOLS)
    assert protocol_of("phic_protocols", mixed, {"a": oh, "b": qd}, PROTOCOLS) == "ohern,quench_decompress"
    # the same protocol name with other parameters is another protocol
    with pytest.raises(ValueError, match="was made by protocol"):
        protocol_of("phic_protocols", {"a": _Ref("quench0.84")}, {"a": qd}, PROTOCOLS)
    assert protocol_of("phic_protocols", {"a": _Ref("quench0.84")}, {"a": q84}, PROTOCOLS) == "quench0.84"
    with pytest.raises(ValueError, match="no phi_c_protocol_parameters"):
        protocol_of("dz_sqrt", {"a": _Ref("ohern")}, {"a": type("D", (), {"attrs": {}})()}, PROTOCOLS)


def test_merge_refuses_chunks_of_two_protocols(tmp_path):
    from jamrepro.io.ensemble import make_ensemble, merge_chunks, write_ensemble
    a, b = tmp_path / "a.nc", tmp_path / "b.nc"
    write_ensemble(make_ensemble(16, 2, [0], "phi_c"), a)
    write_ensemble(make_ensemble(16, 2, [1], "phi_c", phi_c_protocol="quench_decompress"), b)
    with pytest.raises(ValueError, match="phi_c_protocol"):
        merge_chunks([a, b], tmp_path / "m.nc")


def test_the_window_systematic_is_the_largest_shift_over_the_windows_that_count():
    from jamrepro.analysis import windows
    x = np.logspace(-4, -1, 7)

    def slope_on(y):
        return lambda m: {"beta": np.polyfit(np.log(x[m]), np.log(y[m]), 1)[0]}
    alts = [{"max_dphi": 1e-1, "reason": "wider"}, {"max_dphi": 1e-3, "reason": "narrower"},
            {"max_dphi": 5e-4, "reason": "two points"}]
    mask = lambda w: x <= w["max_dphi"] * (1 + 1e-9)    # noqa: E731
    # a pure power law: every window gives the same exponent, no systematic
    pure = windows.evaluate(alts, mask, x, slope_on(x ** 0.5))
    assert [r.used for r in pure] == [True, True, False] and [r.points for r in pure] == [7, 3, 2]
    assert windows.systematic(pure, "beta", 0.5) == pytest.approx(0.0, abs=1e-12)
    # a correction to scaling tilts the wider window most; the two-point window does not count
    y = x ** 0.5 * (1 + 3 * x)
    central = slope_on(y)(x <= 1e-2)["beta"]
    res = windows.evaluate(alts, mask, x, slope_on(y))
    shifts = [abs(slope_on(y)(x <= m)["beta"] - central) for m in (1e-1 * (1 + 1e-9), 1e-3 * (1 + 1e-9))]
    terms = windows.check_terms(res, "beta", central)
    assert terms["tol_systematic"] == pytest.approx(max(shifts), rel=1e-12) and terms["tol_systematic"] > 0.01
    assert [w["used"] for w in terms["windows"]] == [True, True, False]
    assert terms["windows"][0]["reason"] == "wider" and terms["windows"][2]["points"] == 2
    assert windows.systematic(res, "beta", float("nan")) == 0.0
    # a window that counts but gives no finite estimate (e.g. a negative mean in a log fit): unmeasured
    broken = windows.evaluate(alts, mask, x, lambda m: {"beta": np.nan if m.sum() == 7 else slope_on(y)(m)["beta"]})
    assert broken[0].used and np.isnan(windows.systematic(broken, "beta", central))
    c = make_check("dz_exponent", central, central - 0.01, central + 0.01, {}, **windows.check_terms(broken, "beta", central))
    assert c["tol_systematic"] is None and c["systematic"]["unmeasured"] == ["windows"] and c["status"] == "inconclusive"


def _ladder(z, jammed):
    """A Delta phi ladder dataset (seeds x targets) with contact numbers z and a jammed mask."""
    import xarray as xr
    s, t = z.shape
    targets = np.logspace(-4, -1, t)
    return xr.Dataset({"seed": ("packing", np.repeat(np.arange(s), t)),
                       "delta_phi_target": ("packing", np.tile(targets, s)),
                       "z": ("packing", z.ravel()), "jammed": ("packing", jammed.ravel().astype(int)),
                       "converged": ("packing", np.ones(s * t, int)),
                       "isostatic_excess": ("packing", np.where(jammed, 1, 0).ravel())}), targets


def test_ohern_prefactor_and_the_per_rung_selection_in_closed_form():
    from jamrepro.analysis.dz_sqrt import ohern_prefactor, rung_table
    z = np.array([[4.0 + 3.5 * x ** 0.5 for x in np.logspace(-4, -1, 7)]] * 3)
    jammed = np.ones_like(z, bool)
    jammed[1, 2] = False                          # one seed unjammed at one rung
    ds, targets = _ladder(z + np.arange(3)[:, None] * 0.01, jammed)
    t, tab = rung_table(ds, "z")
    assert np.array_equal(t, targets) and np.isnan(tab[1, 2]) and np.sum(np.isnan(tab)) == 1
    z0, zc = ohern_prefactor(targets, z.mean(axis=0), np.ones(7, bool))
    assert z0 == pytest.approx(3.5, rel=1e-12) and zc == pytest.approx(4.0, rel=1e-12)
    assert np.isnan(ohern_prefactor(targets, z.mean(axis=0), np.arange(7) < 2)[0])   # two points: no fit


def test_isostatic_deficit_counts_every_sphere_ensemble_and_skips_other_models():
    from jamrepro.analysis.tables import isostatic_deficit
    z = np.full((2, 3), 4.0)
    ds, _ = _ladder(z, np.ones((2, 3), bool))
    bad = ds.assign(isostatic_excess=("packing", np.array([0, -1, 2, 0, 0, -2])))
    ell = bad.assign(theta=("packing", np.zeros(6)))
    assert isostatic_deficit({"a": ds, "b": bad, "e": ell}) == (2, 12, {"a": 0, "b": 2})
