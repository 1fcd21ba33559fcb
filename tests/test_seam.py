"""The model seam: a second particle model through the unchanged solvers, pair identity across
neighbor-list rebuilds, per-pair state anchored to the coordinates through FIRE's half steps
back, and the general (non-symmetric) factorization path."""
from dataclasses import dataclass, replace

import numba as nb
import numpy as np
import pytest
import scipy.sparse as sp

from jamrepro.geometry.neighbors import NeighborList, carry, pair_keys, pair_list
from jamrepro.model.packing import Packing
from jamrepro.model.particle_model import ContactBlocks, DofLayout
from jamrepro.model.box import minimum_image
from jamrepro.model.spheres import SPHERES, contacts, energy_forces, hessian_blocks, sphere_params
from jamrepro.observables.contacts import contact_network
from jamrepro.observables.hessian import backbone_layout, dynamical_matrix, translation_free_solver
from jamrepro.observables.moduli import elastic_moduli, strain_responses
from jamrepro.protocols.jamming import compress_to, random_packing
from jamrepro.solvers import fire
from jamrepro.solvers.linear import factorize
from jamrepro.solvers.minimize import minimize

K_ROLL = 0.3          # toy rolling stiffness, eps / d_small^2
ELL = 0.5             # toy orientation length, d_small


# --- a toy second model: discs with one orientation each and a rolling spring per contact ---
#     E = sum_c V(delta_c) + (K_ROLL/2) (R_i theta_i + R_j theta_j)^2, decoupled from translations

@dataclass(frozen=True)
class Rolling:
    """A sphere packing plus one orientation theta_i (radians) per particle."""
    packing: object
    theta: np.ndarray

    box = property(lambda s: s.packing.box)
    n = property(lambda s: s.packing.n)
    dim = property(lambda s: s.packing.dim)
    radii = property(lambda s: s.packing.radii)
    alpha = property(lambda s: s.packing.alpha)
    eps = property(lambda s: s.packing.eps)
    positions = property(lambda s: s.packing.positions)


@nb.njit(cache=False)
def rolling_forces(q, args, g):
    prm, pi, pj, k_roll = args
    n, d = prm.R.shape[0], prm.L.shape[0]
    x = q[:n * d].reshape((n, d))
    e = energy_forces(x, prm, pi, pj, g[:n * d].reshape((n, d)))
    th, gt = q[n * d:], g[n * d:]
    gt[:] = 0.0
    ci, cj, delta, r, nv = contacts(x, prm, pi, pj)
    for k in range(ci.shape[0]):
        i, j = ci[k], cj[k]
        s = prm.R[i] * th[i] + prm.R[j] * th[j]
        e += 0.5 * k_roll * s * s
        gt[i] -= k_roll * s * prm.R[i]
        gt[j] -= k_roll * s * prm.R[j]
    return e


def _rolling_blocks(st, c):
    K = hessian_blocks(c.i, c.j, c.delta, c.r, c.normal, sphere_params(st))
    m, d = K.shape[0], K.shape[1]
    Ri, Rj = st.radii[c.i], st.radii[c.j]
    blocks = [np.zeros((m, d + 1, d + 1)) for _ in range(3)]
    for b, k_tt, k_oo in zip(blocks, (K, -K, K), (Ri * Ri, Ri * Rj, Rj * Rj)):
        b[:, :d, :d] = k_tt
        b[:, d, d] = K_ROLL * k_oo
    return ContactBlocks(*blocks)


ROLLING = replace(
    SPHERES, name="rolling_toy",
    force_kernel=rolling_forces,
    kernel_args=lambda st, pi, pj: (sphere_params(st), pi, pj, K_ROLL),
    layout=lambda st: DofLayout(st.n, st.dim, 1, ELL),
    coordinates=lambda st: np.concatenate([st.positions.ravel(), st.theta]),
    with_coordinates=lambda st, q: Rolling(st.packing.with_positions(q[:st.n * st.dim].reshape(st.n, st.dim).copy()),
                                           q[st.n * st.dim:].copy()),
    contact_kernel=lambda st, q, pi, pj: contacts(q[:st.n * st.dim].reshape(st.n, st.dim), sphere_params(st), pi, pj),
    contact_blocks=_rolling_blocks,
)


# --- a coupled toy: the rolling spring also feels the change of the contact's y-extent,
#     E_c += (K_ROLL/2) s^2,  s = R_i theta_i + R_j theta_j - KAPPA (b_y - b_y^0)
#     (translation invariant; b^0 the branch vector in a reference state, so s = 0 there)
KAPPA = 0.2


@nb.njit(cache=False)
def coupled_forces(q, args, g):
    prm, pi, pj, k_roll, kappa, by0 = args
    n, d = prm.R.shape[0], prm.L.shape[0]
    x = q[:n * d].reshape((n, d))
    gx = g[:n * d].reshape((n, d))
    e = energy_forces(x, prm, pi, pj, gx)
    th, gt = q[n * d:], g[n * d:]
    gt[:] = 0.0
    dr = np.empty(d)
    for k in range(pi.shape[0]):
        i, j = pi[k], pj[k]
        for a in range(d):
            dr[a] = x[j, a] - x[i, a]
        minimum_image(dr, prm.L, prm.tilt)
        if dr[0] * dr[0] + dr[1] * dr[1] >= (prm.R[i] + prm.R[j]) ** 2:
            continue
        s = prm.R[i] * th[i] + prm.R[j] * th[j] - kappa * (dr[1] - by0[k])
        e += 0.5 * k_roll * s * s
        gt[i] -= k_roll * s * prm.R[i]
        gt[j] -= k_roll * s * prm.R[j]
        gx[i, 1] -= k_roll * s * kappa
        gx[j, 1] += k_roll * s * kappa
    return e


def _coupled_blocks(st, c):
    K = hessian_blocks(c.i, c.j, c.delta, c.r, c.normal, sphere_params(st))
    m, d = K.shape[0], K.shape[1]
    g_i = np.zeros((m, d + 1))
    g_j = np.zeros((m, d + 1))
    g_i[:, 1], g_i[:, d] = KAPPA, st.radii[c.i]              # ds/d(y_i, theta_i)
    g_j[:, 1], g_j[:, d] = -KAPPA, st.radii[c.j]
    blocks = []
    for k_tt, a, b in ((K, g_i, g_i), (-K, g_i, g_j), (K, g_j, g_j)):
        blk = K_ROLL * np.einsum("ma,mb->mab", a, b)
        blk[:, :d, :d] += k_tt
        blocks.append(blk)
    return ContactBlocks(*blocks)


def coupled_model(ref):
    """The coupled toy with its reference branch vectors taken from the packing ``ref``."""
    pi, pj = pair_list(ref.positions, ref.box.lengths, ref.box.tilt, 2.0 * ref.radii.max() + 0.3)
    by = ref.box.displacement(ref.positions[pi], ref.positions[pj])[:, 1]
    keys = pair_keys(pi, pj, ref.n)

    def args(st, pi, pj):
        return (sphere_params(st), pi, pj, K_ROLL, KAPPA, carry(by, keys, pair_keys(pi, pj, st.n), fill=0.0))

    return replace(ROLLING, name="coupled_toy", force_kernel=coupled_forces, contact_blocks=_coupled_blocks,
                   kernel_args=args)


@pytest.fixture(scope="module")
def jammed():
    from jamrepro.protocols.jamming import find_phi_c
    return compress_to(find_phi_c(random_packing(64, 2, 0.86, 3), "quench_decompress"), 1e-2).packing


def _rolling(p, seed=0, amplitude=1e-2):
    return Rolling(p, amplitude * np.random.default_rng(seed).standard_normal(p.n))


def test_toy_forces_and_blocks_are_derivatives(jammed):
    st = _rolling(jammed)
    q0 = ROLLING.coordinates(st)
    pi, pj = pair_list(st.positions, st.box.lengths, 0.0, 1.5)
    args = ROLLING.kernel_args(st, pi, pj)
    f = np.empty_like(q0)
    rolling_forces(q0, args, f)
    h = 1e-7
    for k in list(range(0, 8)) + list(range(q0.size - 8, q0.size)):
        qp, qm = q0.copy(), q0.copy()
        qp[k] += h
        qm[k] -= h
        g = np.empty_like(q0)
        fd = -(rolling_forces(qp, args, g) - rolling_forces(qm, args, g)) / (2 * h)
        assert f[k] == pytest.approx(fd, rel=1e-6, abs=1e-10)
    # Hessian from the blocks against finite differences of the forces (columns of theta entries)
    net = contact_network(st, ROLLING)
    H = dynamical_matrix(st, net, remove_rattlers=False, model=ROLLING).toarray()
    layout = ROLLING.layout(st)
    for k in (layout.n_translation, layout.n_translation + 5, 3):
        qp, qm = q0.copy(), q0.copy()
        qp[k] += h
        qm[k] -= h
        fp, fm = np.empty_like(q0), np.empty_like(q0)
        rolling_forces(qp, args, fp)
        rolling_forces(qm, args, fm)
        col = -(fp - fm) / (2 * h)
        scale = np.where(layout.is_translation(), 1.0, 1.0 / ELL)       # D = M^-1/2 H M^-1/2
        assert np.allclose(H[:, k], scale * scale[k] * col, rtol=1e-5, atol=1e-8 * np.abs(col).max())


def test_toy_model_goes_through_minimize(jammed):
    st = _rolling(jammed)
    res = minimize(st, tol=1e-12, model=ROLLING)
    assert res.converged and res.jammed
    assert isinstance(res.packing, Rolling)
    net = contact_network(jammed)
    touching = np.bincount(np.concatenate([net.i, net.j]), minlength=jammed.n) > 0
    assert np.max(np.abs(res.packing.theta[touching])) < 1e-10        # the rolling springs relax
    assert np.array_equal(res.packing.theta[~touching], st.theta[~touching])   # free orientations feel nothing
    assert np.allclose(res.packing.positions, jammed.positions, atol=1e-10)   # translations stay
    sphere = minimize(jammed, tol=1e-12)
    assert res.energy == pytest.approx(sphere.energy, rel=1e-9)
    assert np.allclose(res.stress, sphere.stress, rtol=1e-9)


def test_toy_dynamical_matrix_and_moduli(jammed):
    """Decoupled orientations: the spectrum is the sphere spectrum plus that of the rolling block,
    the moduli are the spheres' and the strains rotate nothing."""
    st = _rolling(jammed, amplitude=0.0)
    net = contact_network(st, ROLLING)
    D = dynamical_matrix(st, net, model=ROLLING).toarray()
    layout = backbone_layout(st, net, ROLLING)
    assert D.shape == (layout.n_dof, layout.n_dof) and layout.n_dof == 3 * (st.n - net.n_rattlers)
    D_sphere = dynamical_matrix(jammed).toarray()
    nt = layout.n_translation
    assert np.allclose(D[:nt, :nt], D_sphere, rtol=1e-14, atol=1e-15 * np.abs(D_sphere).max())
    assert not D[:nt, nt:].any()
    # the rolling block independently: K_ROLL sum_c (R theta)_c^2 over backbone contacts / ELL^2
    idx = np.cumsum(~net.is_rattler) - 1
    c = net.backbone_contacts()
    B = np.zeros((layout.n_particles, c.size))
    B[idx[c.i], np.arange(c.size)] = st.radii[c.i]
    B[idx[c.j], np.arange(c.size)] = st.radii[c.j]
    expected = np.sort(np.concatenate([np.linalg.eigvalsh(D_sphere),
                                       np.linalg.eigvalsh(K_ROLL * B @ B.T / ELL ** 2)]))
    assert np.allclose(np.linalg.eigvalsh(D), expected, atol=1e-12 * expected.max())
    toy, ref = elastic_moduli(st, net, model=ROLLING), elastic_moduli(jammed)
    for key in ("P", "K", "G", "K_affine", "G_affine"):
        assert toy[key] == pytest.approx(ref[key], rel=1e-10), key
    resp = strain_responses(st, net=net, model=ROLLING)["shear_xy"]
    assert resp.u_orientation.shape == (st.n, 1)
    assert np.nanmax(np.abs(resp.u_orientation)) < 1e-12


def test_coupled_toy_response_matches_finite_strain(jammed):
    """Orientations coupled to translations: the linear response to simple shear (translations
    and rotations, in radians) equals the change of re-minimized states under a small box
    shear, and the blocks are the derivatives of the forces."""
    COUPLED = coupled_model(jammed)
    st0 = minimize(_rolling(jammed, amplitude=0.0), tol=1e-13, model=COUPLED).packing
    q0 = COUPLED.coordinates(st0)
    pi, pj = pair_list(st0.positions, st0.box.lengths, 0.0, 1.5)
    args = COUPLED.kernel_args(st0, pi, pj)
    layout = COUPLED.layout(st0)
    H = dynamical_matrix(st0, contact_network(st0, COUPLED), remove_rattlers=False, model=COUPLED,
                         mass_weighted=False).toarray()
    h = 1e-7
    for k in (1, 7, layout.n_translation + 2):
        qp, qm, fp, fm = q0.copy(), q0.copy(), np.empty_like(q0), np.empty_like(q0)
        qp[k] += h
        qm[k] -= h
        coupled_forces(qp, args, fp)
        coupled_forces(qm, args, fm)
        assert np.allclose(H[:, k], -(fp - fm) / (2 * h), rtol=1e-5, atol=1e-7)
    net = contact_network(st0, COUPLED)
    resp = strain_responses(st0, net=net, model=COUPLED)["shear_xy"]
    gamma = 1e-6
    states = []
    for g in (gamma, -gamma):
        box = st0.box.with_shear(g)
        x = st0.positions.copy()
        x[:, 0] += g * x[:, 1]                                   # the affine map of the shear
        states.append(minimize(Rolling(Packing(x, st0.radii, box), st0.theta.copy()), tol=1e-14,
                               model=COUPLED).packing)
    (xp, tp), (xm, tm) = [(s.positions, s.theta) for s in states]
    keep = ~net.is_rattler
    du = (xp - xm) / (2 * gamma)
    du[:, 0] -= st0.positions[:, 1]                              # non-affine part
    du -= du[keep].mean(axis=0)
    dtheta = (tp - tm) / (2 * gamma)
    assert np.abs(resp.u_orientation[keep, 0]).max() > 0.01     # the shear does turn the particles
    assert np.allclose(resp.u_orientation[keep, 0], dtheta[keep], rtol=1e-3, atol=1e-4)
    assert np.allclose(resp.u[keep], du[keep], rtol=1e-3, atol=1e-4)


# --- pair identity ---

def test_carry_moves_state_across_rebuilds():
    p = random_packing(200, 2, 0.8, 1)
    nl = NeighborList(1.4, 0.3)
    nl.build(p.positions, p.box.lengths, 0.0)
    old = nl.keys.copy()
    state = np.stack([old * 1.0, -old * 1.0], axis=1)            # a value that names its pair
    x = p.positions + 0.4 * np.random.default_rng(2).standard_normal(p.positions.shape)
    nl.build(x, p.box.lengths, 0.0)
    new = carry(state, old, nl.keys, fill=np.nan)
    assert new.shape == (nl.keys.size, 2)
    both = np.isin(nl.keys, old)
    assert 0 < both.sum() < nl.keys.size and np.isin(old, nl.keys).sum() < old.size   # some came, some left
    assert np.array_equal(new[both, 0], nl.keys[both] * 1.0) and np.array_equal(new[both, 1], -nl.keys[both] * 1.0)
    assert np.all(np.isnan(new[~both]))
    assert np.array_equal(pair_keys(nl.pi, nl.pj, p.n), nl.pi * p.n + nl.pj) and np.all(nl.pi < nl.pj)
    assert carry(state, old, np.zeros(0, np.int64)).shape == (0, 2)


# --- per-pair state anchored to the coordinates, through FIRE's half steps back ---

@nb.njit(cache=False)
def anchored_forces(q, args, g):
    """Sphere forces plus a dummy per-pair state: the x-separation of every listed pair advanced
    by its change since the anchor (what a tangential spring does), then re-anchored."""
    prm, pi, pj, acc, anchor, calls = args
    n, d = prm.R.shape[0], prm.L.shape[0]
    for k in range(pi.shape[0]):
        i, j = pi[k], pj[k]
        acc[k] += (q[j * d] - q[i * d]) - (anchor[j * d] - anchor[i * d])
    anchor[:] = q
    calls[0] += 1
    return energy_forces(q.reshape((n, d)), prm, pi, pj, g.reshape((n, d)))


def test_per_pair_state_stays_in_step_through_half_steps_back():
    p = random_packing(64, 2, 0.9, 4)
    q = p.positions.ravel().copy()
    q_start = q.copy()
    pi, pj = pair_list(p.positions, p.box.lengths, 0.0, 10.0)   # a list that needs no rebuild
    acc, anchor, calls = np.zeros(pi.size), q.copy(), np.zeros(1, np.int64)
    prm = fire.FireParameters(dt=0.3)                          # large steps: uphill moves and restarts
    v, st = fire.new_state(prm, q.size)
    status, e, fm, steps = fire.fire_run(anchored_forces, (sphere_params(p), pi, pj, acc, anchor, calls), q, v, st,
                                         np.ones(q.size), q.size, 2, q_start.copy(), 1e9, fire.NO_SHELL, 0.0, 0.0, -1.0, 3000,
                                         prm.array())
    assert steps == 3000 and calls[0] == steps + 1
    assert st[5] > 10                                           # half steps back happened
    want = (q[pj * 2] - q[pi * 2]) - (q_start[pj * 2] - q_start[pi * 2])
    g = np.empty_like(q)
    anchored_forces(q, (sphere_params(p), pi, pj, acc, anchor, calls), g)   # the next evaluation catches up
    assert np.allclose(acc, want, rtol=0, atol=1e-11)
    assert np.max(np.abs(want)) > 0.01


class PairHistory:
    """Dummy per-pair state of a history model: the x-separation each listed pair had when it
    entered the list, and its change since then, advanced by the anchored force kernel."""

    def __init__(self, q):
        self.keys = np.zeros(0, np.int64)
        self.entry = np.zeros(0)
        self.acc = np.zeros(0)
        self.anchor = q.copy()
        self.pi = self.pj = np.zeros(0, np.int64)

    def on_rebuild(self, state, q, old_keys, new_keys):
        assert np.array_equal(old_keys, self.keys)
        n = state.n
        pi, pj = new_keys // n, new_keys % n
        sep = q[pj * 2] - q[pi * 2]
        self.acc = carry(self.acc, old_keys, new_keys, fill=0.0)
        self.entry = carry(self.entry, old_keys, new_keys, fill=np.nan)
        new = np.isnan(self.entry)
        self.entry[new] = sep[new]
        self.anchor[:] = q
        self.keys, self.pi, self.pj = new_keys, pi, pj
        self.new_pairs = getattr(self, "new_pairs", 0) + int(new.sum())


def test_history_model_carries_per_pair_state_through_minimize():
    """A model with per-pair history through ``minimize``: Newton is skipped, the state is carried
    across every rebuild, and stays exact: entry separation + accumulated change = separation now."""
    p = random_packing(64, 2, 0.9, 6)
    hist = PairHistory(p.positions.ravel())
    calls = np.zeros(1, np.int64)

    def args(st, pi, pj):
        assert np.array_equal(pi, hist.pi) and np.array_equal(pj, hist.pj)
        return (sphere_params(st), pi, pj, hist.acc, hist.anchor, calls)

    model = replace(SPHERES, name="history_toy", force_kernel=anchored_forces, kernel_args=args, history=True,
                    on_rebuild=hist.on_rebuild)
    res = minimize(p, tol=1e-9, model=model)
    assert res.converged and res.newton_steps == 0 and res.list_builds >= 3
    assert hist.new_pairs > hist.keys.size                     # pairs came and went across the rebuilds
    q = res.packing.positions.ravel()
    sep = q[hist.pj * 2] - q[hist.pi * 2]
    assert np.allclose(hist.entry + hist.acc, sep, rtol=0, atol=1e-10)


# --- the factorization paths ---

def test_general_lu_path_solves_non_symmetric_systems():
    rng = np.random.default_rng(0)
    A = sp.random(60, 60, density=0.1, random_state=1) + sp.eye(60) * 3.0
    assert abs(A - A.T).max() > 0.1
    b = rng.standard_normal(60)
    x = factorize(A.tocsr(), symmetric=False).solve(b)
    assert np.linalg.norm(A @ x - b) < 1e-12 * np.linalg.norm(b)


def test_translation_free_solver_agrees_on_both_paths(jammed):
    net = contact_network(jammed)
    H = dynamical_matrix(jammed, net)
    layout = backbone_layout(jammed, net)
    F = np.random.default_rng(3).standard_normal(layout.n_dof)
    u_sym = translation_free_solver(H, layout, symmetric=True)(F)
    u_gen = translation_free_solver(H, layout, symmetric=False)(F)
    assert np.allclose(u_sym, u_gen, rtol=0, atol=1e-9 * np.abs(u_sym).max())
    Fc = F.reshape(-1, 2) - F.reshape(-1, 2).mean(axis=0)
    assert np.allclose(H @ u_sym, Fc.ravel(), atol=1e-9 * np.abs(Fc).max())
