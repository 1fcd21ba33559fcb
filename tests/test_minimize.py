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
                                         q.copy(), 1e9, fire.NO_SHELL, 0.0, 1e-12, -1.0, 100_000, params.array())
    assert status == fire.CONVERGED and fm <= 1e-12
    assert np.max(np.abs(q)) < 1e-11 and steps < 5000


def test_cached_fire_gives_the_generic_kernels_bits():
    """fire.run (the kernel as a first-class function type, cached on disk) against fire_run (the
    kernel as a dispatcher argument, compiled per process): the same steps, to the last bit."""
    from jamrepro.geometry.neighbors import pair_list
    from jamrepro.model.spheres import SPHERES, flat_energy_forces
    p = random_packing(64, 2, 0.86, seed=5, alpha=2.5)
    pi, pj = pair_list(p.positions, p.box.lengths, 0.0, 2 * p.radii.max() + 0.6)
    params = fire.FireParameters()
    out = []
    for runner in (fire.run, fire.fire_run):
        q = p.positions.ravel().copy()
        v, state = fire.new_state(params, q.size)
        res = runner(flat_energy_forces, SPHERES.kernel_args(p, pi, pj), q, v, state, np.ones(q.size), q.size, 2,
                     q.copy(), 1e9, fire.NO_SHELL, 0.0, 1e-10, -1.0, 3000, params.array())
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


def _shell_counted(monkeypatch):
    """Count the shell-list builds of every NeighborList."""
    from jamrepro.geometry import neighbors
    calls = [0]
    build = neighbors.NeighborList.shell

    def counted(self, *a):
        calls[0] += 1
        return build(self, *a)
    monkeypatch.setattr(neighbors.NeighborList, "shell", counted)
    return calls


@pytest.mark.parametrize("dim, phi, alpha", [(2, 0.86, 2.0), (3, 0.66, 2.0), (2, 0.845, 2.5), (3, 0.648, 2.5)])
def test_the_shell_list_gives_the_pair_lists_bits(dim, phi, alpha, monkeypatch):
    """FIRE over the shell list (refreshed each time a particle moved SHELL_WIDTH / 2) against FIRE over
    the whole 0.3-skin list: the same minimum, the same steps, to the last bit."""
    from jamrepro.solvers import minimize as mz
    calls = _shell_counted(monkeypatch)
    out = []
    for shell in (mz.SHELL_WIDTH, np.inf):       # SHELL_WIDTH >= skin: no shell list
        monkeypatch.setattr(mz, "SHELL_WIDTH", shell)
        calls[0] = 0
        r = minimize(random_packing(128, dim, phi, seed=3, alpha=alpha), raise_on_fail=False)
        out.append((r, calls[0]))
    (a, shells), (b, none) = out
    assert shells > 10 and none == 0
    assert a.converged and a.jammed and a.fire_steps == b.fire_steps and a.newton_steps == b.newton_steps
    assert a.energy == b.energy and np.array_equal(a.packing.positions, b.packing.positions)


def test_no_shell_list_where_the_kernel_keeps_per_pair_state(monkeypatch):
    """Ellipses carry a per-pair warm start in their kernel arguments, reset at every FIRE call:
    splitting FIRE at shell refreshes changes their bits (3585 against 3542 steps for this
    start), so their model leaves the shell off, and it is never built for them."""
    from jamrepro.model.ellipses import ELLIPSES, random_ellipses
    from jamrepro.model.spheres import SPHERES, blocked_spheres
    calls = _shell_counted(monkeypatch)
    # nor where the kernel splits the pair array into fixed blocks (a shorter list regroups the sums)
    assert SPHERES.shell_list and not ELLIPSES.shell_list and not blocked_spheres(2).shell_list
    r = minimize(random_ellipses(64, 0.88, 0.2, seed=2), raise_on_fail=False)
    assert r.converged and calls[0] == 0


def test_a_shell_holds_the_lists_pairs_within_its_width_in_their_order():
    from jamrepro.geometry.neighbors import NeighborList
    p = random_packing(200, 2, 0.84, seed=1)
    nl = NeighborList(2 * p.radii.max(), 0.3, p.radii)
    pi, pj = nl.build(p.positions, p.box.lengths, 0.05)
    si, sj = nl.shell(p.positions, p.box.lengths, 0.05, 0.02)
    from jamrepro.model.box import separation2
    tilt = np.array([0.05, 0.0, 0.0])
    r2 = np.array([separation2(p.positions, i, j, p.box.lengths, tilt, np.empty(2)) for i, j in zip(pi, pj)])
    keep = r2 < (p.radii[pi] + p.radii[pj] + 0.02) ** 2
    assert 0 < keep.sum() < pi.size
    assert np.array_equal(si, pi[keep]) and np.array_equal(sj, pj[keep])
    with pytest.raises(ValueError, match="width"):
        nl.shell(p.positions, p.box.lengths, 0.05, 0.5)


def test_the_creep_cutoff_projects_the_residuals_decay():
    from jamrepro.solvers.minimize import CHUNK, CreepCutoff
    cut = CreepCutoff(window=20_000, margin=2.0)
    steps = list(range(CHUNK, 30_001, CHUNK))
    # exp(-s / 2000): 1e-10 within a few thousand more steps
    assert not cut.creeping(steps, [np.exp(-s / 2000) for s in steps], 1e-10, 200_000)
    # a factor 2 per 20 000 steps from 1e-6: 1e-10 needs 2.7e5 steps, more than 2 x 1e5 left
    slow = [1e-6 * 2.0 ** (-(s - steps[-1]) / 20_000) for s in steps]
    assert cut.creeping(steps, slow, 1e-10, 100_000)
    assert not cut.creeping(steps, slow, 1e-10, 200_000)
    assert cut.creeping(steps, [1e-7] * len(steps), 1e-10, 10 ** 9)          # no decay at all
    assert not cut.creeping(steps[:3], [1e-7] * 3, 1e-10, 10)                 # before the window
    assert not cut.creeping(steps, [1e-7] * len(steps), 1e-6, 10)              # already there
    with pytest.raises(ValueError, match="window"):
        CreepCutoff(window=CHUNK)
    with pytest.raises(ValueError, match="margin"):
        CreepCutoff(margin=1.0)


def test_a_shadow_cutoff_keeps_the_bits_and_an_active_one_stops_there():
    from jamrepro.solvers.minimize import CreepCutoff
    p = random_packing(256, 2, 0.845, seed=3, alpha=2.5)      # ~31 000 FIRE steps to converge
    kw = dict(raise_on_fail=False, max_steps=30_000)
    plain = minimize(p, **kw)
    shadow = minimize(p, creep=CreepCutoff(15_000, 2.0, shadow=True), **kw)
    on = minimize(p, creep=CreepCutoff(15_000, 2.0), **kw)
    assert not plain.converged and plain.fire_steps == 30_000 and plain.creep_step is None
    assert shadow.creep_step is not None and np.array_equal(shadow.packing.positions, plain.packing.positions)
    assert shadow.fire_steps == plain.fire_steps
    assert not on.converged and on.fire_steps == on.creep_step == shadow.creep_step < 30_000
    assert "creep cutoff" in on.message
