"""Ensemble datasets: schema, writers, readers and the streaming merge of chunks.

One netCDF dataset per ensemble (dimensions ``packing``, ``particle``, ``dim``); the packings
themselves are made by ``protocols.ensembles`` from an :class:`EnsembleSpec`, whose JSON is the
dataset's ``parameters`` attribute.
"""
from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import xarray as xr

from ..analysis.tables import at_targets, usable
from ..model import particles
from ..model.box import Box
from ..model.ellipses import EllipsePacking
from ..model.packing import Packing
from ..observables.contacts import contact_network
from ..protocols.ensembles import (PROTOCOLS, EnsembleSpec, JammedSeed, PackingRecord, compress_seeds, press_seeds,
                                   relax_seeds, generate)
from ..protocols.jamming import ENERGY_BAND, walk_alpha
from ..solvers.enthalpy import STRESS_TOL
from .atomic import atomic_path
from .netcdf import write_atomic
from .provenance import provenance

log = logging.getLogger(__name__)
__all__ = ["PROTOCOLS", "EnsembleSpec", "make_ensemble", "jammed_seeds", "compress_ensemble", "write_ensemble",
           "packing_from_dataset", "packings_by_target", "packings_by_pressure", "merge_chunks", "open_lazily",
           "relax_ensemble", "press_ensemble"]

#: 0/1 flags of every packing and their meanings
FLAGS = {"converged": "not_converged converged", "jammed": "unjammed jammed", "in_band": "across_a_jump in_band"}

# (long_name, units) of every per-packing variable
VARIABLES = {
    "position": ("particle centre (cell centred on the origin, as minimized: folding would re-round)", "d_small"),
    "radius": ("particle radius", "d_small"),
    "minor": ("minor semi-axis b of each ellipse (major a = (1 + aspect_excess) b)", "d_small"),
    "theta": ("orientation of each ellipse's major axis against x", "rad"),
    "box_length": ("periodic box edge length (diagonal of the cell matrix)", "d_small"),
    "box_tilt": ("tilt strains [g_xy, g_xz, g_yz] of the cell, h_ab = g_ab L_b (0 in 2D beyond xy)", "1"),
    "box_cell": ("cell matrix h (columns: the cell vectors), upper triangular", "d_small"),
    "phi": ("packing fraction (rattlers included)", "1"),
    "phi_c": ("jamming packing fraction of this packing (band phi minus its Delta phi estimate)", "1"),
    "phi_band": ("packing fraction of the state with E/N in the energy band (O'Hern 2003 phi_c)", "1"),
    "delta_phi": ("excess packing fraction phi - phi_c", "1"),
    "delta_phi_target": ("requested excess packing fraction", "1"),
    "pressure_target": ("requested pressure", "eps d_small^-d"),
    "pressure": ("virial pressure (1/(d V)) sum f_ij r_ij", "eps d_small^-d"),
    "stress": ("virial stress tensor", "eps d_small^-d"),
    "stress_residual": ("max |sigma_ab - P0 delta_ab| / P0 of a relaxed-cell packing (NaN at fixed cell)", "1"),
    "energy": ("total elastic energy", "eps"),
    "z": ("mean contact number of non-rattlers", "1"),
    "n_contacts": ("contacts between non-rattlers", "1"),
    "isostatic_excess": ("N_c - [d(N'-1)+1] over non-rattlers (Goodrich 2012)", "1"),
    "n_rattlers": ("number of rattlers", "1"),
    "is_rattler": ("particle is a rattler (fewer than d+1 contacts, iterated)", "1"),
    "force_residual": ("max net force on non-rattlers / mean contact force", "1"),
    "float64_floor": ("float64 floor of the force residual, eps_mach L / <sigma delta>", "1"),
    "convergence_target": ("residual the minimization converged to, max(tol, factor*floor)", "1"),
    "iterations": ("FIRE iterations of the final minimization", "1"),
    "newton_steps": ("Newton polish steps of the final minimization", "1"),
    "wall_time": ("wall time of the final minimization", "s"),
    "wall_time_phi_c": ("wall time of this seed's phi_c search (shared by its packings)", "s"),
    "converged": ("minimization converged to a stable minimum (1) or not (0)", "1"),
    "stability_restarts": ("kicks off unstable stationary points (negative or unpredicted zero modes) before the "
                           "final minimization was accepted (solvers.stability)", "1"),
    "lowest_eigenvalue": ("lowest eigenvalue of the backbone dynamical matrix beyond the d translations, over "
                          "the zero-mode threshold 1e-10 |D|_inf (NaN where not tested)", "1"),
    "jammed": ("state has finite energy (1) or relaxed to zero energy (0)", "1"),
    "in_band": ("phi_c search ended in the energy band (1) or across a jump (0)", "1"),
    "seed": ("random seed of the initial positions", "1"),
    "rejam_phi_c": ("an unjammed rung re-jammed with its own phi_c (issue 27): that phi_c (NaN: not re-jammed)", "1"),
    "rejam_jammed": ("the re-jammed rung at rejam_phi_c + Delta phi is jammed and converged (1), not (0); NaN: not "
                     "re-jammed", "1"),
    "rejam_z": ("z of non-rattlers of the re-jammed rung", "1"),
    "rejam_isostatic_excess": ("N_c - [d(N'-1)+1] of the re-jammed rung", "1"),
    "rejam_n_rattlers": ("rattlers of the re-jammed rung", "1"),
    "rejam_pressure": ("pressure of the re-jammed rung", "eps d_small^-d"),
    "rejam_in_band": ("the re-jam's O'Hern walk ended in the energy band (1), not (0); NaN: not re-jammed", "1"),
    "rejam_position": ("particle centres of the re-jammed rung (NaN: not re-jammed)", "d_small"),
    "rejam_box_length": ("box edge lengths of the re-jammed rung (NaN: not re-jammed)", "d_small"),
}

#: the re-jam variables (written only by ensembles made with ``rejam_unjammed``)
REJAM = ("rejam_phi_c", "rejam_jammed", "rejam_z", "rejam_isostatic_excess", "rejam_n_rattlers", "rejam_pressure",
         "rejam_in_band")


def _rejam_variables(rec: PackingRecord) -> dict:
    """The re-jam variables of one record (NaN where the rung was not re-jammed), with the
    re-jammed packing itself (``rejam_position``, ``rejam_box_length``) for the figures whose
    observables need it (:func:`packings_by_target` with ``rejammed``)."""
    out = dict.fromkeys(REJAM, np.nan)
    shape = rec.result.packing.positions.shape
    out.update(rejam_position=np.full(shape, np.nan), rejam_box_length=np.full(shape[1], np.nan))
    if rec.rejam is None:
        return out
    res = rec.rejam.result
    out.update(rejam_position=np.asarray(res.packing.positions, float),
               rejam_box_length=np.asarray(res.packing.box.lengths, float))
    net = contact_network(res.packing)
    ok = bool(res.converged and res.jammed)
    out.update(rejam_phi_c=rec.rejam.phi_c, rejam_jammed=float(ok), rejam_pressure=res.pressure,
               rejam_z=net.z if res.jammed else 0.0, rejam_isostatic_excess=float(net.isostatic_excess),
               rejam_n_rattlers=float(net.n_rattlers), rejam_in_band=float(rec.rejam.in_band))
    return out


def _variables(rec: PackingRecord) -> dict:
    """The per-packing variables of one record (schema :data:`VARIABLES`)."""
    res = rec.result
    p = res.packing
    net = contact_network(p)
    return dict(
        position=p.positions, box_length=p.box.lengths.copy(), box_tilt=p.box.tilt,
        box_cell=np.array(p.box.cell), phi=p.phi, phi_c=rec.phi_c,
        phi_band=rec.phi_band, delta_phi=p.phi - rec.phi_c, delta_phi_target=rec.delta_phi_target,
        pressure_target=rec.pressure_target, pressure=res.pressure, stress=res.stress,
        stress_residual=getattr(res, "stress_residual", np.nan), energy=res.energy,
        z=net.z if res.jammed else 0.0, n_contacts=net.n_backbone_contacts,
        isostatic_excess=net.isostatic_excess, n_rattlers=net.n_rattlers,
        is_rattler=net.is_rattler.astype(np.int8), force_residual=res.residual,
        float64_floor=res.floor, convergence_target=res.target, iterations=res.fire_steps,
        newton_steps=res.newton_steps, wall_time=res.wall_time, wall_time_phi_c=rec.wall_time_phi_c,
        converged=int(res.converged), jammed=int(res.jammed), in_band=int(rec.in_band), seed=rec.seed,
        stability_restarts=res.stability_restarts, lowest_eigenvalue=res.lowest_eigenvalue,
        **({"theta": p.theta} if hasattr(p, "theta") else {}))


def make_ensemble(n: int, dim: int, seeds, protocol: str = "delta_phi", values=(), alpha: float = 2.0,
                  size_distribution: str | None = None, phi_start: float | None = None,
                  tol: float = 1e-12, band=ENERGY_BAND, progress=None, phi_c_protocol="ohern",
                  aspect_excess: float | None = None) -> xr.Dataset:
    """Make the packings of one ensemble (``protocols.ensembles.generate``) as a dataset.

    The arguments are those of :class:`~jamrepro.protocols.ensembles.EnsembleSpec`, plus ``progress``.

    Args:
        n: number of particles N.
        dim: 2 or 3.
        seeds: random seeds, one packing start each.
        protocol: one of :data:`PROTOCOLS`.
        values: Delta phi ("delta_phi") or pressures in eps/d_small^d ("pressure"), the same for
            every seed.
        alpha: exponent of V = (eps/alpha) delta^alpha.
        size_distribution: default by dimension (2D bidisperse, 3D monodisperse).
        phi_start: packing fraction of the random start (default: the phi_c protocol's).
        tol: force-residual target of every minimization.
        band: O'Hern's band of E/N for phi_c (eps).
        progress: optional callable(done, total), called after each seed.
        phi_c_protocol: a ``jamming.PhiCProtocol``, its name or its fields (default "ohern").
        aspect_excess: soft ellipses a/b = 1 + aspect_excess (2D bidisperse) instead of spheres
            (None); their minor semi-axes are the disc radii, stored as ``minor``, with ``theta``.
    Returns: the ensemble dataset (schema :data:`VARIABLES`; dimensions packing, particle, dim),
        seeds whose phi_c search failed in its ``failed_seeds`` attribute, the phi_c protocol's
        name and parameters (JSON) in ``phi_c_protocol`` and ``phi_c_protocol_parameters``.
    """
    spec = EnsembleSpec(n, dim, tuple(seeds), protocol, tuple(values), alpha, size_distribution, phi_start,
                        tol, tuple(band), phi_c_protocol, aspect_excess)
    records, failed = generate(spec, progress)
    return _dataset(records, particles.radii(spec.n, spec.size_distribution),
                    dict(spec.parameters(), failed_seeds=failed))


def jammed_seeds(phic: xr.Dataset) -> list[JammedSeed]:
    """The phi_c packings of a ``"phi_c"`` ensemble, as compressions start from them.

    Args:
        phic: an ensemble dataset of protocol "phi_c" (ValueError otherwise).
    Returns: [JammedSeed, ...], one per entry along ``packing``.
    """
    if phic.attrs.get("protocol") != "phi_c":
        raise ValueError(f"compress_ensemble needs a 'phi_c' ensemble, got protocol {phic.attrs.get('protocol')!r}")
    out = []
    for k in range(phic.sizes["packing"]):
        e = phic.isel(packing=k)
        out.append(JammedSeed(packing_from_dataset(phic, k), float(e.phi_c), float(e.phi_band),
                              float(e.wall_time_phi_c), bool(e.in_band), int(e.seed)))
    return out


def compress_ensemble(phic: xr.Dataset, delta_phis, tol: float = 1e-12, progress=None,
                      alpha: float | None = None, seeds: range | None = None,
                      rejam_unjammed: bool = False) -> xr.Dataset:
    """Compress every phi_c packing of a ``"phi_c"`` ensemble to each Delta phi (protocol (c)).

    This is how figures share packings: one phi_c ensemble feeds the phi_c statistics and,
    compressed, every Delta phi ladder made from the same seeds (and, for alpha < 2, with the
    law switched at the band: the Hernian ladders start from the harmonic phi_c packings).

    Args:
        phic: an ensemble dataset of protocol "phi_c".
        delta_phis: the Delta phi = phi - phi_c to reach (1), non-empty.
        tol: force-residual target of every minimization.
        progress: optional callable(done, total), called after each seed.
        alpha: the pair law to compress with (None: the ensemble's; see
            ``protocols.ensembles.compress_seeds``).
        seeds: compress only the packings of these seeds (None: all; a Delta phi chunk cut from
            a larger phi_c chunk, ``pipeline.plan.chunk_size``); every one must lie in the
            ensemble's seeds (ValueError otherwise).
        rejam_unjammed: re-jam every converged rung that unjammed with its own phi_c (O'Hern's
            walk from it, ``protocols.ensembles.rejam``) and store the ``rejam_*`` variables;
            only for ensembles whose phi_c protocol is O'Hern's (ValueError otherwise: a re-jam
            by another walk would mix protocols).
    Returns: a "delta_phi" ensemble dataset (``source_protocol`` "phi_c" in its parameters, and
        ``phi_c_walk_alpha``, the law of the phi_c walk), one packing per (seed, Delta phi);
        non-converged compressions are flagged, not dropped.
    """
    jammed, params = _seed_subset(phic, seeds)
    values = [float(v) for v in delta_phis]
    if not values:
        raise ValueError("delta_phis must be a non-empty list")
    law = walk_law(params)
    if rejam_unjammed and (protocol_name(params) != "ohern" or law != "own"):
        raise ValueError(f"rejam_unjammed: re-jamming walks O'Hern's protocol with the packing's own law, the "
                         f"ensemble's is {protocol_name(params)!r} with walk_law {law!r}")
    records = compress_seeds(jammed, values, tol, progress, alpha, rejam_unjammed)
    walked = walk_alpha(float(params["alpha"]), law)
    params.update(protocol="delta_phi", values=values, tol=tol, source_protocol="phi_c",
                  alpha=float(params["alpha"]) if alpha is None else float(alpha), phi_c_walk_alpha=walked)
    if rejam_unjammed:
        params.update(rejam_unjammed=True)
    return _dataset(records, _sizes(phic), params)


def _seed_subset(phic: xr.Dataset, seeds) -> tuple[list[JammedSeed], dict]:
    """The phi_c packings of ``seeds`` (None: all) and the ensemble's parameters restricted to them.

    Args: phic, a "phi_c" ensemble; seeds, an iterable of seeds that must all lie in the ensemble's
    seeds (ValueError otherwise), or None.  Returns: ([JammedSeed, ...], parameters dict).
    """
    params = json.loads(phic.attrs["parameters"])
    jammed = jammed_seeds(phic)
    if seeds is None:
        return jammed, params
    wanted = {int(s) for s in seeds}
    if not wanted <= set(params["seeds"]):
        raise ValueError(f"seeds must lie in the phi_c ensemble's seeds {params['seeds'][0]} ... "
                         f"{params['seeds'][-1]}, got {min(wanted)} ... {max(wanted)}")
    params.update(seeds=[s for s in params["seeds"] if s in wanted],
                  failed_seeds=[s for s in params.get("failed_seeds", []) if s in wanted])
    return [j for j in jammed if j.seed in wanted], params


def _sizes(ds: xr.Dataset) -> np.ndarray:
    """Per-particle sizes of an ensemble: the radii, or the minor semi-axes of ellipses."""
    return ds["minor"].values if "minor" in ds else ds["radius"].values


def press_ensemble(phic: xr.Dataset, pressures, tol: float = 1e-12, progress=None) -> xr.Dataset:
    """Bring every phi_c packing of a ``"phi_c"`` ensemble (spheres or ellipses) to each pressure
    in its fixed cell (protocol "pressure", ``jamming.press_packing``).

    Args:
        phic: an ensemble dataset of protocol "phi_c".
        pressures: the targets (eps/d_small^d), non-empty, each > 0.
        tol: force-residual target of every minimization.
        progress: optional callable(done, total), called after each seed.
    Returns: a "pressure" ensemble dataset (``source_protocol`` "phi_c"), one packing per
        (seed, pressure); non-converged minimizations flagged, not dropped.
    """
    return _ladder_ensemble(phic, pressures, tol, progress, press_seeds, dict(protocol="pressure"))


def relax_ensemble(phic: xr.Dataset, pressures, tol: float = 1e-12, progress=None,
                   seeds: range | None = None) -> xr.Dataset:
    """Bring every phi_c packing of a ``"phi_c"`` ensemble to each pressure in a relaxed cell
    (protocol (e), shear-stabilized packings).

    Args:
        phic: an ensemble dataset of protocol "phi_c".
        pressures: the P0 to reach (eps/d_small^d), non-empty.
        tol: force-residual target of every minimization.
        progress: optional callable(done, total), called after each seed.
        seeds: only the packings of these seeds (None: all; a relaxed-cell chunk cut from a larger
            phi_c chunk, ``pipeline.plan.chunk_size``), as in :func:`compress_ensemble`.
    Returns: a "pressure_relaxed" ensemble dataset (``source_protocol`` "phi_c"), one packing per
        (seed, P0), each in its own cell (``box_cell``); non-converged ones are flagged.
    """
    return _ladder_ensemble(phic, pressures, tol, progress, relax_seeds,
                            dict(protocol="pressure_relaxed", stress_tol=STRESS_TOL, floor_factor=10.0), seeds)


def _ladder_ensemble(phic, pressures, tol, progress, ladders, extra: dict, seeds=None) -> xr.Dataset:
    """A pressure ladder of the phi_c packings of ``seeds`` (None: all) by ``ladders``
    (``press_seeds`` / ``relax_seeds``)."""
    jammed, params = _seed_subset(phic, seeds)
    values = [float(v) for v in pressures]
    if not values or any(not (v > 0) for v in values):
        raise ValueError(f"pressures must be a non-empty list of values > 0, got {values}")
    records = ladders(jammed, values, tol, progress)
    params.update(values=values, tol=tol, source_protocol="phi_c", **extra)
    return _dataset(records, _sizes(phic), params)


def _dataset(records: list[PackingRecord], radius: np.ndarray, params: dict) -> xr.Dataset:
    rows = [_variables(r) | (_rejam_variables(r) if params.get("rejam_unjammed") else {}) for r in records]

    def stack(key):
        return np.stack([r[key] for r in rows])

    dims = {"position": ("packing", "particle", "dim"), "box_length": ("packing", "dim"),
            "box_tilt": ("packing", "tilt"), "box_cell": ("packing", "dim", "dim_b"),
            "stress": ("packing", "dim", "dim_b"), "is_rattler": ("packing", "particle"),
            "theta": ("packing", "particle"), "rejam_position": ("packing", "particle", "dim"),
            "rejam_box_length": ("packing", "dim")}
    data = {}
    for key in rows[0]:
        data[key] = (dims.get(key, ("packing",)), stack(key))
    ellipses = params.get("aspect_excess") is not None
    data["minor" if ellipses else "radius"] = (("particle",), radius)
    ds = xr.Dataset(data, coords={"packing": np.arange(len(records))})
    for key, (long_name, units) in VARIABLES.items():
        if key in ds:
            ds[key].attrs.update(long_name=long_name, units=units)
    ds["is_rattler"].attrs.update(flag_values=np.array([0, 1], np.int8), flag_meanings="backbone rattler")
    for key, meanings in FLAGS.items():
        ds[key].attrs.update(flag_values=np.array([0, 1], ds[key].dtype), flag_meanings=meanings)
    if ellipses:
        ds.attrs.update(shape="ellipse", aspect_excess=float(params["aspect_excess"]))
    ds.attrs.update(
        title=f"jamrepro ensemble: {params['dim']}D {params['size_distribution']} "
              f"{'ellipses a/b = 1 + %g ' % params['aspect_excess'] if ellipses else ''}N={params['n']} "
              f"alpha={params['alpha']} protocol={params['protocol']}",
        dimension=params["dim"], alpha=params["alpha"], eps=1.0,
        size_distribution=params["size_distribution"], protocol=params["protocol"],
        tolerance=params["tol"], seed=np.array(params["seeds"], dtype=np.int64),
        failed_seeds=np.array(params.get("failed_seeds", []), dtype=np.int64),
        energy_band=np.array(params["energy_band"]), units_note="lengths in small diameters, energies in eps",
        phi_c_protocol=protocol_name(params),
        phi_c_protocol_parameters=json.dumps(params.get("phi_c_protocol"), sort_keys=True),
        **provenance(params))
    return ds


def walk_law(params: dict) -> str:
    """The law the phi_c walk of an ensemble ran with (``PhiCProtocol.walk_law``; "own" where the
    parameters do not say, as before the field existed, or for "fixed_phi").

    Args: params, the ``parameters`` of an ensemble (its JSON, parsed).  Returns: the walk law.
    """
    proto = params.get("phi_c_protocol")
    return proto.get("walk_law", "own") if proto else "own"


def protocol_name(params: dict) -> str:
    """The phi_c protocol's name in an ensemble's parameters ("none" for "fixed_phi").

    Args: params, the ``parameters`` of an ensemble (its JSON, parsed).  Returns: the name.
    """
    proto = params.get("phi_c_protocol")
    return proto["name"] if proto else "none"


def write_ensemble(ds: xr.Dataset, path) -> None:
    """Write an ensemble dataset to netCDF atomically (:func:`~.netcdf.write_atomic`).

    Args:
        ds: the ensemble dataset.
        path: the target file.
    """
    write_atomic(ds, path)


def packing_from_dataset(ds: xr.Dataset, index: int) -> Packing:
    """Rebuild the :class:`Packing` of entry ``index`` of an ensemble dataset.

    Args:
        ds: an ensemble dataset.
        index: position along ``packing``.
    Returns: the Packing: positions (N, d) and radii (N,) in d_small, its box, alpha and eps
        from the dataset's attributes; an :class:`~jamrepro.model.ellipses.EllipsePacking` for an
        ellipse ensemble (its theta, minor semi-axes and aspect_excess).
    """
    e = ds.isel(packing=index)
    tilt = np.asarray(e["box_tilt"].values, float) if "box_tilt" in e else np.zeros(3)
    L = np.asarray(e["box_length"].values, dtype=float)
    box = Box(L, *tilt[:1 if L.size == 2 else 3])
    if "theta" in ds:
        return EllipsePacking(np.asarray(e["position"].values, dtype=float), np.asarray(e["theta"].values, float),
                              np.asarray(ds["minor"].values, float), float(ds.attrs["aspect_excess"]), box,
                              float(ds.attrs["alpha"]), float(ds.attrs["eps"]))
    return Packing(np.asarray(e["position"].values, dtype=float), np.asarray(ds["radius"].values, float),
                   box, float(ds.attrs["alpha"]), float(ds.attrs["eps"]))


def packings_by_target(ds: xr.Dataset, targets) -> dict:
    """{Delta phi target: [(seed, Packing), ...]} of the jammed, converged packings at each target.

    Args:
        ds: a Delta phi ensemble dataset.
        targets: Delta phi targets (1), matched to ``delta_phi_target`` by ``np.isclose`` with
            rtol=1e-9 (and numpy's default atol=1e-8).
    Returns: {float(target): [(seed, Packing), ...]}, in dataset order.
    """
    out = {}
    for t in targets:
        sel = np.flatnonzero(usable(ds, [t]))
        out[float(t)] = [(int(ds.seed.values[k]), packing_from_dataset(ds, int(k))) for k in sel]
    return out


def rejammed_by_target(ds: xr.Dataset, targets) -> dict | None:
    """{Delta phi target: [(seed, Packing), ...]} of the re-jammed rungs (an unjammed rung brought
    the same Delta phi above its own phi_c, ``protocols.ensembles.rejam``) that are jammed and
    converged: the packings the selection "unjammed rungs re-jammed" adds to
    :func:`packings_by_target`'s.  None for an ensemble made without re-jamming.

    Args: ds, a Delta phi ensemble dataset; targets, as :func:`packings_by_target`.
    Raises: ValueError for an ensemble re-jammed before the re-jammed packings were stored (its
        third selection rule could not be measured: remake it).
    """
    if "rejam_jammed" not in ds:
        return None
    if "rejam_position" not in ds:
        raise ValueError("ds: re-jammed (rejam_jammed) but made before the re-jammed packings were stored "
                         "(rejam_position); remake the ensemble to measure its third selection rule")
    ok = ds.rejam_jammed.values == 1
    radius = np.asarray(ds["radius"].values, float)
    alpha, eps = float(ds.attrs["alpha"]), float(ds.attrs["eps"])
    out = {}
    for t in targets:
        sel = np.flatnonzero(ok & at_targets(ds, [t]))
        out[float(t)] = [(int(ds.seed.values[k]), Packing(np.asarray(ds.rejam_position.values[k], float), radius,
                                                           Box(np.asarray(ds.rejam_box_length.values[k], float)),
                                                           alpha, eps)) for k in sel]
    return out


def packings_by_pressure(ds: xr.Dataset, pressures, in_band: bool = False) -> dict:
    """{P0: [(seed, Packing), ...]} of the jammed, converged packings at each pressure target.

    Args:
        ds: a "pressure" or "pressure_relaxed" ensemble dataset.
        pressures: P0 targets (eps/d_small^d), matched to ``pressure_target`` with rtol 1e-9.
        in_band: keep only packings pressed from a band packing whose walk ended in the band.
    Returns: {float(P0): [(seed, Packing), ...]}, in dataset order.
    """
    t = np.asarray(ds.pressure_target.values, dtype=float)
    ok = usable(ds, in_band=in_band)
    out = {}
    for v in pressures:
        sel = np.flatnonzero(ok & np.isclose(t, v, rtol=1e-9, atol=0.0))
        out[float(v)] = [(int(ds.seed.values[k]), packing_from_dataset(ds, int(k))) for k in sel]
    return out


def merge_chunks(paths, out) -> Path:
    """Concatenate ensemble chunks along ``packing`` into ``out``, one chunk at a time.

    Streams with netCDF4 onto an unlimited ``packing`` dimension, so memory stays at one chunk
    (paper-scale ensembles need not fit in memory); every variable keeps its attributes and
    compression.  Seeds and failed seeds are concatenated into the attributes, the others are
    the first chunk's but for its CPU record ``cpu_seconds``, ``packing`` is renumbered, and the
    file is written atomically.

    Args:
        paths: the chunk files, in the order their packings are to appear (at least one).  They
            must come from one ensemble: same dimension, alpha, eps, size distribution, protocol,
            phi_c protocol and its parameters, tolerance, N and Delta phi list (else ValueError).
        out: the merged file.
    Returns: ``Path(out)``.
    """
    import netCDF4

    paths = [str(p) for p in paths]
    if not paths:
        raise ValueError("merge_chunks needs at least one chunk")
    out = Path(out)
    same = ("dimension", "alpha", "eps", "size_distribution", "protocol", "tolerance", "phi_c_protocol",
            "phi_c_protocol_parameters", "aspect_excess", "mu")
    with atomic_path(out) as tmp:
        with _open_chunk(paths[0]) as first, netCDF4.Dataset(tmp, "w", format="NETCDF4") as dst:
            dst.set_auto_mask(False)             # raw values: NaN stays NaN, fill values are not applied
            for name, dim in first.dimensions.items():
                dst.createDimension(name, None if name == "packing" else len(dim))
            for name, var in first.variables.items():
                f = var.filters() or {}
                fill = var.getncattr("_FillValue") if "_FillValue" in var.ncattrs() else False
                v = dst.createVariable(name, var.dtype, var.dimensions, zlib=bool(f.get("zlib")),
                                       complevel=int(f.get("complevel") or 4), shuffle=bool(f.get("shuffle")),
                                       fill_value=fill)
                v.setncatts({k: var.getncattr(k) for k in var.ncattrs() if k != "_FillValue"})
                if "packing" not in var.dimensions:
                    v[:] = var[:]
            # a chunk's own CPU record (pipeline.common.Progress) describes that chunk, not the merge
            dst.setncatts({k: first.getncattr(k) for k in first.ncattrs() if k != "cpu_seconds"})
            ref = {k: first.getncattr(k) for k in same if k in first.ncattrs()}
            ref_values = json.loads(first.getncattr("parameters")).get("values")
            offset, seeds, failed = 0, [], []
            for path in paths:
                with _open_chunk(path) as src:
                    for k, v in ref.items():
                        if not np.array_equal(np.atleast_1d(src.getncattr(k)), np.atleast_1d(v)):
                            raise ValueError(f"chunk {path} differs from {paths[0]} in {k!r}")
                    if json.loads(src.getncattr("parameters")).get("values") != ref_values:
                        raise ValueError(f"chunk {path} has another Delta phi list than {paths[0]}")
                    if src.dimensions["particle"].size != first.dimensions["particle"].size:
                        raise ValueError(f"chunk {path} has another N than {paths[0]}")
                    chunk_seeds = np.atleast_1d(src.getncattr("seed"))
                    seen = np.intersect1d(chunk_seeds, np.concatenate(seeds)) if seeds else []
                    if len(seen):
                        raise ValueError(f"chunk {path} repeats seeds {list(seen)[:5]} of an earlier chunk "
                                         "(the same chunk twice, or overlapping seed ranges)")
                    m = src.dimensions["packing"].size
                    for name, var in src.variables.items():
                        if "packing" in var.dimensions:
                            dst.variables[name][offset:offset + m] = var[:]
                    seeds.append(chunk_seeds)
                    if "failed_seeds" in src.ncattrs():
                        failed.append(np.atleast_1d(src.getncattr("failed_seeds")))
                    offset += m
            dst.variables["packing"][:] = np.arange(offset)
            dst.setncattr("seed", np.concatenate(seeds))
            if failed:
                dst.setncattr("failed_seeds", np.concatenate(failed))
            dst.setncattr("merged_from", json.dumps([Path(p).name for p in paths]))
    return out


#: global attributes every ensemble chunk carries
ENSEMBLE_ATTRIBUTES = ("dimension", "alpha", "eps", "size_distribution", "protocol", "tolerance", "parameters",
                       "seed", "phi_c_protocol")


def _open_chunk(path: str):
    """An ensemble chunk opened with netCDF4 (raw values), or a ValueError that says what is wrong:
    a corrupt or truncated file (and how to rebuild it), or a file that is no ensemble (the
    missing attribute)."""
    import netCDF4
    if not Path(path).exists():
        raise ValueError(f"{path} does not exist")
    try:
        src = netCDF4.Dataset(path)
    except OSError as err:
        raise ValueError(f"{path} is corrupt or truncated ({err}); remove it and rebuild it with "
                         f"`snakemake --cores 2 {path}` (with the --configfile or --config scale=... of "
                         "the run that made it)") from None
    missing = [a for a in ENSEMBLE_ATTRIBUTES if a not in src.ncattrs()]
    if missing or "packing" not in src.dimensions:
        src.close()
        what = f"attribute {missing[0]!r}" if missing else "dimension 'packing'"
        raise ValueError(f"{path} is not a jamrepro ensemble: it has no {what}")
    src.set_auto_mask(False)
    return src


def open_lazily(path) -> xr.Dataset:
    """A merged ensemble opened without loading it (packings are read as they are used).

    Args:
        path: the ensemble file.
    Returns: the lazily opened dataset (netCDF4 engine; the file stays open).
    """
    return xr.open_dataset(path, engine="netcdf4")
