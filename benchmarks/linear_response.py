"""Linear-response benchmark: dynamical matrix + full diagonalization (DOS) and one moduli solve.

    python benchmarks/linear_response.py

Packings are the shared anchor starts (../shared/anchors), minimized to relative residual 1e-12
(3D N = 1000 at phi = 0.65; 2D N = 1024 at phi = 0.86), and periodic tilings of the 2D one
(2 x 1 and 2 x 2 copies: N = 2048 and 4096, still exact minima).  Every case runs in a fresh
process so the peak resident memory (ru_maxrss) is that case's own.  Prints a table, and the
growth exponent of each cost with N.
"""
from __future__ import annotations

import multiprocessing as mp
import resource
import time
from pathlib import Path

import numpy as np

ANCHORS = Path(__file__).resolve().parents[1].parent / "shared" / "anchors"


def _packing(name: str, tiles=(1, 1)):
    from jamrepro import Box, Packing
    from jamrepro.solvers.minimize import minimize
    z = np.load(ANCHORS / f"{name}.npz")
    d = z["positions"].shape[1]
    p = minimize(Packing(z["positions"], z["diameters"] / 2, Box.cubic(float(z["box_length"]), d))).packing
    if tiles == (1, 1):
        return p
    L = p.box.lengths
    x0 = p.box.wrap(p.positions)
    xs = [x0 + np.array([i * L[0], j * L[1]]) for i in range(tiles[0]) for j in range(tiles[1])]
    return Packing(np.vstack(xs), np.tile(p.radii, tiles[0] * tiles[1]),
                   Box(L * np.array(tiles, float)), p.alpha)


def _case(kind, name, tiles, q):
    try:
        _measure(kind, name, tiles, q)
    except Exception as err:          # report, do not hang the parent
        q.put(dict(kind=kind, N=0, d=0, dof=0, assembly=float("nan"), solve=float("nan"), peak_mb=float("nan"),
                   over_base_mb=float("nan"), what=f"failed: {err}"))


def _measure(kind, name, tiles, q):
    from jamrepro.observables.contacts import contact_network
    from jamrepro.observables.hessian import dynamical_matrix
    from jamrepro.observables.moduli import elastic_moduli, strain_responses
    from jamrepro.observables.modes import vibrational_modes
    p = _packing(name, tiles)
    # warm the kernels on the same packing, then time
    net = contact_network(p)
    dynamical_matrix(p, net)
    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    t0 = time.perf_counter()
    net = contact_network(p)
    H = dynamical_matrix(p, net)
    t_asm = time.perf_counter() - t0
    row = dict(kind=kind, N=p.n, d=p.dim, dof=H.shape[0], assembly=t_asm)
    if kind == "dos":
        t0 = time.perf_counter()
        m = vibrational_modes(p, net)
        row["solve"] = time.perf_counter() - t0
        row["what"] = f"dense eigh, all {m.omega.size} modes"
    elif kind == "dos_low":
        t0 = time.perf_counter()
        m = vibrational_modes(p, net, n_low=100)
        row["solve"] = time.perf_counter() - t0
        row["what"] = "sparse shift-invert eigsh, 100 lowest modes"
    else:
        t0 = time.perf_counter()
        resp = strain_responses(p, net=net)
        elastic_moduli(p, net, resp)
        row["solve"] = time.perf_counter() - t0
        row["what"] = f"LU + {len(resp)} strain solves"
    row["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    row["over_base_mb"] = row["peak_mb"] - base
    q.put(row)


def run(kind, name, tiles=(1, 1)):
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    pr = ctx.Process(target=_case, args=(kind, name, tiles, q))
    pr.start()
    row = q.get()
    pr.join()
    return row


def main():
    cases = [("dos", "ic_2d_N1024_phi0.8600", (1, 1)), ("dos", "ic_2d_N1024_phi0.8600", (2, 1)),
             ("dos", "ic_3d_N1000_phi0.6500", (1, 1)), ("dos_low", "ic_3d_N1000_phi0.6500", (1, 1)),
             ("dos_low", "ic_2d_N1024_phi0.8600", (2, 2)),
             ("moduli", "ic_2d_N1024_phi0.8600", (1, 1)), ("moduli", "ic_2d_N1024_phi0.8600", (2, 1)),
             ("moduli", "ic_2d_N1024_phi0.8600", (2, 2)), ("moduli", "ic_3d_N1000_phi0.6500", (1, 1))]
    rows = [run(*c) for c in cases]
    print(f"{'task':8s} {'N':>6s} {'d':>2s} {'dN':>6s} {'assembly s':>11s} {'solve s':>9s} {'peak MB':>8s} "
          f"{'over base':>9s}  what")
    for r in rows:
        print(f"{r['kind']:8s} {r['N']:6d} {r['d']:2d} {r['dof']:6d} {r['assembly']:11.4f} {r['solve']:9.3f} "
              f"{r['peak_mb']:8.0f} {r['over_base_mb']:9.0f}  {r['what']}")
    for kind in ("dos", "moduli", "dos_low"):
        two = [r for r in rows if r["kind"] == kind and r["d"] == 2]
        if len(two) >= 2:
            n = np.log([r["dof"] for r in two])
            print(f"{kind}: solve time grows as N^{np.polyfit(n, np.log([r['solve'] for r in two]), 1)[0]:.2f}, "
                  f"assembly as N^{np.polyfit(n, np.log([r['assembly'] for r in two]), 1)[0]:.2f} (2D, N = "
                  f"{', '.join(str(r['N']) for r in two)})")


if __name__ == "__main__":
    main()
