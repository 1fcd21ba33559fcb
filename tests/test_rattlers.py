"""Iterative rattler removal on hand-made contact graphs."""
import numpy as np

from jamrepro.geometry.contacts import rattler_mask


def _mask(pairs, n, d):
    ci = np.array([a for a, b in pairs], dtype=np.int64)
    cj = np.array([b for a, b in pairs], dtype=np.int64)
    return rattler_mask(ci, cj, n, d + 1)


def test_exactly_d_contacts_is_a_rattler():
    # 2D: particle 4 touches 2 (= d) members of a K4 (each of which has >= 3 contacts)
    k4 = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]
    m = _mask(k4 + [(4, 0), (4, 1)], 5, 2)
    assert m.tolist() == [False, False, False, False, True]


def test_chain_of_rattlers_removed_iteratively():
    # 2D: a K4 core; 4 hangs on core particles 0 and 1 and on 5; 5 hangs on 4 only.
    # 5 is a rattler at once; only after its removal does 4 drop to 2 contacts.
    k4 = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]
    pairs = k4 + [(4, 0), (4, 1), (4, 5)]
    m = _mask(pairs, 6, 2)
    assert m.tolist() == [False, False, False, False, True, True]


def test_everything_rattles_below_jamming():
    assert _mask([(0, 1), (1, 2)], 3, 2).all()
    assert _mask([], 4, 3).all()
