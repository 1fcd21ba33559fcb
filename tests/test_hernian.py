"""Hernian contacts (alpha = 3/2, stiffness ~ delta^(-1/2)): the regularized law of the
minimizer's continuation and the minimization to the float64 floor (issue 14)."""
import re

import numpy as np
import pytest

from jamrepro.geometry.neighbors import pair_list
from jamrepro.model.box import tilt_of
from jamrepro.model.packing import Packing
from jamrepro.model.potentials import pair_energy, pair_force, pair_stiffness
from jamrepro.model.spheres import SphereParams, contacts, energy_forces, hessian_blocks
from jamrepro.protocols.jamming import compress_to, find_phi_c, random_packing
from jamrepro.solvers.minimize import EPS_MACH, measures, minimize

from conftest import numerical_forces, sphere_hessian

DREG = 1e-3
SIGMA = 1.2


@pytest.mark.parametrize("alpha", [1.5, 2.0, 2.5])
@pytest.mark.parametrize("x", [0.01, 0.3, 0.999, 1.001, 3.0])
def test_regularized_force_and_stiffness_are_derivatives(alpha, x):
    """f = (1/sigma) dV/d delta and k = (1/sigma) df/d delta, below and above dreg."""
    d, h = x * DREG, 1e-7 * DREG

    def v(u):
        return pair_energy(u, alpha, 1.0, DREG)

    def f(u):
        return pair_force(u, SIGMA, alpha, 1.0, DREG)

    assert f(d) == pytest.approx((v(d + h) - v(d - h)) / (2 * h) / SIGMA, rel=1e-7)
    assert pair_stiffness(d, SIGMA, alpha, 1.0, DREG) == pytest.approx((f(d + h) - f(d - h)) / (2 * h) / SIGMA, rel=1e-6)


@pytest.mark.parametrize("alpha", [1.5, 2.5])
def test_regularized_law_is_continuous_at_dreg_and_exact_above(alpha):
    below, above = DREG * (1 - 1e-12), DREG * (1 + 1e-12)
    for law in (lambda u, r: pair_energy(u, alpha, 1.0, r), lambda u, r: pair_force(u, SIGMA, alpha, 1.0, r),
                lambda u, r: pair_stiffness(u, SIGMA, alpha, 1.0, r)):
        assert law(below, DREG) == pytest.approx(law(above, DREG), rel=1e-9)
    # forces and stiffnesses above dreg are the exact law's; V differs by a constant there
    for d in (2 * DREG, 0.1):
        assert pair_force(d, SIGMA, alpha, 1.0, DREG) == pair_force(d, SIGMA, alpha, 1.0)
        assert pair_stiffness(d, SIGMA, alpha, 1.0, DREG) == pair_stiffness(d, SIGMA, alpha, 1.0)
    shift = [pair_energy(d, alpha, 1.0) - pair_energy(d, alpha, 1.0, DREG) for d in (2 * DREG, 0.1)]
    assert shift[0] == pytest.approx(shift[1], rel=1e-9)
    assert shift[0] == pytest.approx(DREG ** alpha * (1 / alpha - (5 - alpha) / 6), rel=1e-9)
    # V and f vanish at contact; the stiffness there is bounded: (3 - alpha) dreg^(alpha-2) / sigma^2
    assert pair_energy(0.0, alpha, 1.0, DREG) == 0.0 and pair_force(0.0, SIGMA, alpha, 1.0, DREG) == 0.0
    assert pair_stiffness(0.0, SIGMA, alpha, 1.0, DREG) == pytest.approx((3 - alpha) * DREG ** (alpha - 2) / SIGMA ** 2)


def test_harmonic_law_is_its_own_regularization():
    for d in (1e-6, 0.5 * DREG, 0.3):
        assert pair_energy(d, 2.0, 1.0, DREG) == pytest.approx(pair_energy(d, 2.0, 1.0), rel=1e-12, abs=1e-30)
        assert pair_force(d, SIGMA, 2.0, 1.0, DREG) == pytest.approx(pair_force(d, SIGMA, 2.0, 1.0), rel=1e-12)
        assert pair_stiffness(d, SIGMA, 2.0, 1.0, DREG) == pytest.approx(pair_stiffness(d, SIGMA, 2.0, 1.0), rel=1e-12)


def test_regularized_kernels_match_finite_differences():
    """The sphere kernels with dreg set: forces against -dE/dx, the Hessian against d(-F)/dx,
    with dreg above some overlaps so both branches of the law are exercised."""
    p = random_packing(24, 2, 0.9, seed=6, alpha=1.5)
    pi, pj = pair_list(p.positions, p.box.lengths, 0.0, 2 * p.radii.max() + 0.2)
    R, L = p.radii, p.box.lengths
    delta = contacts(p.positions, SphereParams(R, L, tilt_of(0.0), 1.5, 1.0), pi, pj)[2]
    d = np.sort(delta)
    k = d.size // 2
    dreg = float(np.sqrt(d[k - 1] * d[k]))      # between two overlaps: no contact sits on the branch point
    prm = SphereParams(R, L, tilt_of(0.0), 1.5, 1.0, dreg)
    f = np.empty_like(p.positions)
    energy_forces(p.positions, prm, pi, pj, f)
    fd = numerical_forces(lambda x: energy_forces(x, prm, pi, pj, np.empty_like(p.positions)), p.positions)
    assert np.max(np.abs(f - fd)) < 1e-7 * np.max(np.abs(f))
    ci, cj, dl, r, n = contacts(p.positions, prm, pi, pj)
    assert np.sum(dl < dreg) >= 3 and np.sum(dl > dreg) >= 3
    H = sphere_hessian(p.n, p.dim, ci, cj, hessian_blocks(ci, cj, dl, r, n, prm)).toarray()
    h = min(1e-6, 1e-3 * dl.min(), 1e-3 * np.min(np.abs(dl - dreg)))   # no contact or branch switches
    Hn = np.zeros_like(H)
    for k in range(p.positions.size):
        for sgn in (1, -1):
            x = p.positions.copy().ravel()
            x[k] += sgn * h
            energy_forces(x.reshape(p.positions.shape), prm, pi, pj, f)
            Hn[:, k] -= sgn * f.ravel() / (2 * h)
    assert np.max(np.abs(H - Hn)) < 1e-6 * np.max(np.abs(H))


def test_dreg_is_checked():
    p = random_packing(16, 2, 0.85, seed=1, alpha=1.5)
    with pytest.raises(ValueError, match="dreg"):
        Packing(p.positions, p.radii, p.box, 1.5, 1.0, -1e-3)


@pytest.fixture(scope="module")
def hernian_256():
    """2D N = 256 Hernian packing at Delta phi = 1e-4 from a random start (issue 14's acceptance case)."""
    jam = find_phi_c(random_packing(256, 2, 0.80, seed=1, alpha=1.5))
    return jam, compress_to(jam, 1e-4)


def test_hernian_packing_converges_to_its_float64_floor_from_a_random_start(hernian_256):
    jam, res = hernian_256
    assert jam.result.converged and jam.result.jammed and jam.result.packing.alpha == 1.5
    assert res.converged and res.jammed
    p = res.packing
    assert p.alpha == 1.5 and p.dreg == 0.0          # the exact law, not the regularized one
    stages = re.search(r"(\d+) regularized stages", res.message)
    assert stages and int(stages.group(1)) >= 1
    # the floor of the weakest contact's rounding is still a force balance to better than 1e-6
    assert res.target < 1e-6
    # recomputed from scratch with the exact law: the residual is at the target, and the target is
    # the tolerance or ten times the floor, the floor set by the stiffest contact's rounding
    pi, pj = pair_list(p.positions, p.box.lengths, 0.0, 2 * p.radii.max() + 0.3)
    m = measures(p.model, p, p.model.coordinates(p), pi, pj)
    assert m.res == pytest.approx(res.residual, rel=1e-6)
    assert res.residual <= res.target == pytest.approx(max(1e-12, 10 * m.floor))
    c = m.contacts
    sig = p.radii[c.i] + p.radii[c.j]
    k = 0.5 / sig ** 2 / np.sqrt(np.maximum(c.delta, EPS_MACH * p.box.lengths.max() / (2 * p.radii.max())))
    assert m.floor == pytest.approx(EPS_MACH * p.box.lengths.max() * k.max() / np.mean(np.sqrt(c.delta) / sig), rel=1e-9)
    # the packing is a minimum: jammed, at phi_c + 1e-4, rigid by the count
    assert p.phi == pytest.approx(jam.phi_c + 1e-4, abs=1e-12)
    ratt = m.fs.rattler
    assert np.sum(~ratt[c.i] & ~ratt[c.j]) >= 2 * (np.sum(~ratt) - 1) + 1


def test_exact_law_alone_does_not_relax_the_same_start(hernian_256):
    """What the continuation is for: FIRE + Newton on the exact Hernian law, from the same
    compressed start, stay far above the target for 2e5 FIRE steps (k ~ delta^(-1/2) at every
    contact that forms; measured: relative residual 5e-3 after 2e5 steps and 5e-6 after 1e6, against
    2.6e-8 after the continuation's 1.3e5 steps)."""
    jam, res = hernian_256
    from jamrepro.solvers.minimize import _minimize
    start = jam.result.packing.scaled_to(jam.phi_c + 1e-4)
    from jamrepro.solvers.convergence import Convergence
    kw = dict(convergence=Convergence(1e-12, "relative", 10.0), max_steps=200_000, newton=True, newton_switch=1e-4,
              skin=0.3, energy_zero=None, params=None, raise_on_fail=False, precondition=None, model=start.model)
    plain = _minimize(start, **kw)
    assert not plain.converged and plain.residual > 100 * res.target


def test_hernian_ladder_compresses_the_harmonic_phi_c_ensemble():
    """compress_ensemble(alpha=1.5) on a harmonic phi_c ensemble: the law switched at the band,
    recorded in the dataset; a phi_c ensemble of another walk law is refused."""
    import json

    from jamrepro.io.ensemble import compress_ensemble, make_ensemble
    phic = make_ensemble(32, 2, [0, 1], "phi_c")
    ds = compress_ensemble(phic, [1e-3, 1e-2], alpha=1.5)
    params = json.loads(ds.attrs["parameters"])
    assert float(ds.attrs["alpha"]) == 1.5 and params["phi_c_walk_alpha"] == 2.0 and params["alpha"] == 1.5
    assert bool(ds.converged.all())
    assert np.allclose(ds.phi_c.values.reshape(2, -1)[:, 0], phic.phi_c.values)      # the harmonic walk's phi_c
    with pytest.raises(ValueError, match="alpha"):
        compress_ensemble(phic, [1e-3], alpha=2.5)      # its walk would be Hertzian, not harmonic


def test_plan_compresses_hernian_ladders_from_the_harmonic_phi_c_chunks():
    """The paper-scale moduli ladders at alpha = 3/2 read the alpha = 2 phi_c chunks of the same seeds."""
    from pathlib import Path

    import yaml

    from jamrepro.pipeline import plan
    cfg = yaml.safe_load((Path(__file__).resolve().parents[1] / "config" / "paper.yaml").read_text())
    chunks = [c for c in plan.figure_chunks(cfg, "moduli") if c.alpha == 1.5]
    assert chunks and all(c.kind == "dphi" for c in chunks)
    for c in chunks:
        src = c.phic()
        assert src.alpha == 2.0 and (src.seed0, src.seed1) == (c.seed0, c.seed1)
        assert src.path == plan.phic_chunk_path(cfg, c.protocol, c.system, 1.5, c.n, c.seed0, c.seed1)
        assert "_a2_N" in src.path and src.path.replace("/phic/", "/dphi/").replace("_a2_", "_a1.5_") == c.path


def test_minimizer_ends_where_fire_stalls_at_once():
    """A Hernian compression (2D N = 64, seed 2, Delta phi = 1.5e-3) on which the minimizer looped
    forever: FIRE returned STALLED without a step and Newton took none.  Now a FIRE that stalls
    again at once restarts from rest, and the compression converges."""
    from dataclasses import replace

    from jamrepro.protocols.jamming import compress_packing
    jam = find_phi_c(random_packing(64, 2, 0.80, seed=2, alpha=2.0))
    res = compress_packing(replace(jam.result.packing, alpha=1.5), jam.phi_c, 1.5e-3, raise_on_fail=False)
    assert res.converged and res.jammed and res.residual <= res.target


@pytest.mark.slow
def test_continuation_stage_that_does_not_converge_hands_on_to_a_smaller_dreg():
    """A Hernian compression (2D N = 256, the harmonic band packing of seed 0 stored in
    tests/data, Delta phi = 7e-3) whose second regularized stage (dreg 4e-5) crawls for 1e6 FIRE
    steps at residual ~1e-7 and never converges; the exact-law stage after it did not either
    (residual 1e-5 after another 1e6).  Now an unconverged stage hands on to the next dreg
    (measured: converged after 9 stages, 1.4e6 FIRE steps, 13 s)."""
    from pathlib import Path

    from jamrepro.model.box import Box
    from jamrepro.protocols.jamming import compress_packing
    d = np.load(Path(__file__).parent / "data" / "hernian_stage_stall.npz")
    band = Packing(d["positions"], d["radii"], Box(d["lengths"]), alpha=1.5)
    res = compress_packing(band, float(d["phi_c"]), 7e-3, raise_on_fail=False)
    assert res.converged and res.jammed and res.residual <= res.target < 1e-6
    assert int(re.search(r"(\d+) regularized stages", res.message).group(1)) >= 3


def test_hernian_chunks_are_cut_from_the_harmonic_phi_c_chunk_of_their_seeds():
    """The quick config with dphi_chunk_divisor {1.5: 2} and 8 Hernian moduli packings (the
    quick scale's own settings before 2026-12-20): the alpha = 3/2 ladders come in chunks of C(N) / 2
    seeds, each read from the alpha = 2 phi_c chunk holding its seeds; a divisor that does not
    divide C(N) is refused."""
    from pathlib import Path

    import yaml

    from jamrepro.pipeline import plan
    cfg = yaml.safe_load((Path(__file__).resolve().parents[1] / "config" / "quick.yaml").read_text())
    cfg["dphi_chunk_divisor"] = {1.5: 2}
    cfg["moduli"]["systems"]["2d-bi"].update(packings=32, packings_alpha={1.5: 8})
    plan.check_config(cfg)
    c = plan.chunk_size(cfg, 256)
    assert plan.chunk_size(cfg, 256, "dphi", 1.5) == c // 2 and plan.chunk_size(cfg, 256, "dphi", 2.0) == c
    refs = plan.chunk_refs(cfg, "dphi", "2d-bi", 1.5, 256, 2 * c)
    assert [(r.seed0, r.seed1) for r in refs] == [(k * c // 2, (k + 1) * c // 2) for k in range(4)]
    for r in refs:
        src = r.phic()
        a = (r.seed0 // c) * c
        assert (src.seed0, src.seed1, src.alpha) == (a, a + c, 2.0)
        assert src.path == plan.phic_chunk_path(cfg, r.protocol, r.system, 1.5, r.n, r.seed0, r.seed1)
        assert src.path.endswith(f"2d-bi_a2_N256_s{a}-{a + c}.nc")
    assert plan.merged(cfg, "dphi", "2d-bi", 1.5, 256, 5).packings == c // 2
    k = plan.moduli_packings(cfg["moduli"]["systems"]["2d-bi"], 1.5)
    assert k == 8 and plan.moduli_packings(cfg["moduli"]["systems"]["2d-bi"], 2.0) == 32
    with pytest.raises(ValueError, match="dphi_chunk_divisor"):
        plan.chunk_size(dict(cfg, dphi_chunk_divisor={1.5: 3}), 256, "dphi", 1.5)
    with pytest.raises(ValueError, match="one phi_c chunk"):
        plan.phic_chunk_path(cfg, "ohern", "2d-bi", 1.5, 256, c // 2, c + 1)


def test_compress_ensemble_takes_a_subset_of_seeds():
    """A Delta phi chunk cut from a larger phi_c chunk: only its seeds, the same packings as the
    whole chunk's compression of those seeds, and seeds outside the ensemble refused."""
    import json

    from jamrepro.io.ensemble import compress_ensemble, make_ensemble
    phic = make_ensemble(16, 2, [0, 1, 2], "phi_c")
    part = compress_ensemble(phic, [1e-2], seeds=range(1, 3))
    whole = compress_ensemble(phic, [1e-2])
    assert list(part.seed.values) == [1, 2] and json.loads(part.attrs["parameters"])["seeds"] == [1, 2]
    assert np.array_equal(part.position.values, whole.position.values[1:])
    with pytest.raises(ValueError, match="seeds"):
        compress_ensemble(phic, [1e-2], seeds=range(2, 5))
