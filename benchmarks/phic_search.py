"""What one phi_c search costs, trial by trial (issue 12, item 5).

    python benchmarks/phic_search.py [--seeds 8] [--systems 2d:256,3d:256]

For each system, ``--seeds`` searches from the workflow's own random starts (``find_phi_c`` as
``ensembles.generate`` calls it) and a table of where the minimizations and FIRE iterations go:
the first minimization of the random start, then every later minimization by its outcome
(jammed above the band, in the band, or below it: unjammed or under the band; a compression of
an unjammed start counts by its outcome too).  Prints the phi_c of every seed too, so two versions can be compared
packing by packing.
"""
from __future__ import annotations

import argparse
import time
from collections import defaultdict

import numpy as np


def trace(n, dim, seed):
    """One search with every minimization recorded: [(phase, E/N, FIRE steps, Newton steps, s)]."""
    import jamrepro.protocols.jamming as J
    trials = []
    orig = J.minimize

    def traced(p, **kw):
        r = orig(p, **kw)
        trials.append((r.energy / p.n, r.fire_steps, r.newton_steps, r.wall_time))
        return r

    J.minimize = traced
    try:
        start = J.random_packing(n, dim, J.PhiCProtocol().start_phi(dim), seed)   # O'Hern's start, as generate()
        jam = J.find_phi_c(start)
    finally:
        J.minimize = orig
    lo, hi = J.ENERGY_BAND
    rows = []
    for k, (e, fs, ns, w) in enumerate(trials):
        if k == 0:
            phase = "start"
        elif e > hi:
            phase = "above band"
        elif e > lo:
            phase = "in band"
        else:
            phase = "below band"
        rows.append((phase, e, fs, ns, w))
    return jam, rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--systems", default="2d:256,3d:256", help="dim:N, comma separated")
    a = ap.parse_args()
    import jamrepro.protocols.jamming as J
    J.find_phi_c(J.random_packing(64, 2, J.PhiCProtocol().start_phi(2), 99))   # compile or load the numba cache
    for item in a.systems.split(","):
        dim, n = (int(v) for v in item.lower().replace("d", "").split(":"))
        tot = defaultdict(lambda: np.zeros(4))
        phis, t0 = [], time.perf_counter()
        for seed in range(a.seeds):
            jam, rows = trace(n, dim, seed)
            phis.append(jam.phi_c)
            for phase, e, fs, ns, w in rows:
                tot[phase] += (1, fs, ns, w)
        wall = time.perf_counter() - t0
        print(f"\n{dim}D N={n}: {a.seeds} searches, {wall:.2f} s; per search:")
        print(f"  {'trial':12} {'minimizations':>13} {'FIRE it':>9} {'Newton':>7} {'time s':>7}")
        for phase in ("start", "above band", "in band", "below band"):
            c = tot[phase] / a.seeds
            print(f"  {phase:12} {c[0]:13.2f} {c[1]:9.0f} {c[2]:7.1f} {c[3]:7.3f}")
        print("  phi_c: " + " ".join(f"{v:.12f}" for v in phis))


if __name__ == "__main__":
    main()
