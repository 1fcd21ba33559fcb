"""Cost of one static frictional packing (issue 16): 2D N = 1024, mu = 1, P = 1e-4, by the
``frictional_compression`` protocol (``protocols.frictional``): quasi-static compression from a
dilute random state (phi = 0.70) in affine steps with FIRE-damped relaxation of translations,
rotations and tangential springs at fixed box, until static within 5 % of the target pressure.

    python benchmarks/friction.py [--n 1024] [--mu 1] [--pressure 1e-4] [--alpha 2.5 2.0] [--seed 0]

Reports per normal law: wall time (one core; numba compilation excluded by a warm-up on N = 32),
relaxations, FIRE steps, us per FIRE step, and every static criterion (max |F| and max |T|/R over
<f_n> against 1e-10 or 10x the float64 floor, KE per particle against 1e-24, the Coulomb cones),
and the packing's z, n_m and phi.  Target: under 60 s.

The issue's reference point: LAMMPS ``pair_style granular`` with history and a Berendsen barostat on
the same system (2D N = 1024, mu = 1, P = 1e-4) was not static after 420 s and 2.2 million steps
(the barostat keeps compressing a frictional packing: methods note A1).  That run is not repeated
here (the pip ``lammps`` package would need a quasi-static box-rescaling protocol of its own to be a
like-for-like comparison).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main(argv=None):
    import numba
    numba.set_num_threads(1)
    from jamrepro.observables.friction import frictional_network
    from jamrepro.protocols.frictional import compress_to_pressures

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1024)
    ap.add_argument("--mu", type=float, default=1.0)
    ap.add_argument("--pressure", type=float, default=1e-4)
    ap.add_argument("--alpha", type=float, nargs="+", default=[2.5, 2.0])
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    for alpha in a.alpha:
        compress_to_pressures(32, a.mu, [a.pressure], seed=99, alpha=alpha)          # compile
        t = time.perf_counter()
        (rec,) = compress_to_pressures(a.n, a.mu, [a.pressure], seed=a.seed, alpha=alpha)
        wall = time.perf_counter() - t
        s = rec.static
        net = frictional_network(rec.packing)
        print(f"alpha = {alpha:g} (N = {a.n}, mu = {a.mu:g}, target P = {a.pressure:g}): {wall:.1f} s, "
              f"{rec.trials} relaxations, {rec.fire_steps} FIRE steps ({1e6 * wall / max(rec.fire_steps, 1):.1f} us "
              f"per step with the walk's overhead); P = {rec.pressure:.4g} (reached {rec.reached}); static {s.static}: "
              f"max|F|/<f_n> {s.force:.2e}, max|T|/(R<f_n>) {s.torque:.2e} (target {s.target:.2e}), KE/N "
              f"{s.kinetic:.1e}, cone {s.cone:+.1e}; z = {net.z:.4f}, n_m = {net.n_m:.4f}, "
              f"phi = {rec.packing.phi:.4f}", flush=True)


if __name__ == "__main__":
    main()
