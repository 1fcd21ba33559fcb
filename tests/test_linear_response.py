"""Linear response: dynamical matrix of the backbone, modes and D(omega), moduli, P(alpha).

Closed forms (triangular lattice), finite-strain validation of the moduli (residuals fall as
strain^2 for the stress and strain^3 for the energy), exact zero-mode counts, and the omega*
rule on a density of states with a known crossover.
"""
import math
from dataclasses import replace

import numpy as np
import pytest

from jamrepro.model.box import Box
from jamrepro.model.packing import Packing
from jamrepro.observables.contacts import contact_network
from jamrepro.observables.hessian import dynamical_matrix, zero_mode_count
from jamrepro.observables.moduli import elastic_moduli, strain_directions, strain_responses
from jamrepro.observables.modes import (density_of_states, log_bins, omega_star, participation_ratio,
                                        vibrational_modes)
from jamrepro.observables.nonaffine import contact_displacements
from jamrepro.observables.stress import stress_tensor
from jamrepro.protocols.jamming import compress_to, find_phi_c, random_packing
from jamrepro.solvers.minimize import minimize

from conftest import energy_and_forces


def _triangular(nx, ny, a, alpha=2.0):
    pts = [((i + 0.5 * (j % 2)) * a, j * a * math.sqrt(3) / 2) for j in range(ny) for i in range(nx)]
    box = Box(np.array([nx * a, ny * a * math.sqrt(3) / 2]))
    return Packing(np.array(pts), np.full(nx * ny, 0.5), box, alpha)


@pytest.mark.parametrize("alpha", [2.0, 2.5])
def test_triangular_lattice_moduli_closed_form(alpha):
    """Every particle is a centre of inversion, so the response is affine (Xi = 0) and
    K = (sqrt3/2)(k + f/a), G = (sqrt3/4)(k - 3 f/a) for bond stiffness k and force f."""
    a = 0.97
    p = _triangular(8, 8, a, alpha)
    delta = 1 - a
    k, f = (alpha - 1) * delta ** (alpha - 2), delta ** (alpha - 1)
    resp = strain_responses(p)
    m = elastic_moduli(p, responses=resp)
    assert m["K"] == pytest.approx(math.sqrt(3) / 2 * (k + f / a), rel=1e-12)
    assert m["G"] == pytest.approx(math.sqrt(3) / 4 * (k - 3 * f / a), rel=1e-12)
    assert m["K"] == pytest.approx(m["K_affine"], rel=1e-12) and m["G"] == pytest.approx(m["G_affine"], rel=1e-12)
    for r in resp.values():
        assert np.abs(r.xi).max() < 1e-13 and np.abs(r.u).max() < 1e-10
    # affine compression: every contact approaches by r per unit strain, alpha_ij = pi
    net = contact_network(p)
    c = contact_displacements(p, net, resp["compression"], sign=-1.0)
    assert np.allclose(c.u_par, -a, rtol=1e-12) and np.abs(c.u_perp).max() < 1e-12
    assert np.allclose(c.angle, np.pi)


def test_strain_directions():
    assert sorted(strain_directions(2)) == ["compression", "shear_xy", "shear_yx"]
    assert len(strain_directions(3)) == 7
    with pytest.raises(ValueError, match="dim"):
        strain_directions(4)


@pytest.fixture(scope="module", params=[2.0, 2.5], ids=["harmonic", "hertz"])
def packing_2d(request):
    jam = find_phi_c(random_packing(32, 2, 0.86, 3, alpha=request.param), "quench_decompress")
    return compress_to(jam, 5e-2, tol=1e-14).packing


def _relaxed(q):
    r = minimize(q, tol=1e-14)
    return r, contact_network(r.packing)


def test_shear_modulus_against_finite_strain(packing_2d):
    """Box shear gamma, re-minimized: sigma_xy - G gamma ~ gamma^2 and E - E' gamma - G V gamma^2/2 ~ gamma^3."""
    p = packing_2d
    net = contact_network(p)
    G = strain_responses(p, net=net)["shear_xy"].relaxed
    s0, e0, V = stress_tensor(p, net), energy_and_forces(p)[0], p.box.volume
    res_s, res_e = [], []
    for g in (2e-4, 1e-4, 5e-5):
        x = p.positions.copy()
        x[:, 0] += g * x[:, 1]
        r, n2 = _relaxed(replace(p, positions=x, box=p.box.with_shear(g)))
        assert n2.i.size == net.i.size, "contact network changed: strain too large for a linear test"
        s = stress_tensor(r.packing, n2)
        res_s.append(abs(-(s[0, 1] - s0[0, 1]) - G * g))
        res_e.append(abs(r.energy - e0 + s0[0, 1] * V * g - 0.5 * V * G * g * g))
    assert res_s[0] < 1e-2 * G * 2e-4                       # the linear term dominates
    for a, b in zip(res_s, res_s[1:]):
        assert 3.5 < a / b < 4.5
    for a, b in zip(res_e, res_e[1:]):
        assert 7.0 < a / b < 9.0


def test_bulk_modulus_against_finite_strain(packing_2d):
    """Dilation (1+s): P - P0 + K d s ~ s^2 and the energy to second order ~ s^3."""
    p = packing_2d
    m = elastic_moduli(p)
    d, V, e0 = p.dim, p.box.volume, energy_and_forces(p)[0]
    e2 = V * (d * d * m["K"] - d * (d - 1) * m["P"])
    res_p, res_e = [], []
    for s in (2e-4, 1e-4, 5e-5):
        r, _ = _relaxed(replace(p, positions=p.positions * (1 + s), box=p.box.scaled(1 + s)))
        res_p.append(abs(r.pressure - m["P"] + m["K"] * d * s))
        res_e.append(abs(r.energy - e0 + m["P"] * d * V * s - 0.5 * e2 * s * s))
    for a, b in zip(res_p, res_p[1:]):
        assert 3.5 < a / b < 4.5
    for a, b in zip(res_e, res_e[1:]):
        assert 7.0 < a / b < 9.0


def test_backbone_drops_rattler_contacts():
    """A Hertzian rattler touching the backbone at a float64-floor overlap must not tie the
    backbone to it: rows of the backbone matrix still sum to zero, translations stay zero modes."""
    p0 = _triangular(6, 6, 0.97, alpha=2.5)
    x = np.vstack([p0.positions, p0.positions[0] + [0.0, 0.0]])
    # a small rattler in the hole above particle 0, touching it at overlap 1e-12
    hole = p0.positions[0] + np.array([0.5, math.sqrt(3) / 6]) * 0.97
    gap_dir = (p0.positions[0] - hole) / np.linalg.norm(p0.positions[0] - hole)
    r_small = np.linalg.norm(p0.positions[0] - hole) - 0.5
    x[-1] = hole + gap_dir * (1e-12 * (0.5 + r_small))
    p = Packing(x, np.append(p0.radii, r_small), p0.box, 2.5)
    net = contact_network(p)
    assert net.is_rattler[-1] and not net.is_rattler[:-1].any() and net.i.size > net.n_backbone_contacts
    H = dynamical_matrix(p, net).toarray()
    assert np.abs(H.sum(axis=1)).max() < 1e-14 * np.abs(H).max()
    ev = np.linalg.eigvalsh(H)
    assert zero_mode_count(ev, 1e-12) == 2


def test_modes_dense_and_shift_invert_agree(jammed_2d):
    p = compress_to(jammed_2d, 1e-4).packing
    dense = vibrational_modes(p)
    assert dense.n_zero == 2 and dense.complete
    assert dense.omega.size == 2 * dense.n_backbone - 2
    low = vibrational_modes(p, n_low=12)
    assert np.allclose(low.omega, dense.omega[:12], rtol=1e-8)
    assert np.allclose(low.participation, dense.participation[:12], rtol=1e-6)
    assert np.all((dense.participation > 0) & (dense.participation <= 1 + 1e-12))


def test_participation_ratio_limits():
    n, d = 50, 2
    ext = np.tile([1.0, 0.0], n)[:, None]                 # every particle moves equally: P = 1
    loc = np.zeros((n * d, 1))
    loc[7, 0] = 1.0                                      # one particle: P = 1/N
    assert participation_ratio(ext, d)[0] == pytest.approx(1.0)
    assert participation_ratio(loc, d)[0] == pytest.approx(1.0 / n)


def test_omega_star_of_a_known_crossover():
    """D = (omega/w0)^2 below w0, flat above (to 1): D is half its plateau at w0 / sqrt(2)."""
    edges = log_bins(1e-3, 1.0, 60)
    w0 = 0.02
    rng = np.random.default_rng(0)
    # sample modes from that density: inverse CDF on [0, 1]
    norm = w0 / 3 + (1.0 - w0)
    u = rng.random(2_000_000) * norm
    w = np.where(u < w0 / 3, w0 * (3 * u / w0) ** (1 / 3), u - w0 / 3 + w0)
    D = density_of_states([w], edges)
    assert omega_star(edges, D) == pytest.approx(w0 / math.sqrt(2), rel=0.03)
    # a single isolated soft mode far below omega* does not move it
    D2 = density_of_states([np.append(w, 1.1e-3)], edges)
    assert omega_star(edges, D2) == pytest.approx(omega_star(edges, D), rel=1e-3)


def test_bad_input_raises(jammed_2d):
    p = jammed_2d.result.packing
    with pytest.raises(ValueError, match="strain"):
        strain_responses(p, {"bad": np.eye(3)})
    with pytest.raises(ValueError, match="omega_min"):
        log_bins(0.0, 1.0)
    with pytest.raises(ValueError, match="fraction"):
        omega_star(np.array([1.0, 2.0, 3.0]), np.array([1.0, 1.0]), 1.5)
    with pytest.raises(ValueError, match="n_low"):
        vibrational_modes(p, n_low=0)
    with pytest.raises(ValueError, match="sign"):
        contact_displacements(p, contact_network(p), strain_responses(p)["compression"], sign=2.0)
    gas = random_packing(32, 2, 0.3, 0)
    with pytest.raises(ValueError, match="rattlers"):
        elastic_moduli(minimize(gas).packing)
