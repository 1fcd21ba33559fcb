"""Vibrational modes of the backbone, density of states D(omega), omega* and participation
ratios (review Sec. 3.5.1, Figs. 8-9; Silbert, Liu, Nagel PRL 95, 098301 (2005)).

Unit masses: omega = sqrt(lambda) for the eigenvalues lambda of the dynamical matrix, in units
sqrt(eps / (m d_small^2)).  The d global translations (zero modes) are removed by a scale-free
count; a packing with further zero modes is reported, not silently binned.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse.linalg as spla

from ..model.particle_model import DofLayout
from .contacts import ContactNetwork, contact_network
from .hessian import backbone_layout, dynamical_matrix, zero_mode_count

DENSE_MAX_DOF = 6000      # dense eigh up to d N' = 6000 (~0.3 GB for the matrix, ~1 GB with workspace)


@dataclass(frozen=True)
class Modes:
    """Vibrational modes of a backbone.

    Args: omega, non-trivial frequencies ascending, sqrt(eps/(m d_small^2)); participation, the
    participation ratio of each mode; n_zero, zero modes found; n_backbone, N'; complete, all
    modes (dense) or only the low end (sparse); rotational_weight, the fraction of each (unit,
    mass-weighted) mode in the orientations, sum over l theta entries of |v|^2 (0 for spheres).
    """
    omega: np.ndarray               # non-trivial frequencies, ascending
    participation: np.ndarray       # participation ratio of each mode
    n_zero: int                     # zero modes found (d for a stable periodic backbone)
    n_backbone: int                 # N'
    complete: bool                  # all d N' - n_zero modes (dense) or only the low end (sparse)
    rotational_weight: np.ndarray | None = None


def participation_ratio(vectors: np.ndarray, dim: int, layout: DofLayout | None = None) -> np.ndarray:
    """P = (1/N') (sum_i |u_i|^2)^2 / sum_i |u_i|^4 of each column (review Sec. 3.5.1, Silbert 2009).

    Args: vectors (n_dof, modes) eigenvectors, translations particle-major; dim d; layout, the
    backbone's DofLayout when it has orientations (|u_i|^2 then adds particle i's l theta entries).
    Returns: (modes,) in [1/N', 1].
    """
    v = np.asarray(vectors)
    n_t = v.shape[0] if layout is None else layout.n_translation
    w = (v[:n_t].reshape(-1, dim, v.shape[1]) ** 2).sum(axis=1)        # |u_i|^2, (N', modes)
    if layout is not None and layout.n_orientation:
        w = w + (v[n_t:].reshape(-1, layout.n_orientation, v.shape[1]) ** 2).sum(axis=1)
    return (w.sum(axis=0) ** 2 / (w ** 2).sum(axis=0)) / w.shape[0]


def vibrational_modes(p, net: ContactNetwork | None = None, n_low: int | None = None,
                      rel_tol: float = 1e-10, model=None) -> Modes:
    """All modes by dense ``eigh`` when d N' <= DENSE_MAX_DOF and ``n_low`` is None; otherwise
    the ``n_low`` lowest by sparse shift-invert Lanczos (``eigsh`` around a small negative shift,
    which keeps the factorization regular despite the zero modes).

    Args: p, a model state (a Packing, EllipsePacking, ...); net, its ContactNetwork; n_low, the
    number of low modes (None: all);
    rel_tol, the zero-mode threshold relative to the largest eigenvalue; model, default p.model
    (a variant of it: the slipping frictional matrix).  Returns: :class:`Modes`.
    """
    net = net or contact_network(p, model)
    H = dynamical_matrix(p, net, model=model)
    n_dof, d = H.shape[0], p.dim
    if n_dof < 2 * d:
        raise ValueError("packing has no rigid backbone (all particles are rattlers); it is not jammed")
    if n_low is None and n_dof > DENSE_MAX_DOF:
        raise ValueError(f"d N' = {n_dof} exceeds DENSE_MAX_DOF = {DENSE_MAX_DOF}; pass n_low for the "
                         "low end by shift-invert")
    if n_low is None:
        lam, vec = sla.eigh(H.toarray(), driver="evr")
        lam_max = lam[-1]
    else:
        if not (1 <= n_low < n_dof - d):
            raise ValueError(f"n_low must lie in [1, {n_dof - d - 1}], got {n_low!r}")
        lam_max = float(spla.eigsh(H, k=1, which="LA", return_eigenvectors=False)[0])
        lam, vec = spla.eigsh(H.tocsc(), k=n_low + d, sigma=-1e-6 * lam_max, which="LM")
        order = np.argsort(lam)
        lam, vec = lam[order], vec[:, order]
    n_zero = zero_mode_count(np.append(lam, lam_max), rel_tol)
    lam, vec = lam[n_zero:], vec[:, n_zero:]
    if lam.size and lam[0] < 0:
        raise ValueError(f"negative eigenvalue {lam[0]:.3g} beyond round-off: packing is not at a minimum")
    layout = backbone_layout(p, net, model)
    rot = (vec[layout.n_translation:] ** 2).sum(axis=0) if layout.n_orientation else np.zeros(lam.size)
    return Modes(np.sqrt(lam), participation_ratio(vec, d, layout), n_zero, layout.n_particles, n_low is None, rot)


def log_bins(omega_min: float, omega_max: float, per_decade: int = 10) -> np.ndarray:
    """Log-spaced bin edges from omega_min to omega_max.

    Args: omega_min < omega_max (frequency units); per_decade >= 1 bins.  Returns: edges (B+1,).
    """
    if not (0 < omega_min < omega_max):
        raise ValueError(f"need 0 < omega_min < omega_max, got {omega_min!r}, {omega_max!r}")
    if per_decade < 1:
        raise ValueError(f"per_decade must be >= 1, got {per_decade!r}")
    n = max(1, int(np.ceil(per_decade * np.log10(omega_max / omega_min))))
    return np.geomspace(omega_min, omega_max, n + 1)


def density_of_states(omegas: list[np.ndarray], edges: np.ndarray) -> np.ndarray:
    """D(omega) per bin, normalized per mode: sum_bins D(omega) d omega = fraction of modes in range.

    Args: omegas, the complete spectra of several packings (pooled: every mode counts once);
    edges (B+1,) bin edges.  Returns: D (B,), per unit frequency.
    """
    allw = np.concatenate([np.asarray(w) for w in omegas])
    counts, _ = np.histogram(allw, edges)
    return counts / (allw.size * np.diff(edges))


def omega_star(edges: np.ndarray, D: np.ndarray, fraction: float = 0.5) -> float:
    """Where D(omega) falls to ``fraction`` of its plateau (review Fig. 8 caption).

    Rule: the plateau is the maximum of D over the bins; scanning down in omega from it, omega*
    is the last crossing of ``fraction`` times the maximum, interpolated linearly in log omega
    between bin centres (geometric means).  Scanning down from the plateau, not up from omega = 0,
    keeps the few isolated quasi-localized modes far below omega* (which make narrow low bins
    spike) from setting omega*.  NaN when D never falls below the threshold (omega* below the
    resolved range).

    Args: edges (B+1,) bin edges; D (B,) density of states; fraction in (0, 1).
    """
    if not (0 < fraction < 1):
        raise ValueError(f"fraction must lie in (0, 1), got {fraction!r}")
    D = np.asarray(D, float)
    centres = np.sqrt(edges[1:] * edges[:-1])
    k_max = int(np.argmax(D))
    target = fraction * D[k_max]
    below = np.flatnonzero(D[:k_max] < target)
    if below.size == 0:
        return float("nan")
    k = int(below[-1])                        # last bin below the threshold; k + 1 is at or above
    x0, x1 = np.log(centres[k]), np.log(centres[k + 1])
    t = (target - D[k]) / (D[k + 1] - D[k])
    return float(np.exp(x0 + t * (x1 - x0)))
