"""Two soft ellipses in 2D: the Perram–Wertheim contact function and the pair law.

Ellipse k has semi-axes a_k >= b_k (d_small), orientation theta_k (the angle of its a axis with
x) and shape matrix Q_k = R(theta_k) diag(a_k^2, b_k^2) R(theta_k)^T.  With r = c_2 - c_1 the
Perram–Wertheim function (Perram & Wertheim, J. Comput. Phys. 58, 409 (1985)) is

    f(lam) = lam (1 - lam) r^T G(lam)^-1 r,   G(lam) = (1 - lam) Q_1 + lam Q_2,
    F = max_{lam in [0, 1]} f(lam),

f concave with one maximum.  mu = sqrt(F) is the factor by which both ellipses must be scaled
about their centres to touch, so sigma = r / mu is the exact contact distance along r^ and
F < 1 means overlap.  The pair law (one definition, :func:`pair_energy_gradient`) is

    delta = 1 - sqrt(F),   V = (eps/alpha) delta^alpha   (delta > 0),

which at a = b is the disc law of :mod:`.potentials` (delta = 1 - r/(R_1 + R_2)).

Derivatives at the maximizer lam* (envelope theorem, s = G^-1 r, J the 90 degree rotation):

    dF/dr = 2 lam (1 - lam) s,
    dF/dtheta_1 = -2 lam (1 - lam)^2 s.J Q_1 s,   dF/dtheta_2 = -2 lam^2 (1 - lam) s.J Q_2 s,

(dQ/dtheta = J Q - Q J); and dV = -eps delta^(alpha-1) dF / (2 mu).  The second derivatives
come from the complex step (Squire & Trapp, SIAM Rev. 40, 110 (1998)) on this analytic gradient,
d grad / dq_k = Im grad(q + i h e_k) / h with h = 1e-30: no subtraction, so exact to rounding.
lam* is found in real arithmetic and then refined by one Newton step in complex arithmetic,
which carries d lam*/dq = -f'_q / f'' (the implicit function theorem) to first order in h.

The maximizer: f'(0) = r.Q_1^-1 r > 0 > f'(1) = -r.Q_2^-1 r, and f' decreases on [0, 1], so
lam* is bracketed; Newton on f' (f'' < 0 in closed form) with bisection whenever a step leaves
the bracket or shrinks by less than half the step before last, started from lam_0 = rho_1 / (rho_1 + rho_2), rho_k =
sqrt(r^.Q_k r^) (exact for discs).  Every 2 x 2 inverse is explicit (adjugate over determinant).
Units: lengths d_small, angles radians, energies eps.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from .potentials import check_alpha, check_eps

LAMBDA_TOL = 1e-15    # the bracket width at which lam* is final (lam in [0, 1])
MAX_ITER = 100        # Newton/bisection iterations (bisection alone needs 50 for 1e-15)
COMPLEX_STEP = 1e-30  # h of the complex-step Hessian, d_small or radians


@nb.njit(inline="always", cache=True)
def shape_matrix(a, b, theta):
    """(Q_11, Q_12, Q_22) of Q = R(theta) diag(a^2, b^2) R(theta)^T (d_small^2).

    Args: a, b, semi-axes (d_small); theta, the a axis' angle with x (radians; real or complex).
    """
    c = np.cos(theta)
    s = np.sin(theta)
    a2, b2 = a * a, b * b
    return a2 * c * c + b2 * s * s, (a2 - b2) * c * s, a2 * s * s + b2 * c * c


@nb.njit(inline="always", cache=True)
def _f_derivatives(lam, rx, ry, p11, p12, p22, q11, q12, q22):
    """f, f' and f'' at lam for shape matrices P = Q_1 and Q = Q_2 (module docstring).

    f' = (1 - 2 lam) r.s - lam (1 - lam) s.u,  f'' = -2 r.s - 2 (1 - 2 lam) s.u + 2 lam (1 - lam) u.v,
    s = G^-1 r, u = (Q_2 - Q_1) s, v = G^-1 u.
    """
    m = 1.0 - lam
    g11 = m * p11 + lam * q11
    g12 = m * p12 + lam * q12
    g22 = m * p22 + lam * q22
    det = g11 * g22 - g12 * g12
    sx = (g22 * rx - g12 * ry) / det
    sy = (g11 * ry - g12 * rx) / det
    d11, d12, d22 = q11 - p11, q12 - p12, q22 - p22
    ux = d11 * sx + d12 * sy
    uy = d12 * sx + d22 * sy
    vx = (g22 * ux - g12 * uy) / det
    vy = (g11 * uy - g12 * ux) / det
    rs = rx * sx + ry * sy
    su = sx * ux + sy * uy
    uv = ux * vx + uy * vy
    f = lam * m * rs
    f1 = (1.0 - 2.0 * lam) * rs - lam * m * su
    f2 = -2.0 * rs - 2.0 * (1.0 - 2.0 * lam) * su + 2.0 * lam * m * uv
    return f, f1, f2, sx, sy


@nb.njit(cache=True)
def pw_lambda(rx, ry, p11, p12, p22, q11, q12, q22, lam0):
    """The maximizer lam* of f on [0, 1] and the iterations it took (real arithmetic).

    Args: rx, ry, the centre-to-centre vector r = c_2 - c_1 (d_small); (p11, p12, p22), (q11,
    q12, q22): Q_1 and Q_2 (:func:`shape_matrix`); lam0, a start in (0, 1) (a warm start or
    :func:`disc_lambda`).  Returns: (lam*, iterations).
    """
    lo, hi = 0.0, 1.0
    lam = min(max(lam0, 1e-3), 1.0 - 1e-3)
    dx_old = 1.0                               # the step before last (Numerical Recipes' rtsafe rule)
    dx = 1.0
    for it in range(MAX_ITER):
        _, f1, f2, _, _ = _f_derivatives(lam, rx, ry, p11, p12, p22, q11, q12, q22)
        if f1 > 0.0:
            lo = lam
        elif f1 < 0.0:
            hi = lam
        else:
            return lam, it + 1
        new = lam - f1 / f2 if f2 < 0.0 else -1.0
        if lo <= new <= hi and abs(new - lam) <= LAMBDA_TOL:
            return new, it + 1                 # Newton has converged (quadratically) to rounding
        if not (lo < new < hi) or abs(2.0 * (new - lam)) > abs(dx_old):
            new = 0.5 * (lo + hi)              # bisection: the Newton step leaves the bracket or converges too slowly
        dx_old, dx = dx, new - lam
        if abs(dx) <= LAMBDA_TOL or hi - lo <= LAMBDA_TOL:
            return new, it + 1
        lam = new
    return lam, MAX_ITER


@nb.njit(inline="always", cache=True)
def disc_lambda(rx, ry, p11, p12, p22, q11, q12, q22):
    """lam_0 = rho_1 / (rho_1 + rho_2), rho_k = sqrt(r^.Q_k r^): lam* exactly when both are discs.

    Args: as :func:`pw_lambda` without lam0.
    """
    r2 = rx * rx + ry * ry
    if r2 == 0.0:
        return 0.5
    rho1 = math.sqrt((p11 * rx * rx + 2.0 * p12 * rx * ry + p22 * ry * ry) / r2)
    rho2 = math.sqrt((q11 * rx * rx + 2.0 * q12 * rx * ry + q22 * ry * ry) / r2)
    return rho1 / (rho1 + rho2)


@nb.njit(inline="always", cache=True)
def _contact_at(lam, rx, ry, a1, b1, t1, a2, b2, t2):
    """F and its gradient (dF/drx, dF/dry, dF/dtheta_1, dF/dtheta_2) at a given lam (real or complex)."""
    p11, p12, p22 = shape_matrix(a1, b1, t1)
    q11, q12, q22 = shape_matrix(a2, b2, t2)
    return _contact_of(lam, rx, ry, p11, p12, p22, q11, q12, q22)


@nb.njit(inline="always", cache=True)
def _contact_of(lam, rx, ry, p11, p12, p22, q11, q12, q22):
    """:func:`_contact_at` from the shape matrices Q_1 = (p11, p12, p22), Q_2 = (q11, q12, q22)."""
    f, _, _, sx, sy = _f_derivatives(lam, rx, ry, p11, p12, p22, q11, q12, q22)
    m = 1.0 - lam
    # s.J Q s with J Q s = (-(Q s)_y, (Q s)_x)
    w1x, w1y = p11 * sx + p12 * sy, p12 * sx + p22 * sy
    w2x, w2y = q11 * sx + q12 * sy, q12 * sx + q22 * sy
    sjq1 = -sx * w1y + sy * w1x
    sjq2 = -sx * w2y + sy * w2x
    c = 2.0 * lam * m
    return f, c * sx, c * sy, -c * m * sjq1, -c * lam * sjq2


@nb.njit(cache=True)
def pw_contact(rx, ry, a1, b1, t1, a2, b2, t2, lam0):
    """The Perram–Wertheim contact function F and its gradient.

    Args: rx, ry: r = c_2 - c_1 (d_small); a1, b1, t1 and a2, b2, t2: semi-axes (d_small) and
    orientations (radians) of ellipses 1 and 2; lam0: start of the lam search in (0, 1), or a
    value outside it for the disc estimate :func:`disc_lambda`.
    Returns: (F, dF/drx, dF/dry, dF/dtheta_1, dF/dtheta_2, lam*) (F dimensionless; d_small^-1).
    """
    p11, p12, p22 = shape_matrix(a1, b1, t1)
    q11, q12, q22 = shape_matrix(a2, b2, t2)
    return pw_contact_of(rx, ry, p11, p12, p22, q11, q12, q22, lam0)


@nb.njit(cache=True)
def pw_contact_of(rx, ry, p11, p12, p22, q11, q12, q22, lam0):
    """:func:`pw_contact` from the shape matrices (:func:`shape_matrix`) Q_1 = (p11, p12, p22) and
    Q_2 = (q11, q12, q22), d_small^2: a kernel computes them once per particle, not per pair."""
    if rx == 0.0 and ry == 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.5
    if not (0.0 < lam0 < 1.0):
        lam0 = disc_lambda(rx, ry, p11, p12, p22, q11, q12, q22)
    lam, _ = pw_lambda(rx, ry, p11, p12, p22, q11, q12, q22, lam0)
    F, gx, gy, g1, g2 = _contact_of(lam, rx, ry, p11, p12, p22, q11, q12, q22)
    return F, gx, gy, g1, g2, lam


@nb.njit(inline="always", cache=True)
def _law(F, gx, gy, g1, g2, alpha, eps):
    """V and dV/d(rx, ry, theta_1, theta_2) from F and its gradient (zero unless F < 1)."""
    if not (F.real < 1.0) or F.real <= 0.0:
        z = 0.0 * F
        return z, z, z, z, z
    mu = np.sqrt(F)
    delta = 1.0 - mu
    if alpha == 2.0:
        dp = delta
    else:
        dp = delta ** (alpha - 1.0)
    v = eps / alpha * dp * delta
    c = -eps * dp / (2.0 * mu)       # dV/dF
    return v, c * gx, c * gy, c * g1, c * g2


@nb.njit(cache=True)
def pair_energy_gradient(rx, ry, a1, b1, t1, a2, b2, t2, alpha, eps, lam0):
    """The pair energy V = (eps/alpha)(1 - sqrt(F))^alpha and its gradient.

    Args: as :func:`pw_contact`, plus alpha (> 1) and eps (eps).
    Returns: (V, dV/drx, dV/dry, dV/dtheta_1, dV/dtheta_2, lam*) (eps, eps/d_small, eps).  The
    force on ellipse 2 is -dV/dr, on ellipse 1 +dV/dr; the torques are -dV/dtheta_k.
    """
    F, gx, gy, g1, g2, lam = pw_contact(rx, ry, a1, b1, t1, a2, b2, t2, lam0)
    v, dx, dy, d1, d2 = _law(F, gx, gy, g1, g2, alpha, eps)
    return v, dx, dy, d1, d2, lam


@nb.njit(cache=True)
def pair_energy_gradient_of(rx, ry, p11, p12, p22, q11, q12, q22, alpha, eps, lam0):
    """:func:`pair_energy_gradient` from the shape matrices (as :func:`pw_contact_of`)."""
    F, gx, gy, g1, g2, lam = pw_contact_of(rx, ry, p11, p12, p22, q11, q12, q22, lam0)
    v, dx, dy, d1, d2 = _law(F, gx, gy, g1, g2, alpha, eps)
    return v, dx, dy, d1, d2, lam


@nb.njit(cache=True)
def pair_hessian(rx, ry, a1, b1, t1, a2, b2, t2, alpha, eps, lam0):
    """The 4 x 4 Hessian of V in (rx, ry, theta_1, theta_2) by the complex step (module docstring).

    Args: as :func:`pair_energy_gradient`.  Returns: (4, 4) array (eps/d_small^2, eps/d_small,
    eps); translations of ellipse 1 enter as -r.  Zero when the pair does not overlap.
    """
    p11, p12, p22 = shape_matrix(a1, b1, t1)
    q11, q12, q22 = shape_matrix(a2, b2, t2)
    H = np.zeros((4, 4))
    if rx == 0.0 and ry == 0.0:
        return H
    if not (0.0 < lam0 < 1.0):
        lam0 = disc_lambda(rx, ry, p11, p12, p22, q11, q12, q22)
    lam, _ = pw_lambda(rx, ry, p11, p12, p22, q11, q12, q22, lam0)
    h = COMPLEX_STEP
    for k in range(4):
        zx = complex(rx, h) if k == 0 else complex(rx, 0.0)
        zy = complex(ry, h) if k == 1 else complex(ry, 0.0)
        z1 = complex(t1, h) if k == 2 else complex(t1, 0.0)
        z2 = complex(t2, h) if k == 3 else complex(t2, 0.0)
        c11, c12, c22 = shape_matrix(a1, b1, z1)
        e11, e12, e22 = shape_matrix(a2, b2, z2)
        _, f1, f2, _, _ = _f_derivatives(complex(lam, 0.0), zx, zy, c11, c12, c22, e11, e12, e22)
        zl = lam - f1 / f2                    # one complex Newton step: Im carries d lam*/dq_k
        F, gx, gy, g1, g2 = _contact_at(zl, zx, zy, a1, b1, z1, a2, b2, z2)
        _, dx, dy, d1, d2 = _law(F, gx, gy, g1, g2, alpha, eps)
        H[k, 0] = dx.imag / h
        H[k, 1] = dy.imag / h
        H[k, 2] = d1.imag / h
        H[k, 3] = d2.imag / h
    for k in range(4):                         # symmetric to rounding; make it exactly so
        for m in range(k + 1, 4):
            s = 0.5 * (H[k, m] + H[m, k])
            H[k, m] = s
            H[m, k] = s
    return H


def contact_point(rx, ry, a1, b1, t1, a2, b2, t2, lam):
    """The Perram–Wertheim contact point relative to c_1, x_0 - c_1 = (1 - lam) Q_1 s (d_small).

    Where the two ellipses, scaled by mu about their centres, touch; also c_2 - lam Q_2 s
    (the torque on each ellipse is its lever arm to x_0 crossed with the pair force).

    Args: as :func:`pw_contact`, with lam the maximizer it returned.  Returns: (2,) array.
    """
    p11, p12, p22 = shape_matrix(a1, b1, t1)
    q11, q12, q22 = shape_matrix(a2, b2, t2)
    _, _, _, sx, sy = _f_derivatives(lam, rx, ry, p11, p12, p22, q11, q12, q22)
    return (1.0 - lam) * np.array([p11 * sx + p12 * sy, p12 * sx + p22 * sy])


def check_axes(a, b) -> tuple[np.ndarray, np.ndarray]:
    """Semi-axes as float arrays; ValueError unless finite, b > 0 and a >= b.

    Args: a, b: semi-axes (any shape, d_small).
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b)) and np.all(b > 0)):
        raise ValueError("ellipse semi-axes must be finite with b > 0")
    if np.any(a < b):
        raise ValueError("ellipse semi-axes must have a >= b (a along theta)")
    return a, b


__all__ = ["shape_matrix", "pw_lambda", "disc_lambda", "pw_contact", "pw_contact_of", "pair_energy_gradient",
           "pair_energy_gradient_of", "pair_hessian", "contact_point", "check_axes", "check_alpha", "check_eps"]
