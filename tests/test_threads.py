"""Two force threads, deterministic: the blocked kernel gives the same bits on any thread count."""
import numba
import numpy as np
import pytest

from jamrepro import minimize
from jamrepro.geometry.neighbors import NeighborList
from jamrepro.model.spheres import (flat_energy_forces, flat_energy_forces_blocked, blocked_spheres,
                                    sphere_params)
from jamrepro.protocols.jamming import random_packing


def _forces(fn, args, q):
    g = np.empty_like(q)
    return fn(q, args, g), g


@pytest.mark.parametrize("dim", [2, 3])
def test_blocked_forces_are_the_serial_ones_and_thread_count_free(dim):
    p = random_packing(500, dim, 0.86 if dim == 2 else 0.66, seed=2)
    pi, pj = NeighborList(2 * p.radii.max(), 0.3, p.radii).build(p.positions, p.box.lengths, 0.0)
    q = p.positions.ravel().copy()
    prm = sphere_params(p)
    e0, g0 = _forces(flat_energy_forces, (prm, pi, pj), q)
    e1, g1 = _forces(flat_energy_forces_blocked, (prm, pi, pj, np.empty((1, p.n, dim))), q)
    assert e1 == e0 and np.array_equal(g1, g0)                 # one block is the serial sum
    out = []
    for threads in (1, numba.config.NUMBA_NUM_THREADS):
        numba.set_num_threads(threads)
        out.append(_forces(flat_energy_forces_blocked, (prm, pi, pj, np.empty((3, p.n, dim))), q))
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    assert out[0][0] == out[1][0] and np.array_equal(out[0][1], out[1][1])
    scale = np.abs(g0).max()
    assert np.max(np.abs(out[0][1] - g0)) <= 1e-14 * scale     # another grouping of the same sum
    assert out[0][0] == pytest.approx(e0, rel=1e-13)


def test_blocked_minimization_is_bit_identical_on_one_and_two_threads():
    start = random_packing(400, 3, 0.66, seed=5)
    runs = []
    for threads in (1, numba.config.NUMBA_NUM_THREADS):
        numba.set_num_threads(threads)
        runs.append(minimize(start, tol=1e-10, model=blocked_spheres(2)))
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    a, b = runs
    assert a.converged and a.fire_steps == b.fire_steps and a.newton_steps == b.newton_steps
    assert np.array_equal(a.packing.positions, b.packing.positions) and a.energy == b.energy


def test_blocked_spheres_rejects_zero_blocks():
    with pytest.raises(ValueError, match="blocks"):
        blocked_spheres(0)
