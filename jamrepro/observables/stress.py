"""Virial stress tensor and pressure of a packing.

    sigma_ab = (1/V) sum_contacts f_ij r_ij n_a n_b ,    P = tr(sigma)/d = (1/(d V)) sum f_ij r_ij

(positive in compression), units eps / d_small^d.
"""
from __future__ import annotations

import numpy as np

from .contacts import ContactNetwork, contact_network


def stress_tensor(p, net: ContactNetwork | None = None, model=None) -> np.ndarray:
    """Virial stress (d, d) of a state, eps/d_small^d.

    Args: p, the state; net, its ContactNetwork (computed if None); model, default p.model.
    """
    model = model or p.model
    net = net or contact_network(p, model)
    return model.stress_sum(p, net.contacts) / p.box.volume


def pressure(p, net: ContactNetwork | None = None, model=None) -> float:
    """P = tr(sigma)/d, eps/d_small^d.  Args as :func:`stress_tensor`."""
    return float(np.trace(stress_tensor(p, net, model))) / p.box.dim
