"""Newton polish on the sparse Hessian of the contact network.

Near jamming FIRE converges slowly; once the contact network has stopped
changing, Newton steps ``H dx = F`` converge quadratically.  Rattlers are
held fixed and one backbone particle is pinned, which removes the d global
translations (the zero modes of a periodic packing) without a dense
projector; total force vanishes by Newton's third law, so the pinned particle
is balanced when all others are.  Rattlers are part of the step with a
diagonal shift mu on their coordinates (twice the largest tension |f/r| plus 1e-3 of the
mean stiffness): a rattler with no contact stays put, one with an unbalanced contact takes
a nearly exact Newton step along it.  Holding rattlers fixed instead would
leave their unbalanced forces on the pinned particle (by Newton's third law the
backbone forces sum to minus the rattler forces).  The polish (``solvers.minimize.polish``) damps the
steps Levenberg-Marquardt style until they lower the force norm.
"""
from __future__ import annotations

import warnings

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..model.spheres import contacts, energy_forces, hessian_blocks, sparse_hessian
from .contacts import rattler_mask


def backbone_state(x, R, L, shear, pi, pj, alpha, eps):
    """Forces, energy, contacts and rattler mask of one configuration."""
    n, d = x.shape
    f = np.empty_like(x)
    e = energy_forces(x, R, L, shear, pi, pj, alpha, eps, f)
    ci, cj, delta, r, nvec = contacts(x, R, L, shear, pi, pj)
    ratt = rattler_mask(ci, cj, n, d + 1)
    return e, f, (ci, cj, delta, r, nvec), ratt


def newton_step(x, R, L, shear, pi, pj, alpha, eps, contact_data, ratt, f, damping: float = 0.0):
    """One Newton displacement dx (N, d) solving (H + damping I) dx = F; zero for the pinned particle.

    ``damping`` > 0 gives the Levenberg-Marquardt step, which stays a descent direction where H
    is indefinite (a state still far from its minimum).  Returns None if the solve fails.
    """
    n, d = x.shape
    ci, cj, delta, r, nvec = contact_data
    K = hessian_blocks(ci, cj, R, delta, r, nvec, alpha, eps)
    H = sparse_hessian(n, ci, cj, K)
    if K.shape[0]:
        sig = R[ci] + R[cj]
        k_mean = float(np.mean(eps / sig ** 2 * (alpha - 1.0) * delta ** (alpha - 2.0)))
        t_max = float(np.max(eps / sig * delta ** (alpha - 1.0) / r))
    else:
        k_mean, t_max = 1.0, 0.0
    # rattler shift: just enough to lift the (negative) tension term -f/r, small against the
    # radial stiffness, so a touching rattler's radial step is a Newton step
    mu = 2.0 * t_max + 1e-3 * k_mean
    H = H + sp.diags(np.repeat(np.where(ratt, mu, 0.0), d) + damping * k_mean)
    pinned = np.flatnonzero(~ratt)[0]
    keep = np.ones(n, dtype=bool)
    keep[pinned] = False
    free = (np.flatnonzero(keep)[:, None] * d + np.arange(d)).ravel()
    Hf = H[free][:, free].tocsc()
    with warnings.catch_warnings():
        warnings.simplefilter("error", spla.MatrixRankWarning)
        try:
            # symmetric mode with a symmetric ordering: ~3x cheaper than the default LU
            lu = spla.splu(Hf, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                           options=dict(SymmetricMode=True))
            sol = lu.solve(f.ravel()[free])
        except (spla.MatrixRankWarning, RuntimeError):
            return None
    if not np.all(np.isfinite(sol)):
        return None
    dx = np.zeros(n * d)
    dx[free] = sol
    return dx.reshape(n, d)
