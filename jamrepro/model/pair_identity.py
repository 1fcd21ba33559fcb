"""Pair identity: the key i N + j that names a pair i < j across neighbor-list rebuilds, and
:func:`carry`, which moves per-pair state (a tangential spring) to a rebuilt list's slots.

It sits in the model layer because a model with per-pair history (``model.frictional``) keys its
state by it; ``geometry.neighbors`` names its pairs with the same function.
"""
from __future__ import annotations

import numpy as np


def pair_keys(pi: np.ndarray, pj: np.ndarray, n: int) -> np.ndarray:
    """A pair's identity across rebuilds: the key i N + j.

    Args: pi, pj (m,) pairs with i < j; n particles.  Returns: keys (m,), int64.
    """
    return pi.astype(np.int64) * int(n) + pj


def carry(values: np.ndarray, old_keys: np.ndarray, new_keys: np.ndarray, fill=0.0) -> np.ndarray:
    """Per-pair state moved across a neighbor-list rebuild.

    Args:
        values: state of the old pairs, (m_old, ...) aligned with ``old_keys``.
        old_keys, new_keys: :func:`pair_keys` of the old and new lists (any order, unique).
        fill: value for pairs new to the list.
    Returns: (m_new, ...) array: a pair still listed keeps its value, a new pair gets ``fill``,
    and the state of pairs that left is dropped.
    """
    values = np.asarray(values)
    out = np.full((new_keys.size,) + values.shape[1:], fill, dtype=values.dtype)
    if old_keys.size == 0 or new_keys.size == 0:
        return out
    order = np.argsort(old_keys, kind="stable")
    sorted_keys = old_keys[order]
    pos = np.clip(np.searchsorted(sorted_keys, new_keys), 0, sorted_keys.size - 1)
    found = sorted_keys[pos] == new_keys
    out[found] = values[order[pos[found]]]
    return out
