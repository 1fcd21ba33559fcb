"""Unjamming per Delta phi rung: FIRE straight after the affine jump against steepest descent first.

Each seed's O'Hern band packing is compressed affinely to every rung of the dz_sqrt ladder and
relaxed twice: FIRE + Newton from rest (as before issue 27), and steepest descent until the
contact network stops changing, then FIRE + Newton (``minimize(descent_first=True)``).  Prints the
fraction of seeds that end unjammed (or unconverged) per rung, the CPU per relaxation, and z at
each rung for both (a protocol change moves every seed: the two are compared as distributions).

    python benchmarks/unjamming.py [--dim 2] [--n 256] [--seeds 32]
"""
import argparse
import time

import numpy as np

from jamrepro.observables.contacts import contact_network
from jamrepro.protocols.ensembles import EnsembleSpec
from jamrepro.protocols.jamming import compress_packing, find_phi_c

LADDER = (1e-6, 1e-5, 1e-4, 3e-4, 1e-3, 2e-3, 5e-3, 1e-2, 3e-2, 1e-1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dim", type=int, default=2)
    ap.add_argument("--n", type=int, default=256)
    ap.add_argument("--seeds", type=int, default=32)
    ap.add_argument("--alpha", type=float, default=2.0)
    a = ap.parse_args()
    out = {v: {r: [] for r in LADDER} for v in (False, True)}
    zs = {v: {r: [] for r in LADDER} for v in (False, True)}
    cpu = {False: 0.0, True: 0.0}
    for seed in range(a.seeds):
        spec = EnsembleSpec(a.n, a.dim, (seed,), protocol="phi_c", alpha=a.alpha)
        jam = find_phi_c(spec.start(seed), spec.phi_c_protocol, band=spec.energy_band, tol=1e-12)
        for r in LADDER:
            for v in (False, True):
                t0 = time.process_time()
                res = compress_packing(jam.result.packing, jam.phi_c, r, tol=1e-12, raise_on_fail=False,
                                       descent_first=v)
                cpu[v] += time.process_time() - t0
                ok = res.jammed and res.converged
                out[v][r].append(not ok)
                if ok:
                    zs[v][r].append(contact_network(res.packing).z)
    print(f"{a.dim}D N = {a.n}, alpha = {a.alpha:g}, {a.seeds} seeds; fraction unjammed or unconverged per rung")
    print(f"{'Delta phi':>10} {'FIRE':>8} {'descent':>8} {'<z> FIRE':>10} {'<z> desc':>10}")
    for r in LADDER:
        print(f"{r:10.0e} {np.mean(out[False][r]):8.3f} {np.mean(out[True][r]):8.3f} "
              f"{np.mean(zs[False][r]) if zs[False][r] else np.nan:10.4f} "
              f"{np.mean(zs[True][r]) if zs[True][r] else np.nan:10.4f}")
    n_rel = a.seeds * len(LADDER)
    print(f"CPU per relaxation: FIRE {cpu[False] / n_rel:.3f} s, descent first {cpu[True] / n_rel:.3f} s")


if __name__ == "__main__":
    main()
