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
Herrmann PRE 70, 061303 (2004)), with finite-size corrections: 3N' - 2 independent equations (the
two global translations are not constrained) and one self-stress under pressure, so exactly
N_m <= 2 N_c - (3N' - 1) on the backbone (``model.frictional.generalized_isostatic_count``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry.contacts import rattler_mask
from ..geometry.neighbors import NeighborList
from ..model.frictional import (FRICTIONAL, FrictionalContacts, FrictionalPacking, frictional_contacts,
                                generalized_isostatic_count)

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
        """2 N_c - N_m - (3 N' - 1): free force components less what a static backbone under
        pressure needs (``model.frictional.generalized_isostatic_count``); >= 0 for every static
        packing, 0 at generalized isostaticity."""
        return 2 * self.n_contacts - self.n_mobilized - generalized_isostatic_count(self.n_prime)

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
    smallest above), over backbone contacts; (nan, nan) where a side is empty.

    Args: net, a :func:`frictional_network`.
    """
    v = net.log_unmobilization()
    cut = np.log10(MOBILIZED_THRESHOLD)
    below, above = v[v < cut], v[v >= cut]
    return (float(below.max()) if below.size else np.nan, float(above.min()) if above.size else np.nan)


@dataclass(frozen=True)
class EquilibriumRanks:
    """Ranks of the equilibrium matrix of one backbone (review Appendix, Table 1).

    The matrix maps contact forces to the net force (and torque) on every backbone disc:
    frictionless, 2N' rows by N_c normal forces; frictional, 3N' rows (forces and torques) by 2N_c
    (f_n, f_t); generalized, the same rows by 2N_c - N_m (a mobilized contact's f_t = +-mu f_n is
    tied to its f_n).  Self-stresses (force networks in equilibrium at zero load) are columns less
    rank; a packing under pressure carries at least one.

    Args: frictionless, frictional, generalized: the ranks; n_prime, n_contacts, n_mobilized;
    residual: |A f| / |f| for the packing's own contact forces f = (f_n, f_t): they are a
    self-stress of the backbone, so this is the force and torque imbalance (round-off and the
    relaxation's residual for a static packing; a sign error in A would make it O(1)).
    """

    frictionless: int
    frictional: int
    generalized: int
    n_prime: int
    n_contacts: int
    n_mobilized: int
    residual: float = float("nan")

    @property
    def self_stresses_frictionless(self) -> int:
        return self.n_contacts - self.frictionless

    @property
    def self_stresses_frictional(self) -> int:
        return 2 * self.n_contacts - self.frictional

    @property
    def self_stresses_generalized(self) -> int:
        return 2 * self.n_contacts - self.n_mobilized - self.generalized


def _rank(a: np.ndarray) -> int:
    if a.size == 0:
        return 0
    s = np.linalg.svd(a, compute_uv=False)
    return int(np.sum(s > 1e-10 * s[0])) if s.size and s[0] > 0 else 0


def equilibrium_ranks(p: FrictionalPacking, net: FrictionalNetwork) -> EquilibriumRanks:
    """The :class:`EquilibriumRanks` of a packing's backbone (dense SVD: N' of a few hundred).

    Args: p, the packing; net, its :func:`frictional_network`.
    """
    c = net.contacts
    keep = ~net.rattler
    idx = np.cumsum(keep) - 1
    b = net.backbone
    ci, cj = idx[c.i[b]], idx[c.j[b]]
    nvec, tvec = c.normal[b], c.tangent[b]
    n1, m = int(keep.sum()), int(b.sum())
    A = np.zeros((3 * n1, 2 * m))
    cols = np.arange(m)
    for a in range(2):
        A[2 * cj + a, cols] += nvec[:, a]
        A[2 * ci + a, cols] -= nvec[:, a]
        A[2 * cj + a, m + cols] += tvec[:, a]
        A[2 * ci + a, m + cols] -= tvec[:, a]
    A[2 * n1 + ci, m + cols] -= p.radii[c.i[b]]
    A[2 * n1 + cj, m + cols] -= p.radii[c.j[b]]
    mob = net.mobilized[b]
    gen = A[:, :m].copy()
    sign = np.sign(c.f_t[b])
    gen[:, mob] += p.mu * sign[mob] * A[:, m:][:, mob] if np.isfinite(p.mu) else 0.0
    gen = np.concatenate([gen, A[:, m:][:, ~mob]], axis=1)
    f = np.concatenate([c.f_n[b], c.f_t[b]])
    residual = float(np.linalg.norm(A @ f) / np.linalg.norm(f)) if m else np.nan
    return EquilibriumRanks(_rank(A[:2 * n1, :m]), _rank(A), _rank(gen), n1, m, int(mob.sum()), residual)


class NegativeEigenvalueError(ValueError):
    """The frictional dynamical matrix has a negative eigenvalue beyond round-off (it leaves out the
    tangential force's geometric stiffness, so a static packing is not guaranteed to give a positive
    one)."""


@dataclass(frozen=True)
class FrictionalResponse:
    """Linear response of a frictional packing, with mobilized contacts elastic or slipping.

    Args: omega: the non-zero frequencies of the dynamical matrix (rotations scaled by the
    orientation length); n_zero: its zero modes; K, G: bulk and shear moduli (eps/d_small^2; NaN
    where the response is singular); slipping: whether mobilized contacts had k_t = 0.
    """

    omega: np.ndarray
    n_zero: int
    K: float
    G: float
    slipping: bool


def frictional_response(p: FrictionalPacking, net: FrictionalNetwork, slipping: bool) -> FrictionalResponse:
    """Modes and moduli of the frictional dynamical matrix (``model.frictional.contact_blocks``).

    Args: p, a relaxed packing; net, its :func:`frictional_network` (its mobilized contacts);
    slipping: give mobilized contacts k_t = 0 (Henkes, van Hecke, van Saarloos, EPL 90, 14003 (2010)).
    Raises NegativeEigenvalueError where the matrix has a negative eigenvalue, ValueError without a backbone.
    """
    from ..model.frictional import slipping_model
    from ..model.pair_identity import pair_keys
    from .contacts import contact_network
    from .hessian import SingularResponseError
    from .modes import vibrational_modes
    from .moduli import elastic_moduli

    mob = net.contacts.i[net.mobilized], net.contacts.j[net.mobilized]
    model = slipping_model(pair_keys(mob[0], mob[1], p.n)) if slipping else FRICTIONAL
    cn = contact_network(p, model)
    try:
        modes = vibrational_modes(p, cn, model=model)
    except ValueError as err:
        if "negative eigenvalue" in str(err):
            raise NegativeEigenvalueError(str(err)) from None
        raise
    try:
        m = elastic_moduli(p, cn, model=model)
        K, G = float(m["K"]), float(m["G"])
    except (SingularResponseError, ValueError):
        K = G = float("nan")
    return FrictionalResponse(modes.omega, modes.n_zero, K, G, slipping)
