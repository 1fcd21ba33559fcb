"""What the sphere force kernel's time is made of, on band packings (issue 28, the lean kernel).

One O'Hern band packing per dimension (2D N = 1024 bidisperse, 3D N = 1024 monodisperse), taken
affinely to Delta phi = -1e-3 (no contact), +1e-4 and +1e-2 above its own phi_J, its forces
evaluated ``--reps`` times by

* ``one loop``: a single loop over the pairs (sigma_ij stored per pair), what the library ran
  before its three-pass kernel;
* ``library``: ``model.spheres.pair_energy_forces`` with the ``pair_terms`` FIRE gets: separations,
  then energies and |f|/r of every pair in a branch-free (vectorized) loop, then the sums over the
  contacts in pair order;

each on the workflow's 0.3-skin list and on the 0.02 shell FIRE sums over (``NeighborList.shell``).
Prints ns per particle-evaluation and per listed pair, and checks every variant gives the
library's bits.

    python benchmarks/kernel_variants.py [--reps 2000]
"""
from __future__ import annotations

import argparse
import time

import numba as nb
import numpy as np

from jamrepro.geometry.neighbors import pair_list
from jamrepro.model.potentials import pair_energy, pair_force
from jamrepro.model.spheres import energy_forces, pair_energy_forces, pair_terms, sphere_params
from jamrepro.protocols.ensembles import EnsembleSpec
from jamrepro.protocols.jamming import find_phi_c


@nb.njit(cache=True, error_model="numpy")
def forces_2d_sigma(x, L, sig_p, pi, pj, alpha, eps, f):
    """One loop over the pairs in 2D (unsheared cell), sigma per pair: the library before its three passes."""
    f[:] = 0.0
    Lx, Ly = L[0], L[1]
    iLx, iLy = 1.0 / Lx, 1.0 / Ly
    e = 0.0
    for k in range(pi.shape[0]):
        i = pi[k]
        j = pj[k]
        dy = x[j, 1] - x[i, 1]
        dy -= Ly * np.rint(dy * iLy)
        dx = x[j, 0] - x[i, 0]
        dx -= Lx * np.rint(dx * iLx)
        r2 = dx * dx + dy * dy
        sig = sig_p[k]
        if r2 >= sig * sig:
            continue
        r = np.sqrt(r2)
        delta = 1.0 - r / sig
        e += pair_energy(delta, alpha, eps, 0.0)
        fm = pair_force(delta, sig, alpha, eps, 0.0) / r
        f[i, 0] -= fm * dx
        f[i, 1] -= fm * dy
        f[j, 0] += fm * dx
        f[j, 1] += fm * dy
    return e


@nb.njit(cache=True, error_model="numpy")
def forces_3d_sigma(x, L, sig_p, pi, pj, alpha, eps, f):
    """One loop over the pairs in 3D (orthorhombic cell), sigma per pair."""
    f[:] = 0.0
    Lx, Ly, Lz = L[0], L[1], L[2]
    iLx, iLy, iLz = 1.0 / Lx, 1.0 / Ly, 1.0 / Lz
    e = 0.0
    for k in range(pi.shape[0]):
        i = pi[k]
        j = pj[k]
        dy = x[j, 1] - x[i, 1]
        dy -= Ly * np.rint(dy * iLy)
        dx = x[j, 0] - x[i, 0]
        dx -= Lx * np.rint(dx * iLx)
        dz = x[j, 2] - x[i, 2]
        dz -= Lz * np.rint(dz * iLz)
        r2 = dx * dx + dy * dy + dz * dz
        sig = sig_p[k]
        if r2 >= sig * sig:
            continue
        r = np.sqrt(r2)
        delta = 1.0 - r / sig
        e += pair_energy(delta, alpha, eps, 0.0)
        fm = pair_force(delta, sig, alpha, eps, 0.0) / r
        f[i, 0] -= fm * dx
        f[i, 1] -= fm * dy
        f[i, 2] -= fm * dz
        f[j, 0] += fm * dx
        f[j, 1] += fm * dy
        f[j, 2] += fm * dz
    return e


def timed(fns: dict, reps: int, rounds: int = 7) -> dict:
    """Seconds per call of each function: the best of ``rounds`` rounds of ``reps`` calls, the
    functions interleaved within each round (this machine's speed drifts by tens of per cent)."""
    best = {k: np.inf for k in fns}
    for fn in fns.values():
        fn()
    for _ in range(rounds):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            for _ in range(reps):
                fn()
            best[k] = min(best[k], (time.perf_counter() - t0) / reps)
    return best


def band(dim, n=1024, seed=0):
    spec = EnsembleSpec(n, dim, (seed,), protocol="phi_c")
    return find_phi_c(spec.start(seed), spec.phi_c_protocol, band=spec.energy_band, tol=spec.tol).result.packing


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=2000)
    ap.add_argument("--n", type=int, default=1024)
    a = ap.parse_args()
    for dim in (2, 3):
        p0 = band(dim, a.n)
        for dphi in (-1e-3, 1e-4, 1e-2):
            p = p0.scaled_to(p0.phi + dphi)
            prm = sphere_params(p)
            x = np.ascontiguousarray(p.positions)
            R = p.radii
            pi, pj = pair_list(x, p.box.lengths, 0.0, 2 * R.max() + 0.3, reach=R, skin=0.3)
            sig = R[pi] + R[pj]
            u = x[pj] - x[pi]
            d = np.sqrt(np.sum((u - p.box.lengths * np.rint(u / p.box.lengths)) ** 2, axis=1))
            near = d < sig + 0.02
            si, sj = pi[near], pj[near]
            f0, f = np.empty_like(x), np.empty_like(x)
            e0 = energy_forces(x, prm, pi, pj, f0)
            kern = forces_2d_sigma if dim == 2 else forces_3d_sigma
            L = p.box.lengths
            terms, shell_terms, sig_s = pair_terms(p, pi, pj), pair_terms(p, si, sj), sig[near].copy()
            variants = {
                "one loop, 0.3 list": (lambda: kern(x, L, sig, pi, pj, p.alpha, p.eps, f), pi.size),
                "library, 0.3 list": (lambda: pair_energy_forces(x, prm, pi, pj, *terms, f), pi.size),
                "one loop, 0.02 shell": (lambda: kern(x, L, sig_s, si, sj, p.alpha, p.eps, f), si.size),
                "library, 0.02 shell (FIRE)": (lambda: pair_energy_forces(x, prm, si, sj, *shell_terms, f), si.size),
            }
            print(f"{dim}D N = {a.n}, Delta phi = {dphi:+.0e}: {pi.size} pairs in the 0.3 list, {si.size} in the "
                  f"0.02 shell, {int(np.sum(d < sig))} contacts")
            base = None
            times = timed({k: v[0] for k, v in variants.items()}, a.reps // 7 + 1)
            for name, (fn, m) in variants.items():
                t = times[name]
                e = fn()
                same = e == e0 and np.array_equal(f, f0)
                base = base or t
                print(f"  {name:<28} {t * 1e9 / a.n:7.1f} ns/particle {t * 1e9 / m:6.2f} ns/pair  x{base / t:.2f}  "
                      f"{'same bits' if same else 'DIFFERENT BITS'}")


if __name__ == "__main__":
    main()
