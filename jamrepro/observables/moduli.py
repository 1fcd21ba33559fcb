"""Elastic moduli by exact linear response, affine and relaxed (review Sec. 3.5.3, Fig. 10).

A homogeneous strain maps every contact vector r_ij -> (I + s e) r_ij.  To second order in s
the energy of the affinely deformed packing changes by (1/2) s^2 sum_c a_c . K_c a_c, with
a_c = e r_ij and K_c = V'' n n^T + (V'/r)(I - n n^T) the contact block of the dynamical matrix;
the affine strain also unbalances the forces, Xi_i = sum_j K_ij a_ij, and the particles relax
by u = H^+ Xi (per unit s).  The relaxed second derivative is (O'Hern et al. PRE 68, 011306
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

from ..model.packing import Packing
from ..model.spheres import hessian_blocks
from .contacts import ContactNetwork, contact_network
from .hessian import dynamical_matrix, translation_free_solver
from .stress import pressure


@dataclass(frozen=True)
class StrainResponse:
    """Linear response to the strain ``strain`` (per unit strain amplitude s)."""
    strain: np.ndarray          # (d, d) strain direction e
    affine: float               # (1/V) sum_c a.K a
    relaxed: float              # (1/V) d^2E/ds^2 after the non-affine relaxation
    u: np.ndarray               # (N, d) non-affine displacement per unit s (NaN for rattlers)
    xi: np.ndarray              # (N, d) force field of the affine strain (0 for rattlers)


def strain_directions(dim: int) -> dict[str, np.ndarray]:
    """Dilation ``"compression"`` (e = I) and the simple shears ``"shear_ab"`` (e = e_a e_b^T)."""
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, got {dim!r}")
    out = {"compression": np.eye(dim)}
    axes = "xyz"[:dim]
    for a, b in permutations(range(dim), 2):
        e = np.zeros((dim, dim))
        e[a, b] = 1.0
        out[f"shear_{axes[a]}{axes[b]}"] = e
    return out


def _backbone(p: Packing, net: ContactNetwork):
    keep = ~net.is_rattler
    c = net.backbone
    index = np.cumsum(keep) - 1          # particle -> row among backbone particles
    K = hessian_blocks(net.i[c], net.j[c], p.radii, net.delta[c], net.r[c], net.n[c], p.alpha, p.eps)
    rvec = net.n[c] * net.r[c][:, None]
    return index[net.i[c]], index[net.j[c]], K, rvec, keep


def strain_responses(p: Packing, strains: dict[str, np.ndarray] | None = None,
                     net: ContactNetwork | None = None) -> dict[str, StrainResponse]:
    """Affine and relaxed response to each strain direction (one factorization of H for all)."""
    net = net or contact_network(p)
    strains = strain_directions(p.dim) if strains is None else strains
    bi, bj, K, rvec, keep = _backbone(p, net)
    n_b = int(keep.sum())
    if n_b < 2 or bi.size == 0:
        raise ValueError("packing has no rigid backbone (all particles are rattlers); it is not jammed")
    solve = translation_free_solver(dynamical_matrix(p, net), p.dim)
    V = p.box.volume
    out = {}
    for name, e in strains.items():
        e = np.asarray(e, float)
        if e.shape != (p.dim, p.dim):
            raise ValueError(f"strain {name!r} must be a ({p.dim}, {p.dim}) matrix, got {e.shape}")
        a = rvec @ e.T                                   # affine change of every contact vector
        Ka = np.einsum("mab,mb->ma", K, a)
        xi = np.zeros((n_b, p.dim))
        np.add.at(xi, bi, Ka)
        np.add.at(xi, bj, -Ka)
        u = solve(xi)
        affine = float(np.einsum("ma,ma->", a, Ka)) / V
        relaxed = affine - float(np.einsum("ia,ia->", xi, u)) / V
        u_all = np.full((p.n, p.dim), np.nan)
        u_all[keep] = u
        xi_all = np.zeros((p.n, p.dim))
        xi_all[keep] = xi
        out[name] = StrainResponse(e, affine, relaxed, u_all, xi_all)
    return out


def elastic_moduli(p: Packing, net: ContactNetwork | None = None,
                   responses: dict[str, StrainResponse] | None = None) -> dict[str, float]:
    """Pressure P, bulk modulus K and shear modulus G (mean over simple-shear directions),
    relaxed and affine, in units eps / d_small^d."""
    net = net or contact_network(p)
    responses = responses or strain_responses(p, net=net)
    d = p.dim
    P = pressure(p, net)
    comp = responses["compression"]
    shears = [r for k, r in responses.items() if k.startswith("shear_")]
    return {"P": P,
            "K": (comp.relaxed + d * (d - 1) * P) / d ** 2,
            "K_affine": (comp.affine + d * (d - 1) * P) / d ** 2,
            "G": float(np.mean([r.relaxed for r in shears])),
            "G_affine": float(np.mean([r.affine for r in shears]))}
