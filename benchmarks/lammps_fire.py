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


class LammpsFire:
    """One LAMMPS instance holding a harmonic soft-sphere system: minimize, rescale, read back.

    Args:
        positions: (N, d) start in [0, L), d_small.
        diameters: (N,) particle diameters (at most two distinct values), d_small.
        box_length: the periodic square/cubic box edge L, d_small.
        dt: the initial FIRE step (LAMMPS ``timestep``), sqrt(m d_small^2 / eps).
    Use as a context manager (the instance is closed on exit).  ``minimize`` times the LAMMPS
    ``minimize`` command alone (setup excluded).
    """

    def __init__(self, positions: np.ndarray, diameters: np.ndarray, box_length: float, dt: float = 0.05):
        lammps = _load()
        n, d = positions.shape
        self.n, self.d, self.length = n, d, float(box_length)
        sizes = sorted(float(v) for v in set(np.round(diameters, 12)))
        kind = np.searchsorted(sizes, np.round(diameters, 12)) + 1
        self.lmp = lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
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
        self.volume0 = box_length ** d

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.lmp.close()

    def minimize(self, ftol: float = 1e-12, max_iter: int = 10_000_000) -> dict:
        """FIRE to max |F_component| < ftol; returns {"wall_s", "iterations", "fmax", "energy" (eps)}."""
        step0 = int(self.lmp.extract_global("ntimestep"))   # LAMMPS counts steps on across minimizations
        t0 = time.perf_counter()
        self.lmp.command(f"minimize 0.0 {ftol!r} {max_iter} {10 * max_iter}")
        wall = time.perf_counter() - t0
        f = np.array(self.lmp.numpy.extract_atom("f")[:self.n, :self.d])
        return {"wall_s": wall, "iterations": int(self.lmp.extract_global("ntimestep")) - step0,
                "fmax": float(np.sqrt((f * f).sum(axis=1)).max()), "energy": float(self.lmp.get_thermo("pe")) * self.n}

    def rescale(self, factor: float) -> None:
        """Affine rescaling of box and positions by ``factor`` (phi -> phi / factor^d)."""
        self.length = float(self.length * factor)
        axes = "x y z" if self.d == 3 else "x y"
        self.lmp.command("change_box all " + " ".join(f"{a} final 0 {self.length!r}" for a in axes.split())
                         + " remap units box")


def minimize_fire(positions: np.ndarray, diameters: np.ndarray, box_length: float, ftol: float = 1e-12,
                  max_iter: int = 10_000_000, dt: float = 0.05) -> dict:
    """LAMMPS FIRE from the given start to max |F_component| < ftol.

    Args:
        positions, diameters, box_length, dt: as :class:`LammpsFire`.
        ftol: force tolerance (eps/d_small), LAMMPS ``norm max``.
        max_iter: iteration limit.
    Returns: {"wall_s": minimization wall time (setup excluded), "iterations", "fmax" (largest
    per-particle force norm, eps/d_small), "energy" (eps)}.
    """
    with LammpsFire(positions, diameters, box_length, dt) as sim:
        return sim.minimize(ftol, max_iter)


def ohern_protocol(positions: np.ndarray, diameters: np.ndarray, box_length: float, delta_phi, ftol: float = 1e-13,
                   step: float = 1e-3, band=(1e-16, 2e-16), max_minimizations: int = 400) -> dict:
    """O'Hern's phi_c walk and direct jumps above it, with LAMMPS FIRE (the jamrepro protocol "ohern").

    From the start (below jamming), compress while E/N <= band[0] and decompress while E/N >=
    band[1] in steps of ``step`` halved at every reversal, each minimized from the previous
    state; then the band state is affinely compressed to phi_band + Delta phi for each Delta phi
    (each from the band state, a fresh instance) and minimized.

    Args: positions, diameters, box_length: the start; delta_phi: the jumps (1); ftol: as
    :func:`minimize_fire`; step: the first phi step; band: O'Hern's E/N band (eps);
    max_minimizations: limit of the walk.
    Returns: {"wall_s" (minimizations only), "walk_s", "minimizations", "iterations", "phi_band"}.
    """
    n, d = positions.shape
    phi0 = float(np.sum(np.pi * (0.5 * diameters) ** 2) if d == 2 else np.sum(np.pi / 6 * diameters ** 3)) \
        / box_length ** d
    with LammpsFire(positions, diameters, box_length) as sim:
        r = sim.minimize(ftol)
        wall, its, count = r["wall_s"], r["iterations"], 1
        phi, direction = phi0, 0
        while not band[0] < r["energy"] / n < band[1]:
            if count >= max_minimizations:
                raise RuntimeError(f"LAMMPS O'Hern walk: no band state after {count} minimizations")
            want = 1 if r["energy"] / n <= band[0] else -1
            if direction and want != direction:
                step *= 0.5
            direction = want
            new = phi + want * step
            sim.rescale((phi / new) ** (1.0 / d))
            phi = new
            r = sim.minimize(ftol)
            wall, its, count = wall + r["wall_s"], its + r["iterations"], count + 1
        walk = wall
        x = np.array(sim.lmp.numpy.extract_atom("x")[:n, :d]) % sim.length
        length = sim.length
    for dphi in delta_phi:
        with LammpsFire(x, diameters, length) as sim:
            sim.rescale((phi / (phi + dphi)) ** (1.0 / d))
            r = sim.minimize(ftol)
            wall, its, count = wall + r["wall_s"], its + r["iterations"], count + 1
    return {"wall_s": wall, "walk_s": walk, "minimizations": count, "iterations": its, "phi_band": phi}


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
