"""The workflow's plan as plain functions of the config: canonical seed chunks, the Delta phi
ladder of every shared ensemble, the merged ensemble each figure reads, and the jobs each figure
depends on (for the cost table).  The Snakefile and ``benchmarks/cost_table.py`` both use it, so
the paper-scale job list can be costed without running it.

Every path lies under ``results/<scale>/`` (:func:`root`), so the quick and paper scales live
side by side in one directory and never overwrite each other's ensembles, results or records:
  chunk   results/<scale>/ensembles/{kind}/{protocol}/{system}_a{alpha:g}_N{n}_s{a}-{b}.nc    (kind: phic, dphi, dphi-tol<t>, prelax)
  merged  results/<scale>/ensembles/merged/{kind}/{protocol}/{system}_a{alpha:g}_N{n}_p{k}.nc (the first k seeds)
Ellipse ensembles (kinds ellipse-phic, ellipse-pressure) carry their aspect ratio in the stem,
{system}_e{aspect_excess:g}_a{alpha:g}_N{n}; frictional ones (kind friction, protocol
frictional_compression) their friction coefficient, {system}_m{mu:g}_a{alpha:g}_N{n}.
(protocol: a key of ``config["phi_c_protocols"]``; every figure but phic_protocols reads ``config["phi_c_protocol"]``;
 prelax: the phi_c packings brought to each pressure of :func:`pressures` in a relaxed cell)
  record  results/<scale>/benchmarks/{rule}/{job}.tsv
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..protocols.jamming import walk_alpha

FIGURES = ["phic_width", "phic_protocols", "dz_sqrt", "gr_divergence", "dos", "moduli", "p_alpha", "accuracy_cost",
           "ellipse_z_phi", "ellipse_bands", "friction_zc", "generalized_isostaticity", "friction_scaling",
           "friction_snapshot"]
#: the frictional figures and the protocol of their ensembles (kind "friction", ``protocols.frictional``)
FRICTION_FIGURES = ("friction_zc", "generalized_isostaticity", "friction_scaling", "friction_snapshot")
FRICTION_PROTOCOL = "frictional_compression"
#: the slow preparation of the same protocol on the same seeds (``friction.slow``: smaller steps;
#: generalized_isostaticity compares its P -> 0 distance to the line like with like, issue 27)
FRICTION_SLOW_PROTOCOL = "frictional_compression_slow"


def friction_compression(config: dict, protocol: str) -> dict:
    """The ``protocols.frictional.CompressionProtocol`` fields of a frictional protocol's ensembles.

    Args: config; protocol, :data:`FRICTION_PROTOCOL` or :data:`FRICTION_SLOW_PROTOCOL`.
    Returns: the fields (ValueError for another name).
    """
    if protocol == FRICTION_PROTOCOL:
        return dict(config["friction"]["compression"])
    if protocol == FRICTION_SLOW_PROTOCOL:
        return dict(config["friction"]["slow"]["compression"])
    raise ValueError(f"protocol must be {FRICTION_PROTOCOL!r} or {FRICTION_SLOW_PROTOCOL!r}, got {protocol!r}")


def root(config: dict) -> str:
    """Folder of everything one scale writes.

    Args: config, the workflow config (its "scale").  Returns: "results/<scale>".
    """
    return f"results/{config['scale']}"


def chunk_size(config: dict, n, kind: str = "phic", alpha: float = 2.0) -> int:
    """Packings per ensemble job: ~chunk_work particles per job, between 4 and 100 packings.

    Args:
        config: the workflow config (its "chunk_work", "ellipse_chunk_work" and optional "dphi_chunk_divisor").
        n: number of particles N.
        kind: the chunk kind ("phic", "dphi", "dphi-tol<t>", "prelax").
        alpha: pair-law exponent.
    Returns: C(N) = clip(chunk_work // N, 4, 100); a Delta phi chunk of an alpha listed in
        ``dphi_chunk_divisor`` (alpha -> k) has C(N) / k packings, cut from the phi_c chunk that
        holds its seeds (the Hernian ladders cost 20-50 times the harmonic ones per packing), and
        a relaxed-cell chunk of an N listed in ``prelax_chunk_divisor`` (N -> k) likewise (fewer
        packings at the collapse's small sizes); ellipse chunks hold
        clip(ellipse_chunk_work // N, 4, 100) (their walk costs ~10 times the discs'), frictional
        ones clip(friction_chunk_work // N, 1, 100) (one compression through the whole pressure ladder per seed).
    """
    if kind.startswith("ellipse"):
        return max(4, min(100, int(config["ellipse_chunk_work"]) // int(n)))
    if kind == "friction":
        return max(1, min(100, int(config["friction_chunk_work"]) // int(n)))
    c = max(4, min(100, int(config["chunk_work"]) // int(n)))
    if kind.startswith("dphi"):
        key, by, what = float(alpha), "dphi_chunk_divisor", f"alpha = {float(alpha):g}"
    elif kind == "prelax":
        key, by, what = int(n), "prelax_chunk_divisor", f"N = {int(n)}"
    else:
        return c
    div = {type(key)(a): int(k) for a, k in (config.get(by) or {}).items()}.get(key, 1)
    if div < 1 or c % div:
        raise ValueError(f"config: {by} for {what} must be a divisor >= 1 of the "
                         f"phi_c chunk size C({int(n)}) = {c}, got {div}")
    return c // div


def phic_seeds(config: dict, n, seed0) -> tuple[int, int]:
    """The seed range [a, a + C(N)) of the phi_c chunk that holds seed ``seed0``.

    Args: config; n, number of particles N; seed0, the first seed of a chunk.  Returns: (a, a + C).
    """
    c = chunk_size(config, n)
    a = (int(seed0) // c) * c
    return a, a + c


def covered(config: dict, n, packings, kind: str = "phic", alpha: float = 2.0) -> int:
    """Packings in the whole chunks that cover the first ``packings`` seeds.

    Args:
        config: the workflow config.
        n: number of particles N.
        packings: seeds wanted.
        kind, alpha: the chunks' kind and pair-law exponent (:func:`chunk_size`).
    Returns: ``packings`` rounded up to a multiple of :func:`chunk_size`.
    """
    c = chunk_size(config, n, kind, alpha)
    return c * math.ceil(int(packings) / c)


@dataclass(frozen=True)
class ChunkRef:
    """One ensemble job's file: seeds [seed0, seed1) of one ensemble.

    Args:
        kind: "phic", "dphi", "dphi-tol<t>" or "prelax".
        system: a key of ``config["systems"]``; dim: its dimension.
        alpha: pair-law exponent; n: number of particles N.
        seed0, seed1: the seed range.
        path: the chunk file.
        protocol: the phi_c protocol, a key of ``config["phi_c_protocols"]``.
        source: seeds (a, b) of the phi_c chunk a Delta phi chunk is cut from (None: its own seeds).
        aspect_excess: a/b - 1 of an ellipse ensemble (kinds "ellipse-phic", "ellipse-pressure"; None: spheres).
        mu: friction coefficient of a frictional ensemble (kind "friction"; None: frictionless).
    """

    kind: str
    system: str
    dim: int
    alpha: float
    n: int
    seed0: int
    seed1: int
    path: str
    protocol: str
    source: tuple[int, int] | None = None
    aspect_excess: float | None = None
    mu: float | None = None

    @property
    def packings(self) -> int:
        return self.seed1 - self.seed0

    @property
    def rule(self) -> str:
        """The rule that writes chunks of this kind."""
        return producer(self.kind)

    @property
    def job(self) -> str:
        """The benchmark job name, "{kind}_{protocol}_{file stem}"."""
        return f"{self.kind}_{self.protocol}_" + self.path.rsplit("/", 1)[-1].removesuffix(".nc")

    def phic(self) -> "ChunkRef":
        """The phi_c chunk of the same seeds (what a Delta phi chunk is compressed from); for a
        Delta phi chunk with alpha < 2 the harmonic one (``jamming.walk_alpha``: the law is
        switched at the band); a relaxed-cell chunk reads its own alpha's (``relax_ensemble``
        keeps the stored law)."""
        if self.aspect_excess is not None:          # an ellipse ladder reads its own phi_c chunk
            return replace(self, kind="ellipse-phic", path=self.path.replace(f"/{self.kind}/", "/ellipse-phic/"))
        a = self.alpha if self.kind == "prelax" else walk_alpha(self.alpha)
        s0, s1 = self.source or (self.seed0, self.seed1)
        path = phic_chunk_path_of(self.path, self.kind, self.alpha, a)
        path = path.removesuffix(f"_s{self.seed0}-{self.seed1}.nc") + f"_s{s0}-{s1}.nc"
        return replace(self, kind="phic", alpha=a, seed0=s0, seed1=s1, path=path, source=None)


def phic_chunk_path_of(path: str, kind: str, alpha: float, walked: float) -> str:
    """The phi_c chunk path of an ensemble chunk path (its kind's folder -> phic, alpha -> the walk's)."""
    out = path.replace(f"/{kind}/", "/phic/")
    return out.replace(f"_a{alpha:g}_N", f"_a{walked:g}_N") if walked != alpha else out


def phic_chunk_path(config: dict, protocol: str, system: str, alpha: float, n, seed0, seed1,
                    kind: str = "dphi") -> str:
    """The phi_c chunk a Delta phi (or relaxed-cell) chunk of (protocol, system, alpha, N, seeds) is made from.

    Args: config; protocol; system; alpha, the ladder's exponent; n, seed0, seed1 (wildcard
    strings or ints); kind, the chunk's kind ("dphi", "dphi-tol<t>" or "prelax").  Returns: the
    path of the phi_c chunk holding the seeds (:func:`phic_seeds`); a Delta phi chunk with
    alpha < 2 reads the harmonic one (``jamming.walk_alpha``), a relaxed-cell chunk its own
    alpha's (``relax_ensemble`` keeps the stored law).
    """
    a, b = phic_seeds(config, n, seed0)
    if int(seed1) > b:
        raise ValueError(f"seeds [{seed0}, {seed1}) do not lie in one phi_c chunk [{a}, {b})")
    walked = float(alpha) if kind == "prelax" else walk_alpha(alpha)
    return f"{root(config)}/ensembles/phic/{protocol}/{system}_a{walked:g}_N{int(n)}_s{a}-{b}.nc"


def stem(system: str, alpha, n, aspect_excess: float | None = None, mu: float | None = None) -> str:
    """File stem of an ensemble: "{system}_a{alpha:g}_N{n}", ellipses "{system}_e{aspect_excess:g}_a{alpha:g}_N{n}",
    frictional discs "{system}_m{mu:g}_a{alpha:g}_N{n}"."""
    shape = "" if aspect_excess is None else f"_e{float(aspect_excess):g}"
    shape += "" if mu is None else f"_m{float(mu):g}"
    return f"{system}{shape}_a{float(alpha):g}_N{int(n)}"


def chunk_refs(config: dict, kind: str, system: str, alpha, n, packings, protocol: str | None = None,
               aspect_excess: float | None = None, mu: float | None = None) -> list[ChunkRef]:
    """Canonical chunks covering the first ``packings`` seeds (rounded up to whole chunks).

    Args:
        config: the workflow config.
        kind: "phic", "dphi" or "dphi-tol<t>".
        system: a key of ``config["systems"]``.
        alpha: pair-law exponent.
        n: number of particles N.
        packings: seeds wanted (the first ones).
        protocol: a key of ``config["phi_c_protocols"]`` (default ``config["phi_c_protocol"]``).
        aspect_excess: a/b - 1 of an ellipse ensemble (None: spheres).
        mu: friction coefficient of a frictional ensemble (None: frictionless).
    Returns: the :class:`ChunkRef` of each chunk, seeds [a, a + C) (file names in the module docstring).
    """
    c = chunk_size(config, n, kind, alpha)
    dim = int(config["systems"][system]["dim"])
    protocol = protocol or (FRICTION_PROTOCOL if kind == "friction" else config["phi_c_protocol"])
    out = []
    ex = None if aspect_excess is None else float(aspect_excess)
    fm = None if mu is None else float(mu)
    for a in range(0, int(packings), c):
        src = phic_seeds(config, n, a) if kind.startswith("dphi") or kind == "prelax" else (a, a + c)
        out.append(ChunkRef(kind, system, dim, float(alpha), int(n), a, a + c,
                            f"{root(config)}/ensembles/{kind}/{protocol}/{stem(system, alpha, n, ex, fm)}"
                            f"_s{a}-{a + c}.nc", protocol, None if src == (a, a + c) else src, ex, fm))
    return out


def chunks(config: dict, kind: str, system: str, alpha, n, packings, protocol: str | None = None,
           aspect_excess: float | None = None, mu: float | None = None) -> list[str]:
    """The paths of :func:`chunk_refs` (Snakemake inputs).  Args as :func:`chunk_refs`."""
    return [c.path for c in chunk_refs(config, kind, system, alpha, n, packings, protocol, aspect_excess, mu)]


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
        protocol: the phi_c protocol, a key of ``config["phi_c_protocols"]``.
        aspect_excess: a/b - 1 of an ellipse ensemble (None: spheres).
        mu: friction coefficient of a frictional ensemble (None: frictionless).
    """

    kind: str
    system: str
    dim: int
    alpha: float
    n: int
    packings: int
    path: str
    protocol: str
    aspect_excess: float | None = None
    mu: float | None = None

    @classmethod
    def from_dict(cls, d: dict) -> "EnsembleRef":
        """An EnsembleRef from its fields.

        Args:
            d: the fields, as ``dataclasses.asdict`` writes them.
        Returns: the EnsembleRef.
        """
        return cls(**d)

    @property
    def job(self) -> str:
        """The benchmark job name of the merge, "merged-{kind}_{protocol}_{file stem}"."""
        return f"merged-{self.kind}_{self.protocol}_" + self.path.rsplit("/", 1)[-1].removesuffix(".nc")

    @property
    def merge_rule(self) -> str:
        """The rule that merges its chunks."""
        if self.mu is not None:
            return "merge_friction_ensemble"
        return "merge_ensemble" if self.aspect_excess is None else "merge_ellipse_ensemble"

    def chunks(self, config: dict) -> list[ChunkRef]:
        """The chunks merged into this ensemble."""
        return chunk_refs(config, self.kind, self.system, self.alpha, self.n, self.packings, self.protocol,
                          self.aspect_excess, self.mu)


def merged(config: dict, kind: str, system: str, alpha, n, packings, protocol: str | None = None,
           aspect_excess: float | None = None, mu: float | None = None) -> EnsembleRef:
    """The :class:`EnsembleRef` of the first ``packings`` seeds of an ensemble (whole chunks).

    Args:
        config: the workflow config.
        kind: "phic", "dphi" or "dphi-tol<t>".
        system: a key of ``config["systems"]``.
        alpha: pair-law exponent.
        n: number of particles N.
        packings: seeds wanted (rounded up to whole chunks).
        protocol: a key of ``config["phi_c_protocols"]`` (default ``config["phi_c_protocol"]``).
        aspect_excess: a/b - 1 of an ellipse ensemble (None: spheres).
        mu: friction coefficient of a frictional ensemble (None: frictionless).
    Returns: the EnsembleRef (path ``results/<scale>/ensembles/merged/...``, see the module docstring).
    """
    k = covered(config, n, packings, kind, alpha)
    protocol = protocol or (FRICTION_PROTOCOL if kind == "friction" else config["phi_c_protocol"])
    ex = None if aspect_excess is None else float(aspect_excess)
    fm = None if mu is None else float(mu)
    path = f"{root(config)}/ensembles/merged/{kind}/{protocol}/{stem(system, alpha, n, ex, fm)}_p{k}.nc"
    return EnsembleRef(kind, system, int(config["systems"][system]["dim"]), float(alpha), int(n), k, path, protocol,
                       ex, fm)


def dz_alphas(dz: dict, system: str) -> list[float]:
    """The pair-law exponents of one system's ``dz_sqrt`` ladders: its own ``alphas`` where it
    lists them, else the figure's.  Args: dz, the ``dz_sqrt`` config block; system, a key of its
    ``systems``.  Returns: [alpha, ...]."""
    return [float(a) for a in dz["systems"][system].get("alphas", dz["alphas"])]


def ladder(config: dict, system: str, alpha: float, n: int, protocol: str | None = None) -> list[float]:
    """The Delta phi values some figure needs from the (system, alpha, N, protocol) ensemble, and no others.

    Args:
        config: the workflow config.
        system: a key of ``config["systems"]``.
        alpha: pair-law exponent.
        n: number of particles N.
        protocol: a key of ``config["phi_c_protocols"]`` (default ``config["phi_c_protocol"]``).
    Returns: the sorted Delta phi (1); empty when no figure reads this ensemble.
    """
    need = set()
    pp = config["phic_protocols"]
    protocol = protocol or config["phi_c_protocol"]
    if protocol in pp["protocols"] and system == pp["system"] and alpha == pp["alpha"] \
            and n in {int(k) for k in pp["packings"]}:
        need |= set(pp["delta_phi"])
    if protocol != config["phi_c_protocol"]:
        return sorted(need)        # every other figure reads the default protocol's ensembles
    dz, gr, dos, mod, pa = (config[k] for k in ("dz_sqrt", "gr_divergence", "dos", "moduli", "p_alpha"))
    if system in dz["systems"] and alpha in dz_alphas(dz, system) and dz["systems"][system]["n"] == n:
        need |= set(dz["delta_phi"])
    col = dz["collapse"]
    if system == col["system"] and alpha == col["alpha"] and n in {int(k) for k in col["packings"]}:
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


def pressures(config: dict, system: str, alpha: float, n: int, protocol: str | None = None) -> list[float]:
    """The pressure ladder some figure needs from the relaxed-cell (system, alpha, N) ensemble, and no others.

    Args: config; system; alpha; n; protocol (default ``config["phi_c_protocol"]``).
    Returns: the sorted P0 (eps/d_small^d); empty when no figure reads this ensemble.
    """
    need = set()
    if (protocol or config["phi_c_protocol"]) != config["phi_c_protocol"]:
        return []
    rel = config["moduli"].get("relaxed")
    if rel and system == rel["system"] and alpha in rel["alphas"]:
        sizes = {int(rel["n"])} | ({int(k) for k in rel["collapse"]["packings"]}
                                   if alpha == rel["collapse"]["alpha"] else set())
        if n in sizes:
            need |= set(rel["pressure"])
    pa = config["p_alpha"].get("relaxed")
    if pa and system == pa["system"] and alpha == config["p_alpha"]["alpha"] and n == int(pa["n"]):
        need |= set(pa["pressure"])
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
        "<system>|<alpha:g>" and "collapse|<N>" (dz_sqrt), "<system>|<alpha:g>" and the relaxed-cell
        "relaxed|<system>|<alpha:g>|<N>" (moduli), "<system>" (gr_divergence, dos, p_alpha) and "relaxed|<system>"
        (p_alpha),
        "dz|N<n>", "dz|tol<t:.0e>", "phic|<n>", "moduli" (accuracy_cost),
        "<protocol>|<N>|phic" and "<protocol>|<N>|dphi" (phic_protocols).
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
    relaxed = {}
    rel = mod.get("relaxed")
    if rel:
        for a in rel["alphas"]:
            sizes = {int(rel["n"]): int(rel["packings"])}
            if a == rel["collapse"]["alpha"]:
                sizes.update({int(k): int(v) for k, v in rel["collapse"]["packings"].items()})
            relaxed.update({f"relaxed|{rel['system']}|{a:g}|{n}": m("prelax", rel["system"], a, n, k)
                            for n, k in sorted(sizes.items())})
    pa_rel = pa.get("relaxed")
    pa_relaxed = ({f"relaxed|{pa_rel['system']}": m("prelax", pa_rel["system"], pa["alpha"], pa_rel["n"],
                                                  pa_rel["packings"])} if pa_rel else {})
    pp = config["phic_protocols"]
    protocols = {f"{proto}|{n}|{kind}": merged(config, kind, pp["system"], pp["alpha"], n, k, proto)
                 for proto in pp["protocols"] for n, k in pp["packings"].items() for kind in ("phic", "dphi")}
    return {
        "phic_width": {f"{s}|{n}": m("phic", s, pw["alpha"], n, k) for s, by_n in pw["packings"].items()
                       for n, k in by_n.items()},
        "phic_protocols": protocols,
        "dz_sqrt": {**{f"{s}|{a:g}": m("dphi", s, a, v["n"], v["packings"]) for s, v in dz["systems"].items()
                       for a in dz_alphas(dz, s)},
                    **{f"collapse|{n}": m("dphi", dz["collapse"]["system"], dz["collapse"]["alpha"], n, k)
                       for n, k in dz["collapse"]["packings"].items()}},
        "gr_divergence": {s: m("dphi", s, 2.0, v["n"], v["packings"]) for s, v in gr["systems"].items()},
        "dos": {s: m("dphi", s, 2.0, v["n"], v["packings"]) for s, v in dos["systems"].items()},
        "moduli": {**{f"{s}|{a:g}": m("dphi", s, a, v["n"], moduli_packings(v, a)) for s, v in mod["systems"].items()
                      for a in mod["alphas"]}, **relaxed},
        "p_alpha": {**{s: m("dphi", s, pa["alpha"], v["n"], v["packings"]) for s, v in pa["systems"].items()},
                    **pa_relaxed},
        "accuracy_cost": acc,
        **ellipse_groups(config),
        **friction_groups(config),
    }


def ellipse_groups(config: dict) -> dict[str, dict[str, EnsembleRef]]:
    """The ellipse figures' merged ensembles: labels "<aspect_excess:g>"; ellipse_z_phi reads the
    phi_c band packings, ellipse_bands their pressure ladders (compressed from the same chunks).

    Args: config, the workflow config.  Returns: {figure: {label: EnsembleRef}}.
    """
    out = {}
    for fig, kind in (("ellipse_z_phi", "ellipse-phic"), ("ellipse_bands", "ellipse-pressure")):
        e = config[fig]
        out[fig] = {f"{x:g}": merged(config, kind, e["system"], 2.0, e["n"], e["packings"], aspect_excess=x)
                    for x in e["aspect_excess"]}
    return out


def friction_groups(config: dict) -> dict[str, dict[str, EnsembleRef]]:
    """The frictional figures' merged ensembles, labels "<alpha:g>|<mu:g>": one ensemble per
    (alpha, mu) of the ``friction`` block, shared by the four figures (the scaling figure adds the
    linear law's mu; the snapshot reads one; generalized_isostaticity adds the slow preparation's,
    labels "slow|<alpha:g>|<mu:g>").  Args: config.  Returns: {figure: {label: EnsembleRef}}.
    """
    f = config["friction"]

    def ref(alpha, mu):
        return merged(config, "friction", f["system"], alpha, f["n"], f["packings"], mu=mu)
    hertz = {f"{float(f['alpha']):g}|{float(m):g}": ref(f["alpha"], m) for m in f["mu"]}
    linear = {f"{float(f['linear_alpha']):g}|{float(m):g}": ref(f["linear_alpha"], m) for m in f["linear_mu"]}
    snap = config["friction_snapshot"]["mu"]
    slow = f.get("slow")
    slow_refs = {f"slow|{float(f['alpha']):g}|{float(m):g}":
                 merged(config, "friction", f["system"], f["alpha"], f["n"], slow["packings"], FRICTION_SLOW_PROTOCOL, mu=m)
                 for m in (slow["mu"] if slow else [])}
    return {"friction_zc": hertz, "generalized_isostaticity": {**hertz, **slow_refs}, "friction_scaling": {**hertz, **linear},
            "friction_snapshot": {f"{float(f['alpha']):g}|{float(snap):g}": ref(f["alpha"], snap)}}


def ellipse_pressures(config: dict, n: int, aspect_excess: float) -> list[float]:
    """The pressure ladder of the (N, aspect_excess) ellipse ensemble: ellipse_bands' pressures and
    its equal_z_pressure where it reads that ensemble, else none.  Args: config; n; aspect_excess.  Returns: sorted P (eps/d_small^2).
    """
    b = config["ellipse_bands"]
    if int(n) == int(b["n"]) and float(aspect_excess) in {float(x) for x in b["aspect_excess"]}:
        return sorted({float(p) for p in b["pressure"]} | {float(p) for p in b.get("equal_z_pressure", [])})
    return []


def moduli_packings(system: dict, alpha: float) -> int:
    """Packings of a moduli system at one alpha: its "packings", or its "packings_alpha" entry
    (alpha -> packings; the Hernian ladders are the costliest).

    Args: system, a block of ``config["moduli"]["systems"]``; alpha, the pair-law exponent.
    Returns: the number of seeds.
    """
    by_alpha = {float(a): int(k) for a, k in (system.get("packings_alpha") or {}).items()}
    return by_alpha.get(float(alpha), int(system["packings"]))


def producer(kind: str) -> str:
    """The rule that writes chunks of ``kind``.

    Args:
        kind: "phic", "dphi", "dphi-tol<t>", "prelax", "ellipse-phic" or "ellipse-pressure".
    Returns: "ensemble_phic", "ensemble_dphi", "ensemble_dphi_tol", "ensemble_prelax", "ellipse_phic"
        or "ellipse_pressure".
    """
    return {"phic": "ensemble_phic", "dphi": "ensemble_dphi", "prelax": "ensemble_prelax",
            "ellipse-phic": "ellipse_phic", "ellipse-pressure": "ellipse_pressure",
            "friction": "friction_compression"}.get(kind, "ensemble_dphi_tol")


def figure_chunks(config: dict, fig: str) -> list[ChunkRef]:
    """Every ensemble chunk a figure's data depends on (a Delta phi chunk also needs its phi_c chunk).

    Args:
        config: the workflow config.
        fig: a figure name of :data:`FIGURES`.
    Returns: the distinct :class:`ChunkRef`, sorted by job name.
    """
    out = {}
    for ref in groups(config)[fig].values():
        for c in ref.chunks(config):
            out[c.job] = c
            if c.kind not in ("phic", "ellipse-phic", "friction"):
                out[c.phic().job] = c.phic()
    return [out[k] for k in sorted(out)]


def figure_jobs(config: dict, fig: str) -> list[tuple[str, str]]:
    """(rule, job) of every job a figure's data depends on: chunks (a Delta phi chunk also needs
    its phi_c chunk), merges and the figure's own data job.

    Args:
        config: the workflow config.
        fig: a figure name of :data:`FIGURES`.
    Returns: the sorted (rule, job name) pairs.
    """
    jobs = {(c.rule, c.job) for c in figure_chunks(config, fig)}
    jobs |= {(ref.merge_rule, ref.job) for ref in groups(config)[fig].values()}
    jobs.add((f"{fig}_data", f"{fig}_data"))
    return sorted(jobs)


def benchmark_job(record: str) -> str:
    """Job name of a benchmark record file (its stem).

    Args:
        record: path of a ``.tsv`` benchmark record.
    Returns: the file name without folder and ``.tsv``.
    """
    return record.rsplit("/", 1)[-1].removesuffix(".tsv")


def job_seconds(record) -> float:
    """The cost of one job, in seconds, from its Snakemake benchmark record.

    Snakemake samples a job's CPU time every 0.5 s for its first 15 s and then every 30 s, so
    ``cpu_time`` misses whatever ran after the last sample (a 34 s phi_c chunk read 15 s where
    /usr/bin/time measured 37 s of user time).  Every job here is single-threaded and, under
    ``--cores 2`` on two cores, has a core of its own, so its wall time ``s`` is its CPU time up
    to what other load on the machine steals; the larger of the two is returned.  (On a shared
    or oversubscribed machine this counts waiting too: it is a job's seconds, not strictly CPU.)

    Args: record, path of a ``.tsv`` benchmark record or its table (pandas DataFrame).
    Returns: seconds.
    """
    import pandas as pd
    t = record if isinstance(record, pd.DataFrame) else pd.read_csv(record, sep="\t")
    cpu = pd.to_numeric(t["cpu_time"], errors="coerce").iloc[0] if "cpu_time" in t else float("nan")
    wall = float(t["s"].iloc[0])
    return float(max(wall, cpu)) if cpu == cpu else wall


def benchmark_path(config: dict, rule: str, job: str) -> str:
    """Benchmark record file of a job.

    Args:
        config: the workflow config (its scale).
        rule: the rule name.
        job: the job name.
    Returns: "results/<scale>/benchmarks/{rule}/{job}.tsv".
    """
    return f"{root(config)}/benchmarks/{rule}/{job}.tsv"


def check_config(config: dict) -> None:
    """Rules across fields that the JSON schema cannot state; ValueError naming the key.

    Args:
        config: a workflow config that already passed ``config/schema.yaml``.
    Rules: every system a figure names is defined under ``systems``; ranges increase (h_min <
    h_max, omega_range, accuracy_cost sizes, packings, n_max, fractions); Delta phi lists have no
    repeats; accuracy_cost's ensembles are ones its figures make (its dz system, alpha and N among
    dz_sqrt's, its moduli system and alpha among moduli's, its phi_c system among phic_width's).
    """
    systems = set(config["systems"])

    def need(key, names):
        for s in names:
            if s not in systems:
                raise ValueError(f"config: {key} names system {s!r}, which is not defined under 'systems' "
                                 f"(defined: {sorted(systems)})")

    def increasing(key, values):
        if any(b <= a for a, b in zip(values, values[1:])):
            raise ValueError(f"config: {key} must increase strictly, got {values}")

    need("phic_width.packings", config["phic_width"]["packings"])
    known = set(config["phi_c_protocols"])
    pp = config["phic_protocols"]
    for key, names in (("phi_c_protocol", [config["phi_c_protocol"]]), ("phic_protocols.protocols", pp["protocols"]),
                       ("phic_protocols.reference", [pp["reference"]])):
        for name in names:
            if name not in known:
                raise ValueError(f"config: {key} names protocol {name!r}, which is not defined under "
                                 f"'phi_c_protocols' (defined: {sorted(known)})")
    if pp["reference"] not in pp["protocols"]:
        raise ValueError(f"config: phic_protocols.reference {pp['reference']!r} must be one of phic_protocols.protocols")
    if len(set(pp["protocols"])) != len(pp["protocols"]):
        raise ValueError(f"config: phic_protocols.protocols repeats a name: {pp['protocols']}")
    need("phic_protocols.system", [pp["system"]])
    need("dz_sqrt.collapse.system", [config["dz_sqrt"]["collapse"]["system"]])
    for fig in ("dz_sqrt", "gr_divergence", "dos", "moduli", "p_alpha"):
        need(f"{fig}.systems", config[fig]["systems"])
        dphi = config[fig]["delta_phi"]
        if len(set(dphi)) != len(dphi):
            raise ValueError(f"config: {fig}.delta_phi repeats a value: {dphi}")
    for s, v in config["gr_divergence"]["systems"].items():
        if not v["h_min"] < v["h_max"]:
            raise ValueError(f"config: gr_divergence.systems.{s}: h_min must be < h_max, got {v['h_min']}, {v['h_max']}")
    increasing("dos.omega_range", config["dos"]["omega_range"])
    rel, pa_rel = config["moduli"].get("relaxed"), config["p_alpha"].get("relaxed")
    for key, block in (("moduli.relaxed", rel), ("p_alpha.relaxed", pa_rel)):
        if block:
            need(f"{key}.system", [block["system"]])
            increasing(f"{key}.pressure", block["pressure"])
    if rel and len(rel["affine_max_pressure"]) != len(rel["alphas"]):
        raise ValueError(f"config: moduli.relaxed.affine_max_pressure needs one value per alpha of "
                         f"moduli.relaxed.alphas {rel['alphas']}, got {rel['affine_max_pressure']}")
    if rel and rel["collapse"]["alpha"] not in rel["alphas"]:
        raise ValueError(f"config: moduli.relaxed.collapse.alpha {rel['collapse']['alpha']} must be one of "
                         f"moduli.relaxed.alphas {rel['alphas']}")
    ac = config["accuracy_cost"]
    need("accuracy_cost.*.system", [ac["dz"]["system"], ac["phic"]["system"], ac["moduli"]["system"]])
    for key in ("packings", "sizes"):
        increasing(f"accuracy_cost.dz.{key}", ac["dz"][key])
    increasing("accuracy_cost.phic.fractions", ac["phic"]["fractions"])
    increasing("accuracy_cost.phic.n_max", ac["phic"]["n_max"])
    increasing("accuracy_cost.moduli.packings", ac["moduli"]["packings"])
    dz, mod = config["dz_sqrt"], config["moduli"]
    if ac["dz"]["system"] not in dz["systems"] or ac["dz"]["alpha"] not in dz_alphas(dz, ac["dz"]["system"]) \
            or ac["dz"]["n"] not in ac["dz"]["sizes"]:
        raise ValueError("config: accuracy_cost.dz must name a dz_sqrt system and alpha, and its n must be one of "
                         f"its sizes, got {ac['dz']['system']!r}, alpha={ac['dz']['alpha']}, n={ac['dz']['n']}")
    if ac["moduli"]["system"] not in mod["systems"] or ac["moduli"]["alpha"] not in mod["alphas"]:
        raise ValueError("config: accuracy_cost.moduli must name a moduli system and alpha, got "
                         f"{ac['moduli']['system']!r}, alpha={ac['moduli']['alpha']}")
    if ac["phic"]["system"] not in config["phic_width"]["packings"]:
        raise ValueError(f"config: accuracy_cost.phic.system {ac['phic']['system']!r} has no phic_width.packings")
    ez, eb = config["ellipse_z_phi"], config["ellipse_bands"]
    for key, block in (("ellipse_z_phi", ez), ("ellipse_bands", eb)):
        need(f"{key}.system", [block["system"]])
        sysdef = config["systems"][block["system"]]
        if sysdef["dim"] != 2 or sysdef["size_distribution"] != "bidisperse":
            raise ValueError(f"config: {key}.system must be a 2D bidisperse system (ellipses), got {sysdef}")
        increasing(f"{key}.aspect_excess", block["aspect_excess"])
    increasing("ellipse_bands.pressure", eb["pressure"])
    increasing("ellipse_bands.omega_range", eb["omega_range"])
    # the bands compress ellipse_z_phi's phi_c chunks: the same system, N and a subset of its eps
    if eb["system"] != ez["system"] or eb["n"] != ez["n"] or not set(eb["aspect_excess"]) <= set(ez["aspect_excess"]):
        raise ValueError("config: ellipse_bands must share ellipse_z_phi's system and n and use a subset of its "
                         f"aspect_excess (its phi_c chunks), got {eb['system']}, {eb['n']}, {eb['aspect_excess']}")
    if float(eb["omega_s_pressure"]) not in {float(v) for v in eb["pressure"]}:
        raise ValueError(f"config: ellipse_bands.omega_s_pressure {eb['omega_s_pressure']} must be one of its pressures")
    fr = config["friction"]
    need("friction.system", [fr["system"]])
    sysdef = config["systems"][fr["system"]]
    if sysdef["dim"] != 2 or sysdef["size_distribution"] != "bidisperse":
        raise ValueError(f"config: friction.system must be a 2D bidisperse system (frictional discs), got {sysdef}")
    increasing("friction.pressure", fr["pressure"])
    increasing("friction.mu", fr["mu"])
    mus = {float(m) for m in fr["mu"]}
    if 0.0 not in mus:
        raise ValueError("config: friction.mu must hold 0 (the frictionless z_c friction_zc compares with)")
    for key, val in (("friction_zc.small_mu", config["friction_zc"]["small_mu"]),
                     ("friction_zc.large_mu", config["friction_zc"]["large_mu"]),
                     ("generalized_isostaticity.reference_mu", config["generalized_isostaticity"]["reference_mu"]),
                     ("friction_snapshot.mu", config["friction_snapshot"]["mu"])):
        if float(val) not in mus:
            raise ValueError(f"config: {key} = {val} must be one of friction.mu {sorted(mus)}")
    snap = config["friction_snapshot"]
    if float(snap["pressure"]) not in {float(v) for v in fr["pressure"]} or not 0 <= snap["seed"] < fr["packings"]:
        raise ValueError(f"config: friction_snapshot.pressure must be one of friction.pressure and its seed below "
                         f"friction.packings, got {snap['pressure']}, {snap['seed']}")
    if float(config["friction_scaling"]["alpha"]) != float(fr["alpha"]) or \
            float(config["friction_scaling"]["linear_alpha"]) != float(fr["linear_alpha"]):
        raise ValueError("config: friction_scaling.alpha and linear_alpha must be friction.alpha and linear_alpha")
    slow = fr["slow"]
    if not {float(m) for m in slow["mu"]} <= mus or int(slow["packings"]) > int(fr["packings"]):
        raise ValueError(f"config: friction.slow.mu must lie in friction.mu {sorted(mus)} and friction.slow.packings "
                         f"must not exceed friction.packings ({fr['packings']}: the same seeds), got {slow['mu']}, "
                         f"{slow['packings']}")


def unknown_keys(config: dict, schema: dict) -> None:
    """Refuse a key the schema does not know, naming it (and the nearest known key) in one line.

    Checked before the JSON-schema validation, whose message for a misspelt required key names
    the key it misses rather than the one that was typed.  Args: config; schema, the parsed
    ``config/schema.yaml``.  Raises ValueError.
    """
    import difflib

    def resolve(s):
        while isinstance(s, dict) and "$ref" in s:
            s = schema["$defs"][s["$ref"].rsplit("/", 1)[-1]]
        return s

    def walk(value, s, where):
        s = resolve(s)
        if not isinstance(value, dict) or not isinstance(s, dict):
            return
        props = s.get("properties", {})
        extra = s.get("additionalProperties", True)
        for key, v in value.items():
            if key in props:
                walk(v, props[key], f"{where}{key}.")
            elif extra is False:
                prefix = [k for k in props if str(key).startswith(k) or k.startswith(str(key))]
                near = difflib.get_close_matches(str(key), prefix or list(props), n=1, cutoff=0.0 if prefix else 0.5)
                hint = f"; did you mean {near[0]!r}?" if near else f"; known keys: {sorted(props)}"
                raise ValueError(f"config: unknown key {where}{key}{hint}")
            elif isinstance(extra, dict):
                walk(v, extra, f"{where}{key}.")

    walk(config, schema, "")


def fit_windows(config: dict) -> dict[str, dict]:
    """Every pre-registered fit window of a config with its written reason.

    Args: config, the workflow config.
    Returns: {path: {"values": {...}, "reason": str}}, paths like "dz_sqrt",
        "dz_sqrt.alternative_windows[0]", "dz_sqrt.collapse", "gr_divergence", "moduli".
        ``tests/test_windows.py`` holds them against ``tests/data/windows.json``: a window may
        change only together with its reason.
    """
    out = {}

    def alternatives(path, block):
        for k, w in enumerate(block.get("alternative_windows", ())):
            out[f"{path}.alternative_windows[{k}]"] = {"values": {key: v for key, v in sorted(w.items())
                                                                   if key != "reason"}, "reason": w["reason"]}
    dz = config["dz_sqrt"]
    out["dz_sqrt"] = {"values": {"min_dphi_n2": dz["min_dphi_n2"], "max_dphi": dz["max_dphi"],
                                 "ohern_max_dphi": dz["ohern_max_dphi"]},
                      "reason": dz["window_reason"]}
    alternatives("dz_sqrt", dz)
    col = dz["collapse"]
    out["dz_sqrt.collapse"] = {"values": {"max_dphi": col["max_dphi"], "fit_min_dphi_n2": col["fit_min_dphi_n2"]},
                               "reason": col["window_reason"]}
    alternatives("dz_sqrt.collapse", col)
    pw = config["phic_width"]
    out["phic_width"] = {"values": {"n_min": dict(sorted(pw["n_min"].items())), "q6_max": pw["q6_max"]},
                         "reason": pw["window_reason"]}
    alternatives("phic_width", pw)
    gr = config["gr_divergence"]
    out["gr_divergence"] = {"values": {**{s: [v["h_min"], v["h_max"]] for s, v in sorted(gr["systems"].items())},
                                       "h_star_factor": gr["h_star_factor"]},
                            "reason": gr["window_reason"]}
    alternatives("gr_divergence", gr)
    pk = config["ellipse_z_phi"]["peak_fit"]
    out["ellipse_z_phi.peak_fit"] = {"values": {k: pk[k] for k in ("eps_min", "eps_max", "degree", "degree_alternatives")},
                                     "reason": pk["reason"]}
    ext = config["phic_protocols"]["shift_extrapolation"]
    out["phic_protocols.shift_extrapolation"] = {"values": {"nu": ext["nu"], "nu_alternatives": ext["nu_alternatives"]},
                                                 "reason": ext["reason"]}
    for fig, keys in (("dos", ("min_dphi_n2", "max_dphi")), ("moduli", ("min_dphi_n2", "max_dphi", "affine_max_dphi")),
                      ("p_alpha", ("min_dphi_n2", "max_dphi"))):
        out[fig] = {"values": {k: config[fig][k] for k in keys}, "reason": config[fig]["window_reason"]}
        alternatives(fig, config[fig])
    rel = config["moduli"].get("relaxed")
    if rel:
        out["moduli.relaxed"] = {"values": {k: rel[k] for k in ("min_dz_n", "max_pressure", "affine_max_pressure")},
                                 "reason": rel["window_reason"]}
        alternatives("moduli.relaxed", rel)
        out["moduli.relaxed.collapse"] = {"values": {"min_pn2": rel["collapse"]["min_pn2"]},
                                          "reason": rel["collapse"]["window_reason"]}
        alternatives("moduli.relaxed.collapse", rel["collapse"])
    pa_rel = config["p_alpha"].get("relaxed")
    if pa_rel:
        out["p_alpha.relaxed"] = {"values": {k: pa_rel[k] for k in ("min_dz_n", "max_pressure")},
                                  "reason": pa_rel["window_reason"]}
        alternatives("p_alpha.relaxed", pa_rel)
    for fig, keys in (("ellipse_z_phi", ("onset_min", "onset_max")),
                      ("ellipse_bands", ("gap_ratio", "omega_s_pressure", "omega_s_min", "omega_s_max")),
                      ("friction_zc", ("fit_max_pressure",)),
                      ("generalized_isostaticity", ("fit_max_pressure", "beta", "beta_alternatives")),
                      ("friction_scaling", ("fit_max_pressure", "min_excess"))):
        out[fig] = {"values": {k: config[fig][k] for k in keys}, "reason": config[fig]["window_reason"]}
        alternatives(fig, config[fig])
    return out
