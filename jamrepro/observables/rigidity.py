"""Constraint counting on a real packing: the rigidity matrix, its rank, states of self-stress and
floppy modes (review Appendix, Table "counting"; Maxwell; Calladine, Int. J. Solids Struct. 14,
161 (1978)).

The rigidity (compatibility) matrix R has one row per backbone contact and one column per backbone
degree of freedom, R_cq = sigma_c d delta_c / dq (the model's ``overlap_gradient``; orientation
columns per unit l theta, l the orientation length, so every entry is dimensionless).  Then

    N_0 = n_dof - rank R   zero modes of the stiffness part R^T K R (d trivial translations
                           + floppy modes, which a stress term can only make quartic or lift),
    N_s = N_c - rank R     states of self-stress: contact forces that balance on every particle
                           (the packing's own force network is one),

and N_0 - N_s = n_dof - N_c (Maxwell–Calladine) holds by rank-nullity.  The rank is read from the
singular values with a scale-free criterion: those below ``rel_tol`` times the largest are zero, and
the ratio across that threshold is recorded (``gap``) so a count without a clear gap is visible.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .contacts import ContactNetwork, contact_network

RANK_TOL = 1e-9        # singular values below this fraction of the largest count as zero


@dataclass(frozen=True)
class RigidityCount:
    """The counting of one backbone.

    Args: n_contacts N_c; n_dof, backbone degrees of freedom (d N' + k N'); rank of R; n_self_stress
    N_s = N_c - rank; n_zero N_0 = n_dof - rank; n_trivial, the global translations d; gap, smallest
    singular value kept over the largest one counted zero (inf when none is zero).
    """

    n_contacts: int
    n_dof: int
    rank: int
    n_self_stress: int
    n_zero: int
    n_trivial: int
    gap: float

    @property
    def n_floppy(self) -> int:
        """Zero modes beyond the d translations."""
        return self.n_zero - self.n_trivial


def rigidity_matrix(p, net: ContactNetwork | None = None, model=None):
    """R (N_c, n_dof) over the backbone, CSR (module docstring).

    Args: p, a model state whose model has ``overlap_gradient``; net, its ContactNetwork (computed
    if None); model, default p.model.
    """
    model = model or p.model
    if model.overlap_gradient is None:
        raise ValueError(f"model {model.name!r} has no overlap_gradient: no rigidity matrix")
    net = net or contact_network(p, model)
    layout = model.layout(p)
    c = net.backbone_contacts()
    gi, gj = model.overlap_gradient(p, c)
    if layout.n_orientation:
        scale = np.ones(layout.per_particle)
        scale[layout.dim:] = 1.0 / layout.orientation_length
        gi, gj = gi * scale, gj * scale
    rows = np.repeat(np.arange(c.size), 2 * layout.per_particle)
    cols = np.concatenate([layout.dof_index(c.i), layout.dof_index(c.j)], axis=1).ravel()
    vals = np.concatenate([gi, gj], axis=1).ravel()
    R = sp.csr_matrix((vals, (rows, cols)), shape=(c.size, layout.n_dof))
    _, keep = layout.subset(~net.is_rattler)
    return R[:, keep].tocsr()


def rigidity_count(p, net: ContactNetwork | None = None, model=None, rel_tol: float = RANK_TOL) -> RigidityCount:
    """Rank, self-stresses and zero modes of the backbone's rigidity matrix (dense SVD).

    Args: p, a model state; net, its ContactNetwork; model, default p.model; rel_tol in (0, 1),
    the zero threshold relative to the largest singular value.
    """
    if not (0 < rel_tol < 1):
        raise ValueError(f"rel_tol must lie in (0, 1), got {rel_tol!r}")
    model = model or p.model
    net = net or contact_network(p, model)
    R = rigidity_matrix(p, net, model).toarray()
    s = np.linalg.svd(R, compute_uv=False)
    n_c, n_dof = R.shape
    if not s.size or s[0] == 0.0:
        return RigidityCount(n_c, n_dof, 0, n_c, n_dof, p.dim, float("inf"))
    zero = s < rel_tol * s[0]
    rank = int(np.sum(~zero))
    gap = float(s[rank - 1] / s[rank]) if zero.any() and rank > 0 else float("inf")
    return RigidityCount(n_c, n_dof, rank, n_c - rank, n_dof - rank, p.dim, gap)
