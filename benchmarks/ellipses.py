"""Cost of soft ellipses (issue 15): ns per pair evaluation, one packing to its force-and-torque
target, and its 3N x 3N dense diagonalization, beside the disc code on the same centres.

    python benchmarks/ellipses.py [--n 1024] [--aspect-excess 0.2] [--phi 0.90] [--seed 0]

* pair evaluation: the energy/force/torque kernel over a pair list of a random state at ``phi``
  (Perram–Wertheim solve per overlapping pair; pairs beyond their bounding circles are skipped),
  ns per candidate pair and per overlapping pair, best of 20 calls at the same coordinates (each
  pair's warm-started lambda* is then already exact: a lower bound), and the mean over 20 calls along
  a walk of small random steps (1e-3 d_small, 1e-3 rad per call, as a FIRE trajectory moves, so
  lambda* must be re-solved from the previous call's value); the disc kernel on the same centres and
  minor axes for comparison;
* one packing: a quench from uniformly random centres and orientations at ``phi`` (above the
  ellipses' phi_J ~ 0.88 at aspect 1.2) to relative residual 1e-12 or its float64 floor (FIRE with
  rotations, then the Newton polish on the complex-step Hessian); wall time and iterations, numba
  compilation excluded (a warm-up call on a small state first);
* its dynamical matrix (3N' x 3N', rotations per unit l theta) by dense ``eigh``.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def best_time(fn, repeat=20):
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1024)
    ap.add_argument("--aspect-excess", type=float, default=0.2)
    ap.add_argument("--phi", type=float, default=0.90)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)

    from jamrepro.geometry.contacts import find_contacts
    from jamrepro.geometry.neighbors import NeighborList
    from jamrepro.model.ellipses import ELLIPSES, random_ellipses
    from jamrepro.model.packing import Packing
    from jamrepro.model.spheres import SPHERES
    from jamrepro.observables.modes import vibrational_modes
    from jamrepro.solvers.minimize import minimize

    minimize(random_ellipses(16, a.phi, a.aspect_excess, 99), tol=1e-12, raise_on_fail=False)   # compile

    p = random_ellipses(a.n, a.phi, a.aspect_excess, a.seed)
    q = ELLIPSES.coordinates(p)
    nl = NeighborList(ELLIPSES.cutoff(p), 0.3, ELLIPSES.reach(p))
    pi, pj = nl.build(p.positions, p.box.lengths, p.box.tilt)
    args = ELLIPSES.kernel_args(p, pi, pj)
    g = np.empty_like(q)
    t_e = best_time(lambda: ELLIPSES.force_kernel(q, args, g))
    n_over = find_contacts(ELLIPSES, p, q, pi, pj).size
    rng = np.random.default_rng(a.seed + 1)
    walk = np.cumsum(1e-3 * rng.standard_normal((20, q.size)), axis=0) + q
    ELLIPSES.force_kernel(q, args, g)
    t = time.perf_counter()
    for qk in walk:
        ELLIPSES.force_kernel(qk, args, g)
    t_walk = (time.perf_counter() - t) / len(walk)
    disc = Packing(p.positions, p.minor, p.box)
    nd = NeighborList(SPHERES.cutoff(disc), 0.3, SPHERES.reach(disc))
    di, dj = nd.build(disc.positions, disc.box.lengths, disc.box.tilt)
    dargs = SPHERES.kernel_args(disc, di, dj)
    xd = disc.positions.ravel().copy()
    gd = np.empty_like(xd)
    t_d = best_time(lambda: SPHERES.force_kernel(xd, dargs, gd))
    print(f"pair evaluation, N = {a.n}, aspect 1 + {a.aspect_excess}, phi = {a.phi}:")
    print(f"  ellipses: {t_e * 1e3:.3f} ms per call, {t_e / pi.size * 1e9:.0f} ns per candidate pair "
          f"({pi.size}), {t_e / max(n_over, 1) * 1e9:.0f} ns per overlapping pair ({n_over}) at fixed coordinates; "
          f"along a walk of small steps: {t_walk / pi.size * 1e9:.0f} ns per candidate pair, "
          f"{t_walk / max(n_over, 1) * 1e9:.0f} ns per overlapping pair")
    print(f"  discs (radius b, same centres): {t_d * 1e3:.3f} ms per call, {t_d / di.size * 1e9:.0f} ns per "
          f"candidate pair ({di.size}); ellipses / discs per call: {t_e / t_d:.1f}x")

    t = time.perf_counter()
    r = minimize(p, tol=1e-12)
    wall = time.perf_counter() - t
    print(f"one packing (quench at phi = {a.phi}): {wall:.1f} s, {r.fire_steps} FIRE steps, {r.newton_steps} "
          f"Newton steps, {r.list_builds} list builds; residual {r.residual:.2e} (target {r.target:.1e}, "
          f"floor {r.floor:.1e}), E/N = {r.energy / a.n:.3e}")
    t = time.perf_counter()
    m = vibrational_modes(r.packing)
    t_eig = time.perf_counter() - t
    print(f"dense eigh of the {3 * m.n_backbone} x {3 * m.n_backbone} dynamical matrix (with its assembly): "
          f"{t_eig:.1f} s; {m.n_zero} zero modes, lowest omega {m.omega[0]:.3e}, mean rotational weight of the "
          f"lowest 5 %: {np.mean(m.rotational_weight[:max(1, m.omega.size // 20)]):.2f}")


if __name__ == "__main__":
    main()
