"""When two force threads pay (issue 12, item 3).

    python benchmarks/threads.py [--repeat 5]

For 2D bidisperse and 3D monodisperse packings of growing N (random starts, minimized to a
relative residual 1e-3, i.e. a near-jammed contact network like the ones FIRE spends its
time on), the force evaluation in ns per particle, best of ``--repeat`` rounds: the serial
kernel (``SPHERES``'s ``flat_energy_forces``), and the two-block kernel
(``flat_energy_forces_blocked``, what ``blocked_spheres(2)`` runs) on one and on two numba threads.  It also confirms the two-block result is bit-identical on one and two threads.
"""
from __future__ import annotations

import argparse
import time

import numba
import numpy as np

SIZES = {2: [1024, 4096, 16384, 65536], 3: [1000, 4096, 16384]}


def per_particle_ns(fn, args, q, repeat, calls):
    g = np.empty_like(q)
    fn(q, args, g)
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn(q, args, g)
        best = min(best, (time.perf_counter() - t0) / calls)
    return best / (q.size // args[0].L.size) * 1e9, g


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    from jamrepro import minimize
    from jamrepro.geometry.neighbors import NeighborList
    from jamrepro.model.particles import default_phi_start
    from jamrepro.model.spheres import SPHERES, flat_energy_forces, flat_energy_forces_blocked, sphere_params
    from jamrepro.protocols.jamming import random_packing
    print(f"numba threading layer: {numba.config.THREADING_LAYER}, threads available {numba.config.NUMBA_NUM_THREADS}")
    print(f"{'system':8} {'N':>6} {'serial':>8} {'2 blocks, 1 thread':>19} {'2 blocks, 2 threads':>20} {'gain':>5} {'same bits':>9}")
    for dim, sizes in SIZES.items():
        for n in sizes:
            p = minimize(random_packing(n, dim, default_phi_start(dim), 0), tol=1e-3, newton=False).packing
            nl = NeighborList(2 * p.radii.max(), 0.3, p.radii)
            pi, pj = nl.build(p.positions, p.box.lengths, 0.0)
            q = p.positions.ravel().copy()
            calls = max(20, 2_000_000 // n)
            numba.set_num_threads(1)
            t_serial, _ = per_particle_ns(flat_energy_forces, SPHERES.kernel_args(p, pi, pj), q, a.repeat, calls)
            work = np.empty((2, n, dim))
            t_b1, g1 = per_particle_ns(flat_energy_forces_blocked, (sphere_params(p), pi, pj, work), q, a.repeat, calls)
            numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
            t_b2, g2 = per_particle_ns(flat_energy_forces_blocked, (sphere_params(p), pi, pj, work), q, a.repeat, calls)
            print(f"{dim}D{'':6} {n:6d} {t_serial:8.1f} {t_b1:19.1f} {t_b2:20.1f} {t_serial / t_b2:5.2f} "
                  f"{str(np.array_equal(g1, g2)):>9}")
    print("ns per particle per force evaluation")


if __name__ == "__main__":
    main()
