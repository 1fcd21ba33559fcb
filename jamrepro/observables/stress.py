"""Energy, virial stress tensor and pressure of a packing.

    sigma_ab = (1/V) sum_contacts f_ij r_ij n_a n_b ,    P = tr(sigma)/d = (1/(d V)) sum f_ij r_ij

(positive in compression), units eps / d_small^d.
"""
from __future__ import annotations

import numpy as np

from ..model.packing import Packing
from ..model.spheres import energy_forces, stress_sum
from ..solvers.neighbors import pair_list
from .contacts import ContactNetwork, contact_network


def stress_tensor(p: Packing, net: ContactNetwork | None = None) -> np.ndarray:
    net = net or contact_network(p)
    return stress_sum(net.i, net.j, p.radii, net.delta, net.r, net.n, p.alpha, p.eps) / p.box.volume


def pressure(p: Packing, net: ContactNetwork | None = None) -> float:
    return float(np.trace(stress_tensor(p, net))) / p.dim


def energy_and_forces(p: Packing):
    """Total energy (units eps) and forces (N, d), from a fresh pair list."""
    pi, pj = pair_list(p.positions, p.box.lengths, p.box.shear, 2.0 * p.radii.max())
    f = np.empty_like(p.positions)
    e = energy_forces(p.positions, p.radii, p.box.lengths, p.box.shear, pi, pj, p.alpha, p.eps, f)
    return e, f
