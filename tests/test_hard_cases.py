"""Hard cases that must stay numerically stable (issue: hard cases), each asserting a number."""
import numpy as np
import pytest

from jamrepro import Box, Packing, minimize
from jamrepro.io.ensemble import compress_ensemble, make_ensemble, packing_from_dataset
from jamrepro.model.spheres import contacts, hessian_blocks, sphere_params
from jamrepro.observables.contacts import contact_network
from jamrepro.protocols.jamming import compress_packing, compress_to, find_phi_c, random_packing
from jamrepro.geometry.neighbors import pair_list

from conftest import energy_and_forces, sphere_hessian


def _pair(gap, alpha=2.0):
    """Two unit discs whose centre distance is 1 + gap (gap < 0: overlap -gap)."""
    box = Box.cubic(10.0, 2)
    return Packing(np.array([[2.0, 2.0], [3.0 + gap, 2.0]]), np.full(2, 0.5), box, alpha=alpha)


@pytest.mark.parametrize("alpha", [1.5, 2.0, 2.5])
def test_near_contacts_are_consistent(alpha):
    """A gap of 1e-14 is no contact anywhere; an overlap of 1e-14 is a contact everywhere."""
    for gap, is_contact in ((1e-14, False), (-1e-14, True)):
        p = _pair(gap, alpha)
        net = contact_network(p)
        e, f = energy_and_forces(p)
        pi, pj = pair_list(p.positions, p.box.lengths, 0.0, 1.5)
        ci, cj, delta, r, n = contacts(p.positions, sphere_params(p), pi, pj)
        H = sphere_hessian(2, 2, ci, cj, hessian_blocks(ci, cj, delta, r, n, sphere_params(p)))
        assert (len(net.i) == 1) == is_contact
        assert (e > 0) == is_contact and (np.abs(f).max() > 0) == is_contact
        assert (H.nnz > 0) == is_contact
        if is_contact:
            d = 1.0 - np.hypot(*(p.positions[1] - p.positions[0]))   # the overlap float64 represents
            assert e == pytest.approx(d ** alpha / alpha, rel=1e-12)
            assert abs(f[1, 0]) == pytest.approx(d ** (alpha - 1), rel=1e-12)
            assert np.all(np.isfinite(H.toarray()))


def test_tiny_hertzian_overlaps_have_exact_forces():
    """alpha = 5/2 at overlap 1e-8: no underflow, no NaN, forces equal -dE/dx (central differences)."""
    p = _pair(-1e-8, 2.5)
    e, f = energy_and_forces(p)
    assert np.isfinite(e) and e > 0 and np.all(np.isfinite(f))
    h = 1e-11
    x = p.positions.copy()
    xp, xm = x.copy(), x.copy()
    xp[1, 0] += h
    xm[1, 0] -= h
    fd = -(energy_and_forces(p.with_positions(xp))[0] - energy_and_forces(p.with_positions(xm))[0]) / (2 * h)
    assert f[1, 0] == pytest.approx(fd, rel=1e-4)      # h/delta = 1e-3: truncation ~1e-6, rounding ~1e-5


def test_hertzian_packing_at_delta_phi_1e8():
    """A Hertzian 2D packing 1e-8 above its phi_c: finite, converged to its floor, rigid."""
    jam = find_phi_c(random_packing(128, 2, 0.86, 5, alpha=2.5), "quench_decompress")
    res = compress_to(jam, 1e-8)
    assert res.converged and res.jammed
    assert np.isfinite(res.energy) and res.pressure > 0
    assert res.residual <= 10 * res.floor
    net = contact_network(res.packing)
    assert net.n_backbone_contacts >= 2 * (128 - net.n_rattlers - 1) + 1


def test_unjammed_after_compression_is_flagged():
    """A packing 'compressed' to below its true phi_c relaxes to zero energy: flagged, never jammed."""
    phic = make_ensemble(64, 2, [3], "phi_c")
    wrong = phic.assign(phi_c=phic.phi_c - 1e-3)           # pretend phi_c were 1e-3 lower
    ds = compress_ensemble(wrong, [1e-6, 1e-2])
    assert ds.jammed.values.tolist() == [0, 1]
    assert float(ds.z[0]) == 0.0 and float(ds.energy[0]) / 64 < 0.5 * 1e-22
    # and a direct check of the same state
    res = compress_packing(packing_from_dataset(phic, 0), float(wrong.phi_c[0]), 1e-6)
    assert not res.jammed


def test_decompress_recompress_cycles_reproduce_phi_c(jammed_2d):
    """Compress by 1e-6 and find phi_c again, three times: phi_c and z do not drift."""
    phis, zs = [jammed_2d.phi_c], [contact_network(jammed_2d.result.packing).z]
    jam = jammed_2d
    for _ in range(3):
        jam = find_phi_c(compress_to(jam, 1e-6), "quench_decompress")
        phis.append(jam.phi_c)
        zs.append(contact_network(jam.result.packing).z)
    assert np.ptp(phis) < 1e-10
    assert np.ptp(zs) == 0.0


def test_hostile_input_raises():
    box = Box.cubic(10.0, 2)
    x = np.array([[1.0, 1.0], [1.0, 1.0], [5.0, 5.0]])
    with pytest.raises(ValueError, match="coincide"):
        minimize(Packing(x, np.full(3, 0.5), box))


@pytest.mark.parametrize("dim,phi0", [(2, 0.86), (3, 0.66)])
def test_double_double_polish_below_the_float64_floor(dim, phi0):
    """Delta phi = 1e-8: float64 stalls near 1e-6; the double-double polish reaches <= 1e-12,
    confirmed by an independent 40-digit decimal recomputation; P ~ Delta phi; rigid backbone."""
    from decimal_oracle import residual_decimal
    from jamrepro.solvers.extended import polish_extended
    jam = find_phi_c(random_packing(128, dim, phi0, 2), "quench_decompress")
    res = compress_to(jam, 1e-8)
    assert res.residual > 1e-9                       # float64 cannot do much better here
    ext = polish_extended(res.packing)
    net = contact_network(res.packing)
    assert ext.residual <= 1e-12
    check = residual_decimal(res.packing, ext.x_hi, ext.x_lo, net.is_rattler)
    assert check <= 1e-12 and check == pytest.approx(ext.residual, rel=1e-2, abs=1e-18)
    assert net.n_backbone_contacts >= dim * (128 - net.n_rattlers - 1) + 1
    p7 = compress_to(jam, 1e-7).pressure
    assert res.pressure > 0 and res.pressure / p7 == pytest.approx(0.1, rel=0.05)


@pytest.mark.parametrize("dim,phi0", [(2, 0.86), (3, 0.66)])
def test_exactly_d_zero_modes_near_J(dim, phi0):
    """Delta phi = 1e-8, rattlers removed: exactly d zero modes (translations), a clear gap above
    them, and the same count for tolerances 100x apart."""
    from jamrepro.observables.hessian import dynamical_matrix, zero_mode_count
    res = compress_to(find_phi_c(random_packing(128, dim, phi0, 4), "quench_decompress"), 1e-8)
    ev = np.linalg.eigvalsh(dynamical_matrix(res.packing).toarray())
    assert ev.min() > -1e-10 * ev.max()               # no negative mode beyond round-off
    assert zero_mode_count(ev, 1e-12) == zero_mode_count(ev, 1e-10) == dim
    assert ev[dim] / ev.max() > 1e-8 and ev[dim] > 1e3 * abs(ev[dim - 1])
