"""Enthalpy minimization in a deformable periodic cell: packings at fixed pressure, shear-stabilized.

A packing made in a fixed square box keeps a residual shear stress, and near jamming a growing
fraction of such packings is unstable to some shear of the box (G < 0).  Letting the cell relax
removes them (Dagois-Bohy, Tighe, Simon, Henkes, van Hecke, PRL 109, 095703 (2012)): minimize

    H = U + P0 V

over the particle coordinates and the cell h (upper triangular: in 2D area, pure and simple shear;
in 3D volume and five shears).  The cell is h = (I + e) h_ref with e upper triangular, and the
particles move with it, x = (I + e) x_ref.  With the virial sum S = sum_c |f_c| r_c n_c n_c^T
(stress sigma = S / V), dU/dh = -S h^-T and d(P0 V)/dh = P0 V h^-T, so

    dH/de = (P0 V I - S) (I + e)^-T,       -dH/dx_ref = (I + e)^T F .

FIRE's coordinates are the model's, translations x_ref, then b = L_bar e_ab for a <= b (Voigt
order xx, yy[, zz], [yz, xz,] xy; L_bar = V^(1/d), at least the pair list's range, so a change |db|
moves no listed pair by more than |db| and FIRE's displacement test covers the cell too), with mass
m_cell = V / L_bar^2 per cell coordinate, so that a cell mode of modulus B vibrates at sqrt(B) like
a contact of stiffness k at sqrt(k/m) (m = 1).  (Cell coordinates b = r_list e with their mass
V / r_list^2 gave FIRE 5-20 times more steps: its velocity mixing is not mass-weighted.)
Newton polishes on the full Hessian with the cell rows: at the current state in
the coordinates (u, e), x' = (I + e) x + u, h' = (I + e) h, the blocks are the contact Hessian, the
affine fields Xi_k (generalized forces per unit e_k, ``ParticleModel.affine_field``) and the affine
energies sum_c a_k . K_c a_l plus P0 V d^2 det(I + e); the cell block is solved by its Schur
complement (one factorization of the particle block, d(d+1)/2 + 1 solves).

Converged means the force residual of :func:`~jamrepro.solvers.minimize.minimize` **and** the
stress residual max_ab |sigma_ab - P0 delta_ab| / P0 below max(stress_tol, floor_factor * floor):
the float64 floor eps_mach L / <sigma delta> bounds the stress's relative precision as it bounds
the forces' (a contact force is known to that relative error).
"""
from __future__ import annotations

import functools
import logging
import time
from dataclasses import dataclass, replace
from typing import NamedTuple

import numba as nb
import numpy as np

from ..geometry.contacts import check_no_coincident
from ..geometry.neighbors import pair_list
from ..model.box import Box
from ..model.particle_model import ParticleModel, central_affine_field
from . import fire
from .convergence import Convergence
from .minimize import (CHUNK, MinimizeResult, NotConvergedError, Measures, _inverse_masses, _scaled_dt,
                       kick_size, measures)
from .stability import backbone_stability
from .newton import newton_matrix

log = logging.getLogger(__name__)

#: stress residual |sigma - P0 I| / P0 a converged packing reaches (or floor_factor times the floor)
STRESS_TOL = 1e-10
#: a converged state must be stable to every cell deformation: the lowest eigenvalue of the relaxed
#: cell block (Schur complement) above -CELL_STABILITY times its largest; else a kick along it
CELL_STABILITY = 1e-9
#: kicks off unstable stationary points before the minimization gives up (flagged, not converged)
MAX_KICKS = 5
#: size of a kick: the strain along the unstable direction, relative (|e| = KICK_STRAIN)
KICK_STRAIN = 1e-3


def cell_strain_entries(dim: int) -> tuple[np.ndarray, np.ndarray]:
    """The free entries (a, b), a <= b, of the upper-triangular cell strain, in Voigt order.

    Args: dim, 2 or 3.  Returns: (rows, cols) int64 arrays of length d(d+1)/2: 2D xx, yy, xy;
    3D xx, yy, zz, yz, xz, xy.
    """
    if dim == 2:
        return np.array([0, 1, 0]), np.array([0, 1, 1])
    if dim == 3:
        return np.array([0, 1, 2, 1, 0, 0]), np.array([0, 1, 2, 2, 2, 1])
    raise ValueError(f"dim must be 2 or 3, got {dim!r}")


@nb.njit(cache=True)
def _strained_cell(qb, h_ref, ell, rows, cols):
    """M = I + e from the cell coordinates qb = l e_(rows, cols), and h = M h_ref (both upper
    triangular; explicit loops: a BLAS call per 2 x 2 product would cost more than the pairs)."""
    d = h_ref.shape[0]
    M = np.zeros((d, d))
    for a in range(d):
        M[a, a] = 1.0
    for k in range(rows.shape[0]):
        M[rows[k], cols[k]] += qb[k] / ell
    h = np.zeros((d, d))
    for a in range(d):
        for b in range(a, d):
            acc = 0.0
            for c in range(a, b + 1):
                acc += M[a, c] * h_ref[c, b]
            h[a, b] = acc
    return M, h


@nb.njit(cache=True)
def _upper_inverse(M):
    """The inverse of an upper-triangular matrix (back substitution)."""
    d = M.shape[0]
    inv = np.zeros((d, d))
    for b in range(d - 1, -1, -1):
        inv[b, b] = 1.0 / M[b, b]
        for a in range(b - 1, -1, -1):
            acc = 0.0
            for c in range(a + 1, b + 1):
                acc += M[a, c] * inv[c, b]
            inv[a, b] = -acc / M[a, a]
    return inv


@functools.lru_cache(maxsize=None)
def enthalpy_kernel(cell_kernel):
    """The FIRE force function of H = U + P0 V for a model's ``cell_kernel`` (built once per kernel).

    Args: cell_kernel, numba ``(q, L, tilt, args, f, s) -> E`` (``ParticleModel.cell_kernel``).
    Returns: numba ``(q, eargs, f) -> H`` with eargs = (args, h_ref (d, d), P0, l (the length of a
    cell coordinate, b = l e), rows, cols, n_trans, q_buf, f_buf, s_buf): q and f are [model
    coordinates | cell coordinates].
    """

    @nb.njit(error_model="numpy")
    def kernel(q, eargs, f):
        args, h_ref, P0, ell, rows, cols, n_trans, qm, fm, s = eargs
        d = h_ref.shape[0]
        n_model = qm.shape[0]
        M, h = _strained_cell(q[n_model:], h_ref, ell, rows, cols)
        L = np.empty(d)
        for a in range(d):
            L[a] = h[a, a]
        tilt = np.zeros(3)
        tilt[0] = h[0, 1] / h[1, 1]
        if d == 3:
            tilt[1] = h[0, 2] / h[2, 2]
            tilt[2] = h[1, 2] / h[2, 2]
        for i in range(n_trans // d):                    # x = M x_ref
            for a in range(d):
                acc = 0.0
                for b in range(a, d):
                    acc += M[a, b] * q[i * d + b]
                qm[i * d + a] = acc
        for k in range(n_trans, n_model):                # orientations are not strained
            qm[k] = q[k]
        e = cell_kernel(qm, L, tilt, args, fm, s)
        for i in range(n_trans // d):                    # f_ref = M^T F
            for b in range(d):
                acc = 0.0
                for a in range(b + 1):
                    acc += M[a, b] * fm[i * d + a]
                f[i * d + b] = acc
        for k in range(n_trans, n_model):
            f[k] = fm[k]
        V = 1.0
        for a in range(d):
            V *= L[a]
        Mi = _upper_inverse(M)
        for k in range(rows.shape[0]):         # G = (P0 V I - S) M^-T at (a, b)
            a, b = rows[k], cols[k]
            acc = 0.0
            for c in range(b, d):              # (M^-T)_cb = Mi_bc, nonzero for c >= b
                acc += ((P0 * V if a == c else 0.0) - s[a, c]) * Mi[b, c]
            f[n_model + k] = -acc / ell
        return e + P0 * V

    return kernel


@dataclass
class EnthalpyResult(MinimizeResult):
    """A packing minimized at fixed pressure in a deformable cell (its box is the relaxed cell).

    Adds to :class:`~.minimize.MinimizeResult` (whose ``energy`` is U):
        pressure_target: P0, eps/d_small^d.  enthalpy: U + P0 V, eps.
        stress_residual: max_ab |sigma_ab - P0 delta_ab| / P0.  stress_target: what it converged to.
        kicks: stationary points unstable to a cell deformation, or in the particle block at the
            relaxed cell (``solvers.stability``), that the run stepped off.
    """

    pressure_target: float = np.nan
    enthalpy: float = np.nan
    stress_residual: float = np.nan
    stress_target: float = np.nan
    kicks: int = 0


@dataclass(frozen=True)
class _CellState:
    """One configuration of the enthalpy minimization: the model state (its box the current cell),
    its coordinates, the force measures and the stress."""

    state: object
    q: np.ndarray
    m: Measures
    stress: np.ndarray
    stress_residual: float
    gradient: np.ndarray      # dH/de at e = 0, (n_cell,), eps

    @property
    def merit(self) -> float:
        """|grad H| with the cell entries as forces on L_bar: sqrt(sum |F_i|^2 + |dH/de|^2 / L_bar^2)."""
        lbar = self.state.box.volume ** (1.0 / self.state.box.dim)
        return float(np.sqrt(np.sum(self.m.fnorm ** 2) + np.sum(self.gradient ** 2) / lbar ** 2))


def minimize_enthalpy(packing, pressure: float, tol: float = 1e-12, stress_tol: float = STRESS_TOL,
                      floor_factor: float = 10.0, max_steps: int = 1_000_000, newton: bool = True,
                      newton_switch: float = 1e-4, skin: float = 0.3, params: fire.FireParameters | None = None,
                      precondition: bool | None = None, raise_on_fail: bool = True,
                      model: ParticleModel | None = None) -> EnthalpyResult:
    """Minimize H = U + P0 V over the coordinates and the cell (upper triangular): FIRE, then Newton.

    Args:
        packing: the starting state (its box becomes the reference cell); for spheres a Packing.
        pressure: P0 > 0, eps/d_small^d.
        tol: target force residual (relative, as :func:`~.minimize.minimize`).
        stress_tol: target stress residual max |sigma - P0 I| / P0.
        floor_factor: both converge to max(tol, floor_factor * float64 floor).
        max_steps: FIRE iteration limit (NotConvergedError, or flagged with raise_on_fail=False).
        newton, newton_switch: FIRE runs until both residuals are below newton_switch, then Newton
            polishes on the Hessian with the cell rows.
        skin: neighbor-list skin, d_small (a quarter each for particle moves and cell strain).
        params: FIRE parameters.  precondition: Jacobi FIRE masses (default: nonlinear contacts).
        model: the particle model (default ``packing.model``); it must have a ``cell_kernel``.
    Returns: :class:`EnthalpyResult`, its packing in the relaxed cell.
    """
    if not (np.isfinite(pressure) and pressure > 0):
        raise ValueError(f"pressure must be > 0 (eps/d_small^d), got {pressure!r}")
    conv = Convergence(tol, "relative", floor_factor, stress_tol)
    if int(max_steps) < 1:
        raise ValueError(f"max_steps must be >= 1, got {max_steps!r}")
    model = model or packing.model
    if model.cell_kernel is None:
        raise ValueError(f"model {model.name!r} has no cell_kernel: it cannot relax its cell")
    if model.history:
        raise ValueError(f"model {model.name!r} carries per-pair history: enthalpy minimization is not supported")
    params = params or fire.FireParameters()
    precondition = model.nonlinear(packing) if precondition is None else precondition
    with_box = model.with_box or (lambda s, box: replace(s, box=box))
    t0 = time.perf_counter()
    P0 = float(pressure)
    layout = model.layout(packing)
    d = layout.dim
    rows, cols = cell_strain_entries(d)
    q = model.coordinates(packing)
    x = layout.translations(q)
    x[:] = packing.box.wrap_centered(x)
    st = model.with_coordinates(packing, q)
    r_list = model.cutoff(st) + skin
    reach = None if model.reach is None else model.reach(st)
    builds = 0

    def build(state, qq):
        nonlocal builds
        builds += 1
        xx = layout.translations(qq)
        pi, pj = pair_list(xx, state.box.lengths, state.box.tilt, r_list, None, reach,
                           skin if reach is not None else 0.0)
        return pi, pj, xx.copy(), np.array(state.box.cell)

    def evaluate(state, qq, pi, pj) -> _CellState:
        m = measures(model, state, qq, pi, pj)
        V = state.box.volume
        S = model.stress_sum(state, m.contacts) if m.contacts.size else np.zeros((d, d))
        sigma = S / V
        g = P0 * V * np.eye(d)[rows, cols] - S[rows, cols]
        return _CellState(state, qq, m, sigma, float(np.max(np.abs(sigma - P0 * np.eye(d)))) / P0, g)

    pi, pj, x_build, h_build = build(st, q)
    check_no_coincident(st.box, x, pi, pj, model.cutoff(st))
    cs = evaluate(st, q, pi, pj)
    nq = q.size
    v, fstate = fire.new_state(_scaled_dt(params, model, st, cs.m), nq + rows.size)
    kernel = enthalpy_kernel(model.cell_kernel)
    fire_steps = newton_steps = 0
    switch = newton_switch
    converged = False
    msg = ""
    kicks = 0

    def targets(c: _CellState):
        return conv.target(c.m.floor), conv.stress_target(c.m.floor)

    while True:
        st, q, m = cs.state, cs.q, cs.m
        target, s_target = targets(cs)
        if m.res <= target and cs.stress_residual <= s_target:
            # judged again on a fresh pair list: no pair may have been missed on the way
            pi, pj, x_build, h_build = build(st, q)
            cs = evaluate(st, q, pi, pj)
            target, s_target = targets(cs)
            if cs.m.res <= target and cs.stress_residual <= s_target:
                unstable = _unstable_cell_direction(model, layout, cs, P0, rows, cols)
                particles = backbone_stability(model, cs.state, cs.m.contacts, cs.m.fs.rattler) \
                    if unstable is None else None
                if unstable is None and particles.stable:
                    converged = True
                    break
                # a stationary point unstable to a shear of the cell (or, in the particle block, to
                # a mode of the backbone at this cell): step off it along the unstable direction and go on
                kicks += 1
                if kicks > MAX_KICKS:
                    msg = f"still unstable to a {'cell deformation' if particles is None else 'particle mode'} " \
                          f"after {MAX_KICKS} kicks"
                    break
                if particles is None:
                    cs = _kick(model, layout, cs, unstable, rows, cols, with_box)
                else:
                    size = kick_size(particles, float(np.mean(model.overlap_length(cs.state, cs.m.contacts))),
                                     target * cs.m.fbar, kicks)
                    qk = cs.q + size * particles.mode
                    cs = _CellState(model.with_coordinates(cs.state, qk), qk, cs.m, cs.stress, cs.stress_residual,
                                    cs.gradient)
                    newton = False           # Newton's merit is minimized by the saddle as well
                pi, pj, x_build, h_build = build(cs.state, cs.q)
                cs = evaluate(cs.state, cs.q, pi, pj)
                v[:] = 0.0
                switch = newton_switch
            continue
        if fire_steps >= max_steps:
            msg = f"FIRE hit max_steps={max_steps}"
            break
        fbar = m.fbar if m.fbar > 0 else P0        # no contacts yet: the force of P0 on a unit face
        f_stop = max(switch, target) if newton else target          # FIRE stops at these residuals
        s_stop = max(switch, s_target) if newton else s_target
        fire_tol = max(f_stop * fbar, 1e-300)
        V = st.box.volume
        # cell coordinates b = L_bar e (L_bar = V^(1/d) >= r_list): a change |db| moves no listed pair
        # by more than |db| r_list / L_bar <= |db| (|e|_2 <= |e|_F), so FIRE's displacement test
        # covers the cell's strain since the list was built
        ell = V ** (1.0 / d)
        # a cell entry counts as |f_b| w = (|sigma - P0| / P0) fbar f_stop / s_stop: below fire_tol
        # exactly when its stress residual is below s_stop
        w_cell = np.full(rows.size, ell * fbar / (V * P0) * f_stop / s_stop)
        pv = _scaled_dt(params, model, st, m).array()
        pv = np.concatenate([pv, np.full(layout.n_dof - layout.n_translation, 1.0 / layout.orientation_length),
                             w_cell])
        base = _inverse_masses(model, st, layout, m) if precondition else layout.inverse_masses()
        inv_mass = np.concatenate([base, np.full(rows.size, ell ** 2 / V)])      # cell mass V / ell^2
        qe = np.concatenate([q, np.zeros(rows.size)])
        h_now = np.array(st.box.cell)
        eargs = (model.kernel_args(st, pi, pj), h_now, P0, ell, rows, cols,
                 layout.n_translation, np.empty(nq), np.empty(nq), np.empty((d, d)))
        # the list was built at (x_build, h_build): FIRE measures particle moves against the affine
        # image of x_build in this chunk's cell, and the cell coordinates against those of h_build
        A = h_now @ np.linalg.inv(h_build)
        e_build = h_build @ np.linalg.inv(h_now) - np.eye(d)
        q_ref = np.concatenate([(x_build @ A.T).ravel(), q[layout.n_translation:], ell * e_build[rows, cols]])
        status, _, fm, steps = fire.run(kernel, eargs, qe, v, fstate, inv_mass, layout.n_translation, d,
                                             q_ref, 0.25 * skin, fire.NO_SHELL, 0.0, fire_tol, -np.inf, min(CHUNK, max_steps - fire_steps), pv)
        fire_steps += steps
        M, h = _strained_cell(qe[nq:], h_now, ell, rows, cols)
        qn = qe[:nq].copy()
        xn = layout.translations(qn)
        xn[:] = layout.translations(qe[:nq]) @ M.T
        st_new = model.with_coordinates(with_box(st, Box.from_cell(h)), qn)
        if status == fire.REBUILD:
            pi, pj, x_build, h_build = build(st_new, qn)
        cs = evaluate(st_new, qn, pi, pj)
        log.debug("enthalpy FIRE status %d after %d steps: res %.3e stress %.3e", status, fire_steps, cs.m.res,
                  cs.stress_residual)
        if status in (fire.REBUILD, fire.MAX_STEPS):
            continue
        if status == fire.STALLED:
            switch = min(switch, 1e-3)
        k = 0
        if newton:
            cs, k = _polish(model, layout, cs, evaluate, build, (pi, pj, x_build, h_build), P0, rows, cols, tol,
                            stress_tol, skin, r_list, with_box)
            newton_steps += k
            if k:
                v[:] = 0.0
            pi, pj, x_build, h_build = build(cs.state, cs.q)      # the polished state's own list
            cs = evaluate(cs.state, cs.q, pi, pj)
        if steps == 0 and k == 0 and switch <= 1e-300:
            msg = "neither FIRE nor Newton moves the state any more"
            break
        switch = max(switch * 1e-2, 1e-300)
    st, m = cs.state, cs.m
    target, s_target = conv.target(m.floor), conv.stress_target(m.floor)
    U = float(m.energy)
    out = EnthalpyResult(st, U, m.res, m.fmax, m.floor, target, converged, bool(m.contacts.size > 0),
                         fire_steps, newton_steps, builds, time.perf_counter() - t0, cs.stress, msg,
                         pressure_target=P0, enthalpy=U + P0 * st.box.volume,
                         stress_residual=cs.stress_residual, stress_target=s_target, kicks=kicks,
                         stable=True if converged else None, stability_restarts=kicks)
    if not converged and raise_on_fail:
        raise NotConvergedError(f"enthalpy minimization did not converge: {msg}; residual {m.res:.3g} "
                                f"(target {target:.3g}), stress residual {cs.stress_residual:.3g} "
                                f"(target {s_target:.3g})")
    return out


def cell_hessian(model: ParticleModel, state, contacts, pressure: float, rows, cols):
    """The cell rows of the enthalpy Hessian in the coordinates (u, e) of the module docstring.

    Args: model; state; contacts, its Contacts; pressure P0; rows, cols, the cell entries
    (:func:`cell_strain_entries`).
    Returns: (xi (n_cell, n_dof): the generalized forces per unit e_k, i.e. -d^2H/du de_k;
    A (n_cell, n_cell): d^2H/de_k de_l of the affine map, eps).
    """
    layout = model.layout(state)
    d = layout.dim
    blocks = model.contact_blocks(state, contacts)
    field_of = model.affine_field or central_affine_field
    gi, gj = layout.dof_index(contacts.i), layout.dof_index(contacts.j)
    nc = rows.size
    E = np.zeros((nc, d, d))
    E[np.arange(nc), rows, cols] = 1.0
    xi = np.zeros((nc, layout.n_dof))
    A = np.zeros((nc, nc))
    for k in range(nc):
        fk = field_of(state, contacts, blocks, E[k])
        np.add.at(xi[k], gi, fk.on_i)
        np.add.at(xi[k], gj, fk.on_j)
        A[k, k] = fk.energy
    for k in range(nc):
        for l in range(k + 1, nc):
            both = field_of(state, contacts, blocks, E[k] + E[l]).energy
            A[k, l] = A[l, k] = 0.5 * (both - A[k, k] - A[l, l])
    V = state.box.volume
    diag = rows == cols                      # P0 V det(I + e): d^2/de_aa de_bb = P0 V for a != b
    for k in np.flatnonzero(diag):
        for l in np.flatnonzero(diag):
            if k != l:
                A[k, l] += pressure * V
    return xi, A


class CellSchur(NamedTuple):
    """The cell block of the enthalpy Hessian with the particles relaxed (the Schur complement).

    Args: schur (n_cell, n_cell), A - Xi^T H^+ Xi symmetrized (eps; V times the relaxed
    stress-strain coefficients in the cell's own strain entries); xi (n_cell, n_dof), the affine
    fields; Z (n_cell, n_dof), H^+ Xi (the non-affine response per unit e_k); uF (n_dof,), H^+ F.
    """

    schur: np.ndarray
    xi: np.ndarray
    Z: np.ndarray
    uF: np.ndarray


def cell_schur(model, layout, state, fs, P0, rows, cols) -> CellSchur | None:
    """:class:`CellSchur` of a configuration (one factorization of the particle block), or None
    when a solve fails.  Args: model; layout; state; fs, its ForceState; P0; rows, cols."""
    system = newton_matrix(model, state, layout, fs)
    if system is None:
        return None
    xi, A = cell_hessian(model, state, fs.contacts, P0, rows, cols)
    uF = system.solve(fs.f)
    Z = [system.solve(x) for x in xi]
    if uF is None or any(z is None for z in Z):
        return None
    Z = np.array(Z)
    schur = A - xi @ Z.T
    return CellSchur(0.5 * (schur + schur.T), xi, Z, uF)


def _polish(model, layout, cs: _CellState, evaluate, build, lists, P0, rows, cols, tol, stress_tol,
            skin, r_list, with_box, max_steps: int = 20):
    """Newton steps with the cell rows from ``cs``; returns (best state, accepted steps).

    Each trial point keeps the pair list while no particle moved more than a quarter skin from
    the list's affine image and the strain since the build moves no pair more than a quarter skin
    (the spectral norm of h h_build^-1 - I times the list range), else the list is rebuilt."""
    pi, pj, x_build, h_build = lists
    best = cs
    k = 0
    stall = 0
    d = layout.dim
    for _ in range(max_steps):
        m = cs.m
        if (m.res <= tol and cs.stress_residual <= stress_tol) or m.fs.rattler.all():
            break
        sc = cell_schur(model, layout, cs.state, m.fs, P0, rows, cols)
        # the cell block must be stable: Newton on an indefinite one walks onto a saddle of H (a
        # converged state unstable to some shear); FIRE, which only goes downhill, takes over
        if sc is None or np.linalg.eigvalsh(sc.schur)[0] <= 0:
            break
        xi, Z, uF = sc.xi, sc.Z, sc.uF
        try:
            e = np.linalg.solve(sc.schur, -cs.gradient + xi @ uF)
        except np.linalg.LinAlgError:
            break
        du = uF + e @ Z
        merit = cs.merit
        accepted = False
        lam = 1.0
        for _ in range(6):
            M = np.eye(d)
            M[rows, cols] += lam * e
            h = M @ np.array(cs.state.box.cell)
            qt = cs.q + lam * du
            xt = layout.translations(qt)
            xt[:] = layout.translations(cs.q) @ M.T + lam * layout.translations(du)
            try:
                st_t = model.with_coordinates(with_box(cs.state, Box.from_cell(h)), qt)
            except ValueError:
                lam *= 0.5
                continue
            A_list = h @ np.linalg.inv(h_build)
            moved = np.sqrt(np.max(np.sum((xt - x_build @ A_list.T) ** 2, axis=1)))
            if moved > 0.25 * skin or np.linalg.norm(A_list - np.eye(d), 2) * r_list > 0.25 * skin:
                pi, pj, x_build, h_build = build(st_t, qt)
            ct = evaluate(st_t, qt, pi, pj)
            if ct.merit < merit:
                accepted = True
                break
            lam *= 0.5
        if not accepted:
            break
        stall = stall + 1 if (lam == 1.0 and ct.merit > 0.5 * merit) else 0
        cs = ct
        k += 1
        if _worse(best, cs, tol, stress_tol):
            best = cs
        if stall >= 2:
            break
    return best, k


def _unstable_cell_direction(model, layout, cs: _CellState, P0, rows, cols):
    """The cell strain direction (n_cell,) along which the relaxed enthalpy decreases, or None when
    the cell block is stable (lowest eigenvalue >= -CELL_STABILITY times the largest)."""
    sc = cell_schur(model, layout, cs.state, cs.m.fs, P0, rows, cols)
    if sc is None:
        return None
    w, vecs = np.linalg.eigh(sc.schur)
    if w[0] >= -CELL_STABILITY * abs(w[-1]):
        return None
    return vecs[:, 0], sc


def _kick(model, layout, cs: _CellState, unstable, rows, cols, with_box) -> _CellState:
    """The state strained by KICK_STRAIN along the unstable cell direction, the particles moved by
    their non-affine response to it (u = H^+ Xi e)."""
    direction, sc = unstable
    d = layout.dim
    e = KICK_STRAIN * direction
    M = np.eye(d)
    M[rows, cols] += e
    du = e @ sc.Z
    q = cs.q + du
    x = layout.translations(q)
    x[:] = layout.translations(cs.q) @ M.T + layout.translations(du)
    state = model.with_coordinates(with_box(cs.state, Box.from_cell(M @ np.array(cs.state.box.cell))), q)
    return _CellState(state, q, cs.m, cs.stress, cs.stress_residual, cs.gradient)


def _worse(a: _CellState, b: _CellState, tol, stress_tol) -> bool:
    """True when b is closer to convergence than a (the larger of its two residuals over its target)."""
    def badness(c):
        return max(c.m.res / tol, c.stress_residual / stress_tol)
    return badness(b) < badness(a)
