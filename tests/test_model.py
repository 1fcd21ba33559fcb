"""Model layer: potentials, forces, pressure, Hessian against finite differences and closed forms."""
import dataclasses
import math

import numba as nb
import numpy as np
import pytest

from jamrepro.model.box import Box, separation2, tilt_of
from jamrepro.model.packing import Packing
from jamrepro.model.potentials import pair_energy, pair_force
from jamrepro.model.spheres import SphereParams, contacts, energy_forces, hessian_blocks, stress_sum
from jamrepro.observables.contacts import contact_network
from jamrepro.observables.stress import pressure
from jamrepro.protocols.jamming import random_packing
from jamrepro.geometry.neighbors import pair_list

from conftest import energy_and_forces, numerical_forces, sphere_hessian

CASES = [(d, a) for d in (2, 3) for a in (1.5, 2.0, 2.5)]


def _kernel_inputs(p, shear=0.0):
    pi, pj = pair_list(p.positions, p.box.lengths, shear, 2 * p.radii.max() + 0.2)
    return p.radii, p.box.lengths, tilt_of(shear), pi, pj


def _energy(p, shear=0.0):
    R, L, s, pi, pj = _kernel_inputs(p, shear)
    f = np.empty_like(p.positions)
    return lambda x: energy_forces(x, SphereParams(R, L, s, p.alpha, p.eps), pi, pj, f)


@pytest.mark.parametrize("dim,alpha", CASES)
def test_forces_are_minus_gradient(dim, alpha):
    p = random_packing(24, dim, 0.9 if dim == 2 else 0.7, seed=3, alpha=alpha)
    R, L, s, pi, pj = _kernel_inputs(p)
    f = np.empty_like(p.positions)
    energy_forces(p.positions, SphereParams(R, L, s, alpha, 1.0), pi, pj, f)
    fd = numerical_forces(_energy(p), p.positions)
    assert np.max(np.abs(f - fd)) < 1e-7 * np.max(np.abs(f))
    assert np.allclose(f.sum(axis=0), 0.0, atol=1e-13 * np.abs(f).sum())


@pytest.mark.parametrize("dim,alpha,tilt", [c + (0.13,) for c in CASES] + [(3, 2.0, (0.13, -0.2, 0.31)),
                                                                            (3, 2.5, (0.0, 0.17, -0.08))])
def test_forces_under_shear_are_minus_gradient(dim, alpha, tilt):
    p = random_packing(24, dim, 0.9 if dim == 2 else 0.7, seed=4, alpha=alpha)
    box = Box(p.box.lengths, *np.atleast_1d(tilt))
    p = Packing(p.positions, p.radii, box, alpha)
    R, L, s, pi, pj = _kernel_inputs(p, box.tilt)
    f = np.empty_like(p.positions)
    energy_forces(p.positions, SphereParams(R, L, s, alpha, 1.0), pi, pj, f)
    fd = numerical_forces(_energy(p, box.tilt), p.positions)
    assert np.max(np.abs(f - fd)) < 1e-7 * np.max(np.abs(f))


@pytest.mark.parametrize("dim,alpha", CASES)
def test_pressure_is_minus_dE_dV(dim, alpha):
    """P = -dE/dV under affine scaling of box and positions (virial theorem)."""
    # the virial theorem holds for any configuration; a random one has no near-zero overlaps
    p = random_packing(32, dim, 0.88 if dim == 2 else 0.68, seed=5, alpha=alpha)

    def energy_at(scale):
        q = Packing(p.positions * scale, p.radii, p.box.scaled(scale), alpha)
        return energy_and_forces(q)[0], q.box.volume

    # fourth-order central difference with a step well inside the smallest overlap: for alpha = 3/2
    # V'' diverges as delta -> 0, so a step comparable to the smallest overlap is not in the Taylor regime
    h = min(1e-5, 1e-2 * contact_network(p).delta.min())
    ev = {k: energy_at(1 + k * h) for k in (-2, -1, 1, 2)}
    de = 8 * (ev[1][0] - ev[-1][0]) - (ev[2][0] - ev[-2][0])
    dv = 8 * (ev[1][1] - ev[-1][1]) - (ev[2][1] - ev[-2][1])
    assert pressure(p) == pytest.approx(-de / dv, rel=1e-7)


@pytest.mark.parametrize("dim,alpha", CASES)
def test_hessian_matches_finite_differences(dim, alpha):
    p = random_packing(24, dim, 0.9 if dim == 2 else 0.7, seed=6, alpha=alpha)
    R, L, s, pi, pj = _kernel_inputs(p)
    ci, cj, delta, r, n = contacts(p.positions, SphereParams(R, L, s, alpha, 1.0), pi, pj)
    H = sphere_hessian(p.n, p.dim, ci, cj, hessian_blocks(ci, cj, delta, r, n, SphereParams(R, L, s, alpha, 1.0))).toarray()
    h = min(1e-6, 1e-3 * delta.min())   # stay inside the smallest overlap (no contact switches)
    Hn = np.zeros_like(H)
    f = np.empty_like(p.positions)
    for k in range(p.positions.size):
        for sgn in (1, -1):
            x = p.positions.copy().ravel()
            x[k] += sgn * h
            energy_forces(x.reshape(p.positions.shape), SphereParams(R, L, s, alpha, 1.0), pi, pj, f)
            Hn[:, k] -= sgn * f.ravel() / (2 * h)
    assert np.max(np.abs(H - Hn)) < 1e-6 * np.max(np.abs(H))
    assert np.max(np.abs(H - H.T)) <= 4 * np.finfo(float).eps * np.abs(H).max()   # symmetric to round-off
    assert np.allclose(H.sum(axis=1), 0.0, atol=1e-12 * np.abs(H).max())


def test_two_overlapping_discs_closed_form():
    """Two discs of diameter 1 at distance r = 0.9: delta = 0.1, E = delta^2/2, |F| = delta/sigma."""
    box = Box.cubic(10.0, 2)
    p = Packing(np.array([[1.0, 1.0], [1.9, 1.0]]), np.array([0.5, 0.5]), box, alpha=2.0)
    e, f = energy_and_forces(p)
    assert e == pytest.approx(0.5 * 0.1 ** 2, rel=1e-12)
    assert f[0] == pytest.approx([-0.1, 0.0], abs=1e-14)
    assert f[1] == pytest.approx([0.1, 0.0], abs=1e-14)
    # P = f r / (d V)
    assert pressure(p) == pytest.approx(0.1 * 0.9 / (2 * 100.0), rel=1e-12)
    # Hertz: E = (2/5) delta^(5/2), |F| = delta^(3/2)
    q = Packing(p.positions, p.radii, box, alpha=2.5)
    e, f = energy_and_forces(q)
    assert e == pytest.approx(0.4 * 0.1 ** 2.5, rel=1e-12)
    assert f[1, 0] == pytest.approx(0.1 ** 1.5, rel=1e-12)
    # across the periodic boundary the same pair gives the same numbers
    r = Packing(np.array([[0.2, 5.0], [9.3, 5.0]]), p.radii, box, alpha=2.0)
    assert energy_and_forces(r)[0] == pytest.approx(0.5 * 0.1 ** 2, rel=1e-10)


def _triangular(nx, ny, a):
    pts = [((i + 0.5 * (j % 2)) * a, j * a * math.sqrt(3) / 2) for j in range(ny) for i in range(nx)]
    return np.array(pts), Box(np.array([nx * a, ny * a * math.sqrt(3) / 2]))


def test_compressed_triangular_lattice():
    """Triangular lattice of unit discs at spacing a < 1: z = 6, P = sqrt(3) delta / a, balanced."""
    a = 0.95
    x, box = _triangular(8, 8, a)
    p = Packing(x, np.full(64, 0.5), box)
    net = contact_network(p)
    assert net.z == 6.0 and net.n_rattlers == 0
    assert np.allclose(net.delta, 1 - a, rtol=1e-12)
    assert pressure(p) == pytest.approx(math.sqrt(3) * (1 - a) / a, rel=1e-12)
    e, f = energy_and_forces(p)
    assert e / p.n == pytest.approx(3 * 0.5 * (1 - a) ** 2, rel=1e-12)
    assert np.max(np.abs(f)) < 1e-13
    # stress is isotropic for the triangular lattice
    s = stress_sum(net.i, net.j, net.delta, net.r, net.normal, SphereParams(p.radii, box.lengths, box.tilt, 2.0, 1.0)) / box.volume
    assert s[0, 0] == pytest.approx(s[1, 1], rel=1e-12) and abs(s[0, 1]) < 1e-14


def test_minimum_image_under_shear():
    box = Box(np.array([10.0, 8.0]), shear=0.25)
    # the image of (0, 0) one box up is (gamma*Ly, Ly) = (2, 8)
    d = box.displacement(np.array([0.0, 0.0]), np.array([2.1, 7.9]))
    assert d == pytest.approx([0.1, -0.1], abs=1e-12)
    x = np.random.default_rng(0).random((50, 2)) * 30 - 10
    w = box.wrap(x)
    assert np.allclose(box.displacement(x, w), 0.0, atol=1e-12)


def test_minimum_image_in_a_triclinic_cell_is_the_nearest_lattice_image():
    """Sequential folding (z, y, x) of a reduced cell finds the image nearest among all 5^3
    lattice translations, for separations within half the smallest perpendicular width."""
    from jamrepro.geometry.neighbors import cell_counts
    box = Box(np.array([10.0, 9.0, 11.0]), 0.3, -0.2, 0.4)
    h = box.cell
    assert np.allclose(h, [[10.0, 2.7, -2.2], [0.0, 9.0, 4.4], [0.0, 0.0, 11.0]])
    width = 1.0 / np.linalg.norm(np.linalg.inv(h), axis=1)
    assert np.allclose(cell_counts(box.lengths, box.tilt, 1.0), np.floor(width))
    rng = np.random.default_rng(3)
    n = np.array(np.meshgrid(*[np.arange(-2, 3)] * 3)).reshape(3, -1).T
    xi = rng.random((300, 3)) * 40 - 20
    u = rng.normal(size=(300, 3))
    u *= (0.49 * width.min() * rng.random(300) / np.linalg.norm(u, axis=1))[:, None]
    xj = xi + u + (n[rng.integers(len(n), size=300)] @ h.T)
    d = box.displacement(xi, xj)
    assert np.allclose(d, u, atol=1e-12)
    assert np.allclose(box.displacement(xi, box.wrap(xi)), 0.0, atol=1e-12)
    s = box.wrap(xi) @ np.linalg.inv(h).T
    assert np.all((s >= -1e-12) & (s < 1 + 1e-12))


def test_cell_from_a_matrix_reduces_tilts_to_the_same_lattice():
    h = np.array([[10.0, 7.0, 13.0], [0.0, 9.0, -6.0], [0.0, 0.0, 11.0]])
    box = Box.from_cell(h)
    assert np.all(np.abs(box.tilt) <= 0.5)
    # the reduced cell vectors are integer combinations of the original ones, and vice versa
    m = np.linalg.solve(h, box.cell)
    assert np.allclose(m, np.round(m), atol=1e-12) and abs(round(np.linalg.det(m))) == 1
    # a tilt within half the edge it is reduced by is kept, also where it exceeds half the other edge
    wide = Box.from_cell(np.array([[2.0, 0.7], [0.0, 1.0]]))
    assert np.array_equal(wide.cell, [[2.0, 0.7], [0.0, 1.0]]) and wide.shear == pytest.approx(0.7)
    same = Box.from_cell(Box(np.array([10.0, 9.0]), 0.2).cell)
    assert same.shear == pytest.approx(0.2, rel=1e-15)
    with pytest.raises(ValueError, match="upper-triangular"):
        Box.from_cell(np.array([[1.0, 0.0], [0.5, 1.0]]))
    with pytest.raises(ValueError, match="shear_xz and shear_yz must be 0"):
        Box(np.array([10.0, 9.0]), 0.0, 0.1)


@pytest.mark.parametrize("dim,shear", [(2, 0.0), (2, 0.3), (3, 0.0), (3, -0.2), (3, (0.1, -0.3, 0.25))])
def test_cell_list_matches_brute_force(dim, shear):
    from jamrepro.geometry.neighbors import _pairs_brute, cell_counts, pair_list
    p = random_packing(400, dim, 0.85 if dim == 2 else 0.64, seed=7)
    L = p.box.lengths
    rc = 1.7
    nc = cell_counts(L, shear, rc)
    assert np.all(nc >= 3)
    b = set(zip(*_pairs_brute(p.positions, L, tilt_of(shear), np.full(p.n, 0.5 * rc), 0.0)))
    full = pair_list(p.positions, L, shear, rc)
    assert set(zip(*full)) == b and len(b) > 0 and len(full[0]) == len(b)
    for capacity in (1, len(b), 10 * len(b)):     # too small (a second sweep), exact, generous
        again = pair_list(p.positions, L, shear, rc, capacity)
        assert all(np.array_equal(u, v) for u, v in zip(again, full))   # same pairs, same order


@pytest.mark.parametrize("dim,shear", [(2, 0.0), (2, 0.3), (3, -0.2)])
def test_per_pair_reach_lists_exactly_the_pairs_within_their_own_cutoff(dim, shear):
    """With reaches (the radii) a pair is listed iff r_ij < R_i + R_j + skin, by direct distance
    computation; the list is the full list's subsequence in the same order."""
    from jamrepro.geometry.neighbors import pair_list
    from jamrepro.model.box import Box, separation2, tilt_of
    p = random_packing(400, dim, 0.85 if dim == 2 else 0.64, seed=3,
                       size_distribution="bidisperse")
    box = Box(p.box.lengths, shear=shear)
    skin = 0.3
    rc = 2 * p.radii.max() + skin
    pi, pj = pair_list(p.positions, box.lengths, shear, rc, reach=p.radii, skin=skin)
    i, j = np.triu_indices(p.n, 1)
    r = np.linalg.norm(box.displacement(p.positions[i], p.positions[j]), axis=1)
    within = r < p.radii[i] + p.radii[j] + skin
    assert set(zip(pi, pj)) == set(zip(i[within], j[within]))
    assert np.sum(within) < 0.9 * np.sum(r < rc)          # bidisperse: fewer pairs than one cutoff
    fi, fj = pair_list(p.positions, box.lengths, shear, rc)
    keep = np.isin(fi * p.n + fj, pi * p.n + pj)
    assert np.array_equal(fi[keep], pi) and np.array_equal(fj[keep], pj)
    with pytest.raises(ValueError, match="reach"):
        pair_list(p.positions, box.lengths, shear, 2 * p.radii.max(), reach=p.radii, skin=skin)


def test_per_pair_reach_in_a_small_box_takes_the_brute_force_path():
    """Fewer than 3 cells per dimension (N = 16): the brute-force list honours the reaches too."""
    from jamrepro.geometry.neighbors import cell_counts, pair_list
    p = random_packing(16, 2, 0.86, seed=4)
    skin = 0.3
    rc = 2 * p.radii.max() + skin
    assert np.any(cell_counts(p.box.lengths, 0.0, rc) < 3)
    pi, pj = pair_list(p.positions, p.box.lengths, 0.0, rc, reach=p.radii, skin=skin)
    i, j = np.triu_indices(p.n, 1)
    r = np.linalg.norm(p.box.displacement(p.positions[i], p.positions[j]), axis=1)
    within = r < p.radii[i] + p.radii[j] + skin
    assert set(zip(pi, pj)) == set(zip(i[within], j[within])) and np.sum(within) < np.sum(r < rc)


def test_a_model_whose_reach_disagrees_with_its_cutoff_is_refused():
    """A model derived from SPHERES with a longer range but the spheres' reaches would lose pairs."""
    from dataclasses import replace

    from jamrepro import minimize
    from jamrepro.model.spheres import SPHERES
    longer = replace(SPHERES, name="longer", cutoff=lambda p: 3.0 * float(p.radii.max()))
    with pytest.raises(ValueError, match="reach"):
        minimize(random_packing(32, 2, 0.86, seed=1), model=longer)
    assert minimize(random_packing(32, 2, 0.86, seed=1), model=replace(longer, reach=None)).converged


@nb.njit(cache=True, error_model="numpy")
def _one_loop(x, R, L, tilt, pi, pj, alpha, eps, dreg, f, s):
    """The sphere force kernel as one loop over the pairs with the law at run time (the kernel
    before issue 28), the virial sum S_ab = sum f r n_a n_b into s: the reference the three-pass
    kernels must equal to the bit."""
    f[:] = 0.0
    s[:] = 0.0
    d = x.shape[1]
    dr = np.empty(d)
    triclinic = d == 3 and (tilt[1] != 0.0 or tilt[2] != 0.0)
    e = 0.0
    for k in range(pi.shape[0]):
        i, j = pi[k], pj[k]
        if triclinic:
            r2 = separation2(x, i, j, L, tilt, dr)
        else:
            dy = x[j, 1] - x[i, 1]
            ny = np.rint(dy * (1.0 / L[1]))
            dr[1] = dy - L[1] * ny
            u = x[j, 0] - x[i, 0] - tilt[0] * L[1] * ny
            dr[0] = u - L[0] * np.rint(u * (1.0 / L[0]))
            if d == 3:
                u = x[j, 2] - x[i, 2]
                dr[2] = u - L[2] * np.rint(u * (1.0 / L[2]))
            r2 = 0.0
            for a in range(d):
                r2 += dr[a] * dr[a]
        sig = R[i] + R[j]
        if r2 >= sig * sig:
            continue
        r = np.sqrt(r2)
        delta = 1.0 - r / sig
        e += pair_energy(delta, alpha, eps, dreg)
        fm = pair_force(delta, sig, alpha, eps, dreg) / r
        for a in range(d):
            f[i, a] -= fm * dr[a]
            f[j, a] += fm * dr[a]
            for b in range(a, d):
                s[a, b] += fm * dr[a] * dr[b]
    return e


@pytest.mark.parametrize("dim,cell", [(2, "square"), (2, "sheared"), (3, "cube"), (3, "sheared"), (3, "triclinic")])
@pytest.mark.parametrize("alpha", [2.0, 2.5, 1.5, 3.0])
@pytest.mark.parametrize("dreg", [0.0, 1e-3])
def test_the_three_pass_kernel_gives_the_one_loops_bits(dim, cell, alpha, dreg):
    # energy_forces sums in three passes (separations; |f|/r of every pair, vectorized, and the
    # energy there for the harmonic law; the contacts' sums in pair order), with sigma and eps/sigma
    # per pair and the law's constants folded for alpha = 2, 5/2 (issue 28): one loop with the law
    # at run time must give the same bits
    from jamrepro.model.spheres import SPHERES, energy_forces_virial, pair_terms, sphere_params
    p = random_packing(64, dim, 0.9 if dim == 2 else 0.7, seed=3, alpha=alpha)
    tilt = {"square": (0, 0, 0), "cube": (0, 0, 0), "sheared": (0.13, 0, 0), "triclinic": (0.1, -0.2, 0.15)}[cell]
    p = dataclasses.replace(p, box=Box(p.box.lengths, *tilt[:1 if dim == 2 else 3]))
    prm = sphere_params(p)._replace(dreg=dreg)
    x = np.ascontiguousarray(p.positions)
    pi, pj = pair_list(x, p.box.lengths, prm.tilt, 2 * p.radii.max() + 0.3)
    # a pair exactly at contact (delta = 0) and one a hair inside, of four distinct particles:
    # the edges of the pair test
    k = next(k for k in range(1, pi.size) if len({pi[0], pj[0], pi[k], pj[k]}) == 4)
    for (i, j), r in (((pi[0], pj[0]), p.radii[pi[0]] + p.radii[pj[0]]),
                      ((pi[k], pj[k]), np.nextafter(p.radii[pi[k]] + p.radii[pj[k]], 0.0))):
        x[j] = x[i] + np.eye(dim)[dim - 1] * r
    f, g = np.empty_like(x), np.empty_like(x)
    e = energy_forces(x, prm, pi, pj, f)
    s0 = np.empty((dim, dim))       # its upper triangle
    e0 = _one_loop(x, prm.R, prm.L, prm.tilt, pi, pj, alpha, prm.eps, dreg, g, s0)
    assert e > 0 and np.count_nonzero(f) > 0 and np.all(np.isfinite(f))
    assert e == e0 and np.array_equal(f, g)
    # FIRE's entry, with the per-pair terms made at the list build
    q, h = x.ravel().copy(), np.empty(x.size)
    assert SPHERES.force_kernel(q, (prm, pi, pj, *pair_terms(p, pi, pj)), h) == e
    assert np.array_equal(h.reshape(x.shape), f)
    # a NaN position: the one loop's test lets its pairs through, and so must the three passes
    x5 = x[5, 0]
    x[5, 0] = np.nan
    e, e0 = energy_forces(x, prm, pi, pj, f), _one_loop(x, prm.R, prm.L, prm.tilt, pi, pj, alpha, prm.eps, dreg, g,
                                                       np.empty((dim, dim)))
    assert np.isnan(e) and np.isnan(e0) and np.array_equal(f, g, equal_nan=True) and np.isnan(f).any()
    x[5, 0] = x5
    e = energy_forces(x, prm, pi, pj, f)
    # the virial kernel of the deformable cell (z folded first in 3D): the same forces, energy and
    # virial (in the triclinic cell the two folds agree on these pairs)
    h, s = np.empty_like(x), np.empty((dim, dim))
    assert energy_forces_virial(x, prm.R, prm.L, prm.tilt, alpha, prm.eps, dreg, pi, pj, h, s) == e
    assert np.array_equal(h, f) and np.array_equal(np.triu(s), s0) and np.array_equal(s, s.T)


def test_no_vector_math_library_that_rounds_differently():
    # the kernels' vectorized passes may call pow for an alpha without a fast path; numba's LLVM
    # vectorizes that call only with Intel's SVML (not correctly rounded), which would change bits
    assert not nb.config.USING_SVML


def test_a_regularized_law_above_alpha_three_is_refused():
    # its force (3 - alpha) x + (alpha - 2) x^2 (x = delta/dreg) is attractive at small overlaps and
    # vanishes inside contact, where the three-pass kernel's f != 0 test would differ from one loop
    p = random_packing(16, 2, 0.5, seed=1)
    with pytest.raises(ValueError, match="dreg"):
        dataclasses.replace(p, alpha=3.5, dreg=1e-3)
    assert dataclasses.replace(p, alpha=3.0, dreg=1e-3).dreg == 1e-3
