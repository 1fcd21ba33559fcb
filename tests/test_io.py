"""Ensemble datasets: CF attributes, provenance, atomic write, round trip, determinism."""
import os

import numpy as np
import pytest

from jamrepro.io.ensemble import VARIABLES, make_ensemble, packing_from_dataset, write_ensemble
from jamrepro.io.netcdf import open_dataset

from conftest import energy_and_forces


def concatenated(paths):
    """Ensemble chunks concatenated in memory with xarray (the reference for the streaming merge)."""
    import xarray as xr
    parts = [open_dataset(p) for p in paths]
    ds = xr.concat(parts, dim="packing", data_vars="minimal", coords="minimal", compat="override",
                   join="override", combine_attrs="override")
    return ds.assign_coords(packing=("packing", np.arange(ds.sizes["packing"]), ds.packing.attrs))


@pytest.fixture(scope="module")
def ensemble(tmp_path_factory):
    ds = make_ensemble(64, 2, [0, 1], "delta_phi", [1e-3, 1e-5])
    path = tmp_path_factory.mktemp("ens") / "e.nc"
    write_ensemble(ds, path)
    return ds, path


def test_dataset_layout_and_attributes(ensemble):
    ds, path = ensemble
    back = open_dataset(path)
    assert dict(back.sizes) == {"packing": 4, "particle": 64, "dim": 2, "dim_b": 2, "tilt": 3}
    for name in ["position", "radius", "box_length", "box_tilt", "box_cell", "phi", "phi_c", "delta_phi", "pressure", "energy",
                 "z", "n_rattlers", "is_rattler", "force_residual", "iterations", "wall_time"]:
        assert name in back and back[name].attrs["units"] == VARIABLES[name][1]
        assert back[name].attrs["long_name"]
    for key in ["dimension", "alpha", "eps", "size_distribution", "protocol", "tolerance", "seed",
                "jamrepro_version", "git_hash", "creation_time", "history", "source", "references",
                "units_convention"]:
        assert key in back.attrs
    assert "Conventions" not in back.attrs          # reduced units are no UDUNITS strings
    for key in ("converged", "jammed", "in_band", "is_rattler"):
        assert list(back[key].attrs["flag_values"]) == [0, 1] and len(back[key].attrs["flag_meanings"].split()) == 2
    for key in ("n_rattlers", "n_contacts", "isostatic_excess", "iterations", "newton_steps", "seed"):
        assert back[key].dtype.kind == "i", key
    assert back.attrs["protocol"] == "delta_phi" and back.attrs["dimension"] == 2
    np.testing.assert_allclose(back.delta_phi, [1e-3, 1e-5, 1e-3, 1e-5], rtol=1e-9)
    assert np.all(back.converged == 1) and np.all(back.jammed == 1)
    assert not [f for f in os.listdir(path.parent) if f.endswith(".tmp")]


def test_packing_round_trip(ensemble):
    ds, path = ensemble
    back = open_dataset(path)
    for k in range(back.sizes["packing"]):
        p = packing_from_dataset(back, k)
        assert np.array_equal(p.positions, ds.position.values[k])
        assert p.phi == pytest.approx(float(back.phi[k]), rel=1e-14)
        assert energy_and_forces(p)[0] == pytest.approx(float(back.energy[k]), rel=1e-12)


def test_same_seed_same_dataset(ensemble):
    ds, _ = ensemble
    again = make_ensemble(64, 2, [1], "delta_phi", [1e-3, 1e-5])
    assert np.array_equal(again.position.values, ds.position.values[2:])


def test_failed_seed_is_skipped_and_listed(monkeypatch, tmp_path):
    """A seed whose phi_c search fails is left out and listed; it does not sink the chunk."""
    import jamrepro.io.ensemble as ens
    import jamrepro.protocols.ensembles as gen
    real = gen.find_phi_c

    def flaky(start, *args, **kw):
        if abs(start.positions[0, 0] - np.random.default_rng(1).random() * start.box.lengths[0]) < 1e-12:
            raise RuntimeError("forced failure for seed 1")
        return real(start, *args, **kw)

    monkeypatch.setattr(gen, "find_phi_c", flaky)
    ds = ens.make_ensemble(32, 2, [0, 1, 2], "phi_c")
    assert ds.seed.values.tolist() == [0, 2]
    assert ds.attrs["failed_seeds"].tolist() == [1]
    write_ensemble(ds, tmp_path / "f.nc")
    assert np.atleast_1d(open_dataset(tmp_path / "f.nc").attrs["failed_seeds"]).tolist() == [1]


def test_merge_streams_chunks_identically(tmp_path):
    """merge_chunks == concatenation in memory, variable by variable, attributes included; chunks
    of different ensembles are refused."""
    import xarray as xr

    from jamrepro.io.ensemble import merge_chunks, open_lazily
    paths = []
    for seeds in ([0, 1], [2, 3]):
        ds = make_ensemble(16, 2, seeds, protocol="delta_phi", values=[1e-3, 1e-1])
        paths.append(tmp_path / f"c{seeds[0]}.nc")
        write_ensemble(ds, paths[-1])
    merged = merge_chunks(paths, tmp_path / "m.nc")
    a, b = concatenated(paths), open_lazily(merged)
    assert b.sizes["packing"] == a.sizes["packing"] == 8
    for v in list(a.data_vars) + ["packing"]:
        assert np.array_equal(a[v].values, b[v].values, equal_nan=True), v
        assert set(a[v].attrs) == set(b[v].attrs), v
    assert list(b.attrs["seed"]) == [0, 1, 2, 3]
    src = xr.open_dataset(paths[0])
    assert bool(b.position.encoding.get("zlib")) == bool(src.position.encoding.get("zlib"))   # compression kept
    other = make_ensemble(16, 2, [5], protocol="delta_phi", values=[1e-2])
    write_ensemble(other, tmp_path / "other.nc")
    with pytest.raises(ValueError, match="Delta phi list"):
        merge_chunks([paths[0], tmp_path / "other.nc"], tmp_path / "bad.nc")
    assert not (tmp_path / "bad.nc").exists()
    with pytest.raises(ValueError, match="at least one"):
        merge_chunks([], tmp_path / "none.nc")


def test_paper_plan_is_consistent():
    """The paper-scale plan: every figure's merged ensembles are whole chunks, Delta phi
    ensembles carry the ladder their figures need, and no 2D figure reads 3D data."""
    from pathlib import Path

    import yaml

    from jamrepro.pipeline import plan
    root = Path(__file__).resolve().parents[1]
    for scale in ("quick", "paper"):
        cfg = yaml.safe_load((root / "config" / f"{scale}.yaml").read_text())
        for fig, grp in plan.groups(cfg).items():
            for ref in grp.values():
                assert ref.packings % plan.chunk_size(cfg, ref.n, ref.kind, ref.alpha) == 0
                assert ref.path.endswith(f"{plan.stem(ref.system, ref.alpha, ref.n, ref.aspect_excess, ref.mu)}_p{ref.packings}.nc")
                if ref.kind == "dphi":
                    assert plan.ladder(cfg, ref.system, ref.alpha, ref.n), (fig, ref)
                if fig in ("moduli", "p_alpha"):
                    assert ref.dim == 2, (fig, ref)
                if fig == "dos":
                    assert ref.dim == 3 and ref.alpha == 2.0
            assert (f"{fig}_data", f"{fig}_data") in plan.figure_jobs(cfg, fig)
        # the moduli ladder holds every Delta phi the moduli figure asks for
        m = cfg["moduli"]
        for s, v in m["systems"].items():
            for a in m["alphas"]:
                assert set(m["delta_phi"]) <= set(plan.ladder(cfg, s, a, v["n"]))


def test_figures_select_only_jammed_converged_packings(monkeypatch):
    """Every figure entry point (g(r) included) reads packings through the one selector, which
    drops non-converged and unjammed packings."""
    import xarray as xr

    from jamrepro.pipeline import analyses
    from jamrepro.pipeline.plan import EnsembleRef
    ds = make_ensemble(16, 2, [0, 1, 2], "delta_phi", [1e-2])
    ds["converged"].values[0] = 0
    ds["jammed"].values[1] = 0
    refs = {"2d-bi": EnsembleRef("dphi", "2d-bi", 2, 2.0, 16, 3, "unused.nc", "ohern")}
    seen = {}

    def capture(name):
        def analyze(packs, *args, **kw):
            seen[name] = packs.get("2d-bi", packs.get(("2d-bi", 2.0)))[1e-2]
            return xr.Dataset(), []
        return analyze

    for name in ("gr", "dos", "p_alpha", "moduli"):
        monkeypatch.setattr(getattr(analyses, name), "analyze", capture(name))
    settings = {"systems": {"2d-bi": {"h_min": 1e-3, "h_max": 1e-1}}, "delta_phi": [1e-2], "min_dphi_n2": 0.0,
                "max_dphi": 0.1, "affine_max_dphi": 0.1, "alternative_windows": [], "h_star_factor": 10.0}
    for entry in (analyses.gr_divergence_data, analyses.dos_data, analyses.p_alpha_data, analyses.moduli_data):
        entry(refs, {"2d-bi": ds}, settings, 10)
    assert len(seen["gr"]) == 1 and np.array_equal(seen["gr"][0].positions, packing_from_dataset(ds, 2).positions)
    assert [s for s, _ in seen["dos"]] == [s for s, _ in seen["p_alpha"]] == [s for s, _ in seen["moduli"]] == [2]
    # dz_sqrt reads the dataset itself: its seed table keeps the one seed whose packing counts
    from jamrepro.analysis.dz_sqrt import _table
    targets, z, dropped = _table(ds, "z")
    assert z.shape == (1, 1) and dropped == 2 and z[0, 0] == float(ds.z[2])
