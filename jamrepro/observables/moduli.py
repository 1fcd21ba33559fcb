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
from .stress import pressure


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
