"""The workflow's plan as plain functions of the config: canonical seed chunks, the Delta phi
ladder of every shared ensemble, the merged ensemble each figure reads, and the jobs each figure
depends on (for the cost table).  The Snakefile and ``benchmarks/cost_table.py`` both use it, so
the paper-scale job list can be costed without running it.

File names:
  chunk   results/ensembles/{kind}/{system}_a{alpha:g}_N{n}_s{a}-{b}.nc      (kind: phic, dphi, dphi-tol<t>)
  merged  results/ensembles/merged/{kind}/{system}_a{alpha:g}_N{n}_p{k}.nc   (the first k seeds)
"""
from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass

FIGURES = ["phic_width", "dz_sqrt", "gr_divergence", "dos", "moduli", "p_alpha", "accuracy_cost"]


def chunk_size(config: dict, n) -> int:
    """Packings per ensemble job: ~chunk_work particles per job, between 4 and 100 packings.

    Args:
        config: the workflow config (its "chunk_work").
        n: number of particles N.
    Returns: C(N) = clip(chunk_work // N, 4, 100).
    """
    return max(4, min(100, int(config["chunk_work"]) // int(n)))


def covered(config: dict, n, packings) -> int:
    """Packings in the whole chunks that cover the first ``packings`` seeds.

    Args:
        config: the workflow config.
        n: number of particles N.
        packings: seeds wanted.
    Returns: ``packings`` rounded up to a multiple of :func:`chunk_size`.
    """
    c = chunk_size(config, n)
    return c * math.ceil(int(packings) / c)


def chunks(config: dict, kind: str, system: str, alpha, n, packings) -> list[str]:
    """Canonical chunk files covering the first ``packings`` seeds (rounded up to whole chunks).

    Args:
        config: the workflow config.
        kind: "phic", "dphi" or "dphi-tol<t>".
        system: a key of ``config["systems"]``.
        alpha: pair-law exponent.
        n: number of particles N.
        packings: seeds wanted (the first ones).
    Returns: the chunk paths, seeds [a, a + C) each (file names in the module docstring).
    """
    c = chunk_size(config, n)
    return [f"results/ensembles/{kind}/{system}_a{float(alpha):g}_N{int(n)}_s{a}-{a + c}.nc"
            for a in range(0, int(packings), c)]


@dataclass(frozen=True)
class EnsembleRef:
    """A merged ensemble a figure reads: what it holds, not a file name to parse back.

    Args:
        kind: "phic", "dphi" or "dphi-tol<t>".
        system: a key of ``config["systems"]``.
        dim: its dimension.
        alpha: pair-law exponent.
        n: number of particles N.
        packings: the first ``packings`` seeds (whole chunks).
        path: the merged file.
    """

    kind: str
    system: str
    dim: int
    alpha: float
    n: int
    packings: int
    path: str

    def to_json(self) -> str:
        """The fields as JSON (sorted keys)."""
        return json.dumps(asdict(self), sort_keys=True)

    @classmethod
    def from_dict(cls, d: dict) -> "EnsembleRef":
        """An EnsembleRef from its fields.

        Args:
            d: the fields, as ``dataclasses.asdict`` writes them.
        Returns: the EnsembleRef.
        """
        return cls(**d)


def merged(config: dict, kind: str, system: str, alpha, n, packings) -> EnsembleRef:
    """The :class:`EnsembleRef` of the first ``packings`` seeds of an ensemble (whole chunks).

    Args:
        config: the workflow config.
        kind: "phic", "dphi" or "dphi-tol<t>".
        system: a key of ``config["systems"]``.
        alpha: pair-law exponent.
        n: number of particles N.
        packings: seeds wanted (rounded up to whole chunks).
    Returns: the EnsembleRef (path ``results/ensembles/merged/...``, see the module docstring).
    """
    k = covered(config, n, packings)
    path = f"results/ensembles/merged/{kind}/{system}_a{float(alpha):g}_N{int(n)}_p{k}.nc"
    return EnsembleRef(kind, system, int(config["systems"][system]["dim"]), float(alpha), int(n), k, path)


def ladder(config: dict, system: str, alpha: float, n: int) -> list[float]:
    """The Delta phi values some figure needs from the (system, alpha, N) ensemble, and no others.

    Args:
        config: the workflow config.
        system: a key of ``config["systems"]``.
        alpha: pair-law exponent.
        n: number of particles N.
    Returns: the sorted Delta phi (1); empty when no figure reads this ensemble.
    """
    need = set()
    dz, gr, dos, mod, pa = (config[k] for k in ("dz_sqrt", "gr_divergence", "dos", "moduli", "p_alpha"))
    if alpha in dz["alphas"] and dz["systems"].get(system, {}).get("n") == n:
        need |= set(dz["delta_phi"])
    if alpha == 2.0 and gr["systems"].get(system, {}).get("n") == n:
        need |= set(gr["delta_phi"])
    if alpha == 2.0 and dos["systems"].get(system, {}).get("n") == n:
        need |= set(dos["delta_phi"])
    if alpha in mod["alphas"] and mod["systems"].get(system, {}).get("n") == n:
        need |= set(mod["delta_phi"])
    if alpha == pa["alpha"] and pa["systems"].get(system, {}).get("n") == n:
        need |= set(pa["delta_phi"])
    ac = config["accuracy_cost"]["dz"]
    if system == ac["system"] and alpha == ac["alpha"] and n in ac["sizes"]:
        need |= set(dz["delta_phi"])
    return sorted(need)


def tol_kind(tol: float) -> str:
    """Chunk kind of the compressions at a looser force tolerance.

    Args:
        tol: the force-residual target.
    Returns: "dphi-tol<tol:.0e>".
    """
    return f"dphi-tol{tol:.0e}"


def groups(config: dict) -> dict[str, dict[str, EnsembleRef]]:
    """figure -> {label: EnsembleRef} of the merged ensembles it reads.

    Args:
        config: the workflow config.
    Returns: {figure: {label: EnsembleRef}}; labels "<system>|<N>" (phic_width),
        "<system>|<alpha:g>" (dz_sqrt, moduli), "<system>" (gr_divergence, dos, p_alpha) and
        "dz|N<n>", "dz|tol<t:.0e>", "phic|<n>", "moduli" (accuracy_cost).
    """
    def m(kind, s, a, n, k):
        return merged(config, kind, s, a, n, k)
    pw, dz, gr, dos, mod, pa = (config[k] for k in ("phic_width", "dz_sqrt", "gr_divergence", "dos", "moduli",
                                                    "p_alpha"))
    ac = config["accuracy_cost"]
    acc = {f"dz|N{n}": m("dphi", ac["dz"]["system"], ac["dz"]["alpha"], n,
                         ac["dz"]["packings"][-1] if n == ac["dz"]["n"] else ac["dz"]["size_packings"])
           for n in ac["dz"]["sizes"]}
    acc.update({f"dz|tol{t:.0e}": m(tol_kind(t), ac["dz"]["system"], ac["dz"]["alpha"], ac["dz"]["n"],
                                    ac["dz"]["tol_packings"]) for t in ac["dz"]["tols"]})
    acc.update({f"phic|{n}": m("phic", ac["phic"]["system"], pw["alpha"], n, k)
                for n, k in pw["packings"][ac["phic"]["system"]].items()})
    acc["moduli"] = m("dphi", ac["moduli"]["system"], ac["moduli"]["alpha"], mod["systems"][ac["moduli"]["system"]]["n"],
                      ac["moduli"]["packings"][-1])
    return {
        "phic_width": {f"{s}|{n}": m("phic", s, pw["alpha"], n, k) for s, by_n in pw["packings"].items()
                       for n, k in by_n.items()},
        "dz_sqrt": {f"{s}|{a:g}": m("dphi", s, a, v["n"], v["packings"]) for s, v in dz["systems"].items()
                    for a in dz["alphas"]},
        "gr_divergence": {s: m("dphi", s, 2.0, v["n"], v["packings"]) for s, v in gr["systems"].items()},
        "dos": {s: m("dphi", s, 2.0, v["n"], v["packings"]) for s, v in dos["systems"].items()},
        "moduli": {f"{s}|{a:g}": m("dphi", s, a, v["n"], v["packings"]) for s, v in mod["systems"].items()
                   for a in mod["alphas"]},
        "p_alpha": {s: m("dphi", s, pa["alpha"], v["n"], v["packings"]) for s, v in pa["systems"].items()},
        "accuracy_cost": acc,
    }


def producer(kind: str) -> str:
    """The rule that writes chunks of ``kind``.

    Args:
        kind: "phic", "dphi" or "dphi-tol<t>".
    Returns: "ensemble_phic", "ensemble_dphi" or "ensemble_dphi_tol".
    """
    return "ensemble_phic" if kind == "phic" else ("ensemble_dphi" if kind == "dphi" else "ensemble_dphi_tol")


def phic_chunk(path: str, kind: str) -> str:
    """The phi_c chunk a Delta phi chunk of ``kind`` is compressed from.

    Args:
        path: the Delta phi chunk file.
        kind: its kind, "dphi" or "dphi-tol<t>".
    Returns: the path of the phi_c chunk of the same seeds.
    """
    return path.replace(f"/{kind}/", "/phic/")


def benchmark_job(record: str) -> str:
    """Job name of a benchmark record file (its stem).

    Args:
        record: path of a ``.tsv`` benchmark record.
    Returns: the file name without folder and ``.tsv``.
    """
    return record.rsplit("/", 1)[-1].removesuffix(".tsv")


def chunk_job(path: str) -> tuple[str, str]:
    """(rule, benchmark job name) of a chunk file.

    Args:
        path: a chunk file ``results/ensembles/{kind}/{stem}.nc``.
    Returns: (:func:`producer` of its kind, "{kind}_{stem}").
    """
    kind = path.split("/")[-2]
    return producer(kind), kind + "_" + path.split("/")[-1].removesuffix(".nc")


def merge_job(path: str) -> tuple[str, str]:
    """(rule, benchmark job name) of a merged ensemble file.

    Args:
        path: a merged file ``results/ensembles/merged/{kind}/{stem}.nc``.
    Returns: ("merge_ensemble", "merged-{kind}_{stem}").
    """
    return "merge_ensemble", "merged-" + path.split("/")[-2] + "_" + path.split("/")[-1].removesuffix(".nc")


def figure_jobs(config: dict, fig: str) -> list[tuple[str, str]]:
    """(rule, job) of every job a figure's data depends on: chunks (a Delta phi chunk also needs
    its phi_c chunk), merges and the figure's own data job.

    Args:
        config: the workflow config.
        fig: a figure name of :data:`FIGURES`.
    Returns: the sorted (rule, job name) pairs.
    """
    jobs = set()
    for ref in groups(config)[fig].values():
        jobs.add(merge_job(ref.path))
        kind = ref.kind
        for c in chunks(config, kind, ref.system, ref.alpha, ref.n, ref.packings):
            jobs.add(chunk_job(c))
            if kind != "phic":
                jobs.add(chunk_job(phic_chunk(c, kind)))
    jobs.add((f"{fig}_data", f"{fig}_data"))
    return sorted(jobs)


def benchmark_path(rule: str, job: str) -> str:
    """Benchmark record file of a job.

    Args:
        rule: the rule name.
        job: the job name.
    Returns: "results/benchmarks/{rule}/{job}.tsv".
    """
    return f"results/benchmarks/{rule}/{job}.tsv"
