"""Dynamical matrix (Hessian at unit masses) of a packing with rattlers removed, and its zero modes.

    D = sum_contacts [ V'' n n^T + (V'/r)(I - n n^T) ]     (review Sec. 3.5, incl. the stress term)

assembled sparse over the backbone degrees of freedom (d N' x d N').  Zero modes are counted
scale-free: eigenvalues below ``rel_tol`` times the largest.
"""
from __future__ import annotations

import numpy as np

from ..model.packing import Packing
from ..model.spheres import hessian_blocks, sparse_hessian
from .contacts import ContactNetwork, contact_network


def dynamical_matrix(p: Packing, net: ContactNetwork | None = None, remove_rattlers: bool = True):
    """Sparse dynamical matrix; with ``remove_rattlers`` only backbone rows and columns are kept."""
    net = net or contact_network(p)
    K = hessian_blocks(net.i, net.j, p.radii, net.delta, net.r, net.n, p.alpha, p.eps)
    H = sparse_hessian(p.n, net.i, net.j, K)
    if not remove_rattlers:
        return H
    keep = np.repeat(~net.is_rattler, p.dim)
    return H[keep][:, keep].tocsr()


def zero_mode_count(eigenvalues: np.ndarray, rel_tol: float = 1e-10) -> int:
    """Number of eigenvalues with |lambda| below ``rel_tol`` times the largest |lambda|."""
    if not (0 < rel_tol < 1):
        raise ValueError(f"rel_tol must lie in (0, 1), got {rel_tol!r}")
    ev = np.asarray(eigenvalues)
    return int(np.sum(np.abs(ev) < rel_tol * np.abs(ev).max()))
