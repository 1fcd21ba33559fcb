"""Virial stress tensor and pressure of a packing.

    sigma_ab = (1/V) sum_contacts f_ij r_ij n_a n_b ,    P = tr(sigma)/d = (1/(d V)) sum f_ij r_ij

(positive in compression), units eps / d_small^d.
"""
from __future__ import annotations

import numpy as np

from .contacts import ContactNetwork, contact_network


def stress_tensor(p, net: ContactNetwork | None = None, model=None) -> np.ndarray:
    """Virial stress (d, d) of the state ``p`` (eps/d_small^d); ``net`` reuses its contacts."""
    model = model or p.model
    net = net or contact_network(p, model)
    return model.stress_sum(p, net.contacts) / p.box.volume


def pressure(p, net: ContactNetwork | None = None, model=None) -> float:
    """P = tr(sigma)/d (eps/d_small^d)."""
    return float(np.trace(stress_tensor(p, net, model))) / p.box.dim
