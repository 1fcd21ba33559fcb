"""Protocols of O'Hern et al. (2003): phi_c, Delta phi and pressure targets."""
import numpy as np
import pytest

from jamrepro.protocols.jamming import (ENERGY_BAND, at_pressure, compress_to, find_phi_c, quench,
                                        random_packing)


@pytest.mark.parametrize("dim,phi0,lo,hi", [(2, 0.86, 0.835, 0.850), (3, 0.66, 0.625, 0.650)])
def test_mean_phi_c_of_ten_packings(dim, phi0, lo, hi):
    """N = 256: 2D bidisperse phi_c averages 0.835-0.850, 3D monodisperse 0.625-0.650
    (O'Hern 2003: phi* = 0.842 and 0.639 for N -> infinity; N = 256 sits slightly below)."""
    jams = [find_phi_c(random_packing(256, dim, phi0, seed), "quench_decompress") for seed in range(10)]
    phis = np.array([j.phi_c for j in jams])
    assert lo < phis.mean() < hi
    assert 1e-4 < phis.std() < 1e-2      # a finite-size distribution, not one value
    band = [j for j in jams if j.in_band]
    assert len(band) >= 8
    for j in band:
        e = j.result.energy / j.result.packing.n
        assert ENERGY_BAND[0] < e < ENERGY_BAND[1]
        assert 0 < j.phi_band - j.phi_c < 1e-6


def test_pressure_is_linear_in_delta_phi_harmonic(jammed_2d):
    """P ~ Delta phi^(alpha - 1): for harmonic contacts a decade in Delta phi is a decade in P."""
    p5 = compress_to(jammed_2d, 1e-5).pressure
    p6 = compress_to(jammed_2d, 1e-6).pressure
    assert p5 / p6 == pytest.approx(10.0, rel=0.05)


def test_at_pressure(jammed_2d):
    res = at_pressure(jammed_2d, 1e-4, rtol=1e-3)
    assert res.pressure == pytest.approx(1e-4, rel=1e-3)


def test_quench_below_jamming_is_unjammed():
    res = quench(128, 3, 0.55, seed=0)
    # "zero" is the documented energy_zero: (1/alpha) (1e-11)^alpha per particle
    assert not res.jammed and res.energy / 128 < 0.5 * 1e-22


def test_harmonic_search_is_fire_only_and_lands_in_the_band():
    """Issue 12: harmonic phi_c searches run no Newton step; the band packing is still converged
    to the search's tolerance (relative residual <= max(tol, 10 floor))."""
    jam = find_phi_c(random_packing(128, 2, 0.86, 3), "quench_decompress")
    assert jam.newton_steps == 0 and jam.in_band
    r = jam.result
    assert r.converged and r.jammed and r.residual <= r.target
    hertz = find_phi_c(random_packing(64, 2, 0.86, 3, alpha=2.5), "quench_decompress")
    assert hertz.newton_steps > 0 and hertz.in_band         # nonlinear contacts keep the polish


def test_fire_only_search_finds_the_same_phi_c_distribution(monkeypatch):
    """FIRE-only and Newton-polished searches from the same 24 starts (2D N = 64): most seeds
    end in the same basin (phi_c equal to 1e-9), and the means agree within their standard error
    (the two ensembles are the same distribution, not the same bits)."""
    import jamrepro.protocols.jamming as jamming
    starts = [random_packing(64, 2, 0.86, seed) for seed in range(24)]
    fire_only = np.array([find_phi_c(s, "quench_decompress").phi_c for s in starts])
    monkeypatch.setattr(jamming, "SEARCH_NEWTON", True)
    polished = np.array([find_phi_c(s, "quench_decompress").phi_c for s in starts])
    assert np.mean(np.abs(fire_only - polished) < 1e-9) >= 0.75
    diff = fire_only - polished                                  # paired: same starts
    assert abs(diff.mean()) <= 2 * diff.std(ddof=1) / np.sqrt(len(starts)) + 1e-12
    assert 0.8 < np.std(fire_only) / np.std(polished) < 1.25    # the same spread of phi_c


@pytest.mark.parametrize("dim,n", [(2, 32), (3, 64)])
def test_trials_stopping_at_the_band_edge_change_no_search(monkeypatch, dim, n):
    """Bracketing trials stop at E/N < low (issue 12) instead of low / 100: over 20 seeds each the
    searches run the same trials and end on the same packing, to the last bit."""
    import jamrepro.protocols.jamming as jamming
    starts = [random_packing(n, dim, 0.86 if dim == 2 else 0.66, seed) for seed in range(20)]
    early = [find_phi_c(s, "quench_decompress") for s in starts]
    monkeypatch.setattr(jamming, "TRIAL_STOP", 1e-2)
    late = [find_phi_c(s, "quench_decompress") for s in starts]
    for a, b in zip(early, late):
        assert a.minimizations == b.minimizations and a.phi_c == b.phi_c and a.in_band == b.in_band
        assert np.array_equal(a.result.packing.positions, b.result.packing.positions)
        assert a.fire_steps <= b.fire_steps
    assert sum(a.fire_steps for a in early) < sum(b.fire_steps for b in late)   # the stop does save work


def _recorded_walk(monkeypatch, start, protocol="ohern"):
    """find_phi_c with every minimization's (phi, E/N) recorded."""
    import jamrepro.protocols.jamming as jamming
    seen = []
    real = jamming.minimize

    def spy(p, **kw):
        r = real(p, **kw)
        seen.append((p.phi, r.energy / p.n))
        return r
    monkeypatch.setattr(jamming, "minimize", spy)
    return find_phi_c(start, protocol), seen


@pytest.mark.parametrize("dim,n,seed", [(2, 64, 0), (2, 64, 1), (3, 64, 0)])
def test_ohern_walk_compresses_from_below_in_halving_steps(monkeypatch, dim, n, seed):
    """O'Hern's protocol (issue 13): the start lies below jamming; phi grows in steps of 1e-3 until
    the first state above the band, every reversal halves the step and nothing else changes it,
    each trial goes the way its predecessor's energy says, and the walk ends in the band."""
    from jamrepro.protocols.jamming import OHERN_PHI_START
    start = random_packing(n, dim, OHERN_PHI_START[dim], seed)
    jam, seen = _recorded_walk(monkeypatch, start)
    phis, es = np.array([s[0] for s in seen]), np.array([s[1] for s in seen])
    lo, hi = ENERGY_BAND
    assert phis[0] == pytest.approx(OHERN_PHI_START[dim], abs=1e-12) and es[0] <= lo   # unjammed start
    steps = np.diff(phis)
    for k, dphi in enumerate(steps):                   # each step follows its predecessor's energy
        assert (dphi > 0) == (es[k] <= lo) and (dphi < 0) == (es[k] >= hi)
    size = np.abs(steps)
    first_up = np.argmax(es >= hi)                     # compression phase: exactly 1e-3 each
    assert np.allclose(size[:first_up], 1e-3, rtol=1e-9)
    flips = np.sign(steps[1:]) != np.sign(steps[:-1])
    ratio = size[1:] / size[:-1]
    assert np.allclose(ratio[flips], 0.5, rtol=1e-6) and np.allclose(ratio[~flips], 1.0, rtol=1e-6)
    assert jam.in_band and lo < jam.result.energy / n < hi and jam.phi_band == phis[-1]
    assert jam.minimizations == len(seen)
    assert jam.protocol.name == "ohern" and jam.protocol.phi_start == pytest.approx(OHERN_PHI_START[dim], abs=1e-12)
    assert jam.protocol.step == 1e-3


def test_cycle_decompresses_and_walks_back(monkeypatch):
    """ohern with cycle_depth: after the first band state the walk restarts phi_band - depth below
    it and ends in the band again (one decompress-recompress cycle)."""
    from jamrepro.protocols.jamming import PhiCProtocol
    start = random_packing(64, 2, 0.80, 2)
    plain = find_phi_c(start, "ohern")
    jam, seen = _recorded_walk(monkeypatch, start, PhiCProtocol("ohern", cycle_depth=0.04))
    phis = [s[0] for s in seen]
    k = phis.index(plain.phi_band) + 1
    assert phis[k] == pytest.approx(plain.phi_band - 0.04, abs=1e-12)
    assert jam.in_band and jam.minimizations > plain.minimizations


def test_protocol_is_validated_and_recorded():
    from jamrepro.io.ensemble import make_ensemble
    from jamrepro.protocols.jamming import PhiCProtocol, as_protocol
    for bad, match in ((dict(name="slow"), "protocol must be one of"), (dict(step=0.5), "step must lie"),
                       (dict(phi_start=0.99), "phi_start must lie"), (dict(cycle_depth=-0.1), "cycle_depth"),
                       (dict(walk_law="hertz"), "walk_law")):
        with pytest.raises(ValueError, match=match):
            PhiCProtocol(**bad)
    with pytest.raises(ValueError, match="protocol fields"):
        as_protocol({"name": "ohern", "speed": 2})
    ds = make_ensemble(16, 2, [0], "phi_c", phi_c_protocol={"name": "quench_decompress", "phi_start": 0.9})
    import json
    assert ds.attrs["phi_c_protocol"] == "quench_decompress"
    assert json.loads(ds.attrs["phi_c_protocol_parameters"]) == {"name": "quench_decompress", "phi_start": 0.9,
                                                                 "step": 0.01, "cycle_depth": 0.0,
                                                                 "walk_law": "own"}
    assert json.loads(ds.attrs["parameters"])["phi_start"] == 0.9
    with pytest.raises(ValueError, match="contradicts"):
        make_ensemble(16, 2, [0], "phi_c", phi_start=0.85, phi_c_protocol={"name": "ohern", "phi_start": 0.8})


def test_a_harmonic_walk_law_walks_with_alpha_2_and_switches_at_the_band():
    """walk_law "harmonic": a Hertzian packing's phi_c and band phi are its harmonic walk's, to
    the bit, and the band packing is a minimum of the Hertzian law at that phi."""
    from dataclasses import replace
    from jamrepro.protocols.jamming import PhiCProtocol, walk_alpha
    assert walk_alpha(2.5) == 2.5 and walk_alpha(2.5, "harmonic") == 2.0 and walk_alpha(1.5) == 2.0
    start = random_packing(32, 2, 0.80, seed=2, alpha=2.5)
    switched = find_phi_c(start, PhiCProtocol(walk_law="harmonic"))
    harmonic = find_phi_c(replace(start, alpha=2.0))
    assert switched.phi_c == harmonic.phi_c and switched.phi_band == harmonic.phi_band
    res = switched.result
    assert res.packing.alpha == 2.5 and res.converged and res.jammed
    assert res.packing.phi == harmonic.result.packing.phi
    assert switched.fire_steps == harmonic.fire_steps + res.fire_steps


def test_a_harmonic_walk_ensemble_records_its_walk_and_is_not_re_jammed_by_another():
    import json

    from jamrepro.io.ensemble import compress_ensemble, make_ensemble
    phic = make_ensemble(16, 2, [0], "phi_c", alpha=2.5, phi_c_protocol={"name": "ohern", "walk_law": "harmonic"})
    assert json.loads(phic.attrs["phi_c_protocol_parameters"])["walk_law"] == "harmonic"
    ds = compress_ensemble(phic, [1e-3])
    params = json.loads(ds.attrs["parameters"])
    assert params["phi_c_walk_alpha"] == 2.0 and params["alpha"] == 2.5
    with pytest.raises(ValueError, match="walk_law"):
        compress_ensemble(phic, [1e-3], rejam_unjammed=True)
