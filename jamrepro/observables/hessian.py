"""Dynamical matrix (Hessian at unit masses) of a packing with rattlers removed, its zero modes,
and its pseudo-inverse on force fields that exert no net force.

    D = sum_contacts [ V'' n n^T + (V'/r)(I - n n^T) ]     (review Eq. (9)-(11), incl. the stress term)

assembled sparse over the backbone degrees of freedom (d N' x d N').  Zero modes are counted
scale-free: eigenvalues below ``rel_tol`` times the largest.
"""
from __future__ import annotations

import warnings

import numpy as np
import scipy.sparse.linalg as spla

from ..model.packing import Packing
from ..model.spheres import hessian_blocks, sparse_hessian
from .contacts import ContactNetwork, contact_network


def dynamical_matrix(p: Packing, net: ContactNetwork | None = None, remove_rattlers: bool = True):
    """Sparse dynamical matrix of all contacts, or, with ``remove_rattlers``, of the backbone:
    rows and columns of non-rattlers and only contacts between two of them.

    A rattler's residual contact must go with it: a Hertzian stiffness ~ delta^(1/2) stays
    sizeable at a float64-floor overlap, and keeping it on the backbone diagonal would tie the
    backbone to a removed particle and lift the translation zero modes.
    """
    net = net or contact_network(p)
    c = net.backbone if remove_rattlers else np.ones(net.i.size, dtype=bool)
    K = hessian_blocks(net.i[c], net.j[c], p.radii, net.delta[c], net.r[c], net.n[c], p.alpha, p.eps)
    H = sparse_hessian(p.n, net.i[c], net.j[c], K)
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


class SingularResponseError(RuntimeError):
    """The backbone dynamical matrix has zero modes beyond the d global translations."""


def translation_free_solver(H, dim: int):
    """Solve H u = F for a force field F with zero net force; returns ``solve(F) -> u``.

    F's mean (its round-off net force, a translation component) is removed first.

    The d global translations span the null space of a stable periodic backbone.  Pinning one
    particle removes them; the pinned rows are satisfied automatically because the columns of
    H and the entries of F both sum to zero per direction (Newton's third law).  The returned
    u has zero mean, i.e. it is the pseudo-inverse solution H^+ F.  Factorized once (sparse LU
    in symmetric mode), so several strains cost one factorization.  Raises
    :class:`SingularResponseError` when H has further zero modes.
    """
    n_dof = H.shape[0]
    if n_dof % dim or n_dof < 2 * dim:
        raise ValueError(f"H must be (d N', d N') with N' >= 2 for dim={dim}, got {H.shape}")
    free = np.arange(dim, n_dof)
    Hf = H[free][:, free].tocsc()
    h_norm = float(np.sqrt((H.data ** 2).sum())) if hasattr(H, "data") else float(np.linalg.norm(H))
    with warnings.catch_warnings():
        warnings.simplefilter("error", spla.MatrixRankWarning)
        try:
            lu = spla.splu(Hf, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                           options=dict(SymmetricMode=True))
        except (spla.MatrixRankWarning, RuntimeError) as err:
            raise SingularResponseError(f"backbone dynamical matrix is singular: {err}") from None

    def solve(F: np.ndarray) -> np.ndarray:
        F = np.asarray(F, float).reshape(-1, dim)
        F = (F - F.mean(axis=0)).reshape(n_dof)      # drop the round-off net force (translations)
        u = np.zeros(n_dof)
        u[free] = lu.solve(F[free])
        if not np.all(np.isfinite(u)):
            raise SingularResponseError("non-finite response: extra zero modes in the backbone")
        # normwise backward error of the full (unpinned) system
        err = np.linalg.norm(H @ u - F) / (h_norm * np.linalg.norm(u) + np.linalg.norm(F) + 1e-300)
        if err > 1e-8:
            raise SingularResponseError(f"response backward error {err:.2e}: extra zero modes in the backbone")
        u = u.reshape(-1, dim)
        return u - u.mean(axis=0)

    return solve
