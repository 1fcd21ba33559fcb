"""Elastic moduli by exact linear response, affine and relaxed (review Sec. 3.5.3, Fig. 10).

A homogeneous strain maps every contact vector r_ij -> (I + s e) r_ij.  To second order in s
the energy of the affinely deformed packing changes by (1/2) s^2 sum_c a_c . K_c a_c, with
a_c = e r_ij (the branch vector strained) and K_c the translational part of the contact's
H_jj block (for spheres V'' n n^T + (V'/r)(I - n n^T)); the affine strain also unbalances the
generalized forces, Xi_i = -H_ij[:, t] a_c and Xi_j = -H_jj[:, t] a_c (t: translations;
orientations stay put in the affine map), and the particles relax by u = H^+ Xi (per unit s).
The relaxed second derivative is (O'Hern et al. PRE 68, 011306
(2003); Lemaitre & Maloney, J. Stat. Phys. 123, 415 (2006))

    d^2E/ds^2 = sum_c a_c . K_c a_c  -  Xi^T H^+ Xi .

Moduli (units eps / d_small^d, d_small = 1):
* simple shear e = e_a e_b^T (a != b) keeps the volume: G_ab = (1/V) d^2E/ds^2 is the slope of the
  shear stress against shear strain; G is the mean over the d(d-1) ordered pairs (a, b);
* dilation e = I: V(s) = V (1+s)^d and P = -dE/dV give K = -V dP/dV = [(1/V) d^2E/ds^2 + d(d-1) P] / d^2.
The affine moduli (closed symbols of Fig. 10) drop the Xi^T H^+ Xi term.  Rattlers carry no
load and are left out (their u is NaN).
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import permutations

import numpy as np

from ..model.particle_model import central_affine_field
from .contacts import ContactNetwork, contact_network
from .hessian import backbone_layout, dynamical_matrix, translation_free_solver
from .stress import pressure, stress_tensor


@dataclass(frozen=True)
class StrainResponse:
    """Linear response to the strain ``strain`` (per unit strain amplitude s).

    Args:
        strain: (d, d) strain direction e.
        affine: (1/V) sum_c a.K a (eps/d_small^d).
        relaxed: (1/V) d^2E/ds^2 after the non-affine relaxation.
        u: (N, d) non-affine displacement per unit s (NaN for rattlers), d_small.
        xi: (N, d) force field of the affine strain (0 for rattlers), eps/d_small.
        u_orientation: (N, k) non-affine rotation per unit s (NaN for rattlers); k = 0 for spheres.
    """
    strain: np.ndarray
    affine: float
    relaxed: float
    u: np.ndarray
    xi: np.ndarray
    u_orientation: np.ndarray


def strain_directions(dim: int) -> dict[str, np.ndarray]:
    """Dilation ``"compression"`` (e = I) and the simple shears ``"shear_ab"`` (e = e_a e_b^T).

    Args: dim, 2 or 3.  Returns: name -> (d, d) strain direction.
    """
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    out = {"compression": np.eye(dim)}
    axes = "xyz"[:dim]
    for a, b in permutations(range(dim), 2):
        e = np.zeros((dim, dim))
        e[a, b] = 1.0
        out[f"shear_{axes[a]}{axes[b]}"] = e
    return out


def strain_responses(p, strains: dict[str, np.ndarray] | None = None,
                     net: ContactNetwork | None = None, model=None) -> dict[str, StrainResponse]:
    """Affine and relaxed response to each strain direction (one factorization of H for all).

    Args: p, a model state; strains, name -> (d, d) direction (default :func:`strain_directions`);
    net, its contact network; model, default p.model.
    """
    model = model or p.model
    net = net or contact_network(p, model)
    d = p.box.dim
    strains = strain_directions(d) if strains is None else strains
    keep = ~net.is_rattler
    c = net.backbone_contacts()
    index = np.cumsum(keep) - 1                       # particle -> row among backbone particles
    layout = backbone_layout(p, net, model)
    if layout.n_particles < 2 or c.size == 0:
        raise ValueError("packing has no rigid backbone (all particles are rattlers); it is not jammed")
    blocks = model.contact_blocks(p, c)
    affine_field = model.affine_field or central_affine_field
    gi, gj = layout.dof_index(index[c.i]), layout.dof_index(index[c.j])
    # the plain Hessian (not mass-weighted): u is in the coordinates' own units (radians for orientations)
    solve = translation_free_solver(dynamical_matrix(p, net, model=model, mass_weighted=False, blocks=blocks),
                                    layout, model.symmetric)
    n_all = keep.size
    V = p.box.volume
    out = {}
    for name, e in strains.items():
        e = np.asarray(e, float)
        if e.shape != (d, d):
            raise ValueError(f"strain {name!r} must be a ({d}, {d}) matrix, got {e.shape}")
        field = affine_field(p, c, blocks, e)
        xi = np.zeros(layout.n_dof)
        np.add.at(xi, gi, field.on_i)
        np.add.at(xi, gj, field.on_j)
        u = solve(xi)
        affine = field.energy / V
        relaxed = affine - float(np.einsum("i,i->", xi, u)) / V
        u_all = np.full((n_all, d), np.nan)
        u_all[keep] = layout.translations(u)
        xi_all = np.zeros((n_all, d))
        xi_all[keep] = layout.translations(xi)
        rot = np.full((n_all, layout.n_orientation), np.nan)
        rot[keep] = layout.orientations(u)
        out[name] = StrainResponse(e, affine, relaxed, u_all, xi_all, rot)
    return out


def elastic_moduli(p, net: ContactNetwork | None = None,
                   responses: dict[str, StrainResponse] | None = None, model=None) -> dict[str, float]:
    """Pressure P, bulk modulus K and shear modulus G (mean over simple-shear directions),
    relaxed and affine, in units eps / d_small^d.

    Args: p, a model state; net, its contact network; responses, from :func:`strain_responses`
    (computed if None); model, default p.model.
    """
    model = model or p.model
    net = net or contact_network(p, model)
    responses = responses or strain_responses(p, net=net, model=model)
    d = p.box.dim
    P = pressure(p, net, model)
    comp = responses["compression"]
    shears = [r for k, r in responses.items() if k.startswith("shear_")]
    return {"P": P,
            "K": (comp.relaxed + d * (d - 1) * P) / d ** 2,
            "K_affine": (comp.affine + d * (d - 1) * P) / d ** 2,
            "G": float(np.mean([r.relaxed for r in shears])),
            "G_affine": float(np.mean([r.affine for r in shears]))}


#: Voigt order of the symmetric strain basis, engineering shears (e_xy = (E_xy + E_yx)/2 per unit gamma)
VOIGT = {2: ("xx", "yy", "xy"), 3: ("xx", "yy", "zz", "yz", "xz", "xy")}


def voigt_strains(dim: int) -> dict[str, np.ndarray]:
    """The symmetric strain basis e_k of the elastic tensor, in Voigt order (:data:`VOIGT`).

    Args: dim, 2 or 3.  Returns: name -> (d, d) symmetric strain per unit s (shears: engineering
    strain gamma, e = (E_ab + E_ba) / 2).
    """
    if dim not in VOIGT:
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    out = {}
    for name in VOIGT[dim]:
        a, b = "xyz".index(name[0]), "xyz".index(name[1])
        e = np.zeros((dim, dim))
        e[a, b] += 0.5
        e[b, a] += 0.5
        out[name] = e
    return out


def shear_basis(dim: int) -> np.ndarray:
    """An orthonormal basis of the traceless symmetric strains, as Voigt vectors, each with
    e:e = 1/2 (the norm of a simple shear's symmetric part): 2D the xy and the pure shear;
    3D the three simple shears and diag(1, -1, 0)/2, diag(1, 1, -2)/sqrt(12).

    Args: dim, 2 or 3.  Returns: (d(d+1)/2 - 1, d(d+1)/2) array; v^T B v is the shear modulus
    along v.
    """
    if dim == 2:
        return np.array([[0.0, 0.0, 1.0], [0.5, -0.5, 0.0]])
    if dim == 3:
        v = np.zeros((5, 6))
        v[0, 3] = v[1, 4] = v[2, 5] = 1.0
        v[3, :3] = [0.5, -0.5, 0.0]
        v[4, :3] = np.array([1.0, 1.0, -2.0]) / np.sqrt(12.0)
        return v
    raise ValueError(f"dim must be 2 or 3, got {dim!r}")


@dataclass(frozen=True)
class ElasticTensor:
    """Stress-strain coefficients B_kl = d(sigma_t : e_k)/ds_l of a packing under its pre-stress,
    in the Voigt basis :func:`voigt_strains` (sigma_t = -sigma the tensile-positive Cauchy
    stress; units eps / d_small^d).

    With the energy's second derivatives D_kl = (1/V) d^2E/ds_k ds_l along F = I + s_k e_k + s_l e_l,
    the pre-stress terms are (Wallace, Thermodynamics of Crystals (1972), Sec. 2; Dagois-Bohy
    et al. PRL 109, 095703 (2012)):

        B_kl = D_kl - tr(sigma e_k e_l) + tr(e_l) tr(sigma e_k)

    so under an isotropic pressure P, B_kl = D_kl - P tr(e_k e_l) + P tr(e_k) tr(e_l), which is
    (1/V) d^2H/ds_k ds_l of the enthalpy H = E + P V: at an enthalpy minimum in a deformable cell
    B (relaxed) is positive semidefinite.  K = sum_ab B_ab / d^2 over the normal strains
    (e = I); G along a unit shear v (:func:`shear_basis`) is v^T B v: a simple shear's B_xy,xy is
    the slope of sigma_xy against gamma, (1/V) d^2E/dgamma^2 with no pre-stress term (the cell
    volume is unchanged), while a pure shear's carries -P/2.

    Args:
        names: Voigt names (n,).
        relaxed, affine: B (n, n), after and before the non-affine relaxation.
        stress: sigma (d, d) of the packing, eps / d_small^d (compressive positive).
        prestress: the pre-stress terms -tr(sigma e_k e_l) + tr(e_l) tr(sigma e_k) (n, n), included
            in ``relaxed`` and ``affine``; B - prestress is the energy's D alone.
    """

    names: tuple
    relaxed: np.ndarray
    affine: np.ndarray
    stress: np.ndarray
    prestress: np.ndarray

    @property
    def dim(self) -> int:
        return self.stress.shape[0]

    @property
    def pressure(self) -> float:
        return float(np.trace(self.stress)) / self.dim

    def bulk(self, relaxed: bool = True) -> float:
        """K = sum over the normal-strain block of B / d^2 (eps / d_small^d)."""
        B = self.relaxed if relaxed else self.affine
        d = self.dim
        return float(B[:d, :d].sum()) / d ** 2

    def shear_moduli(self, relaxed: bool = True, prestress: bool = True) -> np.ndarray:
        """G along each vector of :func:`shear_basis` (d(d+1)/2 - 1 values, eps / d_small^d);
        prestress False: of the energy's D alone, without the O(p) pre-stress terms."""
        B = self.relaxed if relaxed else self.affine
        if not prestress:
            B = B - self.prestress
        v = shear_basis(self.dim)
        return np.einsum("ka,ab,kb->k", v, B, v)

    def shear_isotropic(self, relaxed: bool = True) -> float:
        """G as the isotropic average over all shear directions: the mean of :meth:`shear_moduli`
        (the trace of B on the traceless subspace divided by its dimension, basis independent)."""
        return float(np.mean(self.shear_moduli(relaxed)))

    def shear_minimum(self, relaxed: bool = True) -> float:
        """The smallest shear modulus over every shear direction: the lowest eigenvalue of B's
        symmetric part on the traceless subspace (>= 0 at an enthalpy minimum)."""
        B = self.relaxed if relaxed else self.affine
        v = shear_basis(self.dim)
        S = v @ (0.5 * (B + B.T)) @ v.T
        return float(np.linalg.eigvalsh(S)[0])


def elastic_tensor(p, net: ContactNetwork | None = None, model=None) -> ElasticTensor:
    """The elastic tensor B of a packing by exact linear response (:class:`ElasticTensor`).

    D_kl = (1/V)[sum_c a_k . K_c a_l - Xi_k^T H^+ Xi_l], the affine cross terms by polarization
    of the model's affine field, the relaxed ones from one factorization of H.

    Args: p, a model state (any cell); net, its contact network; model, default p.model.
    Returns: :class:`ElasticTensor`.
    """
    model = model or p.model
    net = net or contact_network(p, model)
    d = p.box.dim
    basis = voigt_strains(d)
    names = tuple(basis)
    pairs = {f"{a}+{b}": basis[a] + basis[b] for i, a in enumerate(names) for b in names[i + 1:]}
    resp = strain_responses(p, {**basis, **pairs}, net=net, model=model)
    n = len(names)
    aff = np.zeros((n, n))
    rel = np.zeros((n, n))
    for i, a in enumerate(names):
        aff[i, i], rel[i, i] = resp[a].affine, resp[a].relaxed
    for i, a in enumerate(names):
        for j in range(i + 1, n):
            b = names[j]
            r = resp[f"{a}+{b}"]
            aff[i, j] = aff[j, i] = 0.5 * (r.affine - aff[i, i] - aff[j, j])
            rel[i, j] = rel[j, i] = 0.5 * (r.relaxed - rel[i, i] - rel[j, j])
    sigma = stress_tensor(p, net, model)
    corr = np.zeros((n, n))
    E = [basis[a] for a in names]
    for k in range(n):
        for l in range(n):
            corr[k, l] = -np.trace(sigma @ E[k] @ E[l]) + np.trace(E[l]) * np.trace(sigma @ E[k])
    return ElasticTensor(names, rel + corr, aff + corr, sigma, corr)
