"""CPU of whole O'Hern phi_c walks, the library as it is against a variant of it, interleaved.

A walk is one packing of the workflow's phi_c ensembles (``EnsembleSpec(..., protocol="phi_c")``:
the start, the walk to the energy band); each variant runs the same seeds in turn, round after
round (this machine's speed drifts by tens of per cent), and the best round per seed counts.
Printed per (dim, N): seconds per walk, FIRE steps, ns per particle-iteration, and whether the
variants gave the same bits (phi_c, the band packing's positions).

Variants (``--variant``): ``shell`` (the FIRE shell list of ``solvers.minimize``, on against off).

    python benchmarks/walk_time.py [--dims 2 3] [--n 1024] [--seeds 0 1] [--rounds 3]
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from jamrepro.protocols.ensembles import EnsembleSpec  # noqa: E402
from jamrepro.protocols.jamming import find_phi_c  # noqa: E402
from jamrepro.solvers import minimize as mz  # noqa: E402

SHELL_WIDTH = mz.SHELL_WIDTH
VARIANTS = {"shell": {"on": lambda: setattr(mz, "SHELL_WIDTH", SHELL_WIDTH), "off": lambda: setattr(mz, "SHELL_WIDTH", np.inf)}}


def walk(dim, n, seed, alpha):
    spec = EnsembleSpec(n, dim, (seed,), protocol="phi_c", alpha=alpha)
    t0 = time.process_time()
    r = find_phi_c(spec.start(seed), spec.phi_c_protocol, band=spec.energy_band, tol=spec.tol)
    return time.process_time() - t0, r


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dims", type=int, nargs="+", default=[2, 3])
    ap.add_argument("--n", type=int, nargs="+", default=[1024])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    ap.add_argument("--alpha", type=float, default=2.0)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--variant", choices=sorted(VARIANTS), default="shell")
    a = ap.parse_args()
    setters = VARIANTS[a.variant]
    for dim in a.dims:
        for n in a.n:
            for s in setters.values():   # compile or load every kernel first
                s()
                walk(dim, 16 if dim == 2 else 32, 0, a.alpha)
            best, res = {}, {}
            for _ in range(a.rounds):
                for name, s in setters.items():
                    s()
                    for seed in a.seeds:
                        t, r = walk(dim, n, seed, a.alpha)
                        best[name, seed] = min(best.get((name, seed), np.inf), t)
                        res[name, seed] = r
            setters["on"]()
            for seed in a.seeds:
                r0 = res["on", seed]
                same = all(res[k, seed].phi_c == r0.phi_c and np.array_equal(
                    res[k, seed].result.packing.positions, r0.result.packing.positions) for k in setters)
                line = [f"{dim}D N = {n} alpha = {a.alpha:g} seed {seed}:"]
                for name in setters:
                    r = res[name, seed]
                    steps = r.fire_steps
                    line.append(f"{name} {best[name, seed]:.2f} s ({steps} FIRE steps, "
                                f"{best[name, seed] / steps / n * 1e9:.1f} ns/particle-iteration)")
                t_on, t_off = best["on", seed], best["off", seed]
                line.append(f"x{t_off / t_on:.2f}; {'same bits' if same else 'DIFFERENT BITS'}")
                print(" ".join(line), flush=True)


if __name__ == "__main__":
    main()
