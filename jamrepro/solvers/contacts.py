"""Contact-network bookkeeping shared by every particle model: rattlers and counts.

A rattler is a particle with fewer than ``min_contacts`` contacts (d+1 for
frictionless spheres) once the contacts of other rattlers are discarded; the
removal is repeated until no new rattler appears (O'Hern et al. 2003).
"""
from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(cache=True)
def rattler_mask(ci, cj, n, min_contacts):
    """Boolean mask of rattlers from the contact list (ci, cj) of n particles."""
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
    """Mask of contacts between two non-rattlers."""
    return ~(rattler[ci] | rattler[cj])
