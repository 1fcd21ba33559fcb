"""A converged packing is a stable minimum (issue 27, part 1): the stability test of
``solvers.stability`` against dense spectra, and a saddle that the old acceptance took for a
jammed packing.

The compressed square lattice of monodisperse discs is an exact stationary point (every force
cancels by symmetry) and a saddle: sliding a row of discs along the row is resisted only by the
pre-stress term -f/r of the bonds across it, which is negative under compression (review
Eq. (11)): rows slid by u_n = u cos(k n) have lambda(k) = -(2 f / r)(1 - cos k), the lowest
-4 f / r at k = pi (alternate rows in opposite directions), once for rows and once for columns.
"""
import dataclasses
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla

from jamrepro.model.box import Box
from jamrepro.model.ellipses import ELLIPSES, random_ellipses
from jamrepro.model.packing import Packing
from jamrepro.observables.contacts import contact_network
from jamrepro.observables.hessian import dynamical_matrix
from jamrepro.protocols.jamming import compress_to
from jamrepro.solvers import stability
from jamrepro.solvers.convergence import Convergence
from jamrepro.solvers.minimize import _relax, minimize, stability_of


def square_lattice(m: int, a: float) -> Packing:
    """m x m monodisperse discs (d = 1) on a square lattice of spacing a < 1 (every bond compressed)."""
    x = np.array([(i * a, j * a) for i in range(m) for j in range(m)], float) + 0.1
    return Packing(x, np.full(m * m, 0.5), Box.cubic(m * a, 2), 2.0)


def _old_acceptance(p):
    """What minimize accepted before the stability test: the relaxation to a stationary point."""
    kw = dict(convergence=Convergence(1e-12, "relative", 10.0), max_steps=100_000, newton=True,
              newton_switch=1e-4, skin=0.3, energy_zero=None, params=None, raise_on_fail=False,
              precondition=None, model=p.model)
    return _relax(p, kw)


def test_the_square_lattice_saddle_has_the_closed_form_negative_modes():
    a = 0.95
    p = square_lattice(8, a)
    st, overlap, _ = stability_of(p.model, p)
    # harmonic bond: f = 1 - a (eps/d), r = a; alternate rows slid in opposite directions stretch
    # every bond across them transversally by 2u: lambda = -4 f / r, twice (rows and columns)
    f_over_r = (1.0 - a) / a
    # every negative mode, counted exactly by inertia: the lattice is separable, D_xx(k) =
    # 2k(1 - cos kx) - (2f/r)(1 - cos ky) (k = 1) and D_yy alike, D_xy = 0
    kk = 2 * np.pi * np.arange(8) / 8
    kx, ky = np.meshgrid(kk, kk)
    closed = 2 * int(np.sum(2 * (1 - np.cos(kx)) - 2 * f_over_r * (1 - np.cos(ky)) < -1e-12))
    assert st.n_negative == closed == 14 and not st.stable
    np.testing.assert_allclose(st.lowest[:2], -4.0 * f_over_r, rtol=1e-10)
    k = 2 * np.pi * 3 / 8                                           # the next row modes, k = 3 pi / 4
    np.testing.assert_allclose(st.lowest[2:6], -2.0 * f_over_r * (1 - np.cos(k)), rtol=1e-10)
    assert overlap == pytest.approx(1.0 - a, rel=1e-12)
    # the kick direction: its largest particle displacement is 1
    assert np.max(np.hypot(st.mode[0::2], st.mode[1::2])) == pytest.approx(1.0, rel=1e-12)


@pytest.mark.parametrize("a", [0.999, 0.95, 0.90])
def test_a_saddle_accepted_before_is_refused_or_left_now(a):
    p = square_lattice(8, a)
    old = _old_acceptance(p)
    assert old.converged and old.jammed and old.fire_steps == 0       # forces vanish by symmetry
    assert not stability_of(p.model, old.packing)[0].stable             # ... at a saddle
    new = minimize(p, raise_on_fail=False)
    assert new.stability_restarts >= 1
    if new.jammed:
        # re-minimized off the saddle into a stable minimum, judged again by a dense spectrum
        assert new.converged and new.stable
        lam = sla.eigvalsh(dynamical_matrix(new.packing).toarray())
        assert np.sum(lam < stability.ZERO_MODE_REL * np.abs(lam).max()) == 2
    else:
        # phi = pi/4 / a^2 < phi_J: off the saddle the lattice relaxes to zero energy
        assert a == 0.999 and new.energy < 1e-20


def test_the_sparse_path_counts_every_negative_mode_of_a_large_saddle():
    """m = 15 (450 dof, the sparse path): 44 negative modes by the closed form, far more than the
    d + 4 eigenvalues Lanczos returns; the inertia count sees all of them."""
    a, m = 0.95, 15
    p = square_lattice(m, a)
    assert 2 * m * m > stability.DENSE_DOF
    st, *_ = stability_of(p.model, p)
    kk = 2 * np.pi * np.arange(m) / m
    kx, ky = np.meshgrid(kk, kk)
    closed = 2 * int(np.sum(2 * (1 - np.cos(kx)) - 2 * (1 - a) / a * (1 - np.cos(ky)) < -1e-12))
    assert st.n_negative == closed == 44 and not st.stable
    np.testing.assert_allclose(st.lowest[:2], -2 * (1 - a) / a * (1 - np.cos(2 * np.pi * 7 / 15)), rtol=1e-10)


def test_the_sparse_lowest_modes_match_the_dense_spectrum(jammed_2d, monkeypatch):
    res = compress_to(jammed_2d, 1e-6)
    assert res.stable and res.stability_restarts == 0
    net = contact_network(res.packing)
    lam = sla.eigvalsh(dynamical_matrix(res.packing, net).toarray())
    monkeypatch.setattr(stability, "DENSE_DOF", 10)           # force the shift-invert path
    st = stability.backbone_stability(res.packing.model, res.packing, net.contacts, net.is_rattler)
    assert st.stable and st.n_negative == 0 and st.n_extra_zero == 0
    k = st.lowest.size
    np.testing.assert_allclose(st.lowest[2:], lam[2:k], rtol=1e-8)
    assert np.all(np.abs(st.lowest[:2]) < st.threshold)
    assert st.lowest_beyond == pytest.approx(lam[2], rel=1e-8)
    assert res.lowest_eigenvalue == pytest.approx(lam[2] / st.threshold, rel=1e-6)


def test_a_zero_mode_the_model_does_not_predict_is_refused():
    """The square lattice at touching (a = 1 - 1e-12, f ~ 1e-12): the rows slide freely in the
    stiffness part (its bonds across a row are normal to the slide), and the pre-stress that makes
    them negative under compression is below the threshold: extra zero modes, no negative one."""
    p = square_lattice(6, 1.0 - 1e-12)
    st, *_ = stability_of(p.model, p)
    assert st.n_negative == 0 and st.n_extra_zero > 0 and not st.stable


def test_ellipses_are_tested_for_positivity_not_for_zero_modes():
    """Discs as ellipses (aspect excess 0): every rotation is an exact zero mode, which the
    ellipse model predicts (quartic_modes); the same state with that rule switched off is refused."""
    res = minimize(random_ellipses(32, 0.90, 0.0, 3))
    assert res.jammed and res.converged and res.stable
    st, *_ = stability_of(ELLIPSES, res.packing)
    n_prime = int((~contact_network(res.packing).is_rattler).sum())
    assert st.n_negative == 0 and st.n_extra_zero >= min(n_prime, st.lowest.size - 2)
    strict = dataclasses.replace(ELLIPSES, quartic_modes=False)
    assert not stability_of(strict, res.packing)[0].stable


def _stored(name):
    d = np.load(Path(__file__).parent / "data" / name)
    L = d["box_length"]
    assert L[0] == L[1]
    return Packing(d["positions"], d["radii"], Box.cubic(float(L[0]), 2), float(d["alpha"]))


def test_a_stored_protocol_saddle_fails_the_old_acceptance_and_passes_the_new():
    """A state the quench-decompress search (Newton-polished, 2D N = 64, seed 9) accepted as jammed:
    residual 1.2e-8 below its float64 target 2.4e-8, one contact short of d(N'-1)+1, and a Hessian
    eigenvalue -8.7e-7 (about -f/r): a saddle at the touching point of the missing contact."""
    p = _stored("saddle_2d_N64_s9.npz")
    old = _old_acceptance(p)
    assert old.converged and old.jammed                                  # accepted before
    net = contact_network(old.packing)
    assert net.n_backbone_contacts < net.isostatic_count                 # hypostatic
    st, *_ = stability_of(p.model, old.packing)
    assert st.n_negative == 1 and st.lowest[0] == pytest.approx(-8.66e-7, rel=1e-2)
    new = minimize(p, raise_on_fail=False)
    assert new.stability_restarts >= 1
    if new.jammed:                                   # a stable minimum, and no longer hypostatic
        assert new.converged and new.stable
        after = contact_network(new.packing)
        assert after.n_backbone_contacts >= after.isostatic_count
    else:                                            # off the saddle the state unjams (phi below its phi_J)
        assert new.energy / p.n < 1e-16
