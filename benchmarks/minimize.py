"""Minimizer benchmark on the shared anchor configurations, side by side with LAMMPS in the same run.

    python benchmarks/minimize.py [--repeat 3]

Prints wall time, iterations and final residual from the exact starting positions of
../shared/anchors, to max |F| < 1e-12 (eps/d_small) and separately to relative residual 1e-12;
also ns per particle per FIRE iteration (FIRE alone, neighbor-list builds excluded) and numba
compile/cache-load time.  When the ``bench`` extra is installed (``pip install -e '.[bench]'``),
LAMMPS ``min_style fire`` (``benchmarks/lammps_fire.py``: harmonic/cut, the same initial step
dt = 0.05, ``norm max``) runs right after jamrepro on each start, best of the same number of runs,
and the measured ratio is printed; without it the ratio is reported as unavailable.

One start is one basin: from the same positions the two codes may fall into different minima
(different energies, iteration counts differing by 2x either way), so with ``--random-starts K``
each anchor's kind (same N, diameters and box, uniformly random positions from seeds 0..K-1)
is also minimized K times by both, once each, and the medians and the median of the per-start
ratios are printed.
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
    from jamrepro.model.spheres import SPHERES, flat_energy_forces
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
        s, e, fm, k = fire.fire_run(flat_energy_forces, SPHERES.kernel_args(p, pi, pj), q, v,
                                    st, np.ones(q.size), q.size, p.dim, nl.x_ref.ravel(), 0.15, fire.NO_SHELL, 0.0, 0.0, -1.0,
                                    steps - done, prm.array())
        t += time.perf_counter() - t0
        done += k
        if s == fire.REBUILD:
            pi, pj = nl.build(x, p.box.lengths, 0.0)
    return t / done / p.n * 1e9


def random_starts(k, lammps_fire):
    """Both codes on k random starts of each anchor's kind: medians of time, iterations, E/N.

    Args: k, starts per kind (seeds 0..k-1); lammps_fire, the loaded ``lammps_fire`` module.
    The φ = 0.86 anchor's kind is left out to keep the run short (far above jamming the two
    codes' iteration counts from the anchor agree within 10 %).
    """
    from jamrepro import Box, Packing, minimize
    print(f"\nRandom starts of each anchor's kind, {k} per kind, to max|F| < 1e-12 (medians; ratio = "
          "median over starts of LAMMPS time / jamrepro time):")
    print(f"{'kind':24} {'jamrepro s':>10} {'it':>7} {'E/N':>9} {'LAMMPS s':>9} {'it':>7} {'E/N':>9} {'ratio':>6} "
          f"{'range':>12}")
    for name in STARTS[1:]:
        x0, diam, length = lammps_fire.anchor(name)
        d = x0.shape[1]
        ours, theirs = [], []
        for seed in range(k):
            x = np.random.default_rng(seed).random(x0.shape) * length
            r = minimize(Packing(x, diam / 2, Box.cubic(length, d)), tol=1e-12, criterion="absolute")
            ours.append((r.wall_time, r.fire_steps, r.energy / len(x)))
            lm = lammps_fire.minimize_fire(x, diam, length)
            theirs.append((lm["wall_s"], lm["iterations"], lm["energy"] / len(x)))
        o, t = np.array(ours), np.array(theirs)
        # a start that unjams (E/N -> 0 in either code) is a different task: jamrepro stops at its
        # energy floor, LAMMPS runs on to max|F| < 1e-12; only starts jammed in both are compared
        both = (o[:, 2] > 1e-20) & (t[:, 2] > 1e-20)
        if not both.any():
            print(f"{name:24} every start unjammed in one of the codes")
            continue
        o, t = o[both], t[both]
        ratio = t[:, 0] / o[:, 0]
        print(f"{name:24} {np.median(o[:, 0]):10.3f} {np.median(o[:, 1]):7.0f} {np.median(o[:, 2]):9.2e} "
              f"{np.median(t[:, 0]):9.3f} {np.median(t[:, 1]):7.0f} {np.median(t[:, 2]):9.2e} "
              f"{np.median(ratio):5.2f}x {ratio.min():5.2f}-{ratio.max():.2f}  ({both.sum()} of {k} jammed in both)")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3, help="best of this many runs")
    ap.add_argument("--random-starts", type=int, default=0, help="also compare on this many random starts per anchor")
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
    if a.random_starts and not why_not:
        random_starts(a.random_starts, lammps_fire)
    print("\nFIRE iteration cost (force + FIRE update, 2000 steps from the anchor start):")
    for name in ("ic_2d_N1024_phi0.8600", "ic_3d_N1000_phi0.6500"):
        ns = min(fire_ns_per_particle_step(load(name)) for _ in range(a.repeat))
        print(f"  {name:24} {ns:6.1f} ns per particle-iteration")


if __name__ == "__main__":
    main()
