"""Particle sizes, packing fraction and random initial positions.

Units: the small particle diameter is 1.  Size distributions follow
O'Hern et al., PRE 68, 011306 (2003): 2D 50:50 bidisperse discs with diameter
ratio 1:1.4, 3D monodisperse spheres (and 3D 50:50 bidisperse 1:1.4).
"""
from __future__ import annotations

import math

import numpy as np

SIZE_DISTRIBUTIONS = ("bidisperse", "monodisperse")
DIAMETER_RATIO = 1.4


def default_size_distribution(dim: int) -> str:
    """2D: bidisperse (to avoid crystallization), 3D: monodisperse (review Sec. 3.1).

    Args: dim, 2 or 3.  Returns: the name of the size distribution.
    """
    check_dim(dim)
    return "bidisperse" if dim == 2 else "monodisperse"


#: packing fraction of the random (T = infinity) start, above jamming, by (dim, size distribution)
PHI_START = {(2, "bidisperse"): 0.86, (3, "monodisperse"): 0.66, (3, "bidisperse"): 0.68,
             (2, "monodisperse"): 0.91}


def default_phi_start(dim: int, size_distribution: str | None = None) -> float:
    """Starting packing fraction of the random start (the one place it is set: :data:`PHI_START`).

    Args: dim, 2 or 3; size_distribution, default by dimension.  Returns: phi (1).
    """
    dim = check_dim(dim)
    return PHI_START[(dim, size_distribution or default_size_distribution(dim))]


def check_dim(dim) -> int:
    """Args: dim.  Returns it as an int; ValueError unless it is 2 or 3."""
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    return int(dim)


def check_n(n) -> int:
    """Args: n, particle number.  Returns it as an int; ValueError unless an integer >= 2."""
    if int(n) != n or n < 2:
        raise ValueError(f"N (number of particles) must be an integer >= 2, got {n!r}")
    return int(n)


def check_phi(phi) -> float:
    """Args: phi, packing fraction.  Returns it as a float; ValueError unless in (0, 1)."""
    if not (np.isfinite(phi) and 0.0 < phi < 1.0):
        raise ValueError(f"phi (packing fraction) must lie in (0, 1), got {phi!r}")
    return float(phi)


def radii(n: int, size_distribution: str) -> np.ndarray:
    """Radii of ``n`` particles: the first n//2 small (diameter 1), the rest large.

    Args: n >= 2; size_distribution, one of :data:`SIZE_DISTRIBUTIONS`.
    Returns: radii (n,), d_small.
    """
    n = check_n(n)
    if size_distribution == "monodisperse":
        return np.full(n, 0.5)
    if size_distribution == "bidisperse":
        r = np.full(n, 0.5)
        r[n // 2:] = 0.5 * DIAMETER_RATIO
        return r
    raise ValueError(f"size_distribution must be one of {SIZE_DISTRIBUTIONS}, got {size_distribution!r}")


def sphere_volume(r: np.ndarray, dim: int) -> np.ndarray:
    """Volume of a d-ball of radius r (area of a disc in 2D).

    Args: r, radii (any shape), d_small; dim, 2 or 3.  Returns: volumes, d_small^d.
    """
    return math.pi ** (dim / 2) / math.gamma(dim / 2 + 1) * np.asarray(r) ** dim


def packing_fraction(r: np.ndarray, volume: float, dim: int) -> float:
    """phi = sum of undeformed particle volumes / box volume (rattlers included).

    Args: r (N,) radii, d_small; volume of the box, d_small^d; dim.  Returns: phi (1).
    """
    return float(np.sum(sphere_volume(r, dim)) / volume)


def box_length_for(r: np.ndarray, phi: float, dim: int) -> float:
    """Edge of the square/cubic box that holds particles of radii r at packing fraction phi.

    Args: r (N,) radii, d_small; phi in (0, 1); dim.  Returns: the edge length, d_small.
    """
    phi = check_phi(phi)
    return float((np.sum(sphere_volume(r, dim)) / phi) ** (1.0 / dim))


def random_positions(n: int, lengths: np.ndarray, seed: int) -> np.ndarray:
    """Uniformly random positions in the box (an infinite-temperature state).

    Args: n particles; lengths (d,) box edges, d_small; seed, any non-negative integer.
    Returns: positions (n, d) in [0, L), d_small.

    The same seed gives the same positions bit for bit (numpy PCG64).
    """
    rng = np.random.default_rng(seed)
    return rng.random((n, len(lengths))) * np.asarray(lengths)
