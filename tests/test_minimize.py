"""Solvers: FIRE + Newton convergence to the float64 floor, isostatic counts, failure modes."""
import numba as nb
import numpy as np
import pytest

from jamrepro.observables.contacts import contact_network
from jamrepro.protocols.jamming import compress_to, random_packing
from jamrepro.solvers import fire
from jamrepro.solvers.minimize import NotConvergedError, minimize

FLOOR_FACTOR = 10.0   # the minimizer's default: converge to max(tol, 10 x float64 floor)


@pytest.mark.parametrize("which", ["jammed_2d", "jammed_3d"])
def test_delta_phi_1e6_reaches_floor_and_is_isostatic(which, request):
    jam = request.getfixturevalue(which)
    res = compress_to(jam, 1e-6)
    p = res.packing
    assert res.converged and res.jammed
    # the residual sits within the stated factor of its own float64 floor estimate
    assert res.residual <= FLOOR_FACTOR * res.floor
    assert 1e-9 < res.floor < 1e-7          # eps L / <sigma delta> at delta phi = 1e-6
    net = contact_network(p)
    n_prime = p.n - net.n_rattlers
    iso = p.dim * (n_prime - 1) + 1
    assert net.n_backbone_contacts >= iso                   # rigid
    assert net.n_backbone_contacts - iso <= 4               # and within a few contacts of isostatic
    assert net.z == pytest.approx(2 * p.dim, abs=0.05)


def test_delta_phi_1e2_residual_1e12_3d(jammed_3d):
    res = compress_to(jammed_3d, 1e-2)
    assert res.residual <= 1e-12


def test_delta_phi_1e2_residual_2d_at_floor(jammed_2d):
    """2D N=256 (L = 18.7): the float64 floor estimate at delta phi = 1e-2 is ~9e-13, so
    1e-12 is at the floor; the residual must reach the floor within the stated factor."""
    res = compress_to(jammed_2d, 1e-2)
    assert 5e-13 < res.floor < 1.5e-12
    assert res.residual <= max(1e-12, FLOOR_FACTOR * res.floor)


def test_absolute_criterion():
    p = random_packing(128, 2, 0.86, seed=2)
    res = minimize(p, tol=1e-12, criterion="absolute")
    assert res.converged and res.fmax < 1e-12


def test_iteration_limit_raises_or_flags():
    p = random_packing(64, 2, 0.86, seed=3)
    with pytest.raises(NotConvergedError, match="max_steps"):
        minimize(p, max_steps=50)
    res = minimize(p, max_steps=50, raise_on_fail=False)
    assert not res.converged and res.fire_steps == 50


def test_unjammed_state_relaxes_to_zero_energy():
    res = minimize(random_packing(128, 2, 0.5, seed=4))
    assert res.converged and not res.jammed
    assert res.energy / 128 < 0.5 * 1e-22
    net = contact_network(res.packing)
    assert net.z == 0.0 and net.n_rattlers == 128


def test_same_seed_same_positions_bitwise():
    a = minimize(random_packing(128, 3, 0.66, seed=11)).packing.positions
    b = minimize(random_packing(128, 3, 0.66, seed=11)).packing.positions
    assert np.array_equal(a, b)
    c = minimize(random_packing(128, 3, 0.66, seed=12)).packing.positions
    assert not np.array_equal(a, c)


@nb.njit
def _quadratic_forces(q, args, f):
    """E = sum_k c_k q_k^2 / 2: a generic force callback with no particles at all."""
    c = args[0]
    e = 0.0
    for k in range(q.shape[0]):
        f[k] = -c[k] * q[k]
        e += 0.5 * c[k] * q[k] * q[k]
    return e


def test_fire_kernel_is_generic_over_degrees_of_freedom():
    """FIRE only sees flat coordinates and a force callback (rotations/orientations plug in)."""
    c = np.linspace(0.1, 2.0, 12)
    q = np.ones(12)
    params = fire.FireParameters(dt=0.1)
    v, state = fire.new_state(params, 12)
    status, e, fm, steps = fire.fire_run(_quadratic_forces, (c,), q, v, state, np.ones(12), 6, 2,
                                         q.copy(), 1e9, 1e-12, -1.0, 100_000, params.array())
    assert status == fire.CONVERGED and fm <= 1e-12
    assert np.max(np.abs(q)) < 1e-11 and steps < 5000


def test_cached_fire_gives_the_generic_kernels_bits():
    """fire.run (the kernel as a first-class function type, cached on disk) against fire_run (the
    kernel as a dispatcher argument, compiled per process): the same steps, to the last bit."""
    from jamrepro.geometry.neighbors import pair_list
    from jamrepro.model.spheres import flat_energy_forces, sphere_params
    p = random_packing(64, 2, 0.86, seed=5, alpha=2.5)
    pi, pj = pair_list(p.positions, p.box.lengths, 0.0, 2 * p.radii.max() + 0.6)
    params = fire.FireParameters()
    out = []
    for runner in (fire.run, fire.fire_run):
        q = p.positions.ravel().copy()
        v, state = fire.new_state(params, q.size)
        res = runner(flat_energy_forces, (sphere_params(p), pi, pj), q, v, state, np.ones(q.size), q.size, 2,
                     q.copy(), 1e9, 1e-10, -1.0, 3000, params.array())
        out.append((res, q, v, state))
    (r1, q1, v1, s1), (r2, q2, v2, s2) = out
    assert r1 == r2 and r1[3] > 100
    assert np.array_equal(q1, q2) and np.array_equal(v1, v2) and np.array_equal(s1, s2)
    key = next(k for k in fire._COMPILED if k[0] is flat_energy_forces)
    assert fire._COMPILED[key] is not fire.fire_run          # the typed, cacheable path was taken


def test_a_newton_step_that_removes_every_overlap_leaves_the_state_unjammed():
    # 2D N = 64, seed 37, Delta phi = 1e-2 with descent first: FIRE ends near zero energy and the
    # Newton polish lands where no overlap is left (E = 0 exactly); that state was once reported
    # converged *and jammed* (found by benchmarks/equivalence.py: z = 0 at a jammed rung)
    from jamrepro.protocols.ensembles import EnsembleSpec
    from jamrepro.protocols.jamming import find_phi_c
    spec = EnsembleSpec(64, 2, (37,), protocol="phi_c")
    jam = find_phi_c(spec.start(37), spec.phi_c_protocol, band=spec.energy_band, tol=spec.tol)
    res = minimize(jam.result.packing.scaled_to(jam.phi_c + 1e-2), descent_first=True)
    assert res.newton_steps >= 1 and res.energy == 0.0
    assert res.converged and not res.jammed
    # without descent first the same rung stays jammed, with its overlaps
    plain = minimize(jam.result.packing.scaled_to(jam.phi_c + 1e-2))
    assert plain.jammed and plain.energy > 0
