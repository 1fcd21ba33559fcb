"""Contact-network observables of frictional packings: z with the frictional rattler rule, fully
mobilized contacts and the generalized isostaticity count (review Sec. 4 and Appendix).

Rattlers (``rattler_rule``): discs with fewer than 2 force-carrying contacts, removed iteratively
(the frictional convention: a disc held by two opposed forces inside both cones is stable), and for
comparison the frictionless rule, fewer than 3.  A contact carries force when f_n > 1e-12 <f_n>.

Mobilization xi = |f_t| / (mu f_n); a contact is fully mobilized when 1 - xi < 1e-6 (with an exact
Coulomb projection sliding contacts end at the cone to ~1e-10, so the histogram of log10(1 - xi) has
a gap at the threshold: :data:`MOBILIZED_GAP` reports it).  Generalized isostaticity (Shundyak et al.
PRE 75, 010301 (2007)): unknowns 2 per contact less one per mobilized contact, equations 3 per disc,
so a stable 2D packing has n_m <= z - 3 (n_m, mobilized contacts per non-rattler disc; McNamara &
Herrmann PRE 70, 061303 (2004)), with finite-size corrections: 3N' - 2 equations (the two global
translations are not constrained), so exactly N_m <= 2 N_c - 3 N' + 2 on the backbone.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry.contacts import rattler_mask
from ..geometry.neighbors import NeighborList
from ..model.frictional import FRICTIONAL, FrictionalContacts, FrictionalPacking, frictional_contacts

#: a contact is fully mobilized when 1 - |f_t|/(mu f_n) is below this
MOBILIZED_THRESHOLD = 1e-6
#: a contact carries force when f_n exceeds this fraction of the mean normal force
FORCE_CARRYING = 1e-12
RATTLER_RULES = {"frictional": 2, "frictionless": 3}


@dataclass(frozen=True)
class FrictionalNetwork:
    """The backbone of one frictional packing under one rattler rule.

    Args:
        contacts: every force-carrying contact, :class:`~jamrepro.model.frictional.FrictionalContacts`.
        xi: (m,) mobilizations |f_t| / (mu f_n).
        rattler: (N,) mask of rattlers under ``rule``; backbone: (m,) mask of contacts between non-rattlers.
        rule: the rattler rule's name (:data:`RATTLER_RULES`).
    """

    contacts: FrictionalContacts
    xi: np.ndarray
    rattler: np.ndarray
    backbone: np.ndarray
    rule: str

    @property
    def mobilized(self) -> np.ndarray:
        """(m,) mask of fully mobilized contacts, 1 - xi < MOBILIZED_THRESHOLD."""
        return 1.0 - self.xi < MOBILIZED_THRESHOLD

    @property
    def n_prime(self) -> int:
        """Non-rattlers N'."""
        return int(np.sum(~self.rattler))

    @property
    def n_contacts(self) -> int:
        """Backbone contacts N_c."""
        return int(np.sum(self.backbone))

    @property
    def n_mobilized(self) -> int:
        """Fully mobilized backbone contacts N_m."""
        return int(np.sum(self.backbone & self.mobilized))

    @property
    def z(self) -> float:
        """Mean contact number of the backbone, 2 N_c / N' (nan without a backbone)."""
        return 2.0 * self.n_contacts / self.n_prime if self.n_prime else np.nan

    @property
    def n_m(self) -> float:
        """Mobilized contacts per non-rattler disc, N_m / N' (nan without a backbone)."""
        return self.n_mobilized / self.n_prime if self.n_prime else np.nan

    @property
    def isostatic_excess(self) -> int:
        """2 N_c - N_m - (3 N' - 2): unknowns less equations; a stable backbone has it >= 0
        (module docstring), the generalized isostatic one 0."""
        return 2 * self.n_contacts - self.n_mobilized - (3 * self.n_prime - 2)

    def log_unmobilization(self) -> np.ndarray:
        """log10(1 - xi) of every backbone contact, floored at -17 (xi = 1 to the last bit)."""
        return np.log10(np.maximum(1.0 - self.xi[self.backbone], 1e-17))


def _pairs(p: FrictionalPacking):
    nl = NeighborList(FRICTIONAL.cutoff(p), 0.3, p.radii)
    return nl.build(p.positions, p.box.lengths, p.box.tilt)


def frictional_network(p: FrictionalPacking, rule: str = "frictional", pairs=None) -> FrictionalNetwork:
    """Backbone, rattlers and mobilized contacts of a relaxed frictional packing.

    Args: p, a relaxed FrictionalPacking (springs anchored at its coordinates); rule, a key of
    :data:`RATTLER_RULES`; pairs, an optional (pi, pj) list holding every contact.
    Returns: :class:`FrictionalNetwork`.
    """
    if rule not in RATTLER_RULES:
        raise ValueError(f"rule must be one of {sorted(RATTLER_RULES)}, got {rule!r}")
    pi, pj = pairs if pairs is not None else _pairs(p)
    c = frictional_contacts(p, pi, pj)
    if c.size:
        keep = c.f_n > FORCE_CARRYING * float(np.mean(c.f_n))
        c = FrictionalContacts(*(a[keep] for a in c))
    xi = c.mobilization(p.mu)
    ratt = rattler_mask(c.i, c.j, p.n, RATTLER_RULES[rule])
    backbone = ~(ratt[c.i] | ratt[c.j])
    return FrictionalNetwork(c, xi, ratt, backbone, rule)


def mobilized_gap(net: FrictionalNetwork) -> tuple[float, float]:
    """The gap of log10(1 - xi) at the threshold: (largest value below log10(MOBILIZED_THRESHOLD),
    smallest above), over backbone contacts; (nan, nan) where a side is empty."""
    v = net.log_unmobilization()
    cut = np.log10(MOBILIZED_THRESHOLD)
    below, above = v[v < cut], v[v >= cut]
    return (float(below.max()) if below.size else np.nan, float(above.min()) if above.size else np.nan)
