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
    """2D: bidisperse (to avoid crystallization), 3D: monodisperse (review Sec. 3.1)."""
    check_dim(dim)
    return "bidisperse" if dim == 2 else "monodisperse"


#: packing fraction of the random (T = infinity) start, above jamming, by (dim, size distribution)
PHI_START = {(2, "bidisperse"): 0.86, (3, "monodisperse"): 0.66, (3, "bidisperse"): 0.68,
             (2, "monodisperse"): 0.91}


def default_phi_start(dim: int, size_distribution: str | None = None) -> float:
    """Starting packing fraction of the random start (the one place it is set)."""
    dim = check_dim(dim)
    return PHI_START[(dim, size_distribution or default_size_distribution(dim))]


def check_dim(dim) -> int:
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    return int(dim)


def check_n(n) -> int:
    if int(n) != n or n < 2:
        raise ValueError(f"N (number of particles) must be an integer >= 2, got {n!r}")
    return int(n)


def check_phi(phi) -> float:
    if not (np.isfinite(phi) and 0.0 < phi < 1.0):
        raise ValueError(f"phi (packing fraction) must lie in (0, 1), got {phi!r}")
    return float(phi)


def radii(n: int, size_distribution: str) -> np.ndarray:
    """Radii of ``n`` particles: the first n//2 small (diameter 1), the rest large."""
    n = check_n(n)
    if size_distribution == "monodisperse":
        return np.full(n, 0.5)
    if size_distribution == "bidisperse":
        r = np.full(n, 0.5)
        r[n // 2:] = 0.5 * DIAMETER_RATIO
        return r
    raise ValueError(f"size_distribution must be one of {SIZE_DISTRIBUTIONS}, got {size_distribution!r}")


def sphere_volume(r: np.ndarray, dim: int) -> np.ndarray:
    """Volume of a d-ball of radius r (area of a disc in 2D)."""
    return math.pi ** (dim / 2) / math.gamma(dim / 2 + 1) * np.asarray(r) ** dim


def packing_fraction(r: np.ndarray, volume: float, dim: int) -> float:
    """phi = sum of undeformed particle volumes / box volume (rattlers included)."""
    return float(np.sum(sphere_volume(r, dim)) / volume)


def box_length_for(r: np.ndarray, phi: float, dim: int) -> float:
    """Edge of the square/cubic box that holds particles of radii r at packing fraction phi."""
    phi = check_phi(phi)
    return float((np.sum(sphere_volume(r, dim)) / phi) ** (1.0 / dim))


def random_positions(n: int, lengths: np.ndarray, seed: int) -> np.ndarray:
    """Uniformly random positions in the box (an infinite-temperature state).

    The same seed gives the same positions bit for bit (numpy PCG64).
    """
    rng = np.random.default_rng(seed)
    return rng.random((n, len(lengths))) * np.asarray(lengths)
