"""Ensembles of packings: one specification, one record per packing (fixed N, d, alpha, size
distribution, protocol).  The dataset schema and its readers live in ``io.ensemble``.

Protocols:

* ``"phi_c"``     the band packing at each seed's own phi_c only;
* ``"delta_phi"`` every seed compressed to each requested Delta phi above its phi_c;
* ``"pressure"``  every seed brought to each requested pressure (fixed square cell);
* ``"pressure_relaxed"`` every seed brought to each requested pressure in a cell whose volume and
  shears relax (shear-stabilized, ``jamming.at_pressure_relaxed``);
* ``"fixed_phi"`` the quench at ``phi_start`` alone (no phi_c search).

The phi_c search follows the spec's ``phi_c_protocol`` (``jamming.PhiCProtocol``, default
O'Hern's walk from below jamming); every dataset records its name and parameters.

Each seed's random start and minimizations are deterministic: the same seed gives the same
positions to the last bit.
"""
from __future__ import annotations

import logging
import time
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from ..model import particles
from ..model.ellipses import random_ellipses
from ..model.potentials import check_alpha
from ..solvers.minimize import MinimizeResult, NotConvergedError
from .jamming import (ENERGY_BAND, PhiCProtocol, as_protocol, at_pressure, at_pressure_relaxed, compress_packing, walk_alpha,
                      find_phi_c, press_packing, quench, random_packing, relax_at_pressure)

PROTOCOLS = ("phi_c", "delta_phi", "pressure", "pressure_relaxed", "fixed_phi")
ELLIPSE_PROTOCOLS = ("phi_c", "pressure")
log = logging.getLogger(__name__)


@dataclass(frozen=True)
class EnsembleSpec:
    """What an ensemble is made of; serialized as JSON into every dataset (``parameters``).

    Args:
        n: number of particles N.
        dim: 2 or 3.
        seeds: random seeds, one packing start each.
        protocol: one of :data:`PROTOCOLS`.
        values: Delta phi ("delta_phi") or pressures in eps/d_small^d ("pressure",
            "pressure_relaxed"), each reached from every seed.
        alpha: exponent of V = (eps/alpha) delta^alpha.
        size_distribution: default by dimension (2D bidisperse, 3D monodisperse).
        phi_start: packing fraction of the random start (default: the phi_c protocol's, O'Hern's
            0.80 / 0.60 below jamming; "fixed_phi": ``particles.default_phi_start``).
        tol: force-residual target of every minimization (relative to the mean contact force).
        energy_band: O'Hern's band of E/N for phi_c (eps).
        phi_c_protocol: how phi_c is found, a ``jamming.PhiCProtocol``, its name or its fields
            (default "ohern"); stored resolved (start phi and step filled in); None for "fixed_phi".
        aspect_excess: soft ellipses of aspect ratio 1 + aspect_excess (``model.ellipses``; 2D
            bidisperse, protocols "phi_c" and "pressure", O'Hern's walk) instead of spheres (None).
        eps: energy scale of the pair law, fixed to 1 (not an init argument).
    """

    n: int
    dim: int
    seeds: tuple
    protocol: str = "delta_phi"
    values: tuple = ()
    alpha: float = 2.0
    size_distribution: str | None = None
    phi_start: float | None = None
    tol: float = 1e-12
    energy_band: tuple = ENERGY_BAND
    phi_c_protocol: PhiCProtocol | str | dict | None = "ohern"
    aspect_excess: float | None = None
    eps: float = field(default=1.0, init=False)

    def __post_init__(self):
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        set_("dim", particles.check_dim(self.dim))
        set_("n", particles.check_n(self.n))
        set_("alpha", check_alpha(self.alpha))
        if self.protocol not in PROTOCOLS:
            raise ValueError(f"protocol must be one of {PROTOCOLS}, got {self.protocol!r}")
        dist = self.size_distribution or particles.default_size_distribution(self.dim)
        particles.radii(2, dist)  # validates the name
        set_("size_distribution", dist)
        seeds = tuple(int(s) for s in self.seeds)
        if not seeds:
            raise ValueError("seeds must be a non-empty sequence of integers")
        set_("seeds", seeds)
        set_("values", tuple(float(v) for v in self.values))
        if self.protocol in ("delta_phi", "pressure", "pressure_relaxed") and not self.values:
            raise ValueError(f"protocol {self.protocol!r} needs a non-empty list of values")
        if self.protocol == "fixed_phi":
            set_("phi_c_protocol", None)
            set_("phi_start", particles.check_phi(self.phi_start or particles.default_phi_start(self.dim, dist)))
        else:
            proto = as_protocol(self.phi_c_protocol if self.phi_c_protocol is not None else "ohern")
            if self.phi_start is not None:
                if proto.phi_start is not None and proto.phi_start != float(self.phi_start):
                    raise ValueError(f"phi_start {self.phi_start!r} contradicts the phi_c protocol's "
                                     f"phi_start {proto.phi_start!r}")
                proto = replace(proto, phi_start=float(self.phi_start))
            proto = proto.resolved(self.dim, dist)
            set_("phi_c_protocol", proto)
            set_("phi_start", proto.phi_start)
        set_("energy_band", tuple(float(e) for e in self.energy_band))
        if self.aspect_excess is not None:
            ex = float(self.aspect_excess)
            if not (np.isfinite(ex) and 0.0 <= ex <= 10.0):
                raise ValueError(f"aspect_excess (a/b - 1) must lie in [0, 10], got {self.aspect_excess!r}")
            if self.dim != 2 or self.size_distribution != "bidisperse":
                raise ValueError(f"ellipses (aspect_excess) are 2D bidisperse, got dim={self.dim}, "
                                 f"size_distribution={self.size_distribution!r}")
            if self.protocol not in ELLIPSE_PROTOCOLS or self.phi_c_protocol.name != "ohern":
                raise ValueError(f"ellipse ensembles support protocols {ELLIPSE_PROTOCOLS} with the 'ohern' "
                                 f"phi_c walk, got {self.protocol!r} / {self.phi_c_protocol.name!r}")
            set_("aspect_excess", ex)

    def parameters(self) -> dict:
        """The spec as a JSON-ready dict (lists for tuples; no aspect_excess for spheres)."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()
                if not (k == "aspect_excess" and v is None)}

    def start(self, seed: int):
        """The random (T = infinity) start of one seed at ``phi_start``: spheres or ellipses."""
        if self.aspect_excess is not None:
            return random_ellipses(self.n, self.phi_start, self.aspect_excess, seed, self.alpha)
        return random_packing(self.n, self.dim, self.phi_start, seed, self.alpha, self.size_distribution)


@dataclass(frozen=True)
class PackingRecord:
    """One packing of an ensemble with its history.

    Args:
        result: the final minimization (its packing, energy, stress, convergence flags).
        phi_c: the seed's jamming packing fraction (band phi minus its Delta phi estimate; NaN for
            "fixed_phi").
        phi_band: phi of the seed's band packing, O'Hern's phi_c (NaN for "fixed_phi").
        wall_time_phi_c: s spent on the seed's phi_c search.
        in_band: the search ended in the energy band.
        delta_phi_target: the requested Delta phi (NaN when not requested).
        pressure_target: the requested pressure, eps/d_small^d (NaN when not requested).
        seed: the random seed of the start.
    """

    result: MinimizeResult
    phi_c: float
    phi_band: float
    wall_time_phi_c: float
    in_band: bool
    delta_phi_target: float
    pressure_target: float
    seed: int
    rejam: "Rejam | None" = None


@dataclass(frozen=True)
class Rejam:
    """An unjammed rung re-jammed with its own phi_c (issue 27): O'Hern's walk from the unjammed
    state to a new band packing, then the same Delta phi above that packing's phi_c.

    Args:
        phi_c: the new jamming packing fraction (1).
        result: the minimized state at phi_c + Delta phi (a MinimizeResult; it may unjam again).
        in_band: the new walk ended in the energy band (as ``PackingRecord.in_band`` of the seed's).
    """

    phi_c: float
    result: MinimizeResult
    in_band: bool


def rejam(res: MinimizeResult, delta_phi: float, tol: float, band=ENERGY_BAND) -> Rejam | None:
    """Re-jam an unjammed compression with its own phi_c: O'Hern's walk from the unjammed state
    ``res`` (it compresses until jammed, then brackets the band), then ``delta_phi`` above the
    new phi_c.  None when the walk fails (logged).

    Args: res, the converged, unjammed state of a rung; delta_phi, the rung's Delta phi (1); tol,
    the force-residual target; band, O'Hern's E/N band (eps).
    """
    try:
        jam = find_phi_c(res, "ohern", band=band, tol=tol)
    except (NotConvergedError, RuntimeError) as err:
        log.warning("re-jam walk failed (%s)", err)
        return None
    return Rejam(jam.phi_c, compress_packing(jam.result.packing, jam.phi_c, delta_phi, tol=tol,
                                             raise_on_fail=False), jam.in_band)


@dataclass(frozen=True)
class JammedSeed:
    """A seed's phi_c packing as an ensemble stores it (what compressions start from).

    Args:
        packing: the band packing (a Packing; positions and radii in d_small).
        phi_c: its jamming packing fraction (band phi minus its Delta phi estimate).
        phi_band: its phi (O'Hern's phi_c).
        wall_time_phi_c: s spent on the phi_c search.
        in_band: the search ended in the energy band.
        seed: the random seed of the start.
    """

    packing: object
    phi_c: float
    phi_band: float
    wall_time_phi_c: float
    in_band: bool
    seed: int


def generate(spec: EnsembleSpec, progress=None) -> tuple[list[PackingRecord], list[int]]:
    """Make every packing of ``spec``.

    A seed whose phi_c search fails is skipped and listed, not fatal; non-converged compressions
    are recorded with their flag.  RuntimeError when no packing at all could be made.

    Args:
        spec: the ensemble.
        progress: optional callable(done, total), called after each seed that was not skipped.
    Returns: (records, one per (seed, value), or per seed for "phi_c" and "fixed_phi"; seeds whose
        phi_c search failed).
    """
    records, failed = [], []
    nan = float("nan")
    t0 = time.perf_counter()
    for k, seed in enumerate(spec.seeds):
        if spec.protocol == "fixed_phi":
            res = quench(spec.n, spec.dim, spec.phi_start, seed, spec.alpha, spec.size_distribution, tol=spec.tol)
            records.append(PackingRecord(res, nan, nan, 0.0, False, nan, nan, seed))
        else:
            start = spec.start(seed)
            try:
                jam = find_phi_c(start, spec.phi_c_protocol, band=spec.energy_band, tol=spec.tol)
            except (NotConvergedError, RuntimeError) as err:
                # one stubborn seed must not sink a chunk of a hundred: skip it, loudly, and list it
                log.warning("seed %d: phi_c search failed (%s); seed skipped", seed, err)
                failed.append(seed)
                continue
            base = (jam.phi_c, jam.phi_band, jam.wall_time, jam.in_band)
            if spec.protocol == "phi_c":
                records.append(PackingRecord(jam.result, *base, nan, nan, seed))
            for v in spec.values:
                if spec.protocol == "delta_phi":
                    res = compress_packing(jam.result.packing, jam.phi_c, v, tol=spec.tol, raise_on_fail=False)
                    records.append(PackingRecord(res, *base, v, nan, seed))
                elif spec.protocol == "pressure":
                    res = at_pressure(jam, v, tol=spec.tol, raise_on_fail=False)
                    records.append(PackingRecord(res, *base, nan, v, seed))
                elif spec.protocol == "pressure_relaxed":
                    res = at_pressure_relaxed(jam, v, tol=spec.tol, raise_on_fail=False)
                    records.append(PackingRecord(res, *base, nan, v, seed))
        if progress:
            progress(k + 1, len(spec.seeds))
        log.info("seed %d done (%d/%d), %.1f s", seed, k + 1, len(spec.seeds), time.perf_counter() - t0)
    if not records:
        raise RuntimeError(f"no packing of seeds {list(spec.seeds)} could be made (failed: {failed})")
    return records, failed


def compress_seeds(seeds: list[JammedSeed], delta_phis, tol: float = 1e-12, progress=None,
                   alpha: float | None = None, rejam_unjammed: bool = False) -> list[PackingRecord]:
    """Protocol (c) for stored phi_c packings: each compressed to every Delta phi (flagged, not fatal
    when a minimization does not converge).

    Args:
        seeds: the stored phi_c packings.
        delta_phis: the Delta phi = phi - phi_c to reach (1).
        tol: force-residual target of every minimization.
        progress: optional callable(done, total), called after each seed.
        alpha: the pair law to compress with (None: the stored one); another law than the stored
            one only where the walk of that law is the stored one's
            (``jamming.walk_alpha``: alpha < 2 from harmonic phi_c packings, the law switched at the band).
        rejam_unjammed: a converged rung that unjammed is also re-jammed with its own phi_c
            (:func:`rejam`, the record's ``rejam``): the third selection rule of the ladder fits.
    Returns: records, seed-major: every Delta phi of the first seed, then of the next.
    """
    records = []
    for k, s in enumerate(seeds):
        start = s.packing
        if alpha is not None and float(alpha) != start.alpha:
            if walk_alpha(alpha) != start.alpha:
                raise ValueError(f"alpha: phi_c packings walked with alpha = {start.alpha:g} cannot be compressed "
                                 f"with alpha = {alpha:g} (its phi_c walk runs with alpha = {walk_alpha(alpha):g})")
            start = replace(start, alpha=float(alpha))
        for v in delta_phis:
            res = compress_packing(start, s.phi_c, v, tol=tol, raise_on_fail=False)
            again = rejam(res, v, tol) if rejam_unjammed and res.converged and not res.jammed else None
            records.append(PackingRecord(res, s.phi_c, s.phi_band, s.wall_time_phi_c, s.in_band, v,
                                         float("nan"), s.seed, again))
        if progress:
            progress(k + 1, len(seeds))
    return records


def press_seeds(seeds: list[JammedSeed], pressures, tol: float = 1e-12, progress=None) -> list[PackingRecord]:
    """Protocol "pressure" for stored phi_c packings (fixed cell; any model): each brought to
    every pressure (``jamming.press_packing``; flagged, not fatal, when a minimization does not converge).

    Args:
        seeds: the stored phi_c packings.
        pressures: the targets (eps/d_small^d).
        tol: force-residual target of every minimization.
        progress: optional callable(done, total), called after each seed.
    Returns: records, seed-major: every pressure of the first seed, then of the next.
    """
    return _pressure_ladders(press_packing, seeds, pressures, tol, progress)


def relax_seeds(seeds: list[JammedSeed], pressures, tol: float = 1e-12, progress=None) -> list[PackingRecord]:
    """Protocol (e) for stored phi_c packings: each brought to every pressure in a relaxed cell
    (flagged, not fatal, when a minimization does not converge).

    Args:
        seeds: the stored phi_c packings.
        pressures: the P0 to reach (eps/d_small^d).
        tol: force-residual target of every minimization (the stress target is the solver's).
        progress: optional callable(done, total), called after each seed.
    Returns: records, seed-major: every pressure of the first seed, then of the next.
    """
    return _pressure_ladders(relax_at_pressure, seeds, pressures, tol, progress)


def _pressure_ladders(step, seeds, pressures, tol, progress) -> list[PackingRecord]:
    """Every seed's band packing brought to every pressure by ``step(packing, phi_c, P, ...)``."""
    records = []
    for k, s in enumerate(seeds):
        for v in pressures:
            res = step(s.packing, s.phi_c, v, tol=tol, raise_on_fail=False)
            records.append(PackingRecord(res, s.phi_c, s.phi_band, s.wall_time_phi_c, s.in_band, float("nan"),
                                         float(v), s.seed))
        if progress:
            progress(k + 1, len(seeds))
    return records
