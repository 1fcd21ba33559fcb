"""Validation of the frictional creep cutoff (``solvers.minimize.CreepCutoff``) in shadow mode.

Every relaxation of the quick frictional ladder (config/quick.yaml: every alpha, mu and seed, and
the slow preparation) runs to ``max_steps`` as without a cutoff, while a recorder keeps the
chunk-end residuals the cutoff is asked about; each (window, margin) is then replayed on those
records with the cutoff's own rule, so the count is the rule's, not a copy of it:

* false aborts: relaxations the rule would stop that came to rest (or stopped otherwise) before
  max_steps, which would change the walk;
* the FIRE steps it would save (those after the decision, in relaxations that ran to max_steps).

    python benchmarks/creep_cutoff.py [--config config/quick.yaml] [--workers 2] [--out creep.json]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from jamrepro.protocols import frictional  # noqa: E402
from jamrepro.solvers.minimize import CreepCutoff  # noqa: E402

WINDOWS = (15_000, 20_000, 30_000)
MARGINS = (1.5, 2.0, 4.0)
CALLS: list = []


@dataclass(frozen=True)
class Recorder(CreepCutoff):
    """Records what minimize asks the cutoff and never decides."""

    def creeping(self, steps, residuals, target, remaining):
        CALLS.append((list(steps), list(residuals), float(target), int(remaining)))
        return False


def walk(job):
    """One compression with every relaxation recorded: (label, [relaxation records])."""
    label, n, mu, alpha, seed, pressures, compression = job
    proto = frictional.CompressionProtocol(**compression, creep="off")
    relaxations = []
    original = frictional.relax

    def relax(p, pr):
        CALLS.clear()
        res = minimize_recorded(p, pr)
        relaxations.append({"converged": bool(res.converged), "jammed": bool(res.jammed),
                            "fire_steps": int(res.fire_steps), "max_steps": pr.max_steps,
                            "calls": list(CALLS)})
        return res

    def minimize_recorded(p, pr):
        return original(p, replace(pr, creep="shadow"))

    cutoff = frictional.CompressionProtocol.cutoff
    frictional.relax = relax
    frictional.CompressionProtocol.cutoff = lambda self: Recorder(shadow=True) if self.creep != "off" else None
    try:
        t0 = time.process_time()
        frictional.compress_to_pressures(n, mu, pressures, seed, alpha, proto)
        return label, relaxations, time.process_time() - t0
    finally:
        frictional.relax, frictional.CompressionProtocol.cutoff = original, cutoff


def decided(rel, cutoff: CreepCutoff):
    """The FIRE step at which ``cutoff`` would stop this relaxation, or None."""
    for steps, res, target, remaining in rel["calls"]:
        if cutoff.creeping(steps, res, target, remaining):
            return steps[-1]
    return None


def jobs(cfg):
    f = cfg["friction"]
    seeds = range(int(f["packings"]))
    out = []
    for alpha, mus in ((f["alpha"], f["mu"]), (f["linear_alpha"], f["linear_mu"])):
        out += [(f"a{alpha:g} mu{mu:g}", f["n"], float(mu), float(alpha), s, f["pressure"], f["compression"])
                for mu in mus for s in seeds]
    slow = f.get("slow")
    if slow:
        out += [(f"slow a{f['alpha']:g} mu{mu:g}", f["n"], float(mu), float(f["alpha"]), s, f["pressure"],
                 slow["compression"]) for mu in slow["mu"] for s in range(int(slow["packings"]))]
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--config", default=str(ROOT / "config" / "quick.yaml"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="creep_cutoff.json")
    a = ap.parse_args()
    todo = jobs(yaml.safe_load(Path(a.config).read_text()))
    with ProcessPoolExecutor(a.workers) as ex:
        done = list(ex.map(walk, todo))
    rels = [r for _, rs, _ in done for r in rs]
    total = sum(r["fire_steps"] for r in rels)
    print(f"{len(done)} compressions, {len(rels)} relaxations, {total} FIRE steps, "
          f"{sum(t for *_, t in done):.0f} CPU s; {sum(not r['converged'] for r in rels)} not converged, "
          f"{sum(r['fire_steps'] >= r['max_steps'] for r in rels)} at max_steps")
    table = []
    print("| window | margin | stopped | false aborts | FIRE steps saved |")
    print("|---|---|---|---|---|")
    for w in WINDOWS:
        for m in MARGINS:
            cut = CreepCutoff(w, m)
            stopped = false = saved = 0
            for r in rels:
                s = decided(r, cut)
                if s is None:
                    continue
                stopped += 1
                if r["converged"] or r["fire_steps"] < r["max_steps"]:
                    false += 1
                else:
                    saved += r["fire_steps"] - s
            table.append({"window": w, "margin": m, "stopped": stopped, "false_aborts": false,
                          "saved": saved, "fraction_saved": saved / total})
            print(f"| {w} | {m:g} | {stopped} | {false} | {saved} ({100 * saved / total:.1f} %) |")
    longest = max((r["fire_steps"] for r in rels if r["converged"]), default=0)
    print(f"longest converged relaxation: {longest} FIRE steps")
    long = [{"converged": r["converged"], "fire_steps": r["fire_steps"], "steps": r["calls"][-1][0],
             "residuals": r["calls"][-1][1], "target": r["calls"][-1][2]}
            for r in rels if r["calls"] and r["fire_steps"] > min(WINDOWS)]
    Path(a.out).write_text(json.dumps({"table": table, "relaxations": len(rels), "fire_steps": total,
                                       "long_relaxations": long,
                                       "longest_converged": longest,
                                       "per_compression": [{"label": l, "seconds": t, "relaxations": len(rs)}
                                                           for l, rs, t in done]}, indent=1))


if __name__ == "__main__":
    main()
