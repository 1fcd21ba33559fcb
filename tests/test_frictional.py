"""Frictional discs: the Cundall–Strack law with history, energy bookkeeping, the mu -> 0 and
mu -> infinity limits, history across rebuilds, the Hessian, and the compression protocol."""
from __future__ import annotations

from dataclasses import replace

import numba as nb
import numpy as np
import pytest

from jamrepro.geometry.neighbors import NeighborList, pair_keys
from jamrepro.model.box import Box
from jamrepro.model.frictional import (FRICTIONAL, ROWS, FrictionalPacking, TangentialHistory, _separation,
                                       energy_forces, friction_params, frictional_contacts, random_frictional)
from jamrepro.model.potentials import pair_energy, pair_force, pair_stiffness
from jamrepro.model.packing import Packing
from jamrepro.model.particle_model import assemble_hessian
from jamrepro.geometry.contacts import find_contacts
from jamrepro.observables.friction import equilibrium_ranks, frictional_network, frictional_response
from jamrepro.protocols.frictional import CompressionProtocol, compress_to_pressures
from jamrepro.solvers import fire
from jamrepro.solvers.minimize import minimize


def _pair(mu, alpha=2.0, overlap=0.01):
    """Two unit-diameter discs along x in a large box, overlapping by ``overlap`` (of sigma = 1)."""
    box = Box.cubic(10.0, 2)
    x = np.array([[3.0, 5.0], [3.0 + 1.0 - overlap, 5.0]])
    return FrictionalPacking(x, np.zeros(2), np.full(2, 0.5), box, mu, alpha)


class _Driver:
    """Evaluates the force kernel of a two-disc state along a prescribed path of coordinates."""

    def __init__(self, p):
        self.p = p
        self.pi, self.pj = np.array([0]), np.array([1])
        self.h = p.history.for_pairs(self.pi, self.pj, 2)
        self.g = np.empty(6)

    def at(self, q):
        prm = friction_params(self.p)
        e = energy_forces(np.asarray(q, float), (prm, self.pi, self.pj, self.h.xi, self.h.kt, self.h.anchor,
                                                    np.empty((ROWS, self.pi.size))), self.g)
        return e, self.g.copy()


def test_tangential_history_forms_sticks_slides_sticks_again_and_opens():
    mu = 0.5
    p = _pair(mu, overlap=0.0)                         # just touching: not yet a contact
    drv = _Driver(p)
    q = np.array([3.0, 5.0, 4.001, 5.0, 0.0, 0.0])     # apart
    drv.at(q)
    assert drv.h.kt[0] == 0.0 and drv.h.xi[0] == 0.0
    q[2] = 3.99                                        # forms: overlap delta = 0.01
    drv.at(q)
    kn = 1.0                                           # eps / sigma^2, linear law
    kt = p.kappa * kn
    fn = 0.01                                          # eps delta / sigma
    assert drv.h.kt[0] == pytest.approx(kt) and drv.h.xi[0] == 0.0
    # sticks: move j up by steps dy = 1e-3; each adds the slip (0, dy) . t_mid, t_mid the unit
    # bisector of the tangents t = (-n_y, n_x) before and after the step
    def tangent(y):
        n = np.array([0.99, y]) / np.hypot(0.99, y)
        return np.array([-n[1], n[0]])
    slip = 0.0
    for k in range(1, 4):
        q[3] = 5.0 + 1e-3 * k
        _, g = drv.at(q)
        r = np.hypot(0.99, 1e-3 * k)
        tm = tangent(1e-3 * (k - 1)) + tangent(1e-3 * k)
        slip += 1e-3 * tm[1] / np.linalg.norm(tm)
        assert drv.h.xi[0] == pytest.approx(slip, rel=1e-12)
        assert abs(kt * drv.h.xi[0]) < mu * (1.0 - r)
    # slides: drive further until |F_t| reaches mu F_n, then keep going: it stays at the cap
    q[3] = 5.0 + 0.02
    drv.at(q)
    r = np.hypot(0.99, 0.02)
    fn = 1.0 - r
    assert kt * abs(drv.h.xi[0]) == pytest.approx(mu * fn, rel=1e-12)
    q[3] = 5.0 + 0.03
    drv.at(q)
    r = np.hypot(0.99, 0.03)
    assert kt * abs(drv.h.xi[0]) == pytest.approx(mu * (1.0 - r), rel=1e-12)
    cap = drv.h.xi[0]
    # sticks again: reverse by a small amount, the spring unloads elastically from the cap
    q[3] -= 1e-3
    drv.at(q)
    tm = tangent(0.03) + tangent(0.029)
    assert drv.h.xi[0] == pytest.approx(cap - 1e-3 * tm[1] / np.linalg.norm(tm), rel=1e-12)
    assert kt * abs(drv.h.xi[0]) < mu * (1.0 - np.hypot(0.99, 0.029))
    # the force on j opposes its slip, the torques turn both discs the same way (rolling back)
    _, g = drv.at(q)
    assert g[3] < 0.0 and g[4] > 0.0 and g[5] > 0.0 and g[4] == pytest.approx(g[5])
    # opens: the spring is gone, and a new contact starts relaxed
    q[2] = 4.5
    drv.at(q)
    assert drv.h.xi[0] == 0.0 and drv.h.kt[0] == 0.0
    q[2] = 3.99
    drv.at(q)
    assert drv.h.xi[0] == 0.0


def test_forces_and_torques_are_minus_the_gradient_of_the_spring_energy():
    """While sticking, F = -dE/dq with E = V_n + k_t xi^2 / 2 (fixed tangent, linear law): central
    differences of the energy along each coordinate, each from the same spring state."""
    p = _pair(np.inf, overlap=0.02)
    q0 = np.array([3.0, 5.0, 3.98, 5.003, 0.01, -0.02])
    drv = _Driver(p)
    drv.at(q0 - np.array([0, 0, 0, 0.003, 0.01, -0.02]))   # contact forms, then slips to q0
    drv.at(q0)
    base = drv.h.copy()
    _, g = drv.at(q0)
    h = 1e-6
    for k in range(6):
        es = []
        for s in (+1, -1):
            d = _Driver(p)
            d.h.xi[:], d.h.kt[:], d.h.anchor[:] = base.xi, base.kt, base.anchor
            dq = np.zeros(6)
            dq[k] = s * h
            es.append(d.at(q0 + dq)[0])
        fd = -(es[0] - es[1]) / (2 * h)
        assert abs(fd - g[k]) < 1e-6 * max(1e-3, abs(g[k])), (k, fd, g[k])


def _collide(mu, alpha, dt=2e-4, spin=0.0):
    """An oblique collision of two spinning discs by velocity Verlet; returns the total energy
    (kinetic + contact) at every step and the final kinetic energy."""
    p = _pair(mu, alpha, overlap=-0.01)
    drv = _Driver(p)
    q = np.array([3.0, 5.0, 4.01, 5.4, 0.0, 0.0])
    v = np.array([0.5, 0.0, -0.5, 0.0, spin, spin])   # oblique, both spinning the same way: slip
    inv_m = np.array([1, 1, 1, 1, 1 / 0.125, 1 / 0.125])   # unit mass, I = m R^2 / 2 = 1/8
    e, g = drv.at(q)
    totals = []
    for _ in range(int(round(8.0 / dt))):
        v += 0.5 * dt * g * inv_m
        q += dt * v
        e, g = drv.at(q)
        v += 0.5 * dt * g * inv_m
        totals.append(e + 0.5 * np.sum(v * v / inv_m))
    ke = 0.5 * np.sum(v * v / inv_m)
    assert e == 0.0, "the discs must have separated"
    return np.array(totals), ke


@pytest.mark.parametrize("alpha", [2.0, 2.5])
def test_collision_dissipates_and_never_creates_energy(alpha):
    """An oblique collision of spinning discs: sliding dissipates; without sliding (mu = inf) the
    total energy never rises above its start beyond the integrator's O(dt^2) (the slip is taken
    along the mid-step tangent), and the spring's energy left at separation is lost."""
    e0 = 0.5 * (2 * 0.5 ** 2) + 2 * 0.5 * 0.125 * 2.0 ** 2
    totals, ke = _collide(0.3, alpha, spin=2.0)
    assert ke < e0 * (1 - 1e-2), "sliding must dissipate"
    assert np.max(totals) <= e0 * (1 + 1e-12)
    rises = []
    for dt in (4e-4, 2e-4):
        totals, ke = _collide(np.inf, alpha, dt=dt, spin=2.0)
        rises.append(max(0.0, np.max(totals) / e0 - 1.0))
        assert ke < e0 * (1 - 1e-3)
    assert rises[1] < 1e-7
    assert rises[1] <= rises[0] / 3.5 or rises[1] == 0.0      # second order in dt, not first


def test_mu_zero_is_the_frictionless_model_bit_for_bit():
    """mu = 0: the same FIRE trajectory as the sphere model, translations bit for bit, and the
    same minimum (the frictional driver judges torques too, so it may take one step more)."""
    p = random_frictional(64, 0.95, 0.0, seed=3)
    s = Packing(p.positions, p.radii, p.box)
    nl = NeighborList(1.4, 0.3, p.radii)
    pi, pj = nl.build(p.positions, p.box.lengths, p.box.tilt)
    qf = FRICTIONAL.coordinates(p)
    qs = s.positions.ravel().copy()
    prm = fire.FireParameters().array()
    runs = []
    for model, state, q, extra in ((FRICTIONAL, p, qf, [1.0 / p.orientation_length]), (s.model, s, qs, [])):
        v, st = fire.new_state(fire.FireParameters(), q.size)
        out, steps = [], 0
        for _ in range(60):              # FIRE between list rebuilds, the same list for both models
            nl = NeighborList(1.4, 0.3, p.radii)
            pi, pj = nl.build(q[:128].reshape(64, 2), p.box.lengths, p.box.tilt)
            r = fire.fire_run(model.force_kernel, model.kernel_args(state, pi, pj), q, v, st,
                              state.model.layout(state).inverse_masses(), 128, 2, nl.x_ref.ravel(), 0.15,
                              fire.NO_SHELL, 0.0, 0.0, -1.0, 200, np.append(prm, extra))
            out.append(r)
            steps += r[3]
        runs.append((out, steps))
    assert runs[0][0] == runs[1][0] and runs[0][1] >= 100
    assert np.array_equal(qf[:128], qs) and np.all(qf[128:] == 0.0)
    rf = minimize(random_frictional(64, 0.95, 0.0, seed=3), tol=1e-10, newton=False)
    rs = minimize(s, tol=1e-10, newton=False)
    assert rf.converged and rs.converged
    assert np.max(np.abs(p.box.displacement(rf.packing.positions, rs.packing.positions))) < 1e-10
    assert rf.pressure == pytest.approx(rs.pressure, rel=1e-9)
    zf = frictional_network(rf.packing, "frictionless").z
    cs = find_contacts(s.model, rs.packing, rs.packing.positions.ravel(), *NeighborList(1.4, 0.3, p.radii).build(
        rs.packing.positions, p.box.lengths, p.box.tilt))
    from jamrepro.geometry.contacts import rattler_mask
    ratt = rattler_mask(cs.i, cs.j, 64, 3)
    keep = ~(ratt[cs.i] | ratt[cs.j])
    assert zf == pytest.approx(2 * keep.sum() / (~ratt).sum(), abs=0)


def test_mu_infinite_never_slides():
    """mu = inf: the spring grows without bound (no cap), while mu = 1e3 caps it at mu F_n."""
    for mu in (np.inf, 1e3):
        drv = _Driver(_pair(mu, overlap=0.0))
        q = np.array([3.0, 5.0, 3.99, 5.0, 0.0, 0.0])
        drv.at(q)
        q[4] = -40.0                                # roll i by -40 rad: slip R_i * 40 = 20
        drv.at(q)
        if mu == np.inf:
            assert drv.h.xi[0] == pytest.approx(20.0, rel=1e-12)
        else:                                       # mu F_n = 10 < k_t * 20 = 17.1: at the cap
            assert drv.h.kt[0] * drv.h.xi[0] == pytest.approx(mu * 0.01, rel=1e-12) and drv.h.xi[0] < 20.0
    recs = compress_to_pressures(32, np.inf, [1e-4], seed=2)
    net = frictional_network(recs[0].packing)
    assert recs[0].reached and recs[0].static.static
    # a static packing at mu = inf carries tangential forces no finite cone of mu = 1 would allow
    # (7 times the normal force on one contact, seed 2), and still balances every force and torque
    assert np.max(np.abs(net.contacts.f_t) / net.contacts.f_n) > 1.0
    assert equilibrium_ranks(recs[0].packing, net).residual < 1e-8


def test_history_is_carried_across_a_neighbor_list_rebuild():
    """The same path evaluated with one list throughout, and with a rebuilt list (another order,
    more pairs) halfway: the same springs per pair and the same forces."""
    p = random_frictional(48, 0.84, 0.5, seed=5)
    res = minimize(p, tol=1e-8, newton=False)           # a jammed state with loaded springs
    base = res.packing
    rng = np.random.default_rng(0)
    path = [FRICTIONAL.coordinates(base) + 1e-4 * k * rng.standard_normal(3 * 48) for k in range(1, 5)]
    nl = NeighborList(1.4, 0.3, base.radii)
    pi, pj = nl.build(base.positions, base.box.lengths, base.box.tilt)
    one = base.copy()
    for q in path:
        g1 = np.empty(3 * 48)
        energy_forces(q, FRICTIONAL.kernel_args(one, pi, pj), g1)
    two = base.copy()
    for k, q in enumerate(path):
        if k == 2:      # rebuild: a longer list in reversed order
            big = NeighborList(1.4, 1.0, base.radii)
            qi, qj = big.build(q[:96].reshape(48, 2), base.box.lengths, base.box.tilt)
            qi, qj = qi[::-1].copy(), qj[::-1].copy()
            two.history.reslot(pair_keys(qi, qj, 48))
            ai, aj = qi, qj
        elif k < 2:
            ai, aj = pi, pj
        g2 = np.empty(3 * 48)
        energy_forces(q, FRICTIONAL.kernel_args(two, ai, aj), g2)
    k1 = dict(zip(one.history.keys, one.history.xi))
    k2 = dict(zip(two.history.keys, two.history.xi))
    loaded = [k for k, v in k1.items() if v != 0.0]
    assert len(loaded) > 20
    assert all(k2[k] == k1[k] for k in loaded)
    assert np.allclose(g1, g2, rtol=0, atol=1e-14 * np.abs(g1).max())


def test_hessian_blocks_against_finite_differences_of_the_forces():
    """At springs with zero elongation (just formed) the kernel's incremental stiffness is the
    quadratic form of contact_blocks exactly, rotations included (central differences)."""
    p = random_frictional(24, 0.9, np.inf, seed=1)
    res = minimize(replace(p, mu=0.0), tol=1e-10, newton=False)       # a frictionless minimum
    st = replace(res.packing, mu=np.inf, history=TangentialHistory.empty(FRICTIONAL.coordinates(res.packing)))
    nl = NeighborList(1.4, 0.3, st.radii)
    pi, pj = nl.build(st.positions, st.box.lengths, st.box.tilt)
    q0 = FRICTIONAL.coordinates(st)
    g = np.empty_like(q0)
    energy_forces(q0, FRICTIONAL.kernel_args(st, pi, pj), g)             # springs formed, xi = 0
    c = find_contacts(FRICTIONAL, st, q0, pi, pj)
    H = assemble_hessian(FRICTIONAL.layout(st), c.i, c.j, FRICTIONAL.contact_blocks(st, c)).toarray()
    h = 1e-7
    for k in list(range(0, 48, 7)) + list(range(48, 72, 5)):
        cols = []
        for s in (+1, -1):
            trial = st.copy()
            dq = np.zeros_like(q0)
            dq[k] = s * h
            gk = np.empty_like(q0)
            energy_forces(q0 + dq, FRICTIONAL.kernel_args(trial, pi, pj), gk)
            cols.append(gk)
        fd = -(cols[0] - cols[1]) / (2 * h)
        assert np.allclose(fd, H[:, k], rtol=0, atol=1e-6 * np.abs(H).max()), k


def test_compression_reaches_static_packings_that_obey_generalized_isostaticity():
    """Every packing of a compression: static by all criteria, within p_rtol of its target, and
    N_m <= 2 N_c - (3 N' - 2) (an exact inequality that a packing with too many sliding contacts
    would violate); same seed, same bits."""
    recs = compress_to_pressures(64, 0.3, [1e-5, 1e-3], seed=4)
    for r in recs:
        assert r.reached and r.static.static, r.static
        assert abs(r.pressure / r.target - 1) <= 0.05
        net = frictional_network(r.packing)
        assert net.isostatic_excess >= 0
        assert 3.0 <= net.z <= 4.5
        c = frictional_contacts(r.packing, *NeighborList(1.4, 0.3, r.packing.radii).build(
            r.packing.positions, r.packing.box.lengths, r.packing.box.tilt))
        assert np.all(np.abs(c.f_t) <= 0.3 * c.f_n * (1 + 1e-12))
    again = compress_to_pressures(64, 0.3, [1e-5, 1e-3], seed=4)
    assert all(np.array_equal(a.packing.positions, b.packing.positions) for a, b in zip(recs, again))


def test_equilibrium_matrix_and_response_of_real_packings():
    """The measured contact forces are a self-stress of the equilibrium matrix (its signs), the
    frictional rank is 3N' - 2 (rigid backbone), the counting holds, and letting the mobilized
    contacts slip (k_t = 0) can only soften the packing: K and G never rise."""
    recs = compress_to_pressures(64, 0.3, [1e-5], seed=4)
    p = recs[0].packing
    net = frictional_network(p)
    r = equilibrium_ranks(p, net)
    assert r.residual < 1e-8
    assert r.frictional == 3 * r.n_prime - 2
    assert r.frictionless <= min(r.n_contacts, 2 * r.n_prime - 2)
    assert r.self_stresses_generalized >= 1 and net.isostatic_excess >= 0
    assert net.n_mobilized > 0
    el, sl = frictional_response(p, net, False), frictional_response(p, net, True)
    assert el.n_zero == 2                          # the two translations only
    assert sl.K <= el.K * (1 + 1e-9) and sl.G <= el.G * (1 + 1e-9)
    assert sl.G < el.G                              # the mobilized contacts did carry shear stiffness
    # flipping the sign of the tangential forces breaks the balance: the check can fail
    bad = net.contacts._replace(f_t=-net.contacts.f_t)
    assert equilibrium_ranks(p, replace(net, contacts=bad)).residual > 1e-3


def test_bad_inputs_name_the_parameter():
    with pytest.raises(ValueError, match="mu"):
        random_frictional(16, 0.8, -0.1, seed=0)
    with pytest.raises(ValueError, match="kappa"):
        random_frictional(16, 0.8, 0.1, seed=0, kappa=0.0)
    with pytest.raises(ValueError, match="pressures"):
        compress_to_pressures(16, 0.1, [1e-3, 1e-4], seed=0)
    with pytest.raises(ValueError, match="max_step"):
        CompressionProtocol(max_step=0.0)
    with pytest.raises(ValueError, match="step_cut"):
        CompressionProtocol(step_cut=1.5)
    with pytest.raises(ValueError, match="creep"):
        CompressionProtocol(creep="early")
    with pytest.raises(ValueError, match="margin"):
        CompressionProtocol(creep="shadow", creep_margin=0.5)


def test_a_shadow_creep_cutoff_leaves_the_compression_as_it_was(monkeypatch):
    """Shadow mode decides and records, and changes no bit of the walk (what lets
    benchmarks/creep_cutoff.py count false aborts on the real ladder): here a cutoff that
    decides at every relaxation's first chunk end; a relaxation the cutoff stops is charged its
    whole max_steps."""
    from jamrepro.protocols import frictional
    from jamrepro.solvers.minimize import CreepCutoff, MinimizeResult
    seen = []
    relax = frictional.relax

    def recorded(p, pr):
        r = relax(p, pr)
        seen.append(r.creep_step)
        return r
    monkeypatch.setattr(frictional, "relax", recorded)
    monkeypatch.setattr(CreepCutoff, "creeping", lambda self, *a: True)
    recs = {mode: compress_to_pressures(32, 1.0, [1e-4, 1e-3], seed=1, alpha=2.5,
                                        proto=CompressionProtocol(creep=mode, max_steps=40_000))
            for mode in ("off", "shadow")}
    n_off = len(seen) // 2
    assert all(s is None for s in seen[:n_off]) and sum(s is not None for s in seen[n_off:]) > n_off // 2
    for a, b in zip(recs["off"], recs["shadow"]):
        assert a.fire_steps == b.fire_steps and a.trials == b.trials and a.pressure == b.pressure
        assert np.array_equal(a.packing.positions, b.packing.positions)
    proto = CompressionProtocol(creep="on", max_steps=40_000)
    res = recs["off"][0].result
    stopped = MinimizeResult(**{**res.__dict__, "converged": False, "creep_step": 20_000, "fire_steps": 20_000})
    assert proto.charged(stopped) == 40_000 and proto.charged(res) == res.fire_steps
    # a shadow decision stops nothing, so it charges what the relaxation took
    assert CompressionProtocol(creep="shadow", max_steps=40_000).charged(stopped) == 20_000


@nb.njit(cache=True, error_model="numpy")
def _one_loop(q, args, g):
    """The frictional kernel as one loop over the pairs with the law at run time (the kernel before
    issue 28): the reference the three-pass kernel must equal to the bit."""
    prm, pi, pj, xi, kt, anchor = args
    R = prm.R
    n = R.shape[0]
    Lx, Ly = prm.L[0], prm.L[1]
    iLx, iLy = 1.0 / Lx, 1.0 / Ly
    gL = prm.shear * Ly
    alpha, eps, mu, kappa = prm.alpha, prm.eps, prm.mu, prm.kappa
    g[:] = 0.0
    x = q[0:2 * n:2]
    y = q[1:2 * n:2]
    x0 = anchor[0:2 * n:2]
    y0 = anchor[1:2 * n:2]
    e = 0.0
    for k in range(pi.shape[0]):
        i = pi[k]
        j = pj[k]
        dx, dy = _separation(x, y, i, j, Lx, Ly, iLx, iLy, gL)
        r2 = dx * dx + dy * dy
        sig = R[i] + R[j]
        if r2 >= sig * sig:
            xi[k] = 0.0          # the contact opened (or never formed): its spring is gone
            kt[k] = 0.0
            continue
        r = np.sqrt(r2)
        delta = 1.0 - r / sig
        e += pair_energy(delta, alpha, eps, 0.0)
        fn = pair_force(delta, sig, alpha, eps, 0.0)
        fm = fn / r
        g[2 * i] -= fm * dx
        g[2 * i + 1] -= fm * dy
        g[2 * j] += fm * dx
        g[2 * j + 1] += fm * dy
        tx = -dy / r
        ty = dx / r
        k_new = kappa * pair_stiffness(delta, sig, alpha, eps, 0.0)
        s = xi[k]
        if kt[k] > 0.0:          # a lasting contact: advance by the slip since the anchor
            if k_new > kt[k]:
                s *= kt[k] / k_new           # loading: keep F_t, so E_t falls (module docstring)
            ax, ay = _separation(x0, y0, i, j, Lx, Ly, iLx, iLy, gL)
            # the slip along the mean of the old and new tangents (a midpoint rule: second order in
            # the step, so a collision integrated with step dt creates no energy beyond O(dt^2))
            ra = np.sqrt(ax * ax + ay * ay)
            mx = tx - ay / ra
            my = ty + ax / ra
            mn = np.sqrt(mx * mx + my * my)
            s += ((dx - ax) * mx + (dy - ay) * my) / mn \
                - (R[i] * (q[2 * n + i] - anchor[2 * n + i]) + R[j] * (q[2 * n + j] - anchor[2 * n + j]))
        else:
            s = 0.0              # a new contact starts with a relaxed spring
        cap = mu * fn
        if k_new * abs(s) > cap:
            s = cap / k_new if s > 0.0 else -cap / k_new     # slides at the Coulomb cap
        xi[k] = s
        kt[k] = k_new
        ft = k_new * s           # F_t on j is -ft t, on i +ft t
        e += 0.5 * ft * s
        g[2 * i] += ft * tx
        g[2 * i + 1] += ft * ty
        g[2 * j] -= ft * tx
        g[2 * j + 1] -= ft * ty
        g[2 * n + i] += R[i] * ft
        g[2 * n + j] += R[j] * ft
    anchor[:] = q
    return e


@pytest.mark.parametrize("alpha", [2.0, 2.5, 1.5])
@pytest.mark.parametrize("mu", [0.3, np.inf])
def test_the_three_pass_kernel_gives_the_one_loops_bits(alpha, mu):
    # along a path that forms, loads, slides and opens springs (random kicks of every coordinate;
    # counted), the three-pass kernel and one loop give the same energies, forces, torques, springs
    rng = np.random.default_rng(4)
    p = random_frictional(64, 0.9, mu, seed=5, alpha=alpha)
    nl = NeighborList(1.4, 0.3, p.radii)
    pi, pj = nl.build(p.positions, p.box.lengths, p.box.tilt)
    args = FRICTIONAL.kernel_args(p, pi, pj)
    prm = args[0]
    ref = (prm, pi, pj, args[3].copy(), args[4].copy(), args[5].copy())      # the one loop's own springs
    q = FRICTIONAL.coordinates(p)
    g, h = np.empty_like(q), np.empty_like(q)
    formed = loaded = opened = sliding = 0
    for step in range(40):
        kt_before = args[4].copy()
        e = FRICTIONAL.force_kernel(q, args, g)
        e0 = _one_loop(q, ref, h)
        assert e == e0 and np.array_equal(g, h)
        for a, b in zip(args[3:6], ref[3:6]):
            assert np.array_equal(a, b)
        xi, kt, fn = args[3], args[4], args[6][6]
        formed += np.count_nonzero(kt)
        loaded += np.count_nonzero((kt_before > 0) & (kt > kt_before))
        opened += np.count_nonzero((kt_before > 0) & (kt == 0))
        sliding += np.count_nonzero((kt > 0) & np.isclose(kt * np.abs(xi), mu * fn, rtol=1e-12, atol=0))
        q = q + 2e-3 * rng.standard_normal(q.size)
    # a harmonic contact's k_t does not depend on its overlap: no loading to rescale
    assert formed > 100 and opened > 10 and (loaded > 10 if alpha != 2.0 else loaded == 0) and np.all(np.isfinite(g))
    assert (sliding > 10) if np.isfinite(mu) else (sliding == 0)
