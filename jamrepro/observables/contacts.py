"""Contacts, rattlers, contact number z and the isostatic excess of a packing.

Contacts are pairs with overlap delta > 0 (review Eq. (1)); rattlers are removed
iteratively (fewer than d+1 contacts, repeated until none remain); z counts
contacts among the remaining N' particles, z = 2 N_c / N'.  A finite periodic
packing needs N_c >= d(N'-1) + 1 contacts to be rigid (Goodrich, Liu, Nagel,
PRL 109, 095704 (2012)); ``isostatic_excess`` is N_c - [d(N'-1) + 1].
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.packing import Packing
from ..model.spheres import contacts
from ..solvers.contacts import backbone_contacts, rattler_mask
from ..solvers.neighbors import pair_list


@dataclass(frozen=True)
class ContactNetwork:
    i: np.ndarray              # contact pairs (all contacts, rattlers included)
    j: np.ndarray
    delta: np.ndarray          # overlaps
    r: np.ndarray              # centre distances
    n: np.ndarray              # unit vectors from i to j (m, d)
    is_rattler: np.ndarray     # (N,)
    backbone: np.ndarray       # (m,) contact between two non-rattlers

    @property
    def n_rattlers(self) -> int:
        return int(self.is_rattler.sum())

    @property
    def n_backbone_contacts(self) -> int:
        return int(self.backbone.sum())

    @property
    def z(self) -> float:
        """Mean contact number over non-rattlers (0 when every particle is a rattler)."""
        n_prime = self.is_rattler.size - self.n_rattlers
        return 2.0 * self.n_backbone_contacts / n_prime if n_prime else 0.0

    @property
    def isostatic_excess(self) -> int:
        """N_c - [d(N'-1)+1] over the backbone (meaningless, returned as 0, without one)."""
        n_prime = self.is_rattler.size - self.n_rattlers
        if n_prime == 0:
            return 0
        d = self.n.shape[1] if self.n.ndim == 2 else 0
        return self.n_backbone_contacts - (d * (n_prime - 1) + 1)


def contact_network(p: Packing) -> ContactNetwork:
    """All contacts of ``p`` and its rattlers (O(N) through a cell list)."""
    pi, pj = pair_list(p.positions, p.box.lengths, p.box.shear, 2.0 * p.radii.max())
    ci, cj, delta, r, nvec = contacts(p.positions, p.radii, p.box.lengths, p.box.shear, pi, pj)
    ratt = rattler_mask(ci, cj, p.n, p.dim + 1)
    nvec = nvec if nvec.size else np.zeros((0, p.dim))
    return ContactNetwork(ci, cj, delta, r, nvec, ratt, backbone_contacts(ci, cj, ratt))
