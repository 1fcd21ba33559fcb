"""Ellipse ensembles and their analysis (issue 15): the spec, the dataset round trip, the pressure
ladder from stored band packings, the workflow's chunks, and the exact band counts of real packings."""
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from jamrepro.analysis.ellipses import spectrum_counts
from jamrepro.io.ensemble import make_ensemble, packing_from_dataset, press_ensemble
from jamrepro.model.ellipses import ELLIPSES
from jamrepro.observables.rigidity import rigidity_count
from jamrepro.pipeline import plan
from jamrepro.protocols.ensembles import EnsembleSpec
from jamrepro.protocols.jamming import at_pressure, find_phi_c, press_packing, random_packing

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def phic():
    """Two N = 32 ellipse band packings at a/b = 1.2 (O'Hern's walk with rotations)."""
    return make_ensemble(32, 2, [0, 1], "phi_c", aspect_excess=0.2)


def test_spec_refuses_what_ellipses_do_not_support():
    with pytest.raises(ValueError, match="2D bidisperse"):
        EnsembleSpec(32, 3, (0,), "phi_c", aspect_excess=0.2)
    with pytest.raises(ValueError, match="protocols"):
        EnsembleSpec(32, 2, (0,), "delta_phi", (1e-3,), aspect_excess=0.2)
    with pytest.raises(ValueError, match="aspect_excess"):
        EnsembleSpec(32, 2, (0,), "phi_c", aspect_excess=-0.1)
    assert "aspect_excess" not in EnsembleSpec(32, 2, (0,), "phi_c").parameters()   # spheres: unchanged JSON


def test_ellipse_dataset_round_trips_the_state_to_the_bit(phic):
    ds = phic
    assert ds.attrs["shape"] == "ellipse" and ds.attrs["aspect_excess"] == 0.2 and "minor" in ds and "theta" in ds
    assert json.loads(ds.attrs["parameters"])["aspect_excess"] == 0.2
    p = packing_from_dataset(ds, 1)
    assert p.model is ELLIPSES and p.aspect_excess == 0.2
    assert np.array_equal(p.positions, ds.position.values[1]) and np.array_equal(p.theta, ds.theta.values[1])
    assert p.phi == pytest.approx(float(ds.phi.values[1]), rel=1e-15)
    # hypostatic band packings: 4 < z < 6 with rattlers removed
    assert np.all((ds.z.values > 4.0) & (ds.z.values < 6.0)) and np.all(ds.in_band.values == 1)


def test_pressure_ladder_from_stored_band_packings(phic):
    out = press_ensemble(phic, [1e-4, 1e-3])
    assert out.attrs["protocol"] == "pressure" and out.sizes["packing"] == 4
    assert np.all(out.converged.values == 1)
    np.testing.assert_allclose(out.pressure.values, np.tile([1e-4, 1e-3], 2), rtol=1e-3)
    assert np.all(out.phi.values > np.repeat(phic.phi_c.values, 2))


def test_press_packing_is_at_pressure_from_the_stored_state():
    """The refactored pressure walk: the same bits from a JammingResult or from its stored packing."""
    jam = find_phi_c(random_packing(32, 2, 0.80, seed=4))
    a = at_pressure(jam, 1e-3)
    b = press_packing(jam.result.packing, jam.phi_c, 1e-3)
    assert np.array_equal(a.packing.positions, b.packing.positions) and a.pressure == b.pressure


def test_band_counts_of_real_packings(phic):
    """At p = 1e-5 the backbone has one self-stress, so its floppy count is N'(6 - z)/2 - 1; the
    quartic band ends at a gap of the spectrum exactly there; no band edge lies anywhere the exact
    counts do not put one; and the bands the counts delimit are what their names say: the
    rotational band's modes are mostly rotations, the translational band's mostly translations."""
    out = press_ensemble(phic, [1e-5])
    for k in range(out.sizes["packing"]):
        p = packing_from_dataset(out, k)
        c = spectrum_counts(p, 2.0)
        rc = rigidity_count(p)
        assert rc.n_self_stress == 1 and rc.gap > 1e8
        assert c.n_floppy == 3 * c.n_prime - 2 - (c.n_contacts - 1)
        assert c.edges and c.edges[0] == c.n_floppy and not c.misplaced_edges
        q = c.n_floppy - c.n_below
        rot = c.rotational_weight
        assert np.mean(rot[q:c.translational_start]) > 0.5 > np.mean(rot[c.translational_start:])
        assert np.isfinite(c.omega_s) and c.omega_s < c.omega[c.translational_start]
    with pytest.raises(ValueError, match="gap_ratio"):
        spectrum_counts(p, 1.0)


def test_workflow_chunks_of_the_ellipse_figures():
    cfg = yaml.safe_load((ROOT / "config" / "quick.yaml").read_text())
    g = plan.groups(cfg)
    ez, eb = cfg["ellipse_z_phi"], cfg["ellipse_bands"]
    assert sorted(r.aspect_excess for r in g["ellipse_z_phi"].values()) == sorted(ez["aspect_excess"])
    for ref in g["ellipse_bands"].values():
        assert ref.merge_rule == "merge_ellipse_ensemble"
        for c in ref.chunks(cfg):
            src = c.phic()
            assert c.kind == "ellipse-pressure" and src.kind == "ellipse-phic" and src.rule == "ellipse_phic"
            assert f"_e{c.aspect_excess:g}_a2_N{ez['n']}_" in src.path
            # the band packings ellipse_z_phi reads are the ones the bands compress
            assert src.path in {x.path for r in g["ellipse_z_phi"].values() for x in r.chunks(cfg)}
        assert plan.ellipse_pressures(cfg, eb["n"], ref.aspect_excess) == sorted(set(eb["pressure"]) | set(eb["equal_z_pressure"]))
    assert plan.ellipse_pressures(cfg, eb["n"], 0.0) == []        # eps = 0: only its phi_c chunk
    assert plan.chunk_size(cfg, 64, "ellipse-phic") == max(4, cfg["ellipse_chunk_work"] // 64)
    bad = dict(cfg, ellipse_bands=dict(eb, aspect_excess=[0.02, 0.05, 0.17]))
    with pytest.raises(ValueError, match="subset"):
        plan.check_config(bad)


def test_pressure_walk_converges_where_the_proportional_update_oscillated():
    """A 2D N = 64 ellipse band packing (a/b = 1.05, seed 2 of the quick ensemble, stored) whose
    phi_c moves when it is compressed: P ~ (Delta phi - 3.5e-3) near 1e-3, and the proportional
    update Delta phi (P_target/P) oscillated with growing amplitude for 30 trials.  The secant
    update inside the bracket reaches every pressure of the ladder."""
    from jamrepro.model.box import Box
    from jamrepro.model.ellipses import EllipsePacking
    d = np.load(ROOT / "tests" / "data" / "ellipse_pressure_oscillation.npz")
    p = EllipsePacking(d["positions"], d["theta"], d["minor"], float(d["aspect_excess"]), Box(d["lengths"]))
    for target in (1e-5, 1e-4, 1e-3):
        r = press_packing(p, float(d["phi_c"]), target, max_minimizations=15)
        assert r.converged and r.jammed and abs(r.pressure / target - 1) < 1e-3
