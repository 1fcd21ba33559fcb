"""Minimizer benchmark on the shared anchor configurations, side by side with LAMMPS in the same run.

    python benchmarks/minimize.py [--repeat 3]

Prints wall time, iterations and final residual from the exact starting positions of
../shared/anchors, to max |F| < 1e-12 (eps/d_small) and separately to relative residual 1e-12;
also ns per particle per FIRE iteration (FIRE alone, neighbor-list builds excluded) and numba
compile/cache-load time.  When the ``bench`` extra is installed (``pip install -e '.[bench]'``),
LAMMPS ``min_style fire`` (``benchmarks/lammps_fire.py``: harmonic/cut, the same initial step
dt = 0.05, ``norm max``) runs right after jamrepro on each start, best of the same number of runs,
and the measured ratio is printed; without it the ratio is reported as unavailable.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ANCHORS = Path(__file__).resolve().parents[1].parent / "shared" / "anchors"
STARTS = ["ic_2d_N1024_phi0.8600", "ic_2d_N1024_phi0.8450", "ic_2d_N1024_phi0.8425", "ic_3d_N1000_phi0.6500",
          "ic_3d_N1000_phi0.6410"]


def load(name):
    from jamrepro import Box, Packing
    z = np.load(ANCHORS / f"{name}.npz")
    d = z["positions"].shape[1]
    return Packing(z["positions"], z["diameters"] / 2, Box.cubic(float(z["box_length"]), d))


def fire_ns_per_particle_step(p, steps=2000):
    """Time of FIRE iterations alone (no rebuilds, no Newton) from the anchor start."""
    from jamrepro.geometry.neighbors import NeighborList
    from jamrepro.model.spheres import flat_energy_forces, sphere_params
    from jamrepro.solvers import fire
    x = p.positions.copy()
    nl = NeighborList(2 * p.radii.max(), 0.3, p.radii)
    pi, pj = nl.build(x, p.box.lengths, 0.0)
    prm = fire.FireParameters()
    q = x.ravel()
    v, st = fire.new_state(prm, q.size)
    done, t = 0, 0.0
    while done < steps:
        t0 = time.perf_counter()
        s, e, fm, k = fire.fire_run(flat_energy_forces, (sphere_params(p), pi, pj), q, v,
                                    st, np.ones(q.size), q.size, p.dim, nl.x_ref.ravel(), 0.15, 0.0, -1.0,
                                    steps - done, prm.array())
        t += time.perf_counter() - t0
        done += k
        if s == fire.REBUILD:
            pi, pj = nl.build(x, p.box.lengths, 0.0)
    return t / done / p.n * 1e9


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3, help="best of this many runs")
    a = ap.parse_args()
    t0 = time.perf_counter()
    from jamrepro import minimize
    t_import = time.perf_counter() - t0
    t0 = time.perf_counter()
    minimize(load("ic_2d_N1024_phi0.8600"), tol=1e-6)        # compile / load the numba cache
    minimize(load("ic_3d_N1000_phi0.6500"), tol=1e-6)
    t_jit = time.perf_counter() - t0
    print(f"import {t_import:.2f} s; numba compile or cache load + first two runs {t_jit:.2f} s\n")
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import lammps_fire
    why_not = lammps_fire.available()
    if why_not:
        print(f"LAMMPS unavailable ({why_not}): no measured ratio; install the bench extra\n")
    head = (f"{'configuration':24} {'criterion':>16} {'time s':>7} {'FIRE it':>8} {'Newton':>6} "
            f"{'max|F|':>9} {'rel res':>9} {'floor':>9} {'LAMMPS s':>8} {'LAMMPS it':>9} {'ratio':>6}")
    print(head)
    print("-" * len(head))
    for name in STARTS:
        p = load(name)
        lmp = None
        if not why_not:
            lmp = min((lammps_fire.minimize_fire(*lammps_fire.anchor(name)) for _ in range(a.repeat)),
                      key=lambda r: r["wall_s"])
        for crit, label in (("absolute", "max|F|<1e-12"), ("relative", "rel res<1e-12")):
            best = None
            for _ in range(a.repeat):
                r = minimize(p, tol=1e-12, criterion=crit)
                if best is None or r.wall_time < best.wall_time:
                    best = r
            ref = (f"{lmp['wall_s']:8.3f} {lmp['iterations']:9d} {lmp['wall_s'] / best.wall_time:5.2f}x"
                   if lmp and crit == "absolute" else f"{'-':>8} {'-':>9} {'n/a':>6}")
            print(f"{name:24} {label:>16} {best.wall_time:7.3f} {best.fire_steps:8d} {best.newton_steps:6d} "
                  f"{best.fmax:9.2e} {best.residual:9.2e} {best.floor:9.2e} {ref}")
    print("\nFIRE iteration cost (force + FIRE update, 2000 steps from the anchor start):")
    for name in ("ic_2d_N1024_phi0.8600", "ic_3d_N1000_phi0.6500"):
        ns = min(fire_ns_per_particle_step(load(name)) for _ in range(a.repeat))
        print(f"  {name:24} {ns:6.1f} ns per particle-iteration")


if __name__ == "__main__":
    main()
