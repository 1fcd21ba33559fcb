"""Pair distances for g(r): every pair closer than a cutoff, in units of the contact distance.

xi_ij = r_ij / (R_i + R_j) (the review's rescaled distance, Sec. 3.3); xi < 1 is a contact,
h = xi - 1 the gap.  Float64 throughout: near J the interesting gaps go down to ~1e-9.
"""
from __future__ import annotations

import numpy as np

from ..model.packing import Packing
from ..geometry.neighbors import pair_list


def pair_distances(p: Packing, xi_max: float = 2.2, among: np.ndarray | None = None):
    """All pairs with xi = r/(R_i + R_j) < xi_max.

    Args: p, a packing; xi_max > 0, below half the box; among, optional (N,) bool mask: only
    pairs of two particles in it (e.g. the non-rattlers).  Returns: (r (m,) in d_small, xi (m,)).
    """
    if not xi_max > 0:
        raise ValueError(f"xi_max must be > 0, got {xi_max!r}")
    rc = xi_max * 2.0 * p.radii.max()
    if np.min(p.box.lengths) < 2.0 * rc:
        raise ValueError(f"xi_max={xi_max} reaches beyond half the box ({p.box.lengths.min() / 2:g})")
    pi, pj = pair_list(p.positions, p.box.lengths, p.box.shear, rc)
    if among is not None:
        among = np.asarray(among, dtype=bool)
        if among.shape != (p.n,):
            raise ValueError(f"among must be a bool mask of shape ({p.n},), got {among.shape}")
        both = among[pi] & among[pj]
        pi, pj = pi[both], pj[both]
    d = p.box.displacement(p.positions[pi], p.positions[pj])
    r = np.sqrt(np.sum(d * d, axis=1))
    xi = r / (p.radii[pi] + p.radii[pj])
    keep = xi < xi_max
    return r[keep], xi[keep]
