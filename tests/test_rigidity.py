"""Constraint counting on real packings (observables/rigidity.py, the review's Appendix table):
a lattice in closed form, jammed discs (no floppy mode, isostatic count), hypostatic ellipses
(one self-stress, N(6 - z)/2 - 1 floppy modes that the spectrum shows below a gap)."""
from pathlib import Path

import numpy as np
import pytest

from jamrepro.model.box import Box
from jamrepro.model.ellipses import EllipsePacking
from jamrepro.model.packing import Packing
from jamrepro.observables.contacts import contact_network
from jamrepro.observables.hessian import dynamical_matrix
from jamrepro.observables.rigidity import rigidity_count, rigidity_matrix
from jamrepro.protocols.jamming import random_packing
from jamrepro.solvers.minimize import minimize


def _tensions(p, net):
    """t_c = V'(delta_c) / sigma_c = eps delta^(alpha-1) / sigma_c: the force network in R's row units."""
    c = net.backbone_contacts()
    sigma = c.r / (1.0 - c.delta)
    return p.eps * c.delta ** (p.alpha - 1.0) / sigma


def test_square_lattice_in_closed_form():
    """n x n compressed square lattice: each periodic row of x-bonds is a ring (rank n - 1, one
    sliding mode, one tension loop), so rank = 2n(n - 1), 2n zero modes, 2n self-stresses."""
    n = 4
    g = np.arange(n) * 0.98 + 0.49
    x = np.array([[a, b] for a in g for b in g])
    p = Packing(x, np.full(n * n, 0.5), Box.cubic(0.98 * n, 2))
    rc = rigidity_count(p)
    assert (rc.n_contacts, rc.n_dof, rc.rank) == (2 * n * n, 2 * n * n, 2 * n * (n - 1))
    assert rc.n_self_stress == 2 * n and rc.n_zero == 2 * n and rc.n_floppy == 2 * n - 2
    assert rc.gap > 1e10


def test_jammed_discs_have_no_floppy_mode():
    """A jammed disc packing: only the two translations are zero modes (so N_s = N_c - (2N' - 2) by
    rank-nullity), the rank is read across a clear gap, and the contact forces are a state of
    self-stress (force balance, R^T t = 0)."""
    p = minimize(random_packing(64, 2, 0.86, 3), tol=1e-12).packing
    net = contact_network(p)
    rc = rigidity_count(p, net)
    n_prime = p.n - net.n_rattlers
    assert rc.n_floppy == 0 and rc.n_trivial == 2 and rc.n_dof == 2 * n_prime
    assert rc.gap > 1e8
    t = _tensions(p, net)
    R = rigidity_matrix(p, net)
    assert np.linalg.norm(R.T @ t) < 1e-10 * np.linalg.norm(t)


@pytest.fixture(scope="module")
def ellipses_near_jamming():
    """64 ellipses (aspect 1.3) minimized from a state of the phi_c walk: E/N ~ 6e-11, just above J."""
    d = np.load(Path(__file__).parent / "data" / "ellipses_torque_bound.npz")
    p = EllipsePacking(d["positions"], d["theta"], d["minor"], float(d["aspect_excess"]), Box(d["lengths"]))
    return minimize(p, tol=1e-12).packing


def test_hypostatic_ellipses_count(ellipses_near_jamming):
    """Near jamming the ellipse backbone is hypostatic (z < 6) with exactly one self-stress (its own
    force network, which balances forces and torques); its floppy modes number 3N' - 2 - N_c + 1 =
    N'(6 - z)/2 - 1, and the dynamical matrix has exactly that many non-trivial modes below a gap
    (quartic at P = 0, lifted by the pre-stress; Mailman et al. PRL 102, 255501 (2009))."""
    p = ellipses_near_jamming
    net = contact_network(p)
    rc = rigidity_count(p, net)
    n_prime = p.n - net.n_rattlers
    assert net.z < 6.0
    assert rc.n_self_stress == 1 and rc.gap > 1e8    # so n_floppy = 3N' - 2 - N_c + 1 = N'(6 - z)/2 - 1
    assert rc.n_dof == 3 * n_prime and rc.n_contacts == net.n_backbone_contacts
    t = _tensions(p, net)
    assert np.linalg.norm(rigidity_matrix(p, net).T @ t) < 1e-10 * np.linalg.norm(t)
    w = np.linalg.eigvalsh(dynamical_matrix(p, net).toarray())
    k = rc.n_zero                       # trivial + floppy
    assert w[k] / w[k - 1] > 50.0       # the gap above the quartic modes
    assert np.all(np.abs(w[:2]) < 1e-12 * w[-1]) and w[2] > 1e-12 * w[-1]


def test_ellipse_modes_and_their_rotational_weight(ellipses_near_jamming):
    """The 3N' - 2 modes of the mass-weighted dynamical matrix: rotational weights in [0, 1] summing to
    N' (the orientation entries of a complete orthonormal basis; the two translations carry none);
    the floppy-mode count from the rigidity matrix is the number of modes below the spectral gap, and
    those quartic modes are rotation-dominated (Zeravcic et al. EPL 87, 26001 (2009))."""
    from jamrepro.observables.modes import vibrational_modes
    p = ellipses_near_jamming
    net = contact_network(p)
    m = vibrational_modes(p, net)
    rc = rigidity_count(p, net)
    n_prime = p.n - net.n_rattlers
    assert m.n_zero == 2 and m.omega.size == 3 * n_prime - 2 and m.n_backbone == n_prime
    assert np.all((m.rotational_weight >= 0) & (m.rotational_weight <= 1 + 1e-12))
    assert m.rotational_weight.sum() == pytest.approx(n_prime, rel=1e-10)
    f = rc.n_floppy
    assert m.omega[f] / m.omega[f - 1] > 7.0
    assert np.mean(m.rotational_weight[:f]) > 0.5
