"""Equivalence of two variants of the packing protocol as distributions (issue 28, part 1).

A speed-up that changes rounding or the path moves every seed to another basin, so it is judged
on ensembles: each variant makes O'Hern's phi_c packing of the same seeds and compresses it to
Delta phi = 1e-4 and 1e-2; phi_c, z and log10 P at each Delta phi are compared by
``jamrepro.analysis.equivalence.compare`` (TOST on the mean, an F interval on the sd, KS on the
shape).  Margins, stated before any run:

* phi_c: 1e-3, the published error of phi* (O'Hern et al. PRE 68, 011306 (2003); the review's
  phi_star_2d / phi_star_3d): a speed-up must not move the ensemble's mean by as much as the
  literature resolves;
* z at Delta phi: 0.3 Delta phi^(1/2), the published error of O'Hern's z_0 (3.5 +- 0.3, 7.9 +- 0.5)
  times the law: 0.003 at 1e-4, 0.03 at 1e-2;
* log10 P at Delta phi: 0.02 (5 % in P; no published error: the allowance of the pressure slopes);
* the sd of each: a ratio inside [0.8, 1.25] (the width of P(phi_c) is published to ~10 %, O'Hern 2003).

Variants (``VARIANTS``): ``reference`` (the workflow's), ``descent_first`` (steepest descent
until the contact network stops changing before FIRE at every compression: a path change that
must come out equivalent) and ``quench_decompress`` (another phi_c protocol, a history
effect of ~1e-3 in phi_c at these N: the control the harness must be able to call different) and
``law_switch`` (the walk with the harmonic law, switched to the packing's own at the band:
``PhiCProtocol.walk_law = "harmonic"``, judged at alpha = 5/2).

    python benchmarks/equivalence.py --variant descent_first [--dim 2] [--n 64] [--seeds 32]
"""
from __future__ import annotations

import argparse
import time
from dataclasses import dataclass, field

import numpy as np

from jamrepro.analysis.equivalence import compare, overall
from jamrepro.observables.contacts import contact_network
from jamrepro.protocols.ensembles import EnsembleSpec
from jamrepro.protocols.jamming import compress_packing, find_phi_c

DELTA_PHI = (1e-4, 1e-2)
PHI_C_MARGIN = 1e-3
Z0_ERROR = 0.3
LOG_P_MARGIN = 0.02
SD_RATIO = 1.25


@dataclass(frozen=True)
class Variant:
    """A variant of the protocol: its phi_c protocol and the extra arguments of the compressions.

    Args: name; phi_c_protocol, a ``jamming.PhiCProtocol`` name or its fields; compress, keyword
    arguments of ``jamming.compress_packing``.
    """

    name: str
    phi_c_protocol: str | dict = "ohern"
    compress: dict = field(default_factory=dict)


VARIANTS = {v.name: v for v in (Variant("reference"), Variant("descent_first", compress={"descent_first": True}),
                                 Variant("quench_decompress", phi_c_protocol="quench_decompress"),
                                 Variant("law_switch", phi_c_protocol={"name": "ohern", "walk_law": "harmonic"}))}


def walks(protocol: str | dict, n: int, dim: int, seeds, alpha: float = 2.0) -> list:
    """The phi_c walk of each seed (``jamming.find_phi_c``), with the CPU seconds it took."""
    out = []
    for seed in seeds:
        spec = EnsembleSpec(n, dim, (seed,), protocol="phi_c", alpha=alpha, phi_c_protocol=protocol)
        t0 = time.process_time()
        jam = find_phi_c(spec.start(seed), spec.phi_c_protocol, band=spec.energy_band, tol=spec.tol)
        out.append((jam, time.process_time() - t0))
    return out


def sample(variant: Variant, jams: list) -> dict[str, np.ndarray]:
    """phi_c, and z and log10 P at each Delta phi of :data:`DELTA_PHI`, per seed (NaN where a
    compression unjammed or did not converge), and the CPU seconds spent (walks included).

    Args: variant; jams, :func:`walks` of the variant's phi_c protocol.
    """
    out = {"phi_c": [j.phi_c for j, _ in jams]} | {f"{k} at {t:g}": [] for t in DELTA_PHI for k in ("z", "log10 P")}
    t0 = time.process_time()
    for jam, _ in jams:
        for t in DELTA_PHI:
            res = compress_packing(jam.result.packing, jam.phi_c, t, tol=1e-12, raise_on_fail=False,
                                   **variant.compress)
            ok = res.converged and res.jammed
            out[f"z at {t:g}"].append(contact_network(res.packing).z if ok else np.nan)
            out[f"log10 P at {t:g}"].append(np.log10(res.pressure) if ok and res.pressure > 0 else np.nan)
    res = {k: np.array(v, float) for k, v in out.items()}
    res["cpu_s"] = np.array(time.process_time() - t0 + sum(c for _, c in jams))
    return res


def margins() -> dict[str, float]:
    """The pre-registered margin of the mean of each quantity (module docstring)."""
    out = {"phi_c": PHI_C_MARGIN}
    for t in DELTA_PHI:
        out[f"z at {t:g}"] = Z0_ERROR * t ** 0.5
        out[f"log10 P at {t:g}"] = LOG_P_MARGIN
    return out


def judge(a: dict, b: dict) -> list:
    """Every quantity of :func:`sample` of the reference (a) and the variant (b) compared."""
    return [compare(k, a[k], b[k], m, SD_RATIO) for k, m in margins().items()]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", default="descent_first", choices=sorted(VARIANTS))
    ap.add_argument("--reference", default="reference", choices=sorted(VARIANTS))
    ap.add_argument("--dim", type=int, default=2)
    ap.add_argument("--n", type=int, default=64)
    ap.add_argument("--seeds", type=int, default=32)
    ap.add_argument("--alpha", type=float, default=2.0)
    a = ap.parse_args()
    seeds = range(a.seeds)
    ref_v, var_v = VARIANTS[a.reference], VARIANTS[a.variant]
    ref_w = walks(ref_v.phi_c_protocol, a.n, a.dim, seeds, a.alpha)
    var_w = ref_w if var_v.phi_c_protocol == ref_v.phi_c_protocol else walks(var_v.phi_c_protocol, a.n, a.dim, seeds,
                                                                             a.alpha)
    ref, var = sample(ref_v, ref_w), sample(var_v, var_w)
    print(f"{a.variant} against {a.reference}: {a.dim}D N = {a.n}, alpha = {a.alpha:g}, seeds 0 ... {a.seeds - 1}; "
          f"CPU {float(ref['cpu_s']):.1f} s against {float(var['cpu_s']):.1f} s")
    comps = judge(ref, var)
    for c in comps:
        print("  " + c.line())
    print(f"verdict: {overall(comps)}")


if __name__ == "__main__":
    main()
