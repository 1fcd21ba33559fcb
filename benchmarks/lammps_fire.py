"""LAMMPS FIRE on the same harmonic soft-sphere starts, timed in the same process tree as jamrepro.

Needs the optional ``bench`` extra (``pip install -e '.[bench]'``: the pip ``lammps`` package and
the MPI library it links to).  ``pair_style harmonic/cut`` is E = k (r_c - r)^2 for r < r_c; with
r_c = sigma_ij and k = eps / (2 sigma_ij^2) it is jamrepro's V = (eps/2)(1 - r/sigma_ij)^2.
``min_style fire`` with ``min_modify norm max`` stops when the largest force component falls
below ftol (LAMMPS's criterion; jamrepro's absolute criterion uses the per-particle norm, at most
sqrt(d) larger).

    python benchmarks/lammps_fire.py            # times every anchor start, best of 3
"""
from __future__ import annotations

import ctypes
import os
import sys
import time
from pathlib import Path

import numpy as np

ANCHORS = Path(__file__).resolve().parents[1].parent / "shared" / "anchors"


def available() -> str | None:
    """None when LAMMPS with harmonic/cut can be started here, else the reason it cannot."""
    try:
        _load()
    except (ImportError, OSError) as err:
        return f"{type(err).__name__}: {err}"
    return None


def _load():
    # the pip mpich package puts libmpi into <prefix>/lib, outside the loader's path: load it first
    for name in ("libmpi.so.12", "libmpi.so"):
        lib = Path(sys.prefix) / "lib" / name
        if lib.exists():
            ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
            break
    import lammps
    return lammps


def minimize_fire(positions: np.ndarray, diameters: np.ndarray, box_length: float, ftol: float = 1e-12,
                  max_iter: int = 10_000_000, dt: float = 0.05) -> dict:
    """LAMMPS FIRE from the given start to max |F_component| < ftol.

    Args:
        positions: (N, d) start in [0, L), d_small.
        diameters: (N,) particle diameters (at most two distinct values), d_small.
        box_length: the periodic square/cubic box edge L, d_small.
        ftol: force tolerance (eps/d_small), LAMMPS ``norm max``.
        max_iter: iteration limit.
        dt: the initial FIRE step (LAMMPS ``timestep``), sqrt(m d_small^2 / eps).
    Returns: {"wall_s": minimization wall time (setup excluded), "iterations", "fmax" (largest
    per-particle force norm, eps/d_small), "energy" (eps)}.
    """
    lammps = _load()
    n, d = positions.shape
    sizes = sorted(float(v) for v in set(np.round(diameters, 12)))
    kind = np.searchsorted(sizes, np.round(diameters, 12)) + 1
    lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    try:
        zhi = box_length if d == 3 else 0.5
        zlo = 0.0 if d == 3 else -0.5
        cmds = [f"dimension {d}", "units lj", "atom_style atomic", "atom_modify map array sort 0 0",
                "boundary p p p", f"region box block 0 {box_length!r} 0 {box_length!r} {zlo} {zhi}",
                f"create_box {len(sizes)} box"]
        lmp.commands_list(cmds)
        x = np.zeros((n, 3))
        x[:, :d] = positions
        lmp.create_atoms(n, list(range(1, n + 1)), kind.tolist(), x.ravel().tolist())
        cmds = ["mass * 1.0", "pair_style harmonic/cut", "neighbor 0.3 bin", "neigh_modify delay 0 every 1 check yes"]
        for a in range(len(sizes)):
            for b in range(a, len(sizes)):
                sigma = 0.5 * (sizes[a] + sizes[b])
                cmds.append(f"pair_coeff {a + 1} {b + 1} {1.0 / (2 * sigma * sigma)!r} {sigma!r}")
        if d == 2:
            cmds.append("fix twod all enforce2d")
        # FIRE 2.0 with LAMMPS's defaults (Guénolé 2020: tmax 10, tmin 0.02, delay 20, ...) and
        # jamrepro's initial step dt = 0.05 (LAMMPS's lj default 0.005 needs ~6x the iterations)
        cmds += [f"timestep {dt!r}", "min_style fire", "min_modify norm max", "thermo_style custom step pe fnorm fmax"]
        lmp.commands_list(cmds)
        t0 = time.perf_counter()
        lmp.command(f"minimize 0.0 {ftol!r} {max_iter} {10 * max_iter}")
        wall = time.perf_counter() - t0
        f = np.array(lmp.numpy.extract_atom("f")[:n, :d])
        return {"wall_s": wall, "iterations": int(lmp.get_thermo("step")),
                "fmax": float(np.sqrt((f * f).sum(axis=1)).max()), "energy": float(lmp.get_thermo("pe")) * n}
    finally:
        lmp.close()


def anchor(name: str):
    z = np.load(ANCHORS / f"{name}.npz")
    return np.array(z["positions"], float), np.array(z["diameters"], float), float(z["box_length"])


if __name__ == "__main__":
    reason = available()
    if reason:
        sys.exit(f"LAMMPS unavailable ({reason}); install the bench extra: pip install -e '.[bench]'")
    for f in sorted(ANCHORS.glob("ic_*.npz")):
        if "0.6500" in f.stem and f.stem.startswith("ic_2d"):
            continue            # 2D phi = 0.65 is far below jamming: no overlaps to relax
        runs = [minimize_fire(*anchor(f.stem)) for _ in range(3)]
        best = min(runs, key=lambda r: r["wall_s"])
        print(f"{f.stem:24} {best['wall_s']:7.3f} s {best['iterations']:8d} it fmax {best['fmax']:.2e} "
              f"({os.cpu_count()} cores visible, 1 used)")
