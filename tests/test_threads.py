"""Two force threads, deterministic: the blocked kernel gives the same bits on any thread count."""
import numba
import numpy as np
import pytest

from jamrepro import minimize
from jamrepro.geometry.neighbors import NeighborList
from jamrepro.model.spheres import (SPHERES, flat_energy_forces, flat_energy_forces_blocked, blocked_spheres,
                                    sphere_params)
from jamrepro.protocols.jamming import random_packing


TWO = pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2,
                         reason="thread-count independence needs at least 2 numba threads")


@pytest.fixture
def threads():
    """numba.set_num_threads, restored afterwards whatever the test does."""
    yield numba.set_num_threads
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)


def _forces(fn, args, q):
    g = np.empty_like(q)
    return fn(q, args, g), g


@TWO
@pytest.mark.parametrize("dim", [2, 3])
def test_blocked_forces_are_the_serial_ones_and_thread_count_free(dim, threads):
    p = random_packing(500, dim, 0.86 if dim == 2 else 0.66, seed=2)
    pi, pj = NeighborList(2 * p.radii.max(), 0.3, p.radii).build(p.positions, p.box.lengths, 0.0)
    q = p.positions.ravel().copy()
    prm = sphere_params(p)
    e0, g0 = _forces(flat_energy_forces, SPHERES.kernel_args(p, pi, pj), q)
    e1, g1 = _forces(flat_energy_forces_blocked, (prm, pi, pj, np.empty((1, p.n, dim))), q)
    assert e1 == e0 and np.array_equal(g1, g0)                 # one block is the serial sum
    out = []
    for count in (1, 2):
        threads(count)
        out.append(_forces(flat_energy_forces_blocked, (prm, pi, pj, np.empty((3, p.n, dim))), q))
    assert out[0][0] == out[1][0] and np.array_equal(out[0][1], out[1][1])
    scale = np.abs(g0).max()
    assert np.max(np.abs(out[0][1] - g0)) <= 1e-14 * scale     # another grouping of the same sum
    assert out[0][0] == pytest.approx(e0, rel=1e-13)


@TWO
def test_blocked_minimization_is_bit_identical_on_one_and_two_threads(threads):
    start = random_packing(400, 3, 0.66, seed=5)
    runs = []
    for count in (1, 2):
        threads(count)
        runs.append(minimize(start, tol=1e-10, model=blocked_spheres(2)))
    a, b = runs
    assert a.converged and a.fire_steps == b.fire_steps and a.newton_steps == b.newton_steps
    assert np.array_equal(a.packing.positions, b.packing.positions) and a.energy == b.energy


def test_blocked_spheres_rejects_zero_blocks():
    with pytest.raises(ValueError, match="blocks"):
        blocked_spheres(0)


def test_force_model_threads_only_where_they_pay():
    from jamrepro.model.spheres import SPHERES, force_model
    assert force_model(4096, 3, threads=1) is SPHERES
    assert force_model(1000, 3, threads=2) is SPHERES
    assert force_model(65536, 2, threads=2) is SPHERES            # no 2D size gained on 2 cores
    assert force_model(4096, 3, threads=2).name == "soft_spheres_blocked2"
