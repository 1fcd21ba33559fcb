"""Purely repulsive pair potentials of the review's Eq. (1):

    V_ij = (eps/alpha) * delta_ij**alpha,   delta_ij = 1 - r_ij/(R_i + R_j) > 0,

alpha = 2 (harmonic), 5/2 (Hertz), 3/2 ("Hernian"); eps = 1 sets the energy
unit.  With sigma = R_i + R_j the radial derivatives are

    V'(r)  = -(eps/sigma)      * delta**(alpha-1)
    V''(r) =  (eps/sigma**2)   * (alpha-1) * delta**(alpha-2).
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np


def check_alpha(alpha) -> float:
    """Args: alpha, the pair-law exponent; ValueError unless finite and > 1.  Returns it as a float."""
    if not (np.isfinite(alpha) and alpha > 1.0):
        raise ValueError(f"alpha (potential exponent) must be > 1, got {alpha!r}")
    return float(alpha)


def check_eps(eps) -> float:
    """Args: eps, the energy scale; ValueError unless finite and > 0.  Returns it as a float."""
    if not (np.isfinite(eps) and eps > 0.0):
        raise ValueError(f"eps (energy scale) must be > 0, got {eps!r}")
    return float(eps)


@nb.njit(inline="always", cache=True)
def power(delta, p):
    """delta**p with fast paths for the exponents the review uses (p in {0, 1/2, 1, 3/2, 2}).

    Args: delta >= 0 (dimensionless overlap); p, the exponent.
    """
    if p == 1.0:
        return delta
    if p == 0.5:
        return math.sqrt(delta)
    if p == 1.5:
        return delta * math.sqrt(delta)
    if p == 2.0:
        return delta * delta
    if p == 0.0:
        return 1.0
    return delta ** p


def contact_force_array(delta, sigma, alpha, eps):
    """Vectorized :func:`pair_force`, f = (eps/sigma) delta^(alpha-1) (eps/d_small).

    Args: delta (m,) overlaps; sigma (m,) contact diameters R_i + R_j, d_small; alpha; eps.
    """
    return eps / sigma * delta ** (alpha - 1.0)


def contact_stiffness_array(delta, sigma, alpha, eps):
    """Vectorized :func:`pair_stiffness`, k = (eps/sigma^2)(alpha-1) delta^(alpha-2) (eps/d_small^2).

    Args: delta (m,) overlaps; sigma (m,) contact diameters, d_small; alpha; eps.
    """
    return eps / sigma ** 2 * (alpha - 1.0) * delta ** (alpha - 2.0)


@nb.njit(inline="always", cache=True)
def pair_energy(delta, alpha, eps):
    """V = (eps/alpha) delta^alpha for delta > 0 (eps).

    Args: delta, the overlap 1 - r/sigma; alpha; eps.
    """
    return eps / alpha * power(delta, alpha)


@nb.njit(inline="always", cache=True)
def pair_force(delta, sigma, alpha, eps):
    """Repulsive force magnitude f = -V'(r) = (eps/sigma) delta^(alpha-1) (eps/d_small).

    Args: delta, the overlap; sigma = R_i + R_j, d_small; alpha; eps.
    """
    return eps / sigma * power(delta, alpha - 1.0)


@nb.njit(inline="always", cache=True)
def pair_stiffness(delta, sigma, alpha, eps):
    """Radial stiffness k = V''(r) = (eps/sigma^2)(alpha-1) delta^(alpha-2) (eps/d_small^2).

    Args: delta, the overlap; sigma = R_i + R_j, d_small; alpha; eps.
    """
    return eps / (sigma * sigma) * (alpha - 1.0) * power(delta, alpha - 2.0)
