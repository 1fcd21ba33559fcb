"""Cost of one packing by O'Hern's protocol, jamrepro and LAMMPS FIRE side by side in one run.

    python benchmarks/ohern_protocol.py [--packings 3] [--n 1024] [--dim 2]

One packing: phi_c by O'Hern's walk (random start at phi = 0.80 in 2D / 0.60 in 3D, steps of
1e-3 halved at every reversal, each re-minimized from the previous state, until 1e-16 < E/N <
2e-16), then eight direct jumps from the band state to Delta phi = logspace(-5, -1, 8).
jamrepro runs it twice: with the workflow's criterion (relative force residual 1e-12, tighter
than any absolute one at the band state, where contact forces are ~1e-8) and with LAMMPS's
(max |F| < 1e-13 absolute; LAMMPS ``norm max`` tests components, jamrepro the per-particle norm).
Times are the minimizations' wall time (LAMMPS instance setup excluded) and medians over the
packings (seeds 0..K-1, the same starts for both codes).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

DELTA_PHI = np.logspace(-5, -1, 8)


def jamrepro_packing(start, **kw):
    """(wall s of all minimizations, minimizations, FIRE steps, phi_band) of one packing."""
    from jamrepro.protocols.jamming import compress_to, find_phi_c
    jam = find_phi_c(start, "ohern", **kw)
    wall, count, steps = jam.wall_time, jam.minimizations, jam.fire_steps
    for dphi in DELTA_PHI:
        r = compress_to(jam, float(dphi), **kw)
        wall, count, steps = wall + r.wall_time, count + 1, steps + r.fire_steps
    return wall, count, steps, jam.phi_band


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--packings", type=int, default=3, help="seeds 0..K-1")
    ap.add_argument("--n", type=int, default=1024)
    ap.add_argument("--dim", type=int, default=2)
    a = ap.parse_args()
    from jamrepro.protocols.jamming import OHERN_PHI_START, random_packing
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import lammps_fire
    why_not = lammps_fire.available()
    random_packing(64, a.dim, OHERN_PHI_START[a.dim], 0)
    jamrepro_packing(random_packing(64, a.dim, OHERN_PHI_START[a.dim], 0))   # numba compile / cache load
    rows = {"jamrepro rel 1e-12": [], "jamrepro abs 1e-13": [], "LAMMPS abs 1e-13": []}
    for seed in range(a.packings):
        start = random_packing(a.n, a.dim, OHERN_PHI_START[a.dim], seed)
        rows["jamrepro rel 1e-12"].append(jamrepro_packing(start))
        rows["jamrepro abs 1e-13"].append(jamrepro_packing(start, tol=1e-13, criterion="absolute"))
        if not why_not:
            lm = lammps_fire.ohern_protocol(start.positions % start.box.lengths, 2 * start.radii,
                                            float(start.box.lengths[0]), DELTA_PHI)
            rows["LAMMPS abs 1e-13"].append((lm["wall_s"], lm["minimizations"], lm["iterations"], lm["phi_band"]))
        print(f"seed {seed}: " + "; ".join(f"{k} {v[-1][0]:.2f} s phi_band {v[-1][3]:.6f}" for k, v in rows.items()
                                           if v), flush=True)
    print(f"\n{a.dim}D N={a.n}, {a.packings} packings, O'Hern walk + {len(DELTA_PHI)} jumps (medians):")
    print(f"{'code / criterion':22} {'wall s':>8} {'minimizations':>14} {'FIRE it':>9}")
    for k, v in rows.items():
        if not v:
            print(f"{k:22} unavailable ({why_not})")
            continue
        o = np.array(v)
        print(f"{k:22} {np.median(o[:, 0]):8.2f} {np.median(o[:, 1]):14.0f} {np.median(o[:, 2]):9.0f}")
    if rows["LAMMPS abs 1e-13"]:
        lm = np.array(rows["LAMMPS abs 1e-13"])[:, 0]
        for k in ("jamrepro rel 1e-12", "jamrepro abs 1e-13"):
            ratio = lm / np.array(rows[k])[:, 0]
            print(f"LAMMPS / {k}: median {np.median(ratio):.2f}x (range {ratio.min():.2f}-{ratio.max():.2f})")


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    print(f"total {time.perf_counter() - t0:.0f} s")
