"""What a new user and a shared cluster run into: file modes, escaped check tables, metadata
along the measured dimensions, clear errors for coincident particles and bad chunks."""
import json
import os
import stat

import numpy as np
import pytest

from jamrepro import Box, Packing
from jamrepro.analysis.checks import checks_html, check_rows, make_check
from jamrepro.io.atomic import write_checks, write_json
from jamrepro.io.ensemble import make_ensemble, merge_chunks, write_ensemble
from jamrepro.io.netcdf import write_atomic
from jamrepro.observables.contacts import contact_network
from jamrepro.observables.stress import pressure
from jamrepro.protocols.jamming import random_packing
from jamrepro.solvers.minimize import minimize


@pytest.fixture
def umask_022():
    old = os.umask(0o022)
    yield
    os.umask(old)


@pytest.fixture(scope="module")
def chunks(tmp_path_factory):
    d = tmp_path_factory.mktemp("chunks")
    paths = []
    for seeds in ([0, 1], [2]):
        paths.append(d / f"c{seeds[0]}.nc")
        write_ensemble(make_ensemble(16, 2, seeds, "delta_phi", [1e-2]), paths[-1])
    return paths


def _mode(path):
    return stat.S_IMODE(os.stat(path).st_mode)


def test_atomic_writes_follow_the_umask(tmp_path, chunks, umask_022):
    import xarray as xr
    write_atomic(xr.Dataset({"a": (("x",), [1.0])}), tmp_path / "a.nc")
    write_json({"a": 1}, tmp_path / "a.json")
    write_checks([], tmp_path / "c.check.json", "fig")
    merge_chunks(chunks, tmp_path / "m.nc")
    for name in ("a.nc", "a.json", "c.check.json", "m.nc"):
        assert _mode(tmp_path / name) == 0o644, name


def test_a_killed_write_leaves_no_temp_file_behind(tmp_path):
    target = tmp_path / "x.json"
    stale = tmp_path / ".x.json.abc12_yz.tmp"        # what a killed write of the same target leaves
    other = tmp_path / ".x.json.bak.abc12_yz.tmp"    # a killed write of another target, x.json.bak
    stale.write_text("half")
    other.write_text("half")
    write_json({"a": 1}, target)
    assert json.loads(target.read_text()) == {"a": 1}
    assert not stale.exists() and other.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == [other.name, "x.json"]


def _check(note, regime=None):
    return make_check("dz_exponent", 0.55, 0.5, 0.6, regime or {"system": "2d-bi", "alpha": 2.0}, note)


def test_check_tables_escape_their_text_and_name_the_owning_check():
    note = "log-log slope of w = <median |alpha - pi/2|> against <z> - 4 & more"
    page = checks_html([_check(note)], "p_alpha")
    assert "&lt;median |alpha - pi/2|&gt; against &lt;z&gt; - 4 &amp; more" in page
    assert "<z>" not in page and "<median" not in page
    diag = make_check("ci_cost_slope", -0.46, -0.55, -0.37, {"check": "moduli_G_exponent_a2.5"})
    assert check_rows([diag])[0]["check"] == "ci_cost_slope (moduli_G_exponent_a2.5)"
    assert "ci_cost_slope (moduli_G_exponent_a2.5)" in checks_html([diag], "accuracy_cost")


def test_moduli_dataset_carries_published_values_along_alpha():
    """The published exponent of each alpha column is that alpha's value (not the first alpha's)."""
    from jamrepro.analysis import moduli
    targets = [1e-3, 1e-2, 3e-2, 1e-1]
    base = random_packing(16, 2, 0.86, 0)
    rng = np.random.default_rng(0)

    def rows(alpha):
        def obs(p):
            t = p.eps
            amp = 1 + 0.01 * rng.standard_normal()
            return {"P": amp * t ** (alpha - 1), "K": amp * t ** (alpha - 2), "G": amp * t ** (alpha - 1.5),
                    "K_affine": amp * t ** (alpha - 2), "G_affine": amp * t ** (alpha - 2),
                    "z": 4 + t ** 0.5, "dz_iso": t ** 0.5, "G_negative": 0.0}
        return obs

    parts = []
    for alpha in (2.0, 2.5):
        packs = {t: [(s, Packing(base.positions, base.radii, base.box, alpha, eps=t)) for s in range(6)]
                 for t in targets}
        ds, _ = moduli.analyze({("2d-bi", alpha): packs}, 0.0, 0.1, 0.1, n_boot=20, observable=rows(alpha))
        parts.append(ds)
    import xarray as xr
    ds = xr.merge(parts, compat="no_conflicts", join="outer")
    for alpha in (2.0, 2.5):
        s = ds.sel(system="2d-bi", alpha=alpha)
        assert float(s.G_exponent_published) == alpha - 1.5
        assert float(s.P_exponent_published) == alpha - 1.0
        lo, hi = s.G_exponent_ci95.values
        assert lo <= float(s.G_exponent) <= hi
        assert float(s.G_exponent) == pytest.approx(alpha - 1.5, abs=0.02)
    assert "published" not in ds.G_exponent.attrs


def test_coincident_particles_raise_value_error_everywhere():
    p = Packing(np.array([[1.0, 1.0], [1.0, 1.0], [3.0, 3.0]]), np.full(3, 0.5), Box.cubic(6.0, 2))
    for f in (contact_network, pressure, minimize):
        with pytest.raises(ValueError, match="coincide"):
            f(p)


def test_merge_refuses_repeated_chunks_and_bad_files(tmp_path, chunks):
    with pytest.raises(ValueError, match="repeats seeds"):
        merge_chunks([chunks[0], chunks[0]], tmp_path / "twice.nc")
    import xarray as xr
    xr.Dataset({"a": (("x",), [1.0])}).to_netcdf(tmp_path / "other.nc")
    with pytest.raises(ValueError, match=r"other.nc is not a jamrepro ensemble: it has no attribute 'dimension'"):
        merge_chunks([chunks[0], tmp_path / "other.nc"], tmp_path / "bad.nc")
    cut = tmp_path / "cut.nc"
    cut.write_bytes(chunks[1].read_bytes()[:2000])
    with pytest.raises(ValueError, match=r"cut.nc is corrupt or truncated .*snakemake --cores 2 .*cut.nc"):
        merge_chunks([chunks[0], cut], tmp_path / "bad.nc")
    assert not (tmp_path / "bad.nc").exists() and not (tmp_path / "twice.nc").exists()
    assert not list(tmp_path.glob(".*.tmp"))


@pytest.mark.parametrize("argv,match", [
    (["pack", "--n", "5"], "--n: must be >= 7"),
    (["pack", "--delta-phi", "1e-3", "1.5"], "--delta-phi: must lie in (0, 1)"),
    (["pack", "--seed", "-1"], "--seed: must be an integer >= 0"),
    (["pack", "--alpha", "1.0"], "--alpha: must be > 1"),
    (["pack", "--tol", "0.1"], "--tol: must lie in (0, 1e-3]"),
    (["pack", "--format", "netcdf"], "--output: required with --format netcdf"),
    (["pack", "--output", "/nonexistent/dir/x.json"], "--output: cannot write"),
    (["ensemble", "--seeds", "3:1", "-o", "x.nc"], "--seeds: must be a:b with 0 <= a < b"),
    (["pack", "--dim", "4"], "invalid choice"),
])
def test_command_line_rejects_bad_arguments_before_computing(argv, match, capsys, monkeypatch):
    from jamrepro import __main__ as cli
    monkeypatch.setattr("jamrepro.io.ensemble.make_ensemble", lambda *a, **k: pytest.fail("computed"))
    with pytest.raises(SystemExit) as exit_:
        cli.main(argv)
    assert exit_.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert match in err[-1] and err[-1].startswith("jamrepro")


def test_command_line_writes_every_format(tmp_path, capsys):
    from jamrepro import __main__ as cli
    from jamrepro.io.netcdf import open_dataset
    base = ["pack", "--n", "16", "--delta-phi", "1e-2", "--seed", "2", "--no-progress"]
    assert cli.main(base + ["--format", "json", "--output", str(tmp_path / "p.json")]) == 0
    doc = json.loads((tmp_path / "p.json").read_text())
    assert doc["n"] == 16 and doc["packings"][0]["delta_phi_target"] == 1e-2
    assert cli.main(base + ["--format", "netcdf", "--output", str(tmp_path / "p.nc")]) == 0
    ds = open_dataset(tmp_path / "p.nc")
    assert float(ds.pressure[0]) == pytest.approx(doc["packings"][0]["pressure"], rel=0, abs=0)
    assert cli.main(base) == 0
    assert "phi_c =" in capsys.readouterr().out
    with pytest.raises(SystemExit) as v:
        cli.main(["--version"])
    assert v.value.code == 0


def test_a_chunk_keeps_its_cpu_per_seed_and_the_merge_drops_it(tmp_path):
    """Progress counts the process's own CPU clock per seed (the cost model's record), the
    seeds and setup add up to the process time at the last seed, and a merge of chunks does
    not carry one chunk's record as if it were the merge's."""
    import logging
    import time

    import xarray as xr

    from jamrepro.pipeline.common import Progress
    paths = []
    for seeds in ([0, 1], [2]):
        prog = Progress(logging.getLogger("test"), "chunk")
        ds = make_ensemble(16, 2, seeds, "phi_c", (), progress=prog)
        spent = time.process_time() - prog.setup         # the chunk's work: its seeds and the assembly
        paths.append(tmp_path / f"c{seeds[0]}.nc")
        write_ensemble(prog.stamp(ds), paths[-1])
        rec = json.loads(xr.open_dataset(paths[-1]).attrs["cpu_seconds"])
        assert len(rec["seeds"]) == len(seeds) and min(rec["seeds"]) > 0
        assert rec["setup"] == prog.setup and 0.5 * spent < sum(rec["seeds"]) <= spent
    merge_chunks(paths, tmp_path / "m.nc")
    assert "cpu_seconds" not in xr.open_dataset(tmp_path / "m.nc").attrs
