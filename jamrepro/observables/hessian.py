"""Dynamical matrix (Hessian at unit masses) of a packing with rattlers removed, its zero modes,
and its pseudo-inverse on force fields that exert no net force.

    D = sum_contacts [ V'' n n^T + (V'/r)(I - n n^T) ]     (review Eq. (9)-(11), incl. the stress term)

for spheres; in general the model's per-contact blocks, assembled sparse over the backbone
degrees of freedom (d N' x d N' for spheres).  Orientational rows and columns are divided by
the model's orientation length l (moment of inertia m l^2 at unit mass), so every eigenvalue
is a squared frequency in the units of the translations.  Zero modes are counted scale-free:
eigenvalues below ``rel_tol`` times the largest.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..model.particle_model import DofLayout, assemble_hessian
from ..solvers.linear import SingularMatrixError, factorize
from .contacts import ContactNetwork, contact_network


def dynamical_matrix(p, net: ContactNetwork | None = None, remove_rattlers: bool = True, model=None,
                     mass_weighted: bool = True, blocks=None):
    """Sparse dynamical matrix of all contacts, or, with ``remove_rattlers``, of the backbone:
    rows and columns of non-rattlers and only contacts between two of them.

    Args: p, a model state; net, its contact network (computed if None); model, default p.model;
    mass_weighted: divide orientational rows and columns by the orientation length (the
    dynamical matrix, for modes); False gives the plain Hessian d^2E/dq dq (for linear response);
    blocks: the model's ContactBlocks of exactly these contacts (the backbone's with
    ``remove_rattlers``), when the caller has them already.
    Returns CSR (n_dof, n_dof) in the DOF order of the (backbone) layout, eps/d_small^2.

    A rattler's residual contact must go with it: a Hertzian stiffness ~ delta^(1/2) stays
    sizeable at a float64-floor overlap, and keeping it on the backbone diagonal would tie the
    backbone to a removed particle and lift the translation zero modes.
    """
    model = model or p.model
    net = net or contact_network(p, model)
    layout = model.layout(p)
    c = net.contacts.select(net.backbone if remove_rattlers else np.ones(net.i.size, dtype=bool))
    H = assemble_hessian(layout, c.i, c.j, blocks if blocks is not None else model.contact_blocks(p, c))
    if layout.n_orientation and mass_weighted:
        scale = np.where(layout.is_translation(), 1.0, 1.0 / layout.orientation_length)
        H = (sp.diags(scale) @ H @ sp.diags(scale)).tocsr()
    if not remove_rattlers:
        return H
    _, keep = layout.subset(~net.is_rattler)
    return H[keep][:, keep].tocsr()


def backbone_layout(p, net: ContactNetwork, model=None) -> DofLayout:
    """The :class:`DofLayout` of the non-rattlers (the rows of :func:`dynamical_matrix`).

    Args: p, the state; net, its ContactNetwork; model, default p.model.
    """
    model = model or p.model
    return model.layout(p).subset(~net.is_rattler)[0]


def zero_mode_count(eigenvalues: np.ndarray, rel_tol: float = 1e-10) -> int:
    """Number of eigenvalues with |lambda| below ``rel_tol`` times the largest |lambda|.

    Args: eigenvalues (n,) of a dynamical matrix; rel_tol in (0, 1).
    """
    if not (0 < rel_tol < 1):
        raise ValueError(f"rel_tol must lie in (0, 1), got {rel_tol!r}")
    ev = np.asarray(eigenvalues)
    return int(np.sum(np.abs(ev) < rel_tol * np.abs(ev).max()))


class SingularResponseError(RuntimeError):
    """The backbone dynamical matrix has zero modes beyond the d global translations.

    Args: the message.
    """


def translation_free_solver(H, layout: DofLayout, symmetric: bool = True):
    """Solve H u = F for a force field F with zero net force; returns ``solve(F) -> u``.

    Args:
        H: sparse (n_dof, n_dof) backbone matrix in the order of ``layout``.
        layout: the backbone's :class:`DofLayout` (only its translations are pinned and
            mean-subtracted; orientations are solved for as they are).
        symmetric: factorize in SuperLU's symmetric mode (False: general LU, for a model whose
            stiffness is not symmetric; see ``solvers.linear``).
    ``solve`` takes and returns flat (n_dof,) vectors.

    F's mean translational part (its round-off net force) is removed first.  The d global
    translations span the null space of a stable periodic backbone.  Pinning one particle's
    translations removes them; the pinned rows are satisfied automatically because the columns
    of H and the entries of F both sum to zero per direction (Newton's third law).  The returned
    u has zero mean translation, i.e. it is the pseudo-inverse solution H^+ F.  Factorized once,
    so several strains cost one factorization.  Raises :class:`SingularResponseError` when H has
    further zero modes.
    """
    n_dof = H.shape[0]
    if n_dof != layout.n_dof or layout.n_particles < 2:
        raise ValueError(f"H must be ({layout.n_dof}, {layout.n_dof}) for a layout of N' >= 2 particles, "
                         f"got {H.shape} with N' = {layout.n_particles}")
    free = np.setdiff1d(np.arange(n_dof), layout.dof_index([0])[0, :layout.dim])
    h_norm = float(np.sqrt((H.data ** 2).sum())) if hasattr(H, "data") else float(np.linalg.norm(H))
    try:
        lu = factorize(H[free][:, free], symmetric)
    except SingularMatrixError as err:
        raise SingularResponseError(f"backbone dynamical matrix is singular: {err}") from None

    def solve(F: np.ndarray) -> np.ndarray:
        F = np.array(F, dtype=float).reshape(n_dof)
        Ft = layout.translations(F)
        Ft -= Ft.mean(axis=0)                         # drop the round-off net force (translations)
        u = np.zeros(n_dof)
        try:
            u[free] = lu.solve(F[free])
        except RuntimeError as err:
            raise SingularResponseError(f"backbone response solve failed: {err}") from None
        if not np.all(np.isfinite(u)):
            raise SingularResponseError("non-finite response: extra zero modes in the backbone")
        # normwise backward error of the full (unpinned) system
        err = np.linalg.norm(H @ u - F) / (h_norm * np.linalg.norm(u) + np.linalg.norm(F) + 1e-300)
        if err > 1e-8:
            raise SingularResponseError(f"response backward error {err:.2e}: extra zero modes in the backbone")
        ut = layout.translations(u)
        ut -= ut.mean(axis=0)
        return u

    return solve
