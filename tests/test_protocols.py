"""Protocols of O'Hern et al. (2003): phi_c, Delta phi and pressure targets."""
import numpy as np
import pytest

from jamrepro.protocols.jamming import (ENERGY_BAND, at_pressure, compress_to, find_phi_c, quench,
                                        random_packing)


@pytest.mark.parametrize("dim,phi0,lo,hi", [(2, 0.86, 0.835, 0.850), (3, 0.66, 0.625, 0.650)])
def test_mean_phi_c_of_ten_packings(dim, phi0, lo, hi):
    """N = 256: 2D bidisperse phi_c averages 0.835-0.850, 3D monodisperse 0.625-0.650
    (O'Hern 2003: phi* = 0.842 and 0.639 for N -> infinity; N = 256 sits slightly below)."""
    jams = [find_phi_c(random_packing(256, dim, phi0, seed)) for seed in range(10)]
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
    jam = find_phi_c(random_packing(128, 2, 0.86, 3))
    assert jam.newton_steps == 0 and jam.in_band
    r = jam.result
    assert r.converged and r.jammed and r.residual <= r.target
    hertz = find_phi_c(random_packing(64, 2, 0.86, 3, alpha=2.5))
    assert hertz.newton_steps > 0 and hertz.in_band         # nonlinear contacts keep the polish


def test_fire_only_search_finds_the_same_phi_c_distribution(monkeypatch):
    """FIRE-only and Newton-polished searches from the same 24 starts (2D N = 64): most seeds
    end in the same basin (phi_c equal to 1e-9), and the means agree within their standard error
    (the two ensembles are the same distribution, not the same bits)."""
    import jamrepro.protocols.jamming as jamming
    starts = [random_packing(64, 2, 0.86, seed) for seed in range(24)]
    fire_only = np.array([find_phi_c(s).phi_c for s in starts])
    monkeypatch.setattr(jamming, "SEARCH_NEWTON", True)
    polished = np.array([find_phi_c(s).phi_c for s in starts])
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
    early = [find_phi_c(s) for s in starts]
    monkeypatch.setattr(jamming, "TRIAL_STOP", 1e-2)
    late = [find_phi_c(s) for s in starts]
    for a, b in zip(early, late):
        assert a.minimizations == b.minimizations and a.phi_c == b.phi_c and a.in_band == b.in_band
        assert np.array_equal(a.result.packing.positions, b.result.packing.positions)
        assert a.fire_steps <= b.fire_steps
    assert sum(a.fire_steps for a in early) < sum(b.fire_steps for b in late)   # the stop does save work
