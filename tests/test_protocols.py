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
