"""Soft frictionless ellipses in 2D: the state, numba kernels over a pair list, and the
:data:`ELLIPSES` model bundle the solvers and observables ask.

Degrees of freedom (``DofLayout(N, 2, 1, l)``): q = [x_0, y_0, ..., x_{N-1}, y_{N-1} |
theta_0 ... theta_{N-1}], theta the angle of the major axis with x.  Ellipse i has minor
semi-axis b_i (the disc radius of the same size class: 50:50 bidisperse 0.5 : 0.7, d_small = 1)
and major semi-axis a_i = (1 + aspect_excess) b_i; aspect_excess = 0 are the discs of
:mod:`.spheres`.  The pair law is the one of :mod:`.ellipse_pair`,
V = (eps/alpha)(1 - sqrt F)^alpha with F the Perram–Wertheim contact function.

Units: lengths d_small, angles radians, energies eps.  The orientation length
l = <sqrt((a^2 + b^2)/4)> (the radius of gyration of a uniform ellipse; R/sqrt 2 for a disc)
turns torques into forces in the residual and gives FIRE the moment of inertia m l^2, so
rotations and translations relax at similar rates.  The contact normal is the direction of the
pair force, grad_r F = 2 lam (1 - lam) G^-1 r, not the centre line: contacts carry both.
Rattlers: fewer than 3 contacts, removed iteratively, as for discs (Schreck, Xu, O'Hern, Soft
Matter 6, 2960 (2010) count ellipse contacts so); ellipse packings are hypostatic (z < 6), so
the isostatic count 3N' - 2 + 1 (three degrees of freedom per ellipse, two trivial translations,
one for the pressure, as d(N' - 1) + 1 for discs) is an upper reference, not a requirement.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import NamedTuple

import numba as nb
import numpy as np

from .box import Box
from .ellipse_pair import check_axes, pair_energy_gradient_of, pair_hessian, pw_contact, shape_matrix
from .particle_model import OVERLAP_ZERO, ContactBlocks, DofLayout, ParticleModel
from .potentials import check_alpha, check_eps, pair_stiffness


class EllipseParams(NamedTuple):
    """What every ellipse kernel needs besides coordinates and pairs.

    Args: A, B: major and minor semi-axes (N,), d_small; L (2,) box edge lengths; shear, the
    xy tilt strain; alpha, eps: the pair law.
    """

    A: np.ndarray
    B: np.ndarray
    L: np.ndarray
    shear: float
    alpha: float
    eps: float


@nb.njit(inline="always", cache=True)
def _separation(x, y, i, j, L, shear):
    """Minimum-image r = c_j - c_i in a sheared 2D box (the y image first, as :mod:`.spheres`)."""
    Lx, Ly = L[0], L[1]
    dy = y[j] - y[i]
    ny = np.rint(dy / Ly)
    dy -= Ly * ny
    dx = x[j] - x[i] - shear * Ly * ny
    dx -= Lx * np.rint(dx / Lx)
    return dx, dy


@nb.njit(inline="always", cache=True)
def _pair_vector(x, y, i, j, prm):
    """(rx, ry, near): the minimum-image r = c_j - c_i and whether the bounding circles (radii a)
    overlap; pairs that are not near cannot touch."""
    rx, ry = _separation(x, y, i, j, prm.L, prm.shear)
    reach = prm.A[i] + prm.A[j]
    return rx, ry, rx * rx + ry * ry < reach * reach


@nb.njit(cache=True, error_model="numpy")
def energy_forces(q, args, g):
    """Total energy (eps); writes g = -dE/dq (forces eps/d_small, then torques eps).

    Args: q (3N,) coordinates; args = (EllipseParams, pi, pj, lam) with candidate pairs (m,) and
    lam (m,) the last maximizer lam* of each pair (its warm start; outside (0, 1): a cold start
    from the disc estimate), updated in place; g (3N,) output.  Pairs farther apart than a_i + a_j
    (bounding circles) are skipped.  Each particle's shape matrix Q_i is made once per call (the
    same bits as two per pair: ``ellipse_pair.shape_matrix`` either way).
    """
    prm, pi, pj, lam = args
    n = prm.A.shape[0]
    g[:] = 0.0
    xy = q[:2 * n]
    th = q[2 * n:]
    x = xy[0::2]
    y = xy[1::2]
    A, B = prm.A, prm.B
    s11, s12, s22 = np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        s11[i], s12[i], s22[i] = shape_matrix(A[i], B[i], th[i])
    e = 0.0
    for k in range(pi.shape[0]):
        i = pi[k]
        j = pj[k]
        rx, ry, near = _pair_vector(x, y, i, j, prm)
        if not near:
            continue
        v, dx, dy, d1, d2, lam[k] = pair_energy_gradient_of(rx, ry, s11[i], s12[i], s22[i], s11[j], s12[j], s22[j],
                                                             prm.alpha, prm.eps, lam[k])
        if v == 0.0:
            continue
        e += v
        g[2 * i] += dx
        g[2 * i + 1] += dy
        g[2 * j] -= dx
        g[2 * j + 1] -= dy
        g[2 * n + i] -= d1
        g[2 * n + j] -= d2
    return e


@nb.njit(cache=True, error_model="numpy")
def contacts(q, prm, pi, pj):
    """Overlapping pairs (F < 1) among candidates.

    Args: q (3N,) coordinates; prm, :class:`EllipseParams`; pi, pj (m,) candidate pairs.
    Returns: (ci, cj) (c,), overlaps delta = 1 - sqrt F (c,), centre distances r (c,), unit
    contact normals (the force direction on j) (c, 2), branch vectors r_ij = c_j - c_i (c, 2),
    force magnitudes |f| (c,) eps/d_small.
    """
    n = prm.A.shape[0]
    x = q[:2 * n][0::2]
    y = q[:2 * n][1::2]
    th = q[2 * n:]
    A, B = prm.A, prm.B
    m = pi.shape[0]
    keep = np.zeros(m, dtype=np.bool_)
    delta = np.empty(m)
    nrm = np.empty((m, 2))
    br = np.empty((m, 2))
    fm = np.empty(m)
    for k in range(m):
        i = pi[k]
        j = pj[k]
        rx, ry, near = _pair_vector(x, y, i, j, prm)
        if not near:
            continue
        F, gx, gy, _, _, _ = pw_contact(rx, ry, A[i], B[i], th[i], A[j], B[j], th[j], -1.0)
        if not (0.0 < F < 1.0):
            continue
        keep[k] = True
        mu = np.sqrt(F)
        dl = 1.0 - mu
        gn = np.sqrt(gx * gx + gy * gy)
        fm[k] = prm.eps * dl ** (prm.alpha - 1.0) * gn / (2.0 * mu)     # |dV/dF| |grad_r F|
        nrm[k, 0] = gx / gn
        nrm[k, 1] = gy / gn
        br[k, 0] = rx
        br[k, 1] = ry
        delta[k] = dl
    idx = np.nonzero(keep)[0]
    b = br[idx]
    r = np.sqrt(b[:, 0] ** 2 + b[:, 1] ** 2)
    return pi[idx], pj[idx], delta[idx], r, nrm[idx], b, fm[idx]


@nb.njit(cache=True)
def hessian_blocks(ci, cj, branch, th, prm):
    """3 x 3 Hessian blocks (ii, ij, jj) of every contact in (x, y, theta) of i and j.

    From the pair Hessian in (r, theta_i, theta_j) with r = c_j - c_i (dr/dc_i = -1):
    ii = [[H_rr, -H_r1], [-H_1r, H_11]], jj = [[H_rr, H_r2], [H_2r, H_22]],
    ij = [[-H_rr, -H_r2], [H_1r, H_12]].
    Args: contact indices ci, cj (m,); branch vectors (m, 2); orientations th (N,);
    prm, :class:`EllipseParams`.  Returns (m, 3, 3) x 3, eps/d_small^2 (eps/d_small, eps).
    """
    m = ci.shape[0]
    A, B = prm.A, prm.B
    ii = np.zeros((m, 3, 3))
    ij = np.zeros((m, 3, 3))
    jj = np.zeros((m, 3, 3))
    for k in range(m):
        i, j = ci[k], cj[k]
        H = pair_hessian(branch[k, 0], branch[k, 1], A[i], B[i], th[i], A[j], B[j], th[j],
                         prm.alpha, prm.eps, -1.0)
        for a in range(2):
            for c in range(2):
                ii[k, a, c] = H[a, c]
                jj[k, a, c] = H[a, c]
                ij[k, a, c] = -H[a, c]
            ii[k, a, 2] = -H[a, 2]
            ii[k, 2, a] = -H[2, a]
            jj[k, a, 2] = H[a, 3]
            jj[k, 2, a] = H[3, a]
            ij[k, a, 2] = -H[a, 3]
            ij[k, 2, a] = H[2, a]
        ii[k, 2, 2] = H[2, 2]
        jj[k, 2, 2] = H[3, 3]
        ij[k, 2, 2] = H[2, 3]
    return ii, ij, jj


@nb.njit(cache=True)
def overlap_gradients(ci, cj, branch, th, prm):
    """sigma d delta/d(rx, ry, theta_i, theta_j) of every contact, (m, 4) (1 and d_small per radian):
    d delta = -dF / (2 sqrt F), scaled by the contact distance sigma = r / sqrt F.

    Args: as :func:`hessian_blocks`.
    """
    m = ci.shape[0]
    A, B = prm.A, prm.B
    out = np.empty((m, 4))
    for k in range(m):
        i, j = ci[k], cj[k]
        rx, ry = branch[k, 0], branch[k, 1]
        F, gx, gy, g1, g2, _ = pw_contact(rx, ry, A[i], B[i], th[i], A[j], B[j], th[j], -1.0)
        mu = np.sqrt(F)
        sig = np.sqrt(rx * rx + ry * ry) / mu
        c = -sig / (2.0 * mu)
        out[k, 0] = c * gx
        out[k, 1] = c * gy
        out[k, 2] = c * g1
        out[k, 3] = c * g2
    return out


@dataclass(frozen=True)
class EllipsePacking:
    """Soft frictionless ellipses in a periodic 2D box: the state of :data:`ELLIPSES`.

    Args:
        positions: centres (N, 2), d_small.
        theta: orientations of the major axes (N,), radians.
        minor: minor semi-axes b (N,), d_small (0.5 and 0.7 for the 50:50 bidisperse mixture).
        aspect_excess: a/b - 1 >= 0 (the review's epsilon; 0 gives discs).
        box: the periodic :class:`~.box.Box` (2D).
        alpha, eps: the pair law V = (eps/alpha)(1 - sqrt F)^alpha.
    """

    positions: np.ndarray
    theta: np.ndarray
    minor: np.ndarray
    aspect_excess: float
    box: Box
    alpha: float = 2.0
    eps: float = 1.0

    def __post_init__(self):
        x = np.ascontiguousarray(self.positions, dtype=np.float64)
        th = np.ascontiguousarray(self.theta, dtype=np.float64).reshape(-1)
        b = np.ascontiguousarray(self.minor, dtype=np.float64).reshape(-1)
        if self.box.dim != 2 or x.ndim != 2 or x.shape[1] != 2:
            raise ValueError(f"ellipses are 2D: positions must have shape (N, 2) in a 2D box, got {x.shape}")
        if x.shape[0] < 2:
            raise ValueError(f"N (number of particles) must be >= 2, got {x.shape[0]}")
        if th.shape[0] != x.shape[0] or b.shape[0] != x.shape[0]:
            raise ValueError(f"theta and minor must have length N={x.shape[0]}")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(th))):
            raise ValueError("positions and theta must be finite (found NaN or inf)")
        ex = float(self.aspect_excess)
        if not (np.isfinite(ex) and 0.0 <= ex <= 10.0):
            raise ValueError(f"aspect_excess (a/b - 1) must lie in [0, 10], got {self.aspect_excess!r}")
        check_axes((1.0 + ex) * b, b)
        if np.min(self.box.lengths) < 4.0 * (1.0 + ex) * b.max():
            raise ValueError(f"box lengths must be at least two largest major axes "
                             f"({4 * (1 + ex) * b.max():g}), got {self.box.lengths.min():g}")
        object.__setattr__(self, "positions", x)
        object.__setattr__(self, "theta", th)
        object.__setattr__(self, "minor", b)
        object.__setattr__(self, "aspect_excess", ex)
        object.__setattr__(self, "alpha", check_alpha(self.alpha))
        object.__setattr__(self, "eps", check_eps(self.eps))

    @property
    def model(self):
        """:data:`ELLIPSES`."""
        return ELLIPSES

    @property
    def n(self) -> int:
        return self.positions.shape[0]

    @property
    def dim(self) -> int:
        return 2

    @property
    def major(self) -> np.ndarray:
        """Major semi-axes a = (1 + aspect_excess) b (N,), d_small."""
        return (1.0 + self.aspect_excess) * self.minor

    @property
    def radii(self) -> np.ndarray:
        """Bounding-circle radii, the major semi-axes (N,) (the neighbor list's reach)."""
        return self.major

    @property
    def phi(self) -> float:
        """Packing fraction sum(pi a b) / V of the undeformed ellipses, rattlers included."""
        return float(np.pi * np.sum(self.major * self.minor) / self.box.volume)

    @property
    def orientation_length(self) -> float:
        """l = <sqrt((a^2 + b^2)/4)>, d_small (module docstring)."""
        return float(np.mean(np.sqrt((self.major ** 2 + self.minor ** 2) / 4.0)))

    def with_positions(self, x: np.ndarray) -> "EllipsePacking":
        """The same ellipses at centres ``x`` (N, 2), orientations kept."""
        return replace(self, positions=x)

    def scaled_to(self, phi: float) -> "EllipsePacking":
        """Affine rescaling of box and centres to packing fraction ``phi`` (orientations kept).

        Args: phi in (0, 2).  Returns: the rescaled state.
        """
        if not (np.isfinite(phi) and 0.0 < phi < 2.0):
            raise ValueError(f"phi (packing fraction) must lie in (0, 2), got {phi!r}")
        s = (self.phi / phi) ** 0.5
        return replace(self, positions=self.positions * s, box=self.box.scaled(s))


def ellipse_params(p: EllipsePacking) -> EllipseParams:
    """The :class:`EllipseParams` of a state.  Args: p, the EllipsePacking."""
    return EllipseParams(p.major, p.minor, p.box.lengths, float(p.box.tilt[0]), p.alpha, p.eps)


def _coordinates(p: EllipsePacking) -> np.ndarray:
    return np.concatenate([p.positions.ravel(), p.theta])


def _with_coordinates(p: EllipsePacking, q: np.ndarray) -> EllipsePacking:
    n = p.n
    return replace(p, positions=q[:2 * n].reshape(n, 2).copy(), theta=q[2 * n:].copy())


def _contact_kernel(p, q, pi, pj):
    ci, cj, delta, r, nrm, br, _ = contacts(q, ellipse_params(p), pi, pj)
    return ci, cj, delta, r, nrm, br


def _sigma(p, c) -> np.ndarray:
    """Contact distances along the centre lines, sigma = r / sqrt F = r / (1 - delta) (d_small)."""
    return c.r / (1.0 - c.delta)


def contact_force(p, c) -> np.ndarray:
    """|f| = eps delta^(alpha-1) |grad_r sqrt F| of each contact (eps/d_small), from the record alone.

    sqrt F is linear in r along a fixed direction, so r^.grad sqrt F = 1/sigma and
    |grad sqrt F| = 1 / (sigma n.r^) with n the contact normal.  Args: p, the EllipsePacking
    (the pair law); c, its Contacts.
    """
    cos = np.einsum("ca,ca->c", c.normal, c.branch) / c.r
    return p.eps * c.delta ** (p.alpha - 1.0) / (_sigma(p, c) * cos)


def contact_stiffness(p, c) -> np.ndarray:
    """Stiffness along the centre line at fixed orientations, d^2 V / dr^2 =
    (eps/sigma^2)(alpha - 1) delta^(alpha - 2) with sigma = r / sqrt F (eps/d_small^2), exact.

    Args: p, the EllipsePacking; c, its Contacts.
    """
    sig = _sigma(p, c)
    return p.eps / sig ** 2 * (p.alpha - 1.0) * c.delta ** (p.alpha - 2.0)


def _contact_blocks(p, c) -> ContactBlocks:
    ii, ij, jj = hessian_blocks(c.i, c.j, np.ascontiguousarray(c.branch), p.theta, ellipse_params(p))
    return ContactBlocks(ii, ij, jj)


def _overlap_gradient(p, c):
    g = overlap_gradients(c.i, c.j, np.ascontiguousarray(c.branch), p.theta, ellipse_params(p))
    gi = np.stack([-g[:, 0], -g[:, 1], g[:, 2]], axis=1)      # r = c_j - c_i
    gj = np.stack([g[:, 0], g[:, 1], g[:, 3]], axis=1)
    return gi, gj


def stress_sum(p, c) -> np.ndarray:
    """Virial sum S_ab = sum_c r_a f_b over contacts (branch vector r_ij, force f on j), eps;
    stress = S / V.  Not symmetric contact by contact; its antisymmetric part is the net torque,
    zero at mechanical equilibrium.  Args: p; c, its Contacts.
    """
    f = contact_force(p, c)[:, None] * c.normal
    return np.einsum("ca,cb->ab", c.branch, f)


def typical_stiffness(p, c) -> float:
    """k(<delta>) sigma^2 at the mean overlap (eps).  Args: p; c, its Contacts."""
    sig = float(np.mean(_sigma(p, c)))
    return pair_stiffness(float(np.mean(c.delta)), sig, p.alpha, p.eps) * sig ** 2


def energy_zero(p) -> float:
    """E/N below which a state counts as unjammed, (eps/alpha) OVERLAP_ZERO^alpha (as for discs)."""
    return p.eps / p.alpha * OVERLAP_ZERO ** p.alpha


#: Soft frictionless 2D ellipses through the model seam (module docstring).
ELLIPSES = ParticleModel(
    name="soft_ellipses",
    force_kernel=energy_forces,
    kernel_args=lambda p, pi, pj: (ellipse_params(p), pi, pj, np.full(pi.shape[0], -1.0)),
    layout=lambda p: DofLayout(p.n, 2, 1, p.orientation_length),
    coordinates=_coordinates,
    with_coordinates=_with_coordinates,
    cutoff=lambda p: 2.0 * float(p.major.max()),
    reach=lambda p: p.major,
    contact_kernel=_contact_kernel,
    contact_force=contact_force,
    contact_stiffness=contact_stiffness,
    overlap_length=lambda p, c: _sigma(p, c) * c.delta,
    contact_blocks=_contact_blocks,
    stress_sum=stress_sum,
    min_contacts=lambda dim: 3,
    isostatic_count=lambda n_prime, dim: 3 * n_prime - dim + 1,
    energy_zero=energy_zero,
    nonlinear=lambda p: p.alpha != 2.0,
    typical_stiffness=typical_stiffness,
    overlap_gradient=_overlap_gradient,
    quartic_modes=True,     # hypostatic: the quartic modes are held by the pre-stress at p > 0
)


def random_ellipses(n: int, phi: float, aspect_excess: float, seed: int, alpha: float = 2.0) -> EllipsePacking:
    """Uniformly random centres and orientations at packing fraction ``phi`` (the T = infinity start).

    50:50 bidisperse minor semi-axes 0.5 and 0.7 (the disc radii of :mod:`.particles`), a square box.

    Args: n (>= 2), phi (0, 2), aspect_excess a/b - 1 in [0, 10], seed, alpha (> 1).
    """
    from .particles import check_n, check_phi, radii, random_positions
    n = check_n(n)
    phi = check_phi(phi)
    b = radii(n, "bidisperse")
    area = np.pi * np.sum((1.0 + aspect_excess) * b * b)
    box = Box.cubic(float(np.sqrt(area / phi)), 2)
    x = random_positions(n, box.lengths, seed)
    theta = np.random.default_rng([seed, 1]).uniform(0.0, np.pi, n)
    return EllipsePacking(x, theta, b, aspect_excess, box, alpha)
