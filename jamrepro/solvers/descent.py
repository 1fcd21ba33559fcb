"""Steepest descent: the non-inertial first relaxation after an affine jump.

FIRE carries momentum: after an affine compression its velocities can carry a state across a
shallow barrier into another basin, and a jump to a small Delta phi then lands unjammed (issue
27: 9-18 % of the rungs of an independent code at Delta phi = 1e-3).  O'Hern et al. (PRE 68,
011306 (2003)) relaxed with conjugate gradients, which do not overshoot a valley floor.  Here
the first relaxation after a jump is plain gradient flow,

    q <- q + eta M^-1 F(q),   eta = 1 / (2 max_i sum_{j in contacts(i)} k_ij) ,

(M the FIRE masses; eta below 2 / lambda_max by Gershgorin, so every step lowers E), run in
chunks of ``CHECK_EVERY`` steps until the contact network is the same at two checks in a row
(then FIRE + Newton polish as usual) or ``MAX_STEPS`` steps.
"""
from __future__ import annotations

import numba as nb
import numpy as np
from numba import types

from ..geometry.contacts import find_contacts
from ..model.particle_model import ParticleModel

REBUILD, MAX_STEPS, ZERO_ENERGY = 1, 2, 4
#: steps between two looks at the contact network
CHECK_EVERY = 200
#: the most descent steps before FIRE takes over, whatever the network does
MAX_STEPS_DESCENT = 20_000


def _descent_run(force_fn, args, q, inv_mass, n_pos, q_ref, max_disp, eta, e_stop, max_steps):
    """Gradient flow q += eta inv_mass f in place; returns (status, energy, steps).

    Args: force_fn (q, args, f) -> E, numba; args, its arguments; q (n_dof,) coordinates;
    inv_mass (n_dof,); n_pos, positions are the first n_pos entries; q_ref (n_pos,) positions at
    the last list build; max_disp, the displacement (d_small) that makes the list stale; eta, the
    step (d_small^2 / eps); e_stop, the energy (eps) below which the state is unjammed; max_steps.
    """
    f = np.empty_like(q)
    e = force_fn(q, args, f)
    d2 = max_disp * max_disp
    steps = 0
    while steps < max_steps:
        if e < e_stop:
            return ZERO_ENERGY, e, steps
        for k in range(q.shape[0]):
            q[k] += eta * inv_mass[k] * f[k]
        steps += 1
        far = False
        for k in range(n_pos):
            u = q[k] - q_ref[k]
            if u * u > d2:
                far = True
        e = force_fn(q, args, f)
        if far:
            return REBUILD, e, steps
    return MAX_STEPS, e, steps


_RESULT = types.Tuple((types.int64, types.float64, types.int64))
_COMPILED: dict = {}


def _run(force_fn, *argv):
    """:func:`_descent_run` compiled once per (kernel, argument types), cached on disk (as ``fire.run``)."""
    tys = tuple(nb.typeof(a) for a in argv)
    key = (force_fn, tys)
    fn = _COMPILED.get(key)
    if fn is None:
        kernel = types.FunctionType(types.float64(tys[1], tys[0], tys[1]))
        fn = _COMPILED[key] = nb.njit(_RESULT(kernel, *tys), cache=True, error_model="numpy")(_descent_run)
    return fn(force_fn, *argv)


def descent_step(model: ParticleModel, state, contacts, inv_mass: np.ndarray) -> float:
    """eta = 1 / (2 max_i sum_j k_ij / m_i) (module docstring); 0 without contacts.

    Args: model; state; contacts, its Contacts; inv_mass (n_dof,) FIRE's inverse masses.
    """
    if not contacts.size:
        return 0.0
    layout = model.layout(state)
    k = model.contact_stiffness(state, contacts)
    n = layout.n_particles
    ksum = np.bincount(contacts.i, k, n) + np.bincount(contacts.j, k, n)
    per = ksum * layout.translations(inv_mass).max(axis=1)
    return 0.5 / float(per.max())


def descend(model: ParticleModel, p, q: np.ndarray, inv_mass: np.ndarray, rebuild, nl, skin: float,
            e_stop: float) -> tuple[int, bool]:
    """Steepest descent from q (in place) until the contact network stops changing (module docstring).

    Args: model; p, the state (its box and parameters); q (n_dof,) coordinates, moved in place;
    inv_mass (n_dof,); rebuild, () -> (pi, pj) a fresh pair list at the current q; nl, the
    NeighborList (its reference positions); skin, d_small; e_stop, eps.
    Returns: (steps taken, True when the state unjammed on the way).
    """
    layout = model.layout(p)
    pi, pj = rebuild()
    steps, last = 0, None
    while steps < MAX_STEPS_DESCENT:
        c = find_contacts(model, p, q, pi, pj)
        eta = descent_step(model, p, c, inv_mass)
        if eta == 0.0:
            return steps, True
        keys = np.sort(np.minimum(c.i, c.j).astype(np.int64) * layout.n_particles + np.maximum(c.i, c.j))
        if last is not None and np.array_equal(keys, last):
            break
        last = keys
        todo = CHECK_EVERY
        while todo > 0:
            status, e, k = _run(model.force_kernel, model.kernel_args(p, pi, pj), q, inv_mass,
                                layout.n_translation, nl.x_ref.ravel(), 0.5 * skin, eta, e_stop, todo)
            steps, todo = steps + k, todo - k
            if status == ZERO_ENERGY:
                return steps, True
            if status == REBUILD:
                pi, pj = rebuild()
    return steps, False
