"""Unjammed Delta phi rungs re-jammed with their own phi_c (issue 27, the third selection rule)."""
import numpy as np
import pytest

from jamrepro.io.ensemble import REJAM, compress_ensemble, jammed_seeds, make_ensemble, rejammed_by_target
from jamrepro.observables.contacts import contact_network
from jamrepro.protocols.ensembles import rejam
from jamrepro.protocols.jamming import compress_packing


@pytest.fixture(scope="module")
def phic():
    # 2D N = 64, seed 4: its O'Hern packing unjams when compressed by Delta phi = 1.5e-3
    # (the quick dz ensembles record it; found there, not tuned)
    return make_ensemble(64, 2, [4], "phi_c")


def test_an_unjammed_rung_is_rejammed_at_its_own_phi_c(phic):
    seed = jammed_seeds(phic)[0]
    res = compress_packing(seed.packing, seed.phi_c, 1.5e-3, raise_on_fail=False)
    assert res.converged and not res.jammed
    again = rejam(res, 1.5e-3, 1e-12)
    p = again.result.packing
    assert again.result.converged and again.result.jammed and again.result.stable
    # the walk compressed from the unjammed state: its phi_c lies above it, and the rung sits
    # Delta phi above that phi_c
    assert again.phi_c > res.packing.phi
    assert again.in_band                                 # the new walk's own band flag, carried
    assert p.phi == pytest.approx(again.phi_c + 1.5e-3, abs=1e-12)
    assert contact_network(p).isostatic_excess >= 0


def test_ensemble_records_rejam_only_where_a_rung_unjammed(phic):
    d = compress_ensemble(phic, [1e-3, 1.5e-3], rejam_unjammed=True)
    unj = d.jammed.values == 0
    assert unj.tolist() == [False, True]
    for key in REJAM:
        assert np.all(np.isnan(d[key].values[~unj])), key
        assert np.all(np.isfinite(d[key].values[unj])), key
    assert d.rejam_jammed.values[1] == 1 and d.rejam_pressure.values[1] > 0 and d.rejam_in_band.values[1] == 1
    # the re-jammed packing itself is stored: rebuilt, it is the state whose z and pressure were recorded
    again = rejammed_by_target(d, [1e-3, 1.5e-3])
    assert [len(again[1e-3]), len(again[1.5e-3])] == [0, 1]
    seed, p = again[1.5e-3][0]
    assert seed == 4 and p.phi == pytest.approx(d.rejam_phi_c.values[1] + 1.5e-3, abs=1e-12)
    net = contact_network(p)
    assert net.z == d.rejam_z.values[1] and net.isostatic_excess == d.rejam_isostatic_excess.values[1]
    # without the option the variables are absent, and the ladder itself is the same to the bit
    plain = compress_ensemble(phic, [1e-3, 1.5e-3])
    assert not any(k in plain for k in REJAM) and rejammed_by_target(plain, [1e-3]) is None
    assert np.array_equal(plain.position.values, d.position.values)


def test_rejam_refuses_other_protocols():
    q = make_ensemble(16, 2, [0], "phi_c", phi_c_protocol="quench_decompress")
    with pytest.raises(ValueError, match="rejam_unjammed"):
        compress_ensemble(q, [1e-3], rejam_unjammed=True)
