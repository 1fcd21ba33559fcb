"""Command line: make one packing or one ensemble and summarize it.

    python -m jamrepro pack --dim 2 --n 256 --delta-phi 1e-6 --seed 1
    python -m jamrepro ensemble --dim 3 --n 128 --seeds 0:4 --delta-phi 1e-2 1e-4 -o results/e.nc
"""
from __future__ import annotations

import argparse
import logging
import sys


def _seeds(text: str):
    a, _, b = text.partition(":")
    return range(int(a), int(b)) if b else [int(a)]


def main(argv=None) -> int:
    """Run the command line of the module docstring ("pack" or "ensemble").

    Args:
        argv: the arguments without the program name (default ``sys.argv[1:]``): --dim, --n,
            --alpha, --size-distribution, --delta-phi (one or more), --tol; "pack" adds --seed,
            "ensemble" --seeds (a:b or one seed) and -o/--output (the netCDF file).
    Returns: the exit status, 0.
    """
    from . import compress_to, contact_network, find_phi_c, make_ensemble, random_packing, write_ensemble
    from .model.particles import default_phi_start

    ap = argparse.ArgumentParser(prog="jamrepro", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    for name in ("pack", "ensemble"):
        s = sub.add_parser(name)
        s.add_argument("--dim", type=int, default=2)
        s.add_argument("--n", type=int, default=256)
        s.add_argument("--alpha", type=float, default=2.0)
        s.add_argument("--size-distribution", default=None)
        s.add_argument("--delta-phi", type=float, nargs="+", default=[1e-6])
        s.add_argument("--tol", type=float, default=1e-12)
    sub.choices["pack"].add_argument("--seed", type=int, default=0)
    sub.choices["ensemble"].add_argument("--seeds", default="0:4", help="range a:b or one seed")
    sub.choices["ensemble"].add_argument("-o", "--output", required=True)
    a = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s")
    if a.cmd == "pack":
        jam = find_phi_c(random_packing(a.n, a.dim, default_phi_start(a.dim, a.size_distribution), a.seed,
                                        a.alpha, a.size_distribution), tol=a.tol)
        print(f"{a.dim}D N={a.n} alpha={a.alpha} seed={a.seed}: phi_c = {jam.phi_c:.10f} "
              f"({jam.minimizations} minimizations, {jam.wall_time:.2f} s)")
        print(f"{'delta_phi':>10} {'phi':>12} {'P':>11} {'z':>7} {'N_c-iso':>7} {'ratt':>5} "
              f"{'residual':>9} {'floor':>9} {'steps':>7} {'newton':>6} {'s':>6}")
        for dp in a.delta_phi:
            r = compress_to(jam, dp, tol=a.tol)
            net = contact_network(r.packing)
            print(f"{dp:10.1e} {r.packing.phi:12.9f} {r.pressure:11.4e} {net.z:7.4f} "
                  f"{net.isostatic_excess:7d} {net.n_rattlers:5d} {r.residual:9.2e} {r.floor:9.2e} "
                  f"{r.fire_steps:7d} {r.newton_steps:6d} {r.wall_time:6.2f}")
        return 0
    from tqdm import tqdm
    seeds = _seeds(a.seeds)
    with tqdm(total=len(seeds), unit="seed", desc="ensemble") as bar:
        ds = make_ensemble(a.n, a.dim, seeds, "delta_phi", a.delta_phi, a.alpha, a.size_distribution, tol=a.tol,
                           progress=lambda done, total: bar.update(done - bar.n))
    write_ensemble(ds, a.output)
    print(ds)
    return 0


if __name__ == "__main__":
    sys.exit(main())
