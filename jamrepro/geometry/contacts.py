"""Contact records and contact-network bookkeeping shared by every particle model.

:class:`Contacts` is the one record of touching pairs that solvers and observables pass
around: indices, overlaps, centre distances, unit normals and branch vectors.  A rattler is a
particle with fewer than ``min_contacts`` contacts (d+1 for frictionless spheres) once the
contacts of other rattlers are discarded; the removal is repeated until no new rattler appears
(O'Hern et al. 2003).
"""
from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np


@dataclass(frozen=True)
class Contacts:
    """Touching pairs (overlap delta > 0) of a configuration.

    Args:
        i, j: particle indices (m,), i < j.
        delta: dimensionless overlaps (m,).
        r: centre distances (m,), d_small.
        normal: unit vectors from i to j (m, d); for non-spherical models the contact normal.
        branch: centre-to-centre vectors r_ij (m, d), d_small (minimum image).
    """

    i: np.ndarray
    j: np.ndarray
    delta: np.ndarray
    r: np.ndarray
    normal: np.ndarray
    branch: np.ndarray

    @property
    def size(self) -> int:
        return int(self.i.size)

    def select(self, mask: np.ndarray) -> "Contacts":
        """The contacts where ``mask`` is True.  Args: mask (m,) boolean."""
        return Contacts(self.i[mask], self.j[mask], self.delta[mask], self.r[mask], self.normal[mask],
                        self.branch[mask])


def check_no_coincident(box, x: np.ndarray, pi: np.ndarray, pj: np.ndarray, scale: float) -> None:
    """Two particles at the same point have no force direction: refuse them (ValueError).

    Args: box, positions x (N, d), candidate pairs (pi, pj), and the contact scale (d_small):
    centres closer than 1e-12 of it count as coincident.
    """
    if not pi.size:
        return
    d = box.displacement(x[pi], x[pj])
    r = np.sqrt(np.sum(d * d, axis=1))
    bad = np.flatnonzero(r < 1e-12 * scale)
    if bad.size:
        k = bad[0]
        raise ValueError(f"positions: particles {pi[k]} and {pj[k]} coincide (distance {r[k]:.3g}); "
                         f"centre distances must be > 1e-12 contact diameters ({1e-12 * scale:.3g})")


def find_contacts(model, state, q: np.ndarray, pi: np.ndarray, pj: np.ndarray) -> Contacts:
    """The :class:`Contacts` among candidate pairs, from ``model``'s contact kernel.

    Args: model, a ``ParticleModel``; state, its state; q (n_dof,) coordinates; pi, pj (m,)
    candidate pairs.
    """
    out = model.contact_kernel(state, q, pi, pj)
    ci, cj, delta, r, normal = out[:5]
    d = model.layout(state).dim
    normal = normal if normal.size else np.zeros((0, d))
    # central-force models: the branch vector is r n; others return it (the normal is not along it)
    branch = out[5] if len(out) > 5 else normal * r[:, None]
    return Contacts(ci, cj, delta, r, normal, branch)


@nb.njit(cache=True)
def rattler_mask(ci, cj, n, min_contacts):
    """Rattlers, removed iteratively (a removed rattler's contacts no longer count).

    Args: ci, cj (m,) contact indices; n particles; min_contacts, the model's rule (d+1 for
    frictionless spheres).  Returns: boolean mask (n,).
    """
    count = np.zeros(n, dtype=np.int64)
    for k in range(ci.shape[0]):
        count[ci[k]] += 1
        count[cj[k]] += 1
    # adjacency in CSR form so that each removal only updates its neighbours
    start = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        start[i + 1] = start[i] + count[i]
    nbr = np.empty(start[n], dtype=np.int64)
    fill = start[:-1].copy()
    for k in range(ci.shape[0]):
        nbr[fill[ci[k]]] = cj[k]
        fill[ci[k]] += 1
        nbr[fill[cj[k]]] = ci[k]
        fill[cj[k]] += 1
    rattler = np.zeros(n, dtype=np.bool_)
    stack = np.empty(n, dtype=np.int64)
    top = 0
    for i in range(n):
        if count[i] < min_contacts:
            rattler[i] = True
            stack[top] = i
            top += 1
    while top > 0:
        top -= 1
        i = stack[top]
        for t in range(start[i], start[i + 1]):
            j = nbr[t]
            if not rattler[j]:
                count[j] -= 1
                if count[j] < min_contacts:
                    rattler[j] = True
                    stack[top] = j
                    top += 1
    return rattler


def backbone_contacts(ci: np.ndarray, cj: np.ndarray, rattler: np.ndarray) -> np.ndarray:
    """Contacts between two non-rattlers.

    Args: ci, cj (m,) contact indices; rattler (N,) mask.  Returns: boolean mask (m,).
    """
    return ~(rattler[ci] | rattler[cj])
