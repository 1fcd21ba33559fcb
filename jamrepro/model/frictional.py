"""Frictional soft discs in 2D: the state, the Cundall–Strack contact law with per-contact
history, and the :data:`FRICTIONAL` model bundle the minimizer, Hessian and moduli ask.

Degrees of freedom (``DofLayout(N, 2, 1, l)``): q = [x_0, y_0, ..., x_{N-1}, y_{N-1} |
theta_0 ... theta_{N-1}], theta the rotation angle of each disc (radians).  The orientation length
l = sqrt(<R^2>/2) is a disc's radius of gyration (moment of inertia m l^2 = m R^2/2 on average; every disc
gets the same m l^2, not its own m R_i^2/2: the relaxation path, and so which static state it finds, is
the protocol's, not Newtonian dynamics).  The lever arm of the slip is each disc's radius R_i, as in
Cundall & Strack: a rigid rotation dphi of an overlapping pair then slips by (r - sigma) dphi =
-sigma delta dphi, a spurious load of the order of the overlap (not removed here).

Contact law (review Sec. 4; Cundall & Strack, Geotechnique 29, 47 (1979)).  For a pair i < j with
sigma = R_i + R_j, branch vector r = x_j - x_i (minimum image), n = r/|r|, t = z x n = (-n_y, n_x)
and overlap delta = 1 - |r|/sigma > 0:

    normal    F_n = (eps/sigma) delta^(alpha-1)                     (``model.potentials``: the one
              k_n = dF_n/d(sigma delta) = (eps/sigma^2)(alpha-1) delta^(alpha-2)   law of the suite)
    slip      ds = dr . t - (R_i dtheta_i + R_j dtheta_j)   (motion of j's contact point relative to i's;
              t the mean of the tangents before and after the step, a midpoint rule)
    spring    xi += ds while the contact lasts; F_t = -k_t xi on j (+k_t xi on i), k_t = kappa k_n
    Coulomb   |k_t xi| <= mu F_n: beyond it xi is set back onto the cone (sliding at the cap)
    torques   tau_i = tau_j = R k_t xi (each disc's own radius)

alpha = 2 is the linear (Hooke) law, alpha = 5/2 Hertz–Mindlin (k_t / k_n = kappa, the Mindlin ratio
2(1 - nu)/(2 - nu), nu = 1/4: kappa = 6/7).  In 2D the tangent plane is the line along t, so xi is a
scalar: "rotating the spring into the current tangent plane" is keeping it.  When k_t changes with the
overlap (alpha != 2) the stored tangential energy E_t = k_t xi^2/2 must not grow by itself: if k_t grows,
xi is scaled by k_t,old/k_t,new (F_t kept, E_t falls), if it falls xi is kept (F_t and E_t fall): the
incremental Mindlin law with unloading rescale.  Then E_t changes only by the work of tangential motion
and by sliding, never grows on its own, and a collision can only lose energy (tests/test_frictional.py).

History (``TangentialHistory``): one spring per listed pair, named by its pair key i N + j
(``geometry.neighbors.pair_keys``), carried across neighbor-list rebuilds and dropped when the contact
opens (xi = 0).  It is *anchored* to the coordinates (``solvers.fire``): every evaluation of the force
kernel advances the springs by the slip since the coordinates of the previous evaluation and re-anchors,
so FIRE's half steps back reach the springs too.  The kernel therefore mutates the state's history:
a state relaxed by ``minimize`` owns the advanced history; copy it (:meth:`FrictionalPacking.copy`)
to keep the old one.  Evaluating twice at the same coordinates changes nothing.

Units: lengths d_small, angles radians, energies eps (k_n = eps/sigma^2 for alpha = 2).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import NamedTuple

import numba as nb
import numpy as np

from .pair_identity import carry, pair_keys
from .box import Box
from .particle_model import OVERLAP_ZERO, ContactBlocks, DofLayout, ParticleModel
from .potentials import (check_alpha, check_eps, contact_stiffness_array, pair_energy, pair_force,
                         pair_stiffness)

#: Mindlin's ratio of tangential to normal incremental stiffness, 2(1 - nu)/(2 - nu), at nu = 1/4
MINDLIN_RATIO = 2.0 * (1.0 - 0.25) / (2.0 - 0.25)


def check_mu(mu) -> float:
    """Args: mu, the Coulomb friction coefficient; ValueError unless mu >= 0 (inf allowed: never slides)."""
    if not (mu == mu and mu >= 0.0):
        raise ValueError(f"mu (friction coefficient) must be >= 0 (inf allowed), got {mu!r}")
    return float(mu)


def check_kappa(kappa) -> float:
    """Args: kappa = k_t/k_n; ValueError unless finite and > 0."""
    if not (np.isfinite(kappa) and kappa > 0.0):
        raise ValueError(f"kappa (tangential to normal stiffness ratio) must be finite and > 0, got {kappa!r}")
    return float(kappa)


class FrictionParams(NamedTuple):
    """What the frictional kernels need besides coordinates, pairs and springs.

    Args: R (N,) radii, d_small; L (2,) box lengths; shear, the xy tilt strain; alpha, eps: the normal
    law; mu: Coulomb coefficient (inf: no sliding); kappa: k_t / k_n.
    """

    R: np.ndarray
    L: np.ndarray
    shear: float
    alpha: float
    eps: float
    mu: float
    kappa: float


class TangentialHistory:
    """Per-pair tangential springs, keyed by pair identity and anchored to the coordinates.

    Args:
        keys: (m,) int64 pair keys i N + j of the slots.
        xi: (m,) spring elongations, d_small (0 for a pair not in contact).
        kt: (m,) tangential stiffness at the last evaluation (0: not in contact), eps/d_small^2.
        anchor: (3N,) coordinates at the last evaluation.
    """

    def __init__(self, keys: np.ndarray, xi: np.ndarray, kt: np.ndarray, anchor: np.ndarray):
        self.keys = np.ascontiguousarray(keys, dtype=np.int64)
        self.xi = np.ascontiguousarray(xi, dtype=np.float64)
        self.kt = np.ascontiguousarray(kt, dtype=np.float64)
        self.anchor = np.ascontiguousarray(anchor, dtype=np.float64)

    @classmethod
    def empty(cls, q: np.ndarray) -> "TangentialHistory":
        """No springs, anchored at q.  Args: q (3N,) coordinates."""
        z = np.zeros(0)
        return cls(np.zeros(0, np.int64), z, z.copy(), np.array(q, dtype=np.float64))

    def copy(self) -> "TangentialHistory":
        """An independent copy (minimize advances the one it is given)."""
        return TangentialHistory(self.keys.copy(), self.xi.copy(), self.kt.copy(), self.anchor.copy())

    def reslot(self, new_keys: np.ndarray) -> None:
        """Move the springs onto the slots ``new_keys`` (a rebuilt list), in place; pairs that left
        the list lose their spring (they were not in contact: a contact lies inside the list).

        Args: new_keys (m,) int64 pair keys of the new slots.
        """
        if new_keys.shape == self.keys.shape and np.array_equal(new_keys, self.keys):
            return
        self.xi = carry(self.xi, self.keys, new_keys)
        self.kt = carry(self.kt, self.keys, new_keys)
        self.keys = np.array(new_keys, dtype=np.int64)

    def for_pairs(self, pi: np.ndarray, pj: np.ndarray, n: int) -> "TangentialHistory":
        """Itself, slotted to the pairs (pi, pj) (re-slotted in place when they differ).

        Args: pi, pj (m,) pairs i < j; n, the number of discs.
        """
        self.reslot(pair_keys(pi, pj, n))
        return self


@nb.njit(cache=True, error_model="numpy", inline="always")
def _fold(u, length, inv_length):
    return u - length * np.rint(u * inv_length)


@nb.njit(cache=True, error_model="numpy", inline="always")
def _separation(x, y, i, j, Lx, Ly, iLx, iLy, gL):
    """Minimum-image r = x_j - x_i in the sheared 2D box (the y image first, as ``model.spheres``)."""
    dy = y[j] - y[i]
    ny = np.rint(dy * iLy)
    dy -= Ly * ny
    dx = _fold(x[j] - x[i] - gL * ny, Lx, iLx)
    return dx, dy


@nb.njit(cache=True, error_model="numpy")
def energy_forces(q, args, g):
    """Energy (normal + tangential springs, eps); writes g = forces (eps/d_small) then torques (eps).

    Advances every spring by the slip since ``anchor`` and re-anchors (module docstring).

    Args: q (3N,) coordinates; args = (FrictionParams, pi, pj, xi, kt, anchor, w) with candidate
    pairs (m,) i < j, their springs xi (m,) and stiffnesses kt (m,), updated in place, anchor (3N,),
    and w (ROWS, m) the kernel's scratch (``FRICTIONAL.kernel_args``); g (3N,) output.
    """
    prm, pi, pj, xi, kt, anchor, w = args
    return pair_energy_forces(q, prm, pi, pj, xi, kt, anchor, w, g)


#: rows of the kernel's scratch: r (x, y), r^2, the anchored r (x, y); then per pair the overlap,
#: |f_n|, |f_n|/r, the tangent (x, y), k_t of the new overlap, the slip along the mean tangent; sigma
ROWS = 13


@nb.njit(cache=True, error_model="numpy")
def pair_energy_forces(q, prm, pi, pj, xi, kt, anchor, w, g):
    """:func:`energy_forces` in three passes (issue 28): the separations now and at the anchor; every
    function of the geometry alone (normal law, tangent, new k_t, slip) for every pair in a loop
    without a branch, so that its square roots and divisions run four to a vector instruction; the
    springs and the sums in pair order.  The same operations on the same operands as one loop: the
    same bits (tests/test_frictional.py).  Pass 2's law constants are folded for alpha = 2 and 5/2
    (every power there then has a fast path; another alpha may call pow, vectorized only with
    Intel's SVML, which the suite does not install: tests/test_model.py).
    """
    if w.shape[0] != ROWS or w.shape[1] != pi.shape[0] or pj.shape[0] != pi.shape[0] or xi.shape[0] != pi.shape[0] \
            or kt.shape[0] != pi.shape[0]:
        raise ValueError("frictional kernel: xi, kt and w (ROWS, m) must belong to these pairs")
    R = prm.R
    n = R.shape[0]
    Lx, Ly = prm.L[0], prm.L[1]
    iLx, iLy = 1.0 / Lx, 1.0 / Ly
    gL = prm.shear * Ly
    x = q[0:2 * n:2]
    y = q[1:2 * n:2]
    x0 = anchor[0:2 * n:2]
    y0 = anchor[1:2 * n:2]
    for k in range(pi.shape[0]):
        i = pi[k]
        j = pj[k]
        dx, dy = _separation(x, y, i, j, Lx, Ly, iLx, iLy, gL)
        ax, ay = _separation(x0, y0, i, j, Lx, Ly, iLx, iLy, gL)
        w[0, k], w[1, k], w[2, k], w[3, k], w[4, k] = dx, dy, dx * dx + dy * dy, ax, ay
        w[12, k] = R[i] + R[j]
    if prm.alpha == 2.0:
        _geometry_harmonic(R, pi, pj, prm.eps, prm.kappa, w)
    elif prm.alpha == 2.5:
        _geometry_hertzian(R, pi, pj, prm.eps, prm.kappa, w)
    else:
        _geometry_any(R, pi, pj, prm.alpha, prm.eps, prm.kappa, w)
    return _springs_and_sums(q, R, pi, pj, xi, kt, anchor, prm.alpha, prm.eps, prm.mu, w, g)


@nb.njit(cache=True, error_model="numpy", inline="always")
def _geometry(R, pi, pj, alpha, eps, kappa, w):
    """Pass 2: rows 5-11 of w for every pair (meaningless out of contact, where pass 3 skips them).
    No call that cannot be vectorized (delta**alpha): the energy is summed in pass 3."""
    for k in range(pi.shape[0]):
        dx, dy, r2, ax, ay, sig = w[0, k], w[1, k], w[2, k], w[3, k], w[4, k], w[12, k]
        r = np.sqrt(r2)
        delta = 1.0 - r / sig
        fn = pair_force(delta, sig, alpha, eps, 0.0)
        tx = -dy / r
        ty = dx / r
        ra = np.sqrt(ax * ax + ay * ay)
        mx = tx - ay / ra
        my = ty + ax / ra
        mn = np.sqrt(mx * mx + my * my)
        w[5, k] = delta
        w[6, k] = fn
        w[7, k] = fn / r
        w[8, k] = tx
        w[9, k] = ty
        w[10, k] = kappa * pair_stiffness(delta, sig, alpha, eps, 0.0)
        w[11, k] = ((dx - ax) * mx + (dy - ay) * my) / mn


@nb.njit(cache=True, error_model="numpy")
def _geometry_harmonic(R, pi, pj, eps, kappa, w):
    _geometry(R, pi, pj, 2.0, eps, kappa, w)


@nb.njit(cache=True, error_model="numpy")
def _geometry_hertzian(R, pi, pj, eps, kappa, w):
    _geometry(R, pi, pj, 2.5, eps, kappa, w)


@nb.njit(cache=True, error_model="numpy")
def _geometry_any(R, pi, pj, alpha, eps, kappa, w):
    _geometry(R, pi, pj, alpha, eps, kappa, w)


@nb.njit(cache=True, error_model="numpy")
def _springs_and_sums(q, R, pi, pj, xi, kt, anchor, alpha, eps, mu, w, g):
    """Pass 3: every spring advanced, capped and summed with the normal forces, in pair order."""
    n = R.shape[0]
    g[:] = 0.0
    e = 0.0
    for k in range(pi.shape[0]):
        i = pi[k]
        j = pj[k]
        sig = w[12, k]
        if w[2, k] >= sig * sig:
            xi[k] = 0.0          # the contact opened (or never formed): its spring is gone
            kt[k] = 0.0
            continue
        dx, dy = w[0, k], w[1, k]
        e += pair_energy(w[5, k], alpha, eps, 0.0)
        fn = w[6, k]
        fm = w[7, k]
        g[2 * i] -= fm * dx
        g[2 * i + 1] -= fm * dy
        g[2 * j] += fm * dx
        g[2 * j + 1] += fm * dy
        tx, ty, k_new = w[8, k], w[9, k], w[10, k]
        s = xi[k]
        if kt[k] > 0.0:          # a lasting contact: advance by the slip since the anchor
            if k_new > kt[k]:
                s *= kt[k] / k_new           # loading: keep F_t, so E_t falls (module docstring)
            # the slip along the mean of the old and new tangents (a midpoint rule: second order in
            # the step, so a collision integrated with step dt creates no energy beyond O(dt^2))
            s += w[11, k] - (R[i] * (q[2 * n + i] - anchor[2 * n + i]) + R[j] * (q[2 * n + j] - anchor[2 * n + j]))
        else:
            s = 0.0              # a new contact starts with a relaxed spring
        cap = mu * fn
        if k_new * abs(s) > cap:
            s = cap / k_new if s > 0.0 else -cap / k_new     # slides at the Coulomb cap
        xi[k] = s
        kt[k] = k_new
        ft = k_new * s           # F_t on j is -ft t, on i +ft t
        e += 0.5 * ft * s
        g[2 * i] += ft * tx
        g[2 * i + 1] += ft * ty
        g[2 * j] -= ft * tx
        g[2 * j + 1] -= ft * ty
        g[2 * n + i] += R[i] * ft
        g[2 * n + j] += R[j] * ft
    anchor[:] = q
    return e


@nb.njit(cache=True, error_model="numpy")
def contact_table(q, prm, pi, pj, xi, kt):
    """Touching pairs with their forces, read from the springs without advancing them.

    Args: q (3N,) coordinates (the springs' anchor); prm; pi, pj (m,) pairs; xi, kt (m,) their springs.
    Returns: (slot (c,) index into the pairs, ci, cj (c,), delta (c,), r (c,) d_small, normal (c, 2),
    f_n (c,) normal force, f_t (c,) tangential force on j along t (eps/d_small), k_n, k_t (c,)
    stiffnesses eps/d_small^2).
    """
    R = prm.R
    n = R.shape[0]
    Lx, Ly = prm.L[0], prm.L[1]
    iLx, iLy = 1.0 / Lx, 1.0 / Ly
    gL = prm.shear * Ly
    x = q[0:2 * n:2]
    y = q[1:2 * n:2]
    m = pi.shape[0]
    keep = np.zeros(m, dtype=np.bool_)
    rr = np.empty(m)
    nn = np.empty((m, 2))
    for k in range(m):
        i = pi[k]
        j = pj[k]
        dx, dy = _separation(x, y, i, j, Lx, Ly, iLx, iLy, gL)
        r2 = dx * dx + dy * dy
        sig = R[i] + R[j]
        if r2 < sig * sig:
            keep[k] = True
            r = np.sqrt(r2)
            rr[k] = r
            nn[k, 0] = dx / r
            nn[k, 1] = dy / r
    idx = np.nonzero(keep)[0]
    ci = pi[idx]
    cj = pj[idx]
    r = rr[idx]
    sig = R[ci] + R[cj]
    delta = 1.0 - r / sig
    c = idx.shape[0]
    fn = np.empty(c)
    kn = np.empty(c)
    for a in range(c):
        fn[a] = pair_force(delta[a], sig[a], prm.alpha, prm.eps, 0.0)
        kn[a] = pair_stiffness(delta[a], sig[a], prm.alpha, prm.eps, 0.0)
    ktc = prm.kappa * kn
    ft = -ktc * xi[idx]
    return idx, ci, cj, delta, r, nn[idx], fn, ft, kn, ktc


@dataclass(frozen=True)
class FrictionalPacking:
    """Frictional soft discs in a periodic 2D box: the state of :data:`FRICTIONAL`.

    Args:
        positions: centres (N, 2), d_small.
        theta: rotation angles (N,), radians.
        radii: (N,), d_small.
        box: the periodic :class:`~.box.Box` (2D; simple shear allowed).
        mu: Coulomb friction coefficient, >= 0 (0: frictionless; inf: never slides).
        alpha: normal law exponent, F_n ~ delta^(alpha - 1) (2 linear, 5/2 Hertz).
        kappa: k_t / k_n (default :data:`MINDLIN_RATIO`).
        eps: energy scale.
        history: the :class:`TangentialHistory` (default: no springs, anchored at these coordinates).
    """

    positions: np.ndarray
    theta: np.ndarray
    radii: np.ndarray
    box: Box
    mu: float
    alpha: float = 2.0
    kappa: float = MINDLIN_RATIO
    eps: float = 1.0
    history: TangentialHistory | None = None

    def __post_init__(self):
        x = np.ascontiguousarray(self.positions, dtype=np.float64)
        R = np.ascontiguousarray(self.radii, dtype=np.float64).reshape(-1)
        th = np.ascontiguousarray(self.theta, dtype=np.float64).reshape(-1)
        if self.box.dim != 2:
            raise ValueError(f"box must be 2D for frictional discs, got dim {self.box.dim}")
        if x.ndim != 2 or x.shape[1] != 2 or x.shape[0] < 2:
            raise ValueError(f"positions must have shape (N, 2) with N >= 2, got {x.shape}")
        if R.shape[0] != x.shape[0] or th.shape[0] != x.shape[0]:
            raise ValueError(f"radii and theta must have length N = {x.shape[0]}, got {R.shape[0]}, {th.shape[0]}")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(th))):
            raise ValueError("positions and theta must be finite (found NaN or inf)")
        if not np.all(np.isfinite(R)) or np.any(R <= 0):
            raise ValueError("radii must be finite and > 0")
        if np.min(self.box.lengths) < 4.0 * R.max():
            raise ValueError(f"box lengths must be at least two largest diameters ({4 * R.max():g}), "
                             f"got {self.box.lengths.min():g}")
        object.__setattr__(self, "positions", x)
        object.__setattr__(self, "radii", R)
        object.__setattr__(self, "theta", th)
        object.__setattr__(self, "mu", check_mu(self.mu))
        object.__setattr__(self, "alpha", check_alpha(self.alpha))
        object.__setattr__(self, "kappa", check_kappa(self.kappa))
        object.__setattr__(self, "eps", check_eps(self.eps))
        if self.history is None:
            object.__setattr__(self, "history", TangentialHistory.empty(_coordinates(self)))
        elif self.history.anchor.shape != (3 * x.shape[0],):
            raise ValueError(f"history anchor must have 3N = {3 * x.shape[0]} entries, got {self.history.anchor.shape}")

    @property
    def model(self):
        return FRICTIONAL

    @property
    def n(self) -> int:
        return self.positions.shape[0]

    @property
    def dim(self) -> int:
        return 2

    @property
    def phi(self) -> float:
        """Packing fraction of the undeformed discs, rattlers included."""
        return float(np.pi * np.sum(self.radii ** 2) / self.box.volume)

    @property
    def orientation_length(self) -> float:
        """l = sqrt(<R^2>/2), a disc's radius of gyration, d_small."""
        return float(np.sqrt(np.mean(self.radii ** 2) / 2.0))

    def copy(self) -> "FrictionalPacking":
        """The same state with its own copy of the springs (minimize then leaves this one as it is)."""
        return replace(self, history=self.history.copy())

    def scaled_to(self, phi: float) -> "FrictionalPacking":
        """Affine rescaling of box and centres to packing fraction ``phi``, the springs carried along.

        An affine dilation moves every branch vector along itself, so no contact slips: the springs
        keep their elongations and their anchor is dilated with the centres.
        Args: phi in (0, 2).  Returns: the rescaled state with its own springs.
        """
        if not (np.isfinite(phi) and 0.0 < phi < 2.0):
            raise ValueError(f"phi (packing fraction) must lie in (0, 2), got {phi!r}")
        s = (self.phi / phi) ** 0.5
        h = self.history.copy()
        h.anchor[:2 * self.n] *= s
        return replace(self, positions=self.positions * s, box=self.box.scaled(s), history=h)


def generalized_isostatic_count(n_prime: int) -> int:
    """Free contact-force components a static periodic backbone of N' discs under pressure needs:
    3N' - 2 independent balance equations (forces and torques, less the two global translations)
    plus one self-stress (the load-bearing network itself), 3N' - 1.  A mobilized contact has one
    free component (f_t = +-mu f_n), any other two: 2 N_c - N_m >= 3N' - 1 (n_m <= z - 3 at large N).

    Args: n_prime, the backbone's discs N'.  Returns: 3N' - 1.
    """
    return 3 * int(n_prime) - 1


def friction_params(p: FrictionalPacking) -> FrictionParams:
    """The :class:`FrictionParams` of a state.  Args: p, the FrictionalPacking."""
    return FrictionParams(p.radii, p.box.lengths, float(p.box.tilt[0]), p.alpha, p.eps, p.mu, p.kappa)


def _coordinates(p) -> np.ndarray:
    return np.concatenate([p.positions.ravel(), p.theta])


def _with_coordinates(p, q):
    n = p.n
    return replace(p, positions=q[:2 * n].reshape(n, 2).copy(), theta=q[2 * n:].copy())


def _kernel_args(p, pi, pj):
    h = p.history.for_pairs(pi, pj, p.n)
    return (friction_params(p), pi, pj, h.xi, h.kt, h.anchor, np.empty((ROWS, pi.shape[0])))


def _on_rebuild(p, q, old_keys, new_keys):
    p.history.reslot(new_keys)


class FrictionalContacts(NamedTuple):
    """Contacts of a frictional state with their forces (read from the springs).

    Args: i, j (c,); delta, r (c,); normal (c, 2) unit i -> j; f_n (c,) normal, f_t (c,) tangential
    force on j along t = (-n_y, n_x), eps/d_small; k_n, k_t (c,) stiffnesses, eps/d_small^2.
    """

    i: np.ndarray
    j: np.ndarray
    delta: np.ndarray
    r: np.ndarray
    normal: np.ndarray
    f_n: np.ndarray
    f_t: np.ndarray
    k_n: np.ndarray
    k_t: np.ndarray

    @property
    def size(self) -> int:
        return int(self.i.size)

    @property
    def tangent(self) -> np.ndarray:
        return np.stack([-self.normal[:, 1], self.normal[:, 0]], axis=1)

    def mobilization(self, mu: float) -> np.ndarray:
        """xi = |f_t| / (mu f_n) per contact (0 for mu = inf; 1 for mu = 0, where every contact slides).

        Args: mu, the friction coefficient of the packing.  Returns: (c,).
        """
        if mu == 0.0:
            return np.ones(self.size)
        cap = mu * self.f_n
        return np.divide(np.abs(self.f_t), cap, out=np.zeros(self.size), where=cap > 0)


def frictional_contacts(p: FrictionalPacking, pi: np.ndarray, pj: np.ndarray) -> FrictionalContacts:
    """The contacts among pairs (pi, pj) and their forces, at the springs' anchor.

    Args: p, a state whose springs are anchored at its coordinates (a relaxed state); pi, pj (m,)
    candidate pairs (any list holding every contact: the springs are re-slotted to it).
    """
    q = _coordinates(p)
    if not np.allclose(q, p.history.anchor, rtol=0.0, atol=1e-12 * float(p.box.lengths.max())):
        raise ValueError("the state's springs are not anchored at its coordinates: "
                         "evaluate the force kernel there first (a relaxed state is)")
    h = p.history.for_pairs(pi, pj, p.n)
    _, ci, cj, delta, r, nrm, fn, ft, kn, kt = contact_table(q, friction_params(p), pi, pj, h.xi, h.kt)
    return FrictionalContacts(ci, cj, delta, r, nrm, fn, ft, kn, kt)


def _contact_kernel(p, q, pi, pj):
    h = p.history.for_pairs(pi, pj, p.n)
    _, ci, cj, delta, r, nrm, *_ = contact_table(q, friction_params(p), pi, pj, h.xi, h.kt)
    return ci, cj, delta, r, nrm


def _sigma(p, c) -> np.ndarray:
    return p.radii[c.i] + p.radii[c.j]


def contact_blocks(p: FrictionalPacking, c, slipping: np.ndarray | None = None) -> ContactBlocks:
    """3 x 3 Hessian blocks (x, y, theta) of every contact (eps/d_small^2; eps/d_small per radian on
    the rotation rows): the quadratic form of E = V_n(r) + k_t s^2/2 with s = dr.t - R_i dth_i - R_j dth_j,

        K_uu = k_n n n^T + (k_t - f_n/r) t t^T   (u = x_j - x_i),   ds/d(x_i, th_i, x_j, th_j) = (-t, -R_i, t, -R_j)

    (Henkes, van Hecke, van Saarloos, EPL 90, 14003 (2010); the geometric stiffness of the tangential
    force itself is left out, as there).  ``slipping`` (c,) marks contacts whose k_t is set to 0
    (fully mobilized contacts that slip).  Args: p, the state; c, its Contacts (geometry record);
    slipping, optional mask.
    """
    sig = _sigma(p, c)
    kn = pair_stiffness_array(c.delta, sig, p.alpha, p.eps)
    fn = p.eps / sig * c.delta ** (p.alpha - 1.0)
    kt = p.kappa * kn
    if slipping is not None:
        kt = np.where(slipping, 0.0, kt)
    nvec = c.normal
    t = np.stack([-nvec[:, 1], nvec[:, 0]], axis=1)
    Ri, Rj = p.radii[c.i], p.radii[c.j]
    m = c.size
    Kuu = kn[:, None, None] * nvec[:, :, None] * nvec[:, None, :] + \
        (kt - fn / c.r)[:, None, None] * t[:, :, None] * t[:, None, :]
    ii = np.zeros((m, 3, 3))
    ij = np.zeros((m, 3, 3))
    jj = np.zeros((m, 3, 3))
    ii[:, :2, :2] = Kuu
    jj[:, :2, :2] = Kuu
    ij[:, :2, :2] = -Kuu
    ii[:, :2, 2] = ii[:, 2, :2] = (kt * Ri)[:, None] * t
    jj[:, :2, 2] = jj[:, 2, :2] = -(kt * Rj)[:, None] * t
    ii[:, 2, 2] = kt * Ri * Ri
    jj[:, 2, 2] = kt * Rj * Rj
    ij[:, :2, 2] = (kt * Rj)[:, None] * t          # d2E/dx_i dth_j
    ij[:, 2, :2] = -(kt * Ri)[:, None] * t         # d2E/dth_i dx_j
    ij[:, 2, 2] = kt * Ri * Rj
    return ContactBlocks(ii, ij, jj)


def pair_stiffness_array(delta, sigma, alpha, eps):
    """k_n = (eps/sigma^2)(alpha - 1) delta^(alpha - 2) per contact (``potentials``' law).

    Args: delta (c,) overlaps; sigma (c,) contact diameters, d_small; alpha; eps.
    """
    return contact_stiffness_array(delta, sigma, alpha, eps)


def stress_sum(p: FrictionalPacking, c) -> np.ndarray:
    """Virial sum S_ab = sum_c r_a f_b (force f = f_n n - k_t xi t on j), eps; stress = S / V.

    The tangential part adds nothing to the trace (r is along n): the pressure is the normal forces'.
    Args: p (its springs anchored at its coordinates); c, Contacts of p.
    """
    fc = _matched_forces(p, c)
    f = fc.f_n[:, None] * fc.normal + fc.f_t[:, None] * fc.tangent
    return np.einsum("ca,cb->ab", fc.normal * fc.r[:, None], f)


def _matched_forces(p, c) -> FrictionalContacts:
    """The forces of the contacts c: normal ones from their overlaps, tangential ones from the
    springs of the same pairs (matched by pair key; the springs hold the last evaluation's k_t)."""
    keys = pair_keys(c.i, c.j, p.n)
    xi = carry(p.history.xi, p.history.keys, keys)
    kt = carry(p.history.kt, p.history.keys, keys)
    sig = _sigma(p, c)
    fn = p.eps / sig * c.delta ** (p.alpha - 1.0)
    return FrictionalContacts(c.i, c.j, c.delta, c.r, c.normal, fn, -kt * xi,
                              pair_stiffness_array(c.delta, sig, p.alpha, p.eps), kt)


def typical_stiffness(p, c) -> float:
    """k_n(<delta>) sigma^2 at the mean overlap and mean diameter (eps).  Args: p, the state; c, its Contacts."""
    sig = 2.0 * float(np.mean(p.radii))
    return pair_stiffness(float(np.mean(c.delta)), sig, p.alpha, p.eps, 0.0) * sig ** 2


def energy_zero(p) -> float:
    """E/N below which a state counts as unjammed, (eps/alpha) OVERLAP_ZERO^alpha (as for discs).  Args: p, the state."""
    return p.eps / p.alpha * OVERLAP_ZERO ** p.alpha


#: Frictional soft discs through the model seam (module docstring).  Rattlers: fewer than 2
#: contacts (a frictional disc with two opposed contacts inside both cones is stable); a periodic
#: packing of N' discs needs generalized_isostatic_count(N') / 2 contacts when none is mobilized,
#: rounded up.
FRICTIONAL = ParticleModel(
    name="frictional_discs",
    force_kernel=energy_forces,
    kernel_args=_kernel_args,
    layout=lambda p: DofLayout(p.n, 2, 1, p.orientation_length),
    coordinates=_coordinates,
    with_coordinates=_with_coordinates,
    cutoff=lambda p: 2.0 * float(p.radii.max()),
    reach=lambda p: p.radii,
    contact_kernel=_contact_kernel,
    contact_force=lambda p, c: p.eps / _sigma(p, c) * c.delta ** (p.alpha - 1.0),
    contact_stiffness=lambda p, c: pair_stiffness_array(c.delta, _sigma(p, c), p.alpha, p.eps),
    overlap_length=lambda p, c: _sigma(p, c) * c.delta,
    contact_blocks=contact_blocks,
    stress_sum=stress_sum,
    min_contacts=lambda dim: 2,
    isostatic_count=lambda n_prime, dim: (generalized_isostatic_count(n_prime) + 1) // 2,
    energy_zero=energy_zero,
    nonlinear=lambda p: p.alpha != 2.0,
    typical_stiffness=typical_stiffness,
    history=True,
    on_rebuild=_on_rebuild,
)


def slipping_model(mobilized: np.ndarray | None = None) -> ParticleModel:
    """:data:`FRICTIONAL` with k_t = 0 on the contacts ``mobilized`` marks (pair keys, (k,) int64):
    the "slipping" dynamical matrix of Henkes et al. (2010).  Args: mobilized, the keys of fully
    mobilized contacts (None or empty: every contact elastic, the model itself)."""
    if mobilized is None or len(mobilized) == 0:
        return FRICTIONAL
    keys = np.sort(np.asarray(mobilized, dtype=np.int64))

    def blocks(p, c):
        k = pair_keys(c.i, c.j, p.n)
        pos = np.clip(np.searchsorted(keys, k), 0, keys.size - 1)
        return contact_blocks(p, c, slipping=keys[pos] == k)
    return replace(FRICTIONAL, name="frictional_discs_slipping", contact_blocks=blocks)


def random_frictional(n: int, phi: float, mu: float, seed: int, alpha: float = 2.0,
                      kappa: float = MINDLIN_RATIO) -> FrictionalPacking:
    """Uniformly random centres (the T = infinity start) of 50:50 bidisperse discs (diameters 1 and
    1.4, ``model.particles``) in a square box at packing fraction ``phi``; angles 0, no springs.

    Args: n (>= 2); phi in (0, 1); mu (>= 0); seed; alpha (> 1); kappa (> 0).
    """
    from .particles import box_length_for, check_n, check_phi, radii, random_positions
    n = check_n(n)
    phi = check_phi(phi)
    R = radii(n, "bidisperse")
    box = Box.cubic(box_length_for(R, phi, 2), 2)
    return FrictionalPacking(random_positions(n, box.lengths, seed), np.zeros(n), R, box, mu, alpha, kappa)
