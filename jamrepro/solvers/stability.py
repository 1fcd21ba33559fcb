"""Is a stationary point a stable minimum?  The lowest modes of the backbone dynamical matrix.

A force residual at the float64 floor is reached at saddles as well as at minima (Newton's merit
|F| vanishes at both).  A state counts as a stable minimum only if its backbone dynamical matrix
D (``model.particle_model.assemble_hessian`` over contacts between two non-rattlers,
orientational rows divided by the orientation length l, as in ``observables.hessian``) has

* no eigenvalue below -lambda_0, and
* for a model whose rigid packings have no zero modes beyond the d global translations
  (``ParticleModel.quartic_modes`` False: spheres), no further eigenvalue with |lambda| <= lambda_0;
  a model with quartic modes (hypostatic ellipses, stabilized only by their pre-stress at finite
  pressure) is tested for positivity, not for their absence,

with the threshold

    lambda_0 = ZERO_MODE_REL * ||D||_inf ,

||D||_inf (the largest absolute row sum, >= lambda_max by Gershgorin) the stiffest scale of the
packing, ~ 2 z k for contacts of stiffness k (for alpha < 2 the stiffest contact sets it).
ZERO_MODE_REL = 1e-10 is the zero-mode rule of ``observables.hessian.zero_mode_count``; it lies
above the float64 rounding of an eigenvalue (a few eps_mach ||D||, at most n eps_mach ||D|| =
2e-12 ||D|| at n = 1e4), while the softest mode of a rigid packing near J lies far above it
(measured: 1e4 lambda_0 at 2D N = 1024, Delta phi = 1e-6; lambda_min ~ k / L^2 for plane waves,
the pre-stress lowers it by O(p / k) only).

The counts are exact, by Sylvester's law of inertia: D - tau I is factorized with symmetric
(diagonal) pivots (``solvers.linear.factorize``), and its negative pivots are the eigenvalues
below tau; tau = -lambda_0 gives the negative modes, tau = +lambda_0 those below the zero-mode
threshold.  The lowest ``STABILITY_MODES`` + d eigenvalues (reported) come from shift-invert
Lanczos about sigma = -SHIFT_REL ||D||_inf (a fixed start vector: the same bits in every process)
when no mode is negative (then every eigenvalue lies above sigma, so the nearest are the lowest),
and the offending mode of an unstable state from a dense ``eigh`` (dense throughout below
``DENSE_DOF`` degrees of freedom).
Frictional packings (history models) are judged by their own static criterion instead
(``protocols.frictional``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..geometry.contacts import backbone_contacts
from ..model.particle_model import ParticleModel, assemble_hessian
from .linear import SingularMatrixError, factorize

#: eigenvalues with |lambda| <= ZERO_MODE_REL ||D||_inf are zero modes (module docstring)
ZERO_MODE_REL = 1e-10
#: the shift of the shift-invert Lanczos, relative to ||D||_inf
SHIFT_REL = 1e-6
#: eigenvalues sought beyond the d translations
STABILITY_MODES = 4
#: below this many backbone degrees of freedom the spectrum is computed densely
DENSE_DOF = 400


@dataclass(frozen=True)
class Stability:
    """The stability test of one configuration.

    Args:
        lowest: the lowest eigenvalues of the backbone dynamical matrix (ascending, the d global
            translations included), eps/d_small^2 at unit masses.
        threshold: lambda_0 (same units).
        n_negative: eigenvalues below -lambda_0.
        n_extra_zero: eigenvalues with |lambda| <= lambda_0 beyond the d translations.
        stable: no negative mode and, for a model without quartic modes, no extra zero mode.
        dim: d, the number of global translations.
        mode: (n_dof,) the lowest offending mode on the full layout (rattlers 0, orientations in
            radians), unit max particle displacement; None when stable.
    """

    lowest: np.ndarray
    threshold: float
    n_negative: int
    n_extra_zero: int
    stable: bool
    dim: int
    mode: np.ndarray | None = None

    @property
    def lowest_beyond(self) -> float:
        """The lowest eigenvalue once the d closest to zero (the translations) are set aside (NaN
        when there are no more)."""
        rest = np.delete(self.lowest, np.argsort(np.abs(self.lowest))[:self.dim])
        return float(rest.min()) if rest.size else float("nan")


def backbone_stability(model: ParticleModel, state, contacts, rattler: np.ndarray) -> Stability:
    """The stability test of the module docstring.

    Args:
        model: the particle model (its ``quartic_modes`` says which zero modes are allowed).
        state: the model state whose contacts are ``contacts``.
        contacts: its :class:`~jamrepro.geometry.contacts.Contacts`.
        rattler: (N,) rattler mask.
    Returns: :class:`Stability`.  A backbone of fewer than two particles is stable (nothing to test).
    """
    layout = model.layout(state)
    d = layout.dim
    sub, keep = layout.subset(~rattler)
    if sub.n_particles < 2:
        return Stability(np.zeros(0), 0.0, 0, 0, True, d)
    c = contacts.select(backbone_contacts(contacts.i, contacts.j, rattler))
    H = assemble_hessian(layout, c.i, c.j, model.contact_blocks(state, c))
    scale = np.where(layout.is_translation(), 1.0, 1.0 / layout.orientation_length)
    if layout.n_orientation:
        H = sp.diags(scale) @ H @ sp.diags(scale)
    H = sp.csc_matrix(H)[keep][:, keep]
    h_inf = float(abs(H).sum(axis=1).max())
    lam0 = ZERO_MODE_REL * h_inf
    n = H.shape[0]
    k = min(d + STABILITY_MODES, n - 1)
    n_neg, n_below = eigenvalues_below(H, -lam0), eigenvalues_below(H, lam0)
    n_zero = max(n_below - n_neg - d, 0)
    stable = n_neg == 0 and (model.quartic_modes or n_zero == 0)
    if not stable or n <= DENSE_DOF:
        # an unstable state (rare) needs its offending modes: all eigenpairs up to the threshold
        lam, vec = _dense_lowest(H, k if stable else max(k, n_below + 1))
    else:
        # no negative mode: every eigenvalue lies above sigma, so the nearest to it are the lowest
        sigma = -SHIFT_REL * h_inf
        lu = _factor(H - sigma * sp.identity(n, format="csc"))
        op = spla.LinearOperator((n, n), matvec=lu.solve, dtype=float)
        v0 = np.random.default_rng(0).standard_normal(n)
        lam, vec = spla.eigsh(H, k=k, sigma=sigma, which="LM", OPinv=op, v0=v0)
        order = np.argsort(lam)
        lam, vec = lam[order], vec[:, order]
    mode = None
    if not stable:
        # the offending mode: the lowest negative one, else the lowest zero mode that is no translation
        v = vec[:, 0] if n_neg else _non_translation(vec[:, np.abs(lam) <= lam0], sub)
        full = np.zeros(layout.n_dof)
        full[keep] = v
        full *= scale                         # mass-weighted orientation entries l theta -> theta
        norms = layout.particle_force_norms(full * np.where(layout.is_translation(), 1.0,
                                                            layout.orientation_length ** 2))
        mode = full / float(norms.max())
        mode *= np.sign(mode[np.argmax(np.abs(mode))])     # a sign convention: the largest entry > 0
    return Stability(lam, lam0, n_neg, n_zero, stable, d, mode)


def _factor(A):
    """``solvers.linear.factorize`` with symmetric pivots, or the general LU if that fails."""
    A = sp.csc_matrix(A)
    try:
        return factorize(A, symmetric=True)
    except SingularMatrixError:
        return factorize(A, symmetric=False)


def eigenvalues_below(H, tau: float) -> int:
    """The number of eigenvalues of the symmetric H below tau, exactly (Sylvester's law of inertia).

    H - tau I = P^T L D L^T P with SuperLU's symmetric ordering and diagonal pivots (U = D L^T):
    the negative entries of U's diagonal are the negative eigenvalues of H - tau I.  Falls back to
    a dense count when SuperLU had to pivot off the diagonal.

    Args: H, sparse symmetric (n, n); tau, same units.
    """
    A = sp.csc_matrix(H - tau * sp.identity(H.shape[0], format="csc"))
    try:
        lu = factorize(A, symmetric=True)
        if np.array_equal(lu.perm_r, lu.perm_c):
            return int(np.sum(lu.U.diagonal() < 0))
    except SingularMatrixError:
        pass
    return int(np.sum(sla.eigvalsh(A.toarray()) < 0))


def _dense_lowest(H, k: int):
    """The k lowest eigenpairs by dense ``eigh`` (an unstable state: rare, and exact)."""
    k = min(k, H.shape[0])
    return sla.eigh(H.toarray(), subset_by_index=[0, k - 1], driver="evr")


def _non_translation(vecs: np.ndarray, layout) -> np.ndarray:
    """The unit vector of span(vecs) farthest from the d uniform translations of ``layout``."""
    n_t, d = layout.n_translation, layout.dim
    T = np.zeros((vecs.shape[0], d))
    for a in range(d):
        T[a:n_t:d, a] = 1.0 / np.sqrt(layout.n_particles)
    rest = vecs - T @ (T.T @ vecs)                 # each zero mode with its translation removed
    u, s, _ = np.linalg.svd(rest, full_matrices=False)
    return u[:, 0]
