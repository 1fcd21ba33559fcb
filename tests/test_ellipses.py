"""Soft 2D ellipses through the model seam (model/ellipses.py): forces and torques against finite
differences, the assembled Hessian, the virial, the unchanged minimizer, and the disc limit."""
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from jamrepro.geometry.contacts import find_contacts
from jamrepro.geometry.neighbors import NeighborList
from jamrepro.model.box import Box
from jamrepro.model.ellipses import ELLIPSES, EllipsePacking, contacts, ellipse_params, random_ellipses
from jamrepro.model.particle_model import assemble_hessian
from jamrepro.model.packing import Packing
from jamrepro.model.spheres import SPHERES
from jamrepro.protocols.jamming import random_packing
from jamrepro.solvers.minimize import minimize


def _pairs(p, skin=0.3):
    nl = NeighborList(ELLIPSES.cutoff(p), skin, ELLIPSES.reach(p))
    return nl.build(p.positions, p.box.lengths, p.box.tilt)


def _energy(p, q, pi, pj):
    g = np.zeros_like(q)
    return ELLIPSES.force_kernel(q, ELLIPSES.kernel_args(p, pi, pj), g), g


@pytest.fixture(scope="module")
def dense():
    """16 overlapping ellipses (aspect 1.4) in a sheared box: many contacts, all orientations."""
    p = random_ellipses(16, 0.95, 0.4, seed=3)
    return replace(p, box=Box(p.box.lengths, shear=0.13))


@pytest.fixture(scope="module")
def minimized():
    p = random_ellipses(40, 0.92, 0.3, seed=5)
    return minimize(p, tol=1e-12)


def test_forces_and_torques_are_minus_the_gradient(dense):
    """g = -dE/dq for centres and orientations (fourth-order central differences), sheared box."""
    p = dense
    q = ELLIPSES.coordinates(p)
    pi, pj = _pairs(p)
    e, g = _energy(p, q, pi, pj)
    assert e > 0
    h = 1e-4
    num = np.zeros_like(q)
    for k in range(q.size):
        d = np.zeros_like(q)
        d[k] = h
        ek = [_energy(p, q + m * d, pi, pj)[0] for m in (2, 1, -1, -2)]
        num[k] = -(-ek[0] + 8 * ek[1] - 8 * ek[2] + ek[3]) / (12 * h)
    np.testing.assert_allclose(g, num, atol=1e-8 * np.abs(g).max())
    assert np.abs(g[2 * p.n:]).max() > 1e-3          # torques are there


def test_hessian_against_finite_differences_of_forces(dense):
    """The assembled 3N x 3N Hessian (complex-step pair blocks) equals -d g/dq by central differences."""
    p = dense
    q = ELLIPSES.coordinates(p)
    pi, pj = _pairs(p)
    c = find_contacts(ELLIPSES, p, q, pi, pj)
    layout = ELLIPSES.layout(p)
    H = assemble_hessian(layout, c.i, c.j, ELLIPSES.contact_blocks(p, c)).toarray()
    h = 1e-6
    num = np.zeros_like(H)
    for k in range(q.size):
        d = np.zeros_like(q)
        d[k] = h
        num[:, k] = -(_energy(p, q + d, pi, pj)[1] - _energy(p, q - d, pi, pj)[1]) / (2 * h)
    np.testing.assert_allclose(H, num, atol=1e-7 * np.abs(H).max())
    np.testing.assert_allclose(H, H.T, rtol=0, atol=1e-14 * np.abs(H).max())   # summation order only


def test_contact_record(dense):
    """|f| from the contact record alone equals the kernel's, normals are unit and along the force,
    and the normal is off the centre line (an ellipse property)."""
    p = dense
    q = ELLIPSES.coordinates(p)
    pi, pj = _pairs(p)
    c = find_contacts(ELLIPSES, p, q, pi, pj)
    fm = contacts(q, ellipse_params(p), pi, pj)[6]
    np.testing.assert_allclose(ELLIPSES.contact_force(p, c), fm, rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(c.normal, axis=1), 1.0, rtol=1e-14)
    cos = np.einsum("ca,ca->c", c.normal, c.branch) / c.r
    assert np.all(cos > 0) and cos.min() < 0.999


def test_virial_is_minus_the_strain_derivative(dense):
    """dE/ds of an affine map (orientations fixed): dilation gives -tr S, x -> x + g y gives -S_yx."""
    p = dense
    pi, pj = _pairs(p)
    q = ELLIPSES.coordinates(p)
    c = find_contacts(ELLIPSES, p, q, pi, pj)
    S = ELLIPSES.stress_sum(p, c)

    def E(s, shear):
        F = np.array([[1 + s, shear], [0.0, 1 + s]])
        box = Box(p.box.lengths * (1 + s), shear=(p.box.tilt[0] * (1 + s) + shear) / (1 + s))
        st = replace(p, positions=p.positions @ F.T, box=box)
        return _energy(st, ELLIPSES.coordinates(st), pi, pj)[0]

    h = 1e-6
    assert (E(h, 0) - E(-h, 0)) / (2 * h) == pytest.approx(-np.trace(S), rel=1e-7)
    assert (E(0, h) - E(0, -h)) / (2 * h) == pytest.approx(-S[1, 0], rel=1e-6, abs=1e-9)


def test_minimizer_converges_through_the_seam(minimized):
    """FIRE with rotations and the Newton polish reach the force-and-torque target; the Hessian at the
    minimum is positive semi-definite, and the backbone's has exactly the two translation zero modes."""
    r = minimized
    assert r.converged and r.jammed and r.residual <= r.target
    assert r.newton_steps > 0
    p = r.packing
    q = ELLIPSES.coordinates(p)
    pi, pj = _pairs(p)
    c = find_contacts(ELLIPSES, p, q, pi, pj)
    H = assemble_hessian(ELLIPSES.layout(p), c.i, c.j, ELLIPSES.contact_blocks(p, c)).toarray()
    w = np.linalg.eigvalsh(H)
    assert w.min() > -1e-10 * w.max()
    from jamrepro.observables.hessian import dynamical_matrix
    from jamrepro.observables.contacts import contact_network
    wb = np.linalg.eigvalsh(dynamical_matrix(p, contact_network(p)).toarray())   # the backbone
    assert np.sum(np.abs(wb) < 1e-10 * wb.max()) == 2
    S = ELLIPSES.stress_sum(p, c)
    assert abs(S[0, 1] - S[1, 0]) < 1e-9 * np.trace(S)        # no net torque at equilibrium


def test_near_spherical_ellipses_are_discs():
    """Aspect 1 + 1e-6 on a minimized disc packing.  At the disc minimum's centres: every disc contact
    is an ellipse contact (an ellipse contains its disc of radius b), the energy exceeds the disc's by
    at most eps_a sum_c delta_c (each overlap grows by at most eps_a), and the translational block of
    the Hessian has the disc spectrum to 3 eps_a of its top (first order).  Minimized from there, the ellipses converge
    with the same bound on the energy and the same contacts but those within 100 eps_a of opening."""
    ea = 1e-6
    rd = minimize(random_packing(40, 2, 0.92, 11), tol=1e-12)
    pd = rd.packing
    ell = EllipsePacking(pd.positions, np.random.default_rng(1).uniform(0, np.pi, pd.n), pd.radii, ea, pd.box)
    nl = NeighborList(SPHERES.cutoff(pd), 0.3, SPHERES.reach(pd))
    cd = find_contacts(SPHERES, pd, pd.positions.ravel(), *nl.build(pd.positions, pd.box.lengths, pd.box.tilt))
    pi, pj = _pairs(ell)
    ce = find_contacts(ELLIPSES, ell, ELLIPSES.coordinates(ell), pi, pj)
    assert set(zip(cd.i, cd.j)) <= set(zip(ce.i, ce.j))
    e_fixed = _energy(ell, ELLIPSES.coordinates(ell), pi, pj)[0]
    assert 0.0 <= e_fixed - rd.energy <= 1.01 * ea * np.sum(cd.delta)
    He = assemble_hessian(ELLIPSES.layout(ell), ce.i, ce.j, ELLIPSES.contact_blocks(ell, ce)).toarray()
    Hd = assemble_hessian(SPHERES.layout(pd), cd.i, cd.j, SPHERES.contact_blocks(pd, cd)).toarray()
    n = pd.n
    wd = np.linalg.eigvalsh(Hd)
    # k = eps/sigma^2 with sigma grown by at most a factor 1 + eps_a: 2 eps_a, plus eps_a in the tension
    np.testing.assert_allclose(np.linalg.eigvalsh(He[:2 * n, :2 * n]), wd, atol=3 * ea * wd.max())
    assert np.abs(He[2 * n:, :]).max() < 1e-5 * wd.max()       # turning a near-disc costs ~ eps_a: nothing

    re = minimize(ell, tol=1e-12)
    assert re.converged and 0.0 <= re.energy - rd.energy <= 1.01 * ea * np.sum(cd.delta)
    pe = re.packing
    cm = find_contacts(ELLIPSES, pe, ELLIPSES.coordinates(pe), *_pairs(pe))
    strong = lambda c: set(zip(c.i[c.delta > 100 * ea], c.j[c.delta > 100 * ea]))
    assert strong(cd) <= set(zip(cm.i, cm.j)) and strong(cm) <= set(zip(cd.i, cd.j))
    assert len(strong(cd)) > 0.9 * cd.size


def test_state_validation():
    b = np.full(4, 0.5)
    x = np.random.default_rng(0).uniform(0, 6, (4, 2))
    with pytest.raises(ValueError, match="aspect_excess"):
        EllipsePacking(x, np.zeros(4), b, -0.1, Box.cubic(6.0, 2))
    with pytest.raises(ValueError, match="2D"):
        EllipsePacking(np.zeros((4, 3)), np.zeros(4), b, 0.1, Box.cubic(6.0, 3))
    with pytest.raises(ValueError, match="theta and minor"):
        EllipsePacking(x, np.zeros(3), b, 0.1, Box.cubic(6.0, 2))
    with pytest.raises(ValueError, match="box lengths"):
        EllipsePacking(x, np.zeros(4), b, 2.0, Box.cubic(4.0, 2))


def test_fire_alone_reaches_the_combined_force_and_torque_target():
    """A state of the phi_c walk near the band (N = 64, aspect 1.3), FIRE alone: it once stopped 1.2e-14
    above target forever, since FIRE judged forces and torques apart (max |f|, max |tau|/l) while the
    residual combines them per particle.  FIRE now aims sqrt 2 lower (with the lam warm start this
    state no longer sits on that edge; the exit itself is tested below)."""
    d = np.load(Path(__file__).parent / "data" / "ellipses_torque_bound.npz")
    p = EllipsePacking(d["positions"], d["theta"], d["minor"], float(d["aspect_excess"]), Box(d["lengths"]))
    r = minimize(p, tol=1e-12, energy_zero=1e-16, newton=False)
    assert r.converged and r.residual <= r.target


def test_phi_c_walk_with_rotations():
    """O'Hern's walk runs unchanged on ellipses (with the Newton polish, the default for oriented
    particles): the band packing is hypostatic, z < 6 (Donev et al. Science 303, 990 (2004)), and
    jams denser than the discs of the same sizes and start (the cusp of phi_J; Delaney 2005); the
    pressure protocol lands on its targets."""
    from jamrepro.observables.contacts import contact_network
    from jamrepro.protocols.jamming import find_phi_c
    start = random_ellipses(32, 0.80, 0.3, seed=1)
    jam = find_phi_c(start)
    assert jam.in_band and jam.newton_steps > 0
    net = contact_network(jam.result.packing)
    assert 4.0 < net.z < 6.0
    disc = find_phi_c(Packing(start.positions, start.minor, start.box))
    assert jam.phi_c > disc.phi_c + 0.02
    from jamrepro.protocols.jamming import at_pressure
    for target in (1e-5, 1e-3):                       # the pressure protocol on ellipses
        r = at_pressure(jam, target)
        assert r.converged and r.pressure == pytest.approx(target, rel=1e-3)


def test_a_minimization_that_stops_moving_ends_flagged(monkeypatch):
    """FIRE converged by its own measure while the residual stays above target and nothing else moves
    the state (here: the target made unreachable): the run must end, flagged not converged, not loop."""
    import jamrepro.solvers.minimize as mz
    from jamrepro.solvers.convergence import Convergence
    monkeypatch.setattr(Convergence, "done", lambda *a, **k: False)
    p = random_ellipses(16, 0.9, 0.2, seed=2)
    r = mz.minimize(p, tol=1e-12, newton=False, raise_on_fail=False)
    assert not r.converged and "stopped moving" in r.message
    with pytest.raises(mz.NotConvergedError):
        mz.minimize(p, tol=1e-12, newton=False)


def test_warm_started_lambda_gives_the_cold_start_forces(dense):
    """The force kernel warm-starts each pair's lam* from its last value: after a move the forces equal
    a cold start's to rounding, and the stored lam* are the maximizers of the new geometry."""
    p = dense
    q = ELLIPSES.coordinates(p)
    pi, pj = _pairs(p)
    args = ELLIPSES.kernel_args(p, pi, pj)
    g = np.zeros_like(q)
    ELLIPSES.force_kernel(q, args, g)                       # fills lam
    lam_before = args[3].copy()
    q2 = q + np.random.default_rng(4).normal(0.0, 1e-3, q.size)
    e_warm = ELLIPSES.force_kernel(q2, args, g)
    e_cold, g_cold = _energy(p, q2, pi, pj)
    assert e_warm == pytest.approx(e_cold, rel=1e-13)
    np.testing.assert_allclose(g, g_cold, rtol=0, atol=1e-13 * np.abs(g_cold).max())
    touched = (lam_before > 0) & (lam_before < 1)
    assert touched.sum() > 10 and np.any(args[3][touched] != lam_before[touched])


def test_shape_matrices_once_per_particle_give_the_pair_loops_bits(dense):
    """The force kernel makes each particle's shape matrix once per call, not twice per pair: the
    energy, forces, torques and warm-started lam* equal, to the last bit, those of the pair loop
    that made them per pair (``pair_energy_gradient``), cold and warm, sheared box, alpha = 2 and
    5/2, along random moves that make and break contacts."""
    import numba as nb

    from jamrepro.model.ellipse_pair import pair_energy_gradient
    from jamrepro.model.ellipses import _pair_vector

    @nb.njit
    def per_pair(q, prm, pi, pj, lam, g):
        n = prm.A.shape[0]
        g[:] = 0.0
        x, y, th = q[0:2 * n:2], q[1:2 * n:2], q[2 * n:]
        e = 0.0
        for k in range(pi.shape[0]):
            i, j = pi[k], pj[k]
            rx, ry, near = _pair_vector(x, y, i, j, prm)
            if not near:
                continue
            v, dx, dy, d1, d2, lam[k] = pair_energy_gradient(rx, ry, prm.A[i], prm.B[i], th[i], prm.A[j],
                                                              prm.B[j], th[j], prm.alpha, prm.eps, lam[k])
            if v == 0.0:
                continue
            e += v
            g[2 * i] += dx
            g[2 * i + 1] += dy
            g[2 * j] -= dx
            g[2 * j + 1] -= dy
            g[2 * n + i] -= d1
            g[2 * n + j] -= d2
        return e

    rng = np.random.default_rng(11)
    for alpha in (2.0, 2.5):
        p = replace(dense, alpha=alpha)
        q = ELLIPSES.coordinates(p)
        pi, pj = _pairs(p)
        args = ELLIPSES.kernel_args(p, pi, pj)
        lam_ref = args[3].copy()
        g, g_ref = np.zeros_like(q), np.zeros_like(q)
        seen = []
        for step in range(30):
            e = ELLIPSES.force_kernel(q, args, g)
            e_ref = per_pair(q, args[0], pi, pj, lam_ref, g_ref)
            assert e == e_ref and np.array_equal(g, g_ref) and np.array_equal(args[3], lam_ref), (alpha, step)
            ci, cj = contacts(q, args[0], pi, pj)[:2]
            seen.append(set(zip(ci.tolist(), cj.tolist())))
            q = q + rng.normal(0.0, 1e-2, q.size)
        formed = sum(len(b - a) for a, b in zip(seen, seen[1:]))
        broken = sum(len(a - b) for a, b in zip(seen, seen[1:]))
        assert e > 0 and formed > 0 and broken > 0, (formed, broken)
