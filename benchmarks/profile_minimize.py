"""Where a minimization's time goes, by part, on the shared anchor starts.

    python benchmarks/profile_minimize.py [--repeat 3]

cProfile runs per start (after a warm-up that compiles or loads the numba kernels), the best of
``--repeat``, split by part: the FIRE kernel (force loop and update, one call per chunk or
neighbor-list rebuild), the cell/Verlet list builds, the Newton polish (Hessian assembly, SuperLU
factorization and solve, and its trial force evaluations), and the rest (convergence measures
between FIRE runs, Python).
"""
from __future__ import annotations

import argparse
import cProfile
import pstats
from pathlib import Path

import numpy as np

ANCHORS = Path(__file__).resolve().parents[1].parent / "shared" / "anchors"
STARTS = ["ic_2d_N1024_phi0.8450", "ic_2d_N1024_phi0.8425", "ic_3d_N1000_phi0.6500", "ic_3d_N1000_phi0.6410"]
#: part -> the (file, function) whose cumulative time it is; the parts do not overlap
PARTS = {"FIRE kernel": ("fire.py", "run"), "list builds": ("neighbors.py", "pair_list"),
         "Newton polish": ("minimize.py", "polish")}


def load(name):
    from jamrepro import Box, Packing
    z = np.load(ANCHORS / f"{name}.npz")
    d = z["positions"].shape[1]
    return Packing(z["positions"], z["diameters"] / 2, Box.cubic(float(z["box_length"]), d))


def profile(p) -> tuple[float, dict, object]:
    from jamrepro import minimize
    prof = cProfile.Profile()
    prof.enable()
    res = minimize(p, tol=1e-12, criterion="absolute")
    prof.disable()
    stats = pstats.Stats(prof).stats
    cum = {}
    for (path, _, func), (_, _, _, ct, _) in stats.items():
        cum[(Path(path).name, func)] = cum.get((Path(path).name, func), 0.0) + ct
    total = res.wall_time
    parts = {name: cum.get(key, 0.0) for name, key in PARTS.items()}
    parts["other"] = total - sum(parts.values())
    return total, parts, res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3, help="best of this many runs")
    a = ap.parse_args()
    from jamrepro import minimize
    minimize(load(STARTS[0]), tol=1e-6)
    minimize(load(STARTS[2]), tol=1e-6)
    head = f"{'start':24} {'total s':>8} " + " ".join(f"{n:>20}" for n in list(PARTS) + ["other"])
    print(head)
    print("-" * len(head))
    for name in STARTS:
        total, parts, res = min((profile(load(name)) for _ in range(a.repeat)), key=lambda t: t[0])
        cells = " ".join(f"{v:6.3f} s ({100 * v / total:4.1f} %)".rjust(20) for v in parts.values())
        print(f"{name:24} {total:8.3f} {cells}")
        n = res.packing.n
        print(f"{'':24} FIRE {res.fire_steps} it: {1e9 * parts['FIRE kernel'] / res.fire_steps / n:.1f} ns per "
              f"particle-iteration incl. call overhead; {res.list_builds} builds at "
              f"{1e3 * parts['list builds'] / res.list_builds:.2f} ms; {res.newton_steps} Newton steps")


if __name__ == "__main__":
    main()
