"""Newton polish on the sparse Hessian of the contact network, for any particle model.

Near jamming FIRE converges slowly; once the contact network has stopped changing, Newton
steps ``H dq = F`` converge quadratically.  The Hessian is assembled from the model's
per-contact blocks (:func:`~jamrepro.model.particle_model.assemble_hessian`).  One backbone
particle's translations are pinned, which removes the d global translations (the zero modes of
a periodic packing) without a dense projector; total force vanishes by Newton's third law, so
the pinned particle is balanced when all others are.  Rattlers are part of the step with a
diagonal shift mu on their coordinates (twice the largest tension |f/r| plus 1e-3 of the mean
stiffness): a rattler with no contact stays put, one with an unbalanced contact takes a nearly
exact Newton step along it.  Holding rattlers fixed instead would leave their unbalanced forces
on the pinned particle (by Newton's third law the backbone forces sum to minus the rattler
forces).  The polish (``solvers.minimize.polish``) damps the steps Levenberg-Marquardt style
until they lower the force norm.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import scipy.sparse as sp

from ..geometry.contacts import Contacts, find_contacts, rattler_mask
from ..model.particle_model import DofLayout, ParticleModel, assemble_hessian
from .linear import SingularMatrixError, factorize


@dataclass(frozen=True)
class ForceState:
    """Energy, forces, contacts and rattlers of one configuration q.

    Args:
        energy: total energy (eps).
        f: generalized forces -dE/dq, flat (n_dof,).
        contacts: the :class:`Contacts` of q.
        rattler: (N,) rattler mask by the model's rule.
        state: the model state at q (what ``contact_blocks`` reads besides the contacts: the
            orientations of a model that has them).
    """

    energy: float
    f: np.ndarray
    contacts: Contacts
    rattler: np.ndarray
    state: object = None


def force_state(model: ParticleModel, state, q: np.ndarray, pi: np.ndarray, pj: np.ndarray) -> ForceState:
    """Energy, forces, contacts and rattlers of one configuration.

    Args: model; state (parameters and box); q (n_dof,) coordinates; pi, pj (m,) candidate pairs.
    Returns: :class:`ForceState`.
    """
    f = np.empty_like(q)
    e = model.force_kernel(q, model.kernel_args(state, pi, pj), f)
    c = find_contacts(model, state, q, pi, pj)
    layout = model.layout(state)
    return ForceState(e, f, c, rattler_mask(c.i, c.j, layout.n_particles, model.min_contacts(layout.dim)),
                      model.with_coordinates(state, q))


class PinnedSolve(NamedTuple):
    """A factorized Newton matrix (H + shifts) with one backbone particle's translations pinned.

    Args: lu, the SuperLU factorization of the free block; free (n_free,) the unpinned entries
    of q; n_dof, the length of q.
    """

    lu: object
    free: np.ndarray
    n_dof: int

    def solve(self, rhs: np.ndarray):
        """dq (n_dof,) with H dq = rhs on the free entries, 0 on the pinned ones; None on failure.

        Args: rhs (n_dof,) generalized forces (eps/d_small).
        """
        try:
            sol = self.lu.solve(rhs[self.free])
        except RuntimeError:
            return None
        if not np.all(np.isfinite(sol)):
            return None
        dq = np.zeros(self.n_dof)
        dq[self.free] = sol
        return dq


def newton_matrix(model: ParticleModel, state, layout: DofLayout, fs: ForceState, damping: float = 0.0):
    """The factorized Newton matrix of a configuration (:class:`PinnedSolve`), None if singular.

    The Hessian of the contacts, plus the rattler shift mu (module docstring) and ``damping``
    times the mean contact stiffness on the diagonal; one backbone particle's translations pinned.

    Args: model; state; layout, its DofLayout; fs, the ForceState; damping, Levenberg-Marquardt
    shift in units of the mean contact stiffness.
    """
    c, ratt = fs.contacts, fs.rattler
    at_q = fs.state if fs.state is not None else state
    H = assemble_hessian(layout, c.i, c.j, model.contact_blocks(at_q, c))
    if c.size:
        k_mean = float(np.mean(model.contact_stiffness(state, c)))
        t_max = float(np.max(model.contact_force(state, c) / c.r))
    else:
        k_mean, t_max = 1.0, 0.0
    # rattler shift: just enough to lift the (negative) tension term -f/r, small against the
    # radial stiffness, so a touching rattler's radial step is a Newton step
    mu = 2.0 * t_max + 1e-3 * k_mean
    H = H + sp.diags(np.where(ratt, mu, 0.0)[layout.particle_of_dof()] + damping * k_mean)
    backbone = np.flatnonzero(~ratt)
    pinned = backbone[0] if backbone.size else 0     # no backbone yet (a state far from jamming): pin particle 0
    free = np.setdiff1d(np.arange(layout.n_dof), layout.dof_index([pinned])[0, :layout.dim])
    try:
        lu = factorize(H[free][:, free], model.symmetric)
    except SingularMatrixError:
        return None
    return PinnedSolve(lu, free, layout.n_dof)


def newton_step(model: ParticleModel, state, layout: DofLayout, fs: ForceState, damping: float = 0.0):
    """One Newton displacement dq (n_dof,) solving (H + damping I) dq = F; zero for the pinned
    particle's translations.

    Args: model; state; layout, its DofLayout; fs, the ForceState of the configuration;
    damping, Levenberg-Marquardt shift in units of the mean contact stiffness.

    ``damping`` > 0 (units of the mean contact stiffness) gives the Levenberg-Marquardt step,
    which stays a descent direction where H is indefinite (a state still far from its minimum).
    Returns None if the solve fails.
    """
    system = newton_matrix(model, state, layout, fs, damping)
    return None if system is None else system.solve(fs.f)
