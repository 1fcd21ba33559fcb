"""The model seam: a particle type as a bundle of kernels and a degree-of-freedom layout.

The minimizer (``solvers.minimize``), the Newton polish, the dynamical matrix and the moduli
never spell out a pair law: they ask a :class:`ParticleModel`.  A model is a plain frozen
dataclass of functions (no class hierarchy); a new particle type (ellipses, frictional discs)
plugs in by building one.  Everything a model returns is in the state's own units (lengths in
small diameters, energies in eps) and on the flat coordinate vector ``q`` laid out by
:class:`DofLayout`:

    q = [ x_0 .. x_{N-1} (N*d translations) | theta_0 .. theta_{N-1} (N*k orientations) ]

Translations come first, particle by particle, so FIRE's convergence and neighbor-list checks
(first ``N*d`` entries) and the translation zero modes (pinned and mean-subtracted) need no
further knowledge of the model.  Orientations are multiplied by ``orientation_length`` wherever
they are compared with lengths (force residuals, mode weights).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, NamedTuple

import numpy as np

#: typical overlap (dimensionless) below which a state counts as unjammed: round-off level,
#: a thousand times below the smallest Delta phi the suite studies (1e-8)
OVERLAP_ZERO = 1e-11


class DofLayout(NamedTuple):
    """Where each degree of freedom of N particles sits in the flat vector q.

    Args:
        n_particles: N.
        dim: spatial dimension d (translations per particle).
        n_orientation: orientational coordinates per particle k (0 for spheres).
        orientation_length: length that turns an orientation (radians) into a displacement,
            and a torque into a force (units d_small); 1 when k = 0.
    """

    n_particles: int
    dim: int
    n_orientation: int = 0
    orientation_length: float = 1.0

    @property
    def per_particle(self) -> int:
        """Degrees of freedom per particle, d + k."""
        return self.dim + self.n_orientation

    @property
    def n_dof(self) -> int:
        return self.n_particles * self.per_particle

    @property
    def n_translation(self) -> int:
        """N d: the leading entries of q that are translations."""
        return self.n_particles * self.dim

    def dof_index(self, particles: np.ndarray) -> np.ndarray:
        """Global indices of every local degree of freedom.

        Args: particles (m,) indices.  Returns: (m, d + k) int64, translations first.
        """
        p = np.asarray(particles, dtype=np.int64)[:, None]
        t = p * self.dim + np.arange(self.dim)
        if not self.n_orientation:
            return t
        o = self.n_translation + p * self.n_orientation + np.arange(self.n_orientation)
        return np.concatenate([t, o], axis=1)

    def particle_of_dof(self) -> np.ndarray:
        """Particle index of every entry of q, (n_dof,)."""
        n = np.arange(self.n_particles)
        return np.concatenate([np.repeat(n, self.dim), np.repeat(n, self.n_orientation)])

    def is_translation(self) -> np.ndarray:
        """Boolean mask (n_dof,) of translational entries."""
        mask = np.zeros(self.n_dof, dtype=bool)
        mask[:self.n_translation] = True
        return mask

    def translations(self, q: np.ndarray) -> np.ndarray:
        """The (N, d) translational view of a flat vector.  Args: q (n_dof,)."""
        return q[:self.n_translation].reshape(self.n_particles, self.dim)

    def orientations(self, q: np.ndarray) -> np.ndarray:
        """The (N, k) orientational view of a flat vector (k = 0: an empty (N, 0) array).  Args: q (n_dof,)."""
        return q[self.n_translation:].reshape(self.n_particles, self.n_orientation)

    def inverse_masses(self, mass: np.ndarray | None = None) -> np.ndarray:
        """Inverse masses (n_dof,) for FIRE: 1/m_i on translations and 1/(m_i l^2) on orientations
        (moment of inertia m l^2 with l = orientation_length, so l*theta relaxes like a
        translation); ``mass`` (N,) defaults to 1."""
        inv = np.ones(self.n_particles) if mass is None else 1.0 / mass
        out = inv[self.particle_of_dof()]
        if self.n_orientation:
            out[self.n_translation:] /= self.orientation_length ** 2
        return out

    def particle_force_norms(self, f: np.ndarray) -> np.ndarray:
        """|F_i| per particle, (N,): translations, plus torques divided by the orientation length.

        Args: f (n_dof,) generalized forces (eps/d_small, torques in eps).
        """
        ft = self.translations(f)
        s = np.sum(ft * ft, axis=1)
        if self.n_orientation:
            tau = self.orientations(f) / self.orientation_length
            s = s + np.sum(tau * tau, axis=1)
        return np.sqrt(s)

    def subset(self, keep: np.ndarray) -> tuple["DofLayout", np.ndarray]:
        """Layout of a subset of the particles and where their entries sit in q.

        Args: keep (N,) boolean.  Returns: (the subset's DofLayout, indices (n_dof_sub,) into q in
        the subset's own order).
        """
        idx = np.flatnonzero(keep)
        sub = self._replace(n_particles=idx.size)
        cols = self.dof_index(idx)
        order = np.concatenate([cols[:, :self.dim].ravel(), cols[:, self.dim:].ravel()])
        return sub, order


class ContactBlocks(NamedTuple):
    """Per-contact blocks of the Hessian (eps / d_small^2), for contacts (i, j):

        H_ii += ii,  H_ij += ij,  H_ji += ji,  H_jj += jj.

    Args:
        ii, ij, jj: (m, b, b) arrays, b = d + k degrees of freedom per particle.
        ji: (m, b, b), or None for a symmetric stiffness (then H_ji = ij^T).
    """

    ii: np.ndarray
    ij: np.ndarray
    jj: np.ndarray
    ji: np.ndarray | None = None


class AffineField(NamedTuple):
    """What a homogeneous strain direction e does to each contact, to first order in the strain s.

    Args:
        on_i, on_j: (m, b) generalized forces on the contact's two particles per unit s
            (eps/d_small for translations, eps for orientations).
        energy: d^2 E / ds^2 of the contacts' energy under the affine map alone, summed (eps).
    """

    on_i: np.ndarray
    on_j: np.ndarray
    energy: float


def central_affine_field(state, contacts, blocks: ContactBlocks, e: np.ndarray) -> AffineField:
    """Affine field of a contact law that depends on the relative translation only (orientations
    do not move in the affine map): the branch vector changes by a = e r_ij, so

        on_i = -H_ij[:, t] a,   on_j = -H_jj[:, t] a,   d^2E_c/ds^2 = a . H_jj[t, t] a

    (t: the d translational columns).  Args: state; contacts (its branch vectors); blocks, the
    contacts' :class:`ContactBlocks`; e (d, d) the strain direction.
    """
    d = e.shape[0]
    a = contacts.branch @ e.T                         # affine change of every branch vector, (m, d)
    on_j = -np.einsum("mab,mb->ma", blocks.jj[:, :, :d], a)
    on_i = -np.einsum("mab,mb->ma", blocks.ij[:, :, :d], a)
    return AffineField(on_i, on_j, float(np.einsum("ma,ma->", a, -on_j[:, :d])))


@dataclass(frozen=True)
class ParticleModel:
    """A particle type, as the solvers and observables see it.

    Every field is a function of the model state (for spheres a :class:`~.packing.Packing`)
    and, where it says so, of a contact record (``i, j, delta, r, normal, branch`` arrays, see
    ``geometry.contacts.Contacts``).

    Args:
        name: short name recorded in datasets.
        force_kernel: numba function ``(q, args, f) -> E`` writing f = -dE/dq (FIRE's callback).
        kernel_args: ``(state, pi, pj) -> args`` for ``force_kernel`` on candidate pairs (pi, pj).
        layout: ``state -> DofLayout``.
        coordinates: ``state -> q``, a fresh flat float64 vector (translations as stored).
        with_coordinates: ``(state, q) -> state``.
        cutoff: ``state -> r_c``, the largest centre distance at which two particles interact.
        reach: ``state -> (N,)`` per-particle reaches, d_small (2 max(reach) <= r_c): particles i
            and j interact only closer than reach_i + reach_j (spheres: the radii), so the
            neighbor list can leave out the pairs that cannot touch (None: r_c for every pair).
        contact_kernel: ``(state, q, pi, pj) -> (i, j, delta, r, normal[, branch])`` of touching
            pairs; a model whose contact normal is not along the centre line returns the branch
            vectors r_ij (m, d) too (default: branch = r normal).
        contact_force: ``(state, contacts) -> |f|`` (m,), contact force magnitudes (eps/d_small).
        contact_stiffness: ``(state, contacts) -> k`` (m,), normal stiffnesses (eps/d_small^2).
        overlap_length: ``(state, contacts) -> sigma delta`` (m,), overlaps in d_small (they set
            the float64 floor eps_mach L / <sigma delta> of the force residual).
        contact_blocks: ``(state, contacts) -> ContactBlocks``, the Hessian blocks of each contact;
            ``state`` must be the state at the contacts' coordinates (a model with orientations
            reads them from it; every other field needs only the contact record).
        stress_sum: ``(state, contacts) -> S`` (d, d), virial sum; stress = S / V.
        min_contacts: ``dim -> int``: a particle with fewer contacts is a rattler.
        isostatic_count: ``(n_prime, dim) -> int``: contacts a rigid periodic packing of N'
            particles needs.
        energy_zero: ``state -> E/N`` below which a state counts as unjammed.
        nonlinear: ``state -> bool``: contact stiffness depends on the overlap (any law but the
            linear one); FIRE is then Jacobi-preconditioned and its step scaled, and Newton
            retries damped steps.
        typical_stiffness: ``(state, contacts) -> k sigma^2`` (eps), the stiffness that scales
            FIRE's step for nonlinear contacts, dt = dt_0 / sqrt(k sigma^2).
        affine_field: ``(state, contacts, blocks, e) -> AffineField`` of a homogeneous strain
            direction e (d, d): the forces it exerts on the two particles of every contact and
            its second-order energy (default :func:`central_affine_field`).
        symmetric: True when every contact stiffness is symmetric (H_ji = H_ij^T).
        history: True when forces depend on per-pair history (tangential springs): the Newton
            polish is skipped (its trial points would advance the history) and ``on_rebuild``
            carries the per-pair state across neighbor-list rebuilds.
        on_rebuild: ``(state, q, old_keys, new_keys) -> None``, called after every rebuild with
            the current coordinates and the :func:`~jamrepro.geometry.neighbors.pair_keys` of the
            old and new lists (None: no per-pair state).
        cell_kernel: numba function ``(q, L, tilt, args, f, s) -> E``: energy and forces as
            ``force_kernel`` but in the cell (L (d,), tilt (3,)) given, ignoring the one in
            ``args``, with the virial sum S_ab = sum_c |f_c| r_a n_b (stress = S / V) written into
            ``s`` (d, d); what an enthalpy minimization with a deformable cell asks
            (``solvers.enthalpy``; None: the model has no deformable cell).
        with_box: ``(state, box) -> state``, the state in another cell (default: ``replace(state,
            box=box)``).
        overlap_gradient: ``(state, contacts) -> (g_i, g_j)``, each (m, d + k): sigma times the
            derivatives of every contact's overlap delta with respect to the degrees of freedom of
            its two particles (dimensionless on translations, d_small per radian; sigma the contact
            distance, so spheres give -/+ the normal): the rows of the rigidity matrix
            (``observables.rigidity``; None: the model has none).
        singular_stiffness: ``state -> bool``: the contact stiffness diverges as the overlap
            goes to zero (spheres with alpha < 2); the minimizer then relaxes through a
            continuation in the regularized law and judges the float64 floor by the stiffest
            contact (``solvers.minimize``).  None: never.
        regularized: ``(state, dreg) -> state``, the state with its pair law regularized below
            the overlap ``dreg`` (``model.potentials``; dreg = 0: the exact law).  Needed
            where ``singular_stiffness`` can be True.
        quartic_modes: rigid packings of the model may have zero modes of the stiffness part
            beyond the d translations, stabilized at quartic order or by the pre-stress
            (hypostatic ellipses): the stability test (``solvers.stability``) then asks for no
            negative mode only, not for the absence of further zero modes.
        shell_list: the force kernel skips pairs that do not overlap and its arguments hold no
            per-pair state between calls, so FIRE may sum over a tight shell of the pair list,
            refreshed as often as it goes stale, with the same bits (``solvers.minimize``).
            False where the arguments carry a per-pair warm start (ellipses) or history.
    """

    name: str
    force_kernel: Callable
    kernel_args: Callable[..., Any]
    layout: Callable[[Any], DofLayout]
    coordinates: Callable
    with_coordinates: Callable
    cutoff: Callable[[Any], float]
    contact_kernel: Callable
    contact_force: Callable
    contact_stiffness: Callable
    overlap_length: Callable
    contact_blocks: Callable
    stress_sum: Callable
    min_contacts: Callable[[int], int]
    isostatic_count: Callable[[int, int], int]
    energy_zero: Callable[[Any], float]
    nonlinear: Callable[[Any], bool]
    typical_stiffness: Callable
    affine_field: Callable | None = None
    reach: Callable | None = None
    symmetric: bool = True
    history: bool = False
    on_rebuild: Callable | None = None
    cell_kernel: Callable | None = None
    with_box: Callable | None = None
    overlap_gradient: Callable | None = None
    singular_stiffness: Callable | None = None
    regularized: Callable | None = None
    quartic_modes: bool = False
    shell_list: bool = False


def assemble_hessian(layout: DofLayout, ci: np.ndarray, cj: np.ndarray, blocks: ContactBlocks):
    """Sparse (CSR) Hessian of the contacts (ci, cj) from their per-contact blocks.

    Args:
        layout: the degrees of freedom of the whole state (n_dof rows and columns).
        ci, cj: contact particle indices (m,).
        blocks: :class:`ContactBlocks` with (m, b, b) arrays, b = layout.per_particle.
    Returns: scipy CSR matrix (n_dof, n_dof); duplicate entries are summed in the order
    ii, jj, ij, ji of the contacts.
    """
    import scipy.sparse as sp

    b = layout.per_particle
    if blocks.ii.shape[1:] != (b, b):
        raise ValueError(f"blocks must be (m, {b}, {b}) for this layout, got {blocks.ii.shape}")
    gi, gj = layout.dof_index(ci), layout.dof_index(cj)
    ra, rb = gi[:, :, None], gj[:, :, None]          # rows of particle i / j, (m, b, 1)
    ca, cb = gi[:, None, :], gj[:, None, :]          # columns, (m, 1, b)
    ji = blocks.ji if blocks.ji is not None else np.swapaxes(blocks.ij, 1, 2)
    shape = blocks.ii.shape
    rows = np.concatenate([np.broadcast_to(r, shape).ravel() for r in (ra, rb, ra, rb)])
    cols = np.concatenate([np.broadcast_to(c, shape).ravel() for c in (ca, cb, cb, ca)])
    vals = np.concatenate([blocks.ii.ravel(), blocks.jj.ravel(), blocks.ij.ravel(), ji.ravel()])
    return sp.csr_matrix((vals, (rows, cols)), shape=(layout.n_dof, layout.n_dof))
