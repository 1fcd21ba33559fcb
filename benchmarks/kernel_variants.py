"""What the sphere force kernel's time is made of, on band packings (issue 28, the lean kernel).

One O'Hern band packing per dimension (2D N = 1024 bidisperse, 3D N = 1024 monodisperse), its
forces evaluated ``--reps`` times by the library kernel (the pair law's constants folded) on the
workflow's 0.3-skin list, by the same loops with the law at run time (the kernel before issue 28),
and by variants that keep every bit of the forces:

* ``int32``: the pair indices as int32;
* ``sigma``: sigma_ij = R_i + R_j stored per pair at the list build (the same sum, once);
* ``shell``: the pairs of the 0.3 list closer than sigma_ij + 0.02 only (a tight list refreshed
  from the wide one; pairs that cannot touch contribute nothing, so the interacting pairs are
  summed in the same order).

Prints ns per particle-evaluation and per listed pair, and checks that every variant gives the
library's forces to the bit.

    python benchmarks/kernel_variants.py [--reps 2000]
"""
from __future__ import annotations

import argparse
import time

import numba as nb
import numpy as np

from jamrepro.geometry.neighbors import pair_list
from jamrepro.model.potentials import pair_energy, pair_force
from jamrepro.model.spheres import _energy_forces_2d, _energy_forces_3d, energy_forces, sphere_params
from jamrepro.protocols.ensembles import EnsembleSpec
from jamrepro.protocols.jamming import find_phi_c


@nb.njit(cache=True, error_model="numpy")
def forces_2d_sigma(x, L, sig_p, pi, pj, alpha, eps, f):
    """The library's 2D loop (unsheared cell) with sigma per pair."""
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
    """The library's 3D loop (orthorhombic cell) with sigma per pair."""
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


@nb.njit(cache=True, error_model="numpy")
def forces_unfolded(x, prm, pi, pj, f):
    """The library's loops with the law's parameters as run-time values (before issue 28)."""
    f[:] = 0.0
    if x.shape[1] == 2:
        return _energy_forces_2d(x, prm.R, prm.L, prm.tilt[0], pi, pj, prm.alpha, prm.eps, prm.dreg, f)
    return _energy_forces_3d(x, prm.R, prm.L, prm.tilt, pi, pj, prm.alpha, prm.eps, prm.dreg, f)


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
        p = band(dim, a.n)
        prm = sphere_params(p)
        x = np.ascontiguousarray(p.positions)
        R = p.radii
        pi, pj = pair_list(x, p.box.lengths, 0.0, 2 * R.max() + 0.3, reach=R, skin=0.3)
        sig = R[pi] + R[pj]
        d = np.sqrt(np.sum((x[pj] - x[pi] - p.box.lengths * np.rint((x[pj] - x[pi]) / p.box.lengths)) ** 2, axis=1))
        near = d < sig + 0.02
        si, sj = pi[near], pj[near]
        sig_s = np.ascontiguousarray(sig[near])
        f0, f = np.empty_like(x), np.empty_like(x)
        e0 = energy_forces(x, prm, pi, pj, f0)
        kern = forces_2d_sigma if dim == 2 else forces_3d_sigma
        pi32, pj32, si32, sj32 = (v.astype(np.int32) for v in (pi, pj, si, sj))
        variants = {
            "law at run time (before)": (lambda: forces_unfolded(x, prm, pi, pj, f), pi.size),
            "library (law folded)": (lambda: energy_forces(x, prm, pi, pj, f), pi.size),
            "int32 pairs": (lambda: energy_forces(x, prm, pi32, pj32, f), pi.size),
            "sigma per pair": (lambda: kern(x, p.box.lengths, sig, pi, pj, p.alpha, p.eps, f), pi.size),
            "shell 0.02 (library loop)": (lambda: energy_forces(x, prm, si, sj, f), si.size),
            "shell 0.02 + sigma + int32": (lambda: kern(x, p.box.lengths, sig_s, si32, sj32, p.alpha, p.eps, f),
                                           si.size),
        }
        print(f"{dim}D N = {a.n}: {pi.size} pairs in the 0.3 list ({pi.size / a.n:.2f} per particle), {si.size} in the "
              f"0.02 shell, {int(np.sum(d < sig))} contacts")
        base = None
        times = timed({k: v[0] for k, v in variants.items()}, a.reps // 7 + 1)
        for name, (fn, m) in variants.items():
            t = times[name]
            e = fn()
            same = e == e0 and np.array_equal(f, f0)
            base = base or t
            print(f"  {name:<30} {t * 1e9 / a.n:7.1f} ns/particle {t * 1e9 / m:6.2f} ns/pair  x{base / t:.2f}  "
                  f"{'same bits' if same else 'DIFFERENT BITS'}")


if __name__ == "__main__":
    main()
