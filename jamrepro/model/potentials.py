"""Purely repulsive pair potentials of the review's Eq. (1):

    V_ij = (eps/alpha) * delta_ij**alpha,   delta_ij = 1 - r_ij/(R_i + R_j) > 0,

alpha = 2 (harmonic), 5/2 (Hertz), 3/2 ("Hernian"); eps = 1 sets the energy
unit.  With sigma = R_i + R_j the radial derivatives are

    V'(r)  = -(eps/sigma)      * delta**(alpha-1)
    V''(r) =  (eps/sigma**2)   * (alpha-1) * delta**(alpha-2).

For alpha < 2 the stiffness diverges as delta -> 0.  The minimizer's continuation
(``solvers.minimize``) therefore works with a regularized law below an overlap ``dreg`` > 0
(``dreg = 0``, the default everywhere, is the exact law): with x = delta/dreg < 1,

    f = (eps/sigma) dreg^(alpha-1) [(3-alpha) x + (alpha-2) x^2],

the quadratic in delta that matches the exact force and stiffness at delta = dreg (C^1 force,
bounded stiffness (eps/sigma^2)(3-alpha) dreg^(alpha-2) at contact, like a harmonic one), and
V its integral from 0, so V is continuous: above dreg the exact V less the constant
eps dreg^alpha [1/alpha - (5-alpha)/6].  For alpha = 2 it is the exact law.  Forces and
stiffnesses of contacts with delta >= dreg are exact, so a minimum of the regularized energy
with every overlap >= dreg is a minimum of the exact one.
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


def check_dreg(dreg) -> float:
    """Args: dreg, the regularization overlap; ValueError unless finite, >= 0 and < 1.
    Returns it as a float."""
    if not (np.isfinite(dreg) and 0.0 <= dreg < 1.0):
        raise ValueError(f"dreg (regularization overlap) must be in [0, 1), got {dreg!r}")
    return float(dreg)


def contact_force_array(delta, sigma, alpha, eps, dreg=0.0):
    """Vectorized :func:`pair_force`, f = (eps/sigma) delta^(alpha-1) (eps/d_small).

    Args: delta (m,) overlaps; sigma (m,) contact diameters R_i + R_j, d_small; alpha; eps;
    dreg, the regularization overlap (module docstring; 0: the exact law).
    """
    f = eps / sigma * delta ** (alpha - 1.0)
    if dreg > 0.0:
        x = np.minimum(delta / dreg, 1.0)
        f = np.where(delta < dreg, eps / sigma * dreg ** (alpha - 1.0) * x * ((3.0 - alpha) + (alpha - 2.0) * x), f)
    return f


def contact_stiffness_array(delta, sigma, alpha, eps, dreg=0.0):
    """Vectorized :func:`pair_stiffness`, k = (eps/sigma^2)(alpha-1) delta^(alpha-2) (eps/d_small^2).

    Args: delta (m,) overlaps; sigma (m,) contact diameters, d_small; alpha; eps; dreg, the
    regularization overlap (0: the exact law).
    """
    if dreg > 0.0:
        x = np.minimum(delta / dreg, 1.0)
        kreg = eps / sigma ** 2 * dreg ** (alpha - 2.0) * ((3.0 - alpha) + 2.0 * (alpha - 2.0) * x)
        return np.where(delta < dreg, kreg, eps / sigma ** 2 * (alpha - 1.0) * np.maximum(delta, dreg) ** (alpha - 2.0))
    # an overlap rounded to 0 (r/sigma rounding to 1) would give an infinite stiffness for alpha < 2
    return eps / sigma ** 2 * (alpha - 1.0) * np.maximum(delta, 1e-300) ** (alpha - 2.0)


@nb.njit(inline="always", cache=True)
def pair_energy(delta, alpha, eps, dreg=0.0):
    """V = (eps/alpha) delta^alpha for delta > 0 (eps); regularized below ``dreg`` (module docstring).

    Args: delta, the overlap 1 - r/sigma; alpha; eps; dreg, the regularization overlap (0: exact).
    """
    if dreg > 0.0:
        dra = power(dreg, alpha)
        if delta < dreg:
            x = delta / dreg
            return eps * dra * x * x * (0.5 * (3.0 - alpha) + (alpha - 2.0) * x / 3.0)
        return eps / alpha * power(delta, alpha) - eps * dra * (1.0 / alpha - (5.0 - alpha) / 6.0)
    return eps / alpha * power(delta, alpha)


@nb.njit(inline="always", cache=True)
def pair_force(delta, sigma, alpha, eps, dreg=0.0):
    """Repulsive force magnitude f = -V'(r) = (eps/sigma) delta^(alpha-1) (eps/d_small).

    Args: delta, the overlap; sigma = R_i + R_j, d_small; alpha; eps; dreg, the regularization
    overlap (module docstring; 0: the exact law).
    """
    return pair_force_scaled(delta, eps / sigma, alpha, dreg)


@nb.njit(inline="always", cache=True)
def pair_force_scaled(delta, eps_sigma, alpha, dreg=0.0):
    """:func:`pair_force` from eps/sigma (computed once per pair by a force kernel).

    Args: delta, the overlap; eps_sigma = eps/sigma, eps/d_small; alpha; dreg, the regularization
    overlap (0: exact).
    """
    if dreg > 0.0 and delta < dreg:
        x = delta / dreg
        return eps_sigma * power(dreg, alpha - 1.0) * x * ((3.0 - alpha) + (alpha - 2.0) * x)
    return eps_sigma * power(delta, alpha - 1.0)


@nb.njit(inline="always", cache=True)
def pair_stiffness(delta, sigma, alpha, eps, dreg=0.0):
    """Radial stiffness k = V''(r) = (eps/sigma^2)(alpha-1) delta^(alpha-2) (eps/d_small^2).

    Args: delta, the overlap; sigma = R_i + R_j, d_small; alpha; eps; dreg, the regularization
    overlap (0: the exact law).
    """
    if dreg > 0.0 and delta < dreg:
        x = delta / dreg
        return eps / (sigma * sigma) * power(dreg, alpha - 2.0) * ((3.0 - alpha) + 2.0 * (alpha - 2.0) * x)
    return eps / (sigma * sigma) * (alpha - 1.0) * power(delta, alpha - 2.0)
