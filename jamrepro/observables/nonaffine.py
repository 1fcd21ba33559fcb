"""Relative contact displacements under a strain and the displacement angle (review Sec. 3.5.4).

For a contact i -> j with unit vector n_ij, the relative displacement per unit strain is the
affine part plus the non-affine relaxation,  u_ij = e r_ij + (u_j - u_i);  its components are
u_par = u_ij . n_ij (negative when the particles approach) and u_perp = |u_ij - u_par n_ij| >= 0,
and the displacement angle alpha_ij = atan2(u_perp, u_par) lies in [0, pi] (review Eq. (14):
tan alpha = u_perp / u_par; affine compression gives alpha = pi, floppy motion pi/2).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .contacts import ContactNetwork
from .moduli import StrainResponse


@dataclass(frozen=True)
class ContactDisplacements:
    """Per backbone contact, per unit strain.

    Args: u_par (m,), u_perp (m,) in d_small; angle (m,) in radians, [0, pi].
    """
    u_par: np.ndarray       # (m,) along n_ij, per unit strain (units d_small)
    u_perp: np.ndarray      # (m,) magnitude perpendicular to n_ij
    angle: np.ndarray       # (m,) displacement angle in [0, pi]


def contact_displacements(p, net: ContactNetwork, response: StrainResponse,
                          sign: float = 1.0, affine: bool = True) -> ContactDisplacements:
    """u_par, u_perp and alpha of every backbone contact for the strain ``sign * response.strain``.

    Args: p, the state; net, its contact network; response, from ``moduli.strain_responses``;
    sign, +1 or -1; affine, False for the non-affine part u_j - u_i alone (the part that diverges
    near J; under compression the affine part has no perpendicular component).  Central-force
    models: the relative displacement of the centres.

    ``sign = -1`` with the dilation gives compression (the review's convention: affine
    compression has u_par = -eps r_ij < 0).
    """
    if sign not in (1.0, -1.0):
        raise ValueError(f"sign must be +1 or -1, got {sign!r}")
    c = net.backbone_contacts()
    n = c.normal
    du = sign * ((c.branch @ response.strain.T if affine else 0.0) + response.u[c.j] - response.u[c.i])
    u_par = np.einsum("ma,ma->m", du, n)
    u_perp = np.linalg.norm(du - u_par[:, None] * n, axis=1)
    return ContactDisplacements(u_par, u_perp, np.arctan2(u_perp, u_par))
