"""Command line: make one packing (a phi_c search, then compressions) or an ensemble of them.

    jamrepro pack --dim 2 --n 256 --delta-phi 1e-6 1e-2 --seed 1            # a table on stdout
    jamrepro pack --dim 3 --n 128 --delta-phi 1e-4 --format json --output p.json
    jamrepro ensemble --dim 3 --n 128 --seeds 0:4 --delta-phi 1e-2 1e-4 --output results/e.nc

Every argument is checked before any computation; a bad one ends the program with one line
on stderr and exit status 2.
"""
from __future__ import annotations

import argparse
import json
import logging
import math
import os
import sys
from pathlib import Path

FORMATS = ("table", "json", "netcdf")


def _nonnegative_int(text: str) -> int:
    v = int(text)
    if v < 0:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {text}")
    return v


def _delta_phi(text: str) -> float:
    v = float(text)
    if not (math.isfinite(v) and 0.0 < v < 1.0):
        raise argparse.ArgumentTypeError(f"must lie in (0, 1), got {text}")
    return v


def _seeds(text: str) -> range:
    a, sep, b = text.partition(":")
    try:
        lo = int(a)
        hi = int(b) if sep else lo + 1
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a:b (0 <= a < b) or one seed, got {text!r}") from None
    if not 0 <= lo < hi:
        raise argparse.ArgumentTypeError(f"must be a:b with 0 <= a < b, got {text!r}")
    return range(lo, hi)


def minimum_n(dim: int, size_distribution: str | None, phi_max: float) -> int:
    """The smallest N whose square/cubic box at packing fraction ``phi_max`` still holds two of the
    largest diameters (what a Packing requires).

    Args: dim; size_distribution (default by dimension); phi_max, the densest state made.
    """
    from .model import particles
    n = 2
    while True:
        r = particles.radii(n, size_distribution or particles.default_size_distribution(dim))
        if (particles.sphere_volume(r, dim).sum() / phi_max) ** (1 / dim) >= 4 * r.max():
            return n
        n += 1


def parser() -> argparse.ArgumentParser:
    """The argument parser (help texts give defaults, ranges and choices)."""
    from . import __version__
    ap = argparse.ArgumentParser(prog="jamrepro", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--version", action="version", version=f"jamrepro {__version__}")
    sub = ap.add_subparsers(dest="cmd", required=True)
    for name, what in (("pack", "one packing"), ("ensemble", "an ensemble of packings")):
        s = sub.add_parser(name, help=f"make {what}", formatter_class=argparse.ArgumentDefaultsHelpFormatter)
        s.add_argument("--dim", type=int, default=2, choices=(2, 3), help="spatial dimension")
        s.add_argument("--n", type=int, default=256,
                       help="number of particles (at least what the box needs for two largest diameters)")
        s.add_argument("--alpha", type=float, default=2.0, help="pair-law exponent, > 1 (2 harmonic, 2.5 Hertz)")
        s.add_argument("--size-distribution", default=None, choices=("bidisperse", "monodisperse"),
                       help="default: 2D bidisperse 1:1.4, 3D monodisperse")
        s.add_argument("--delta-phi", type=_delta_phi, nargs="+", default=[1e-6],
                       help="excess packing fractions above phi_c, each in (0, 1)")
        s.add_argument("--tol", type=float, default=1e-12, help="force-residual target, in (0, 1e-3]")
        s.add_argument("--protocol", default="ohern", choices=("ohern", "quench_decompress"),
                       help="phi_c protocol: O'Hern's walk from below jamming (default) or the quench-decompress search")
        s.add_argument("--progress", action=argparse.BooleanOptionalAction, default=sys.stderr.isatty(),
                       help="progress bar on stderr (default: when stderr is a terminal)")
    pack, ens = sub.choices["pack"], sub.choices["ensemble"]
    pack.add_argument("--seed", type=_nonnegative_int, default=0, help="random seed, >= 0")
    pack.add_argument("--format", choices=FORMATS, default="table", help="output format")
    pack.add_argument("--output", default=None, help="output file (default: stdout; netcdf needs a file)")
    ens.add_argument("--seeds", type=_seeds, default=range(0, 4), help="seed range a:b (0 <= a < b) or one seed")
    ens.add_argument("-o", "--output", required=True, help="netCDF file to write")
    return ap


def _check(ap: argparse.ArgumentParser, a) -> None:
    """Cross-argument checks, before any computation (ap.error: one line, exit status 2)."""
    from .analysis.published import published
    from .model.particles import default_phi_start
    from .protocols.jamming import PHI_CEILING
    if not (math.isfinite(a.alpha) and a.alpha > 1.0):
        ap.error(f"argument --alpha: must be > 1, got {a.alpha}")
    if not (math.isfinite(a.tol) and 0.0 < a.tol <= 1e-3):
        ap.error(f"argument --tol: must lie in (0, 1e-3], got {a.tol}")
    # the densest state a run can make: the phi_c search's ceiling, or phi* + the largest Delta phi
    phi_star = published(f"phi_star_{a.dim}d").value
    phi_max = max(default_phi_start(a.dim, a.size_distribution), PHI_CEILING, phi_star + max(a.delta_phi))
    n_min = minimum_n(a.dim, a.size_distribution, phi_max)
    if a.n < n_min:
        ap.error(f"argument --n: must be >= {n_min} for dim={a.dim} up to phi = {phi_max:.3g} "
                 f"(the box must hold two largest diameters), got {a.n}")
    if a.cmd == "pack" and a.format == "netcdf" and a.output is None:
        ap.error("argument --output: required with --format netcdf")
    if a.output is not None:
        out = Path(a.output)
        parent = out.parent if str(out.parent) else Path(".")
        if out.is_dir():
            ap.error(f"argument --output: {out} is a directory")
        if not parent.is_dir() or not os.access(parent, os.W_OK):
            ap.error(f"argument --output: cannot write to {parent} (missing or not writable)")


def _table(ds) -> str:
    at = ds.attrs
    rows = [f"{int(at['dimension'])}D N={ds.sizes['particle']} alpha={float(at['alpha']):g} seed={int(ds.seed[0])}: "
            f"phi_c = {float(ds.phi_c[0]):.10f} ({float(ds.wall_time_phi_c[0]):.2f} s, protocol {at['phi_c_protocol']})"]
    rows.append(f"{'delta_phi':>10} {'phi':>12} {'P':>11} {'z':>7} {'N_c-iso':>7} {'ratt':>5} "
                f"{'residual':>9} {'floor':>9} {'steps':>7} {'newton':>6} {'s':>6} {'conv':>4}")
    for k in range(ds.sizes["packing"]):
        e = ds.isel(packing=k)
        rows.append(f"{float(e.delta_phi_target):10.1e} {float(e.phi):12.9f} {float(e.pressure):11.4e} "
                    f"{float(e.z):7.4f} {int(e.isostatic_excess):7d} {int(e.n_rattlers):5d} "
                    f"{float(e.force_residual):9.2e} {float(e.float64_floor):9.2e} {int(e.iterations):7d} "
                    f"{int(e.newton_steps):6d} {float(e.wall_time):6.2f} {int(e.converged):4d}")
    return "\n".join(rows)


def _json(ds) -> str:
    keys = ("delta_phi_target", "phi", "phi_c", "pressure", "energy", "z", "isostatic_excess", "n_rattlers",
            "force_residual", "float64_floor", "iterations", "newton_steps", "wall_time", "converged", "jammed")
    rows = [{k: ds[k].values[i].item() for k in keys} for i in range(ds.sizes["packing"])]
    return json.dumps({"dimension": int(ds.attrs["dimension"]), "n": ds.sizes["particle"],
                       "phi_c_protocol": json.loads(ds.attrs["phi_c_protocol_parameters"]),
                       "alpha": float(ds.attrs["alpha"]), "seed": int(ds.seed[0]), "packings": rows}, indent=2)


def main(argv=None) -> int:
    """Run the command line of the module docstring ("pack" or "ensemble").

    Args:
        argv: the arguments without the program name (default ``sys.argv[1:]``); see ``--help``.
    Returns: the exit status, 0 (argument errors exit with 2 through argparse).
    """
    ap = parser()
    a = ap.parse_args(argv)
    _check(ap, a)
    from tqdm import tqdm

    from .io.atomic import write_text
    from .io.ensemble import make_ensemble, write_ensemble
    logging.basicConfig(level=logging.WARNING, format="%(asctime)s %(message)s")
    seeds = [a.seed] if a.cmd == "pack" else a.seeds
    with tqdm(total=len(seeds), unit="seed", desc=a.cmd, disable=not a.progress) as bar:
        ds = make_ensemble(a.n, a.dim, seeds, "delta_phi", a.delta_phi, a.alpha, a.size_distribution, tol=a.tol,
                           progress=lambda done, total: bar.update(done - bar.n), phi_c_protocol=a.protocol)
    if a.cmd == "ensemble" or a.format == "netcdf":
        write_ensemble(ds, a.output)
        print(f"wrote {ds.sizes['packing']} packings to {a.output}")
        return 0
    text = _table(ds) if a.format == "table" else _json(ds)
    if a.output is None:
        print(text)
    else:
        write_text(text + "\n", a.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
