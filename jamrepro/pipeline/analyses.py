"""One entry point per figure analysis: merged ensembles in, (dataset, checks) out.

Each function takes ``refs`` (label -> :class:`~jamrepro.pipeline.plan.EnsembleRef`), the opened
ensembles (label -> lazily opened dataset), the figure's config block and the bootstrap size,
selects packings with the one selector (``io.ensemble.packings_by_target``: jammed and
converged only) and calls the figure's analysis.  :data:`ANALYSES` maps figure -> function.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..analysis import (accuracy_cost, dos, dz_sqrt, ellipses, friction, gr, moduli, moduli_relaxed, p_alpha, phic_protocols,
                        phic_width)
from ..analysis.published import published
from ..analysis.tables import at_targets, usable
from ..io.ensemble import packing_from_dataset, packings_by_pressure, packings_by_target, rejammed_by_target
from ..observables.pairs import bond_order_q6
from . import plan


def phic_width_data(refs, ens, settings, n_boot, context=None):
    """Figure phic_width: the phi_c ensembles grouped by system and N, into ``phic_width.analyze``.

    Args:
        refs: label -> EnsembleRef of the figure (``plan.groups(config)[figure]``).
        ens: label -> the lazily opened ensemble dataset.
        settings: the ``phic_width`` config block: n_min (system -> smallest N in the fits), q6_max
            (the crystallite screen of 3D packings), alternative_windows (other size windows).
        n_boot: bootstrap replicas.
        context: unused.
    Returns: (dataset, checks) of :func:`jamrepro.analysis.phic_width.analyze`.
    """
    by_system, q6 = {}, {}
    for label, ref in refs.items():
        by_system.setdefault(ref.system, {})[ref.n] = ens[label]
        if ref.dim == 3:         # the crystallite screen: global bond order of every packing
            ds = ens[label]
            q6.setdefault(ref.system, {})[ref.n] = np.array([bond_order_q6(packing_from_dataset(ds, k))
                                                             for k in range(ds.sizes["packing"])])
    return phic_width.analyze(by_system, n_boot=n_boot, n_min=settings["n_min"], q6=q6, q6_max=settings["q6_max"],
                              alternatives=settings["alternative_windows"])


def phic_protocols_data(refs, ens, settings, n_boot, context=None):
    """Figure phic_protocols: phi_c and fixed-Delta phi ensembles of every protocol, into ``phic_protocols.analyze``.

    Args:
        refs: label -> EnsembleRef of the figure (kinds "phic" and "dphi" per protocol and N).
        ens: label -> the lazily opened ensemble dataset.
        settings: the ``phic_protocols`` config block: system, reference, delta_phi, shift_extrapolation.
        n_boot: bootstrap replicas.
        context: unused.
    Returns: (dataset, checks) of :func:`jamrepro.analysis.phic_protocols.analyze`.
    """
    phic, dphi = {}, {}
    for label, ref in refs.items():
        (phic if ref.kind == "phic" else dphi)[ref.protocol, ref.n] = ens[label]
    return phic_protocols.analyze(phic, dphi, settings["reference"], settings["delta_phi"], n_boot=n_boot,
                                  system=settings["system"], extrapolation=settings["shift_extrapolation"])


#: figures whose ensembles may come from several phi_c protocols (every other one refuses to mix)
MIXES_PROTOCOLS = ("phic_protocols", "generalized_isostaticity")


def protocol_of(fig: str, refs, ens, protocols: dict) -> str:
    """The one phi_c protocol of a figure's ensembles; ValueError when they mix protocols.

    Args: fig, the figure; refs, label -> EnsembleRef (its ``protocol``, a config key); ens, label
    -> opened ensemble; protocols, the config's ``phi_c_protocols``.  Every ensemble's recorded
    ``phi_c_protocol_parameters`` must carry the fields its config entry sets (so "quench0.84"
    and "quench_decompress", both named quench_decompress, are told apart), and a figure outside
    :data:`MIXES_PROTOCOLS` must read one config protocol only.
    Returns: the config protocol name, or the sorted names joined by "," for :data:`MIXES_PROTOCOLS`.
    """
    import json
    names = set()
    for label, ds in ens.items():
        ref = refs[label]
        recorded = ds.attrs.get("phi_c_protocol_parameters")
        if recorded is None:
            raise ValueError(f"{ref.path}: no phi_c_protocol_parameters attribute (made before issue 13); rebuild it")
        fields = json.loads(recorded) or {}
        wanted = protocols[ref.protocol]
        wrong = {k: (fields.get(k), v) for k, v in wanted.items() if fields.get(k) != v}
        if wrong:
            raise ValueError(f"{ref.path} was made by protocol {fields} but the config's {ref.protocol!r} is "
                             f"{wanted} (recorded, wanted): {wrong}")
        names.add(ref.protocol)
    if len(names) > 1 and fig not in MIXES_PROTOCOLS:
        raise ValueError(f"figure {fig} would mix phi_c protocols {sorted(names)}: one figure's "
                         "ensembles must come from one protocol")
    return ",".join(sorted(names))


def gr_divergence_data(refs, ens, settings, n_boot, context=None):
    """Figure gr_divergence: jammed, converged packings at each Delta phi, into ``gr.analyze``.

    Args:
        refs: label -> EnsembleRef of the figure (``plan.groups(config)[figure]``).
        ens: label -> the lazily opened ensemble dataset.
        settings: the ``gr_divergence`` config block: delta_phi, and per system h_min, h_max
            (the fit window in h = xi - 1), alternative_windows (other h windows).
        n_boot: bootstrap replicas.
        context: unused.
    Returns: (dataset, checks) of :func:`jamrepro.analysis.gr.analyze`.
    """
    fit = {s: (v["h_min"], v["h_max"]) for s, v in settings["systems"].items()}
    packs = {ref.system: {t: [p for _, p in ps] for t, ps in packings_by_target(ens[label], settings["delta_phi"]).items()}
             for label, ref in refs.items()}
    return gr.analyze(packs, fit, n_boot=n_boot, alternatives=settings["alternative_windows"],
                      h_star_factor=float(settings["h_star_factor"]))


def dz_sqrt_data(refs, ens, settings, n_boot, context=None):
    """Figure dz_sqrt: each ensemble restricted to the figure's Delta phi, into ``dz_sqrt.analyze``.

    Args:
        refs: label -> EnsembleRef of the figure (``plan.groups(config)[figure]``).
        ens: label -> the lazily opened ensemble dataset.
        settings: the ``dz_sqrt`` config block: delta_phi, min_dphi_n2, max_dphi, alternative_windows,
            collapse (system, alpha, packings, max_dphi, fit_min_dphi_n2, alternative_windows).
        n_boot: bootstrap replicas.
        context: unused.
    Returns: (dataset, checks) of :func:`jamrepro.analysis.dz_sqrt.analyze`.
    """
    def at(label):
        return ens[label].isel(packing=np.flatnonzero(at_targets(ens[label], settings["delta_phi"])))
    keyed = {(ref.system, ref.alpha): at(label) for label, ref in refs.items() if not label.startswith("collapse|")}
    data, checks = dz_sqrt.analyze(keyed, float(settings["min_dphi_n2"]), float(settings["max_dphi"]), n_boot,
                                   settings["alternative_windows"], float(settings["ohern_max_dphi"]))
    col = settings["collapse"]
    sizes = {ref.n: at(label) for label, ref in refs.items() if label.startswith("collapse|")}
    cdata, cchecks = dz_sqrt.analyze_collapse(sizes, float(col["max_dphi"]), col["alternative_windows"], n_boot,
                                              float(col["fit_min_dphi_n2"]))
    for check in cchecks:
        check["regime"].update(system=col["system"], window_reason=col["window_reason"])
    for c in checks:
        c["regime"].setdefault("window_reason", settings["window_reason"])
    return data.merge(cdata), checks + cchecks


def dos_data(refs, ens, settings, n_boot, context=None):
    """Figure dos: jammed, converged packings at each Delta phi, into ``dos.analyze``.

    Args:
        refs: label -> EnsembleRef of the figure (``plan.groups(config)[figure]``).
        ens: label -> the lazily opened ensemble dataset.
        settings: the ``dos`` config block (delta_phi and the settings of ``dos.analyze``).
        n_boot: bootstrap replicas.
        context: unused.
    Returns: (dataset, checks) of :func:`jamrepro.analysis.dos.analyze`.
    """
    packs = {ref.system: packings_by_target(ens[label], settings["delta_phi"]) for label, ref in refs.items()}
    return dos.analyze(packs, settings, n_boot)


def moduli_data(refs, ens, settings, n_boot, context=None):
    """Figure moduli: jammed, converged packings at each Delta phi, into ``moduli.analyze``.

    Args:
        refs: label -> EnsembleRef of the figure (``plan.groups(config)[figure]``).
        ens: label -> the lazily opened ensemble dataset.
        settings: the ``moduli`` config block: delta_phi, min_dphi_n2, max_dphi, affine_max_dphi,
            alternative_windows (other bulk windows of G and G/K).
        n_boot: bootstrap replicas.
        context: unused.
    Returns: (dataset, checks) of :func:`jamrepro.analysis.moduli.analyze` (fixed cell, over
        delta_phi) merged with those of :func:`jamrepro.analysis.moduli_relaxed.analyze` (relaxed cell,
        ensembles of kind "prelax", over pressure; variables prefixed "relaxed_").
    """
    packs = {(ref.system, ref.alpha): packings_by_target(ens[label], settings["delta_phi"])
             for label, ref in refs.items() if ref.kind == "dphi"}
    rejammed = {(ref.system, ref.alpha): rejammed_by_target(ens[label], settings["delta_phi"])
                for label, ref in refs.items() if ref.kind == "dphi"}
    data, checks = moduli.analyze(packs, float(settings["min_dphi_n2"]), float(settings["max_dphi"]),
                                  float(settings["affine_max_dphi"]), n_boot, alternatives=settings["alternative_windows"],
                                  rejammed=rejammed)
    rel = {(ref.system, ref.alpha, ref.n): packings_by_pressure(ens[label], settings["relaxed"]["pressure"])
           for label, ref in refs.items() if ref.kind == "prelax"}
    if not rel:
        return data, checks
    rdata, rchecks = moduli_relaxed.analyze(rel, settings["relaxed"], n_boot)
    rdata = rdata.rename({v: f"relaxed_{v}" for v in rdata.data_vars}).rename({"alpha": "relaxed_alpha"})
    return xr.merge([data, rdata], compat="no_conflicts"), checks + rchecks


def p_alpha_data(refs, ens, settings, n_boot, context=None):
    """Figure p_alpha: jammed, converged packings at each Delta phi, into ``p_alpha.analyze``.

    Args:
        refs: label -> EnsembleRef of the figure (``plan.groups(config)[figure]``).
        ens: label -> the lazily opened ensemble dataset.
        settings: the ``p_alpha`` config block (delta_phi and the settings of ``p_alpha.analyze``).
        n_boot: bootstrap replicas.
        context: unused.
    Returns: (dataset, checks) of :func:`jamrepro.analysis.p_alpha.analyze` (fixed cell) merged with
        those of :func:`jamrepro.analysis.p_alpha.analyze_relaxed` (relaxed cell, kind "prelax").
    """
    packs = {ref.system: packings_by_target(ens[label], settings["delta_phi"]) for label, ref in refs.items()
             if ref.kind == "dphi"}
    rejammed = {ref.system: rejammed_by_target(ens[label], settings["delta_phi"]) for label, ref in refs.items()
                if ref.kind == "dphi"}
    data, checks = p_alpha.analyze(packs, settings, n_boot, rejammed=rejammed)
    rel = {ref.system: packings_by_pressure(ens[label], settings["relaxed"]["pressure"])
           for label, ref in refs.items() if ref.kind == "prelax"}
    if not rel:
        return data, checks
    rdata, rchecks = p_alpha.analyze_relaxed(rel, settings["relaxed"], n_boot)
    return xr.merge([data, rdata], compat="no_conflicts"), checks + rchecks


def accuracy_cost_data(refs, ens, settings, n_boot, context):
    """Figure accuracy_cost: CPU s per packing from the benchmark records, into ``accuracy_cost.analyze``.

    The cost of a Delta phi ensemble adds the CPU of the phi_c chunks it was compressed from; the
    ladder's CPU is split over its Delta phi in proportion to the stored per-packing wall times.

    Args:
        refs: label -> EnsembleRef of the figure (``plan.groups(config)[figure]``).
        ens: label -> the lazily opened ensemble dataset.
        settings: the ``accuracy_cost`` config block (its own n_boot is used).
        n_boot: unused (``settings["n_boot"]`` instead).
        context: the workflow config (``config``), the paper config (``paper``) and the
            benchmark records (``benchmarks``: record files of every job the figure depends on).
    Returns: (dataset of :func:`jamrepro.analysis.accuracy_cost.analyze` with cost_per_packing (s)
        along ``ensemble``, checks).
    """
    cpu = {plan.benchmark_job(f): plan.job_seconds(f) for f in context["benchmarks"]}
    cfg = dict(context["config"])
    cost, share = {}, {}
    for label, ref in refs.items():
        parts = ref.chunks(cfg)
        own = sum(cpu[c.job] for c in parts)
        phic = 0.0 if ref.kind == "phic" else sum(cpu[c.phic().job] for c in parts)
        n_packings = np.unique(ens[label].seed.values).size
        cost[label] = (own + phic) / n_packings
        cost[f"{label}|phic"] = phic / n_packings
        if ref.kind != "phic":
            w = ens[label].wall_time.groupby(ens[label].delta_phi_target).sum()
            share[label] = {float(t): float(v / w.sum()) for t, v in zip(w.delta_phi_target.values, w.values)}
    quick = {"dz_settings": cfg["dz_sqrt"], "dz_packings": cfg["dz_sqrt"]["systems"][settings["dz"]["system"]]["packings"],
             "dz_n": cfg["dz_sqrt"]["systems"][settings["dz"]["system"]]["n"], "tol": cfg["tol"],
             "moduli_settings": cfg["moduli"], "phic_settings": cfg["phic_width"],
             "moduli_packings": plan.moduli_packings(cfg["moduli"]["systems"][settings["moduli"]["system"]],
                                                     float(settings["moduli"]["alpha"]))}
    data, checks = accuracy_cost.analyze(ens, cost, share, settings, quick,
                                         lambda ds, t: packings_by_target(ds, [t])[float(t)],
                                         int(settings["n_boot"]), paper=context.get("paper"))
    data["cost_per_packing"] = (("ensemble",), [cost[k] for k in refs],
                                {"long_name": "CPU s per packing (phi_c search included), from benchmark records",
                                 "units": "s"})
    return data.assign_coords(ensemble=list(refs)), checks


def ellipse_z_phi_data(refs, ens, settings, n_boot, context=None):
    """Figure ellipse_z_phi: the band packings of each eps, into ``ellipses.analyze_z_phi``.

    Args:
        refs: label -> EnsembleRef (its ``aspect_excess``); ens: label -> opened "phi_c" ellipse ensemble.
        settings: the ``ellipse_z_phi`` config block.  n_boot: bootstrap replicas.  context: unused.
    Returns: (dataset, checks) of :func:`jamrepro.analysis.ellipses.analyze_z_phi`.
    """
    by_eps = {refs[k].aspect_excess: ens[k] for k in refs}
    packs = {e: [packing_from_dataset(ds, int(k)) for k in np.flatnonzero(usable(ds, in_band=True))]
             for e, ds in by_eps.items()}
    return ellipses.analyze_z_phi(by_eps, packs, settings, n_boot)


def ellipse_bands_data(refs, ens, settings, n_boot, context=None):
    """Figure ellipse_bands: each eps's pressure ladder, into ``ellipses.analyze_bands``.

    Args:
        refs: label -> EnsembleRef (its ``aspect_excess``); ens: label -> opened "pressure" ellipse ensemble.
        settings: the ``ellipse_bands`` config block.  n_boot: bootstrap replicas.  context: unused.
    Returns: (dataset, checks) of :func:`jamrepro.analysis.ellipses.analyze_bands`.
    """
    by_eps = {refs[k].aspect_excess: ens[k] for k in refs}
    pressures = list(settings["pressure"]) + list(settings["equal_z_pressure"])
    packs = {e: packings_by_pressure(ds, pressures, in_band=True) for e, ds in by_eps.items()}
    return ellipses.analyze_bands(by_eps, packs, settings, n_boot)


def _friction_data(analysis):
    """A frictional figure's data rule: its ensembles (labels "<alpha>|<mu>") into ``analysis``.

    Args: analysis, one of ``analysis.friction``'s analyze_* functions.  Returns: the
    (refs, ens, settings, n_boot, context) -> (dataset, checks) function the data rule calls.
    """
    def data(refs, ens, settings, n_boot, context=None):
        meta = {k: (float(r.alpha), float(r.mu)) for k, r in refs.items()}
        return analysis(ens, meta, settings, n_boot, settings["friction"]["pressure"])
    data.__doc__ = f"Figure data through ``analysis.friction.{analysis.__name__}`` (see :func:`_friction_data`)."
    return data


def generalized_isostaticity_data(refs, ens, settings, n_boot, context=None):
    """Figure generalized_isostaticity: the frictional ensembles into ``friction.analyze_gi``, the slow
    preparation's (labels "slow|...", protocol ``plan.FRICTION_SLOW_PROTOCOL``) apart from the others.

    Args: refs, label -> EnsembleRef; ens, label -> opened ensemble; settings, the figure's block
    with ``friction``; n_boot; context: unused.  Returns: (dataset, checks) of ``analyze_gi``.
    """
    from .plan import FRICTION_SLOW_PROTOCOL
    slow = {k for k, r in refs.items() if r.protocol == FRICTION_SLOW_PROTOCOL}
    meta = {k: (float(r.alpha), float(r.mu)) for k, r in refs.items()}
    return friction.analyze_gi({k: ens[k] for k in ens if k not in slow}, {k: meta[k] for k in meta if k not in slow},
                               settings, n_boot, settings["friction"]["pressure"],
                               slow=({k: ens[k] for k in slow}, {k: meta[k] for k in slow}))


ANALYSES = {"phic_width": phic_width_data, "phic_protocols": phic_protocols_data, "dz_sqrt": dz_sqrt_data, "gr_divergence": gr_divergence_data,
            "dos": dos_data, "moduli": moduli_data, "p_alpha": p_alpha_data, "accuracy_cost": accuracy_cost_data,
            "ellipse_z_phi": ellipse_z_phi_data, "ellipse_bands": ellipse_bands_data,
            "friction_zc": _friction_data(friction.analyze_zc),
            "generalized_isostaticity": generalized_isostaticity_data,
            "friction_scaling": _friction_data(friction.analyze_scaling),
            "friction_snapshot": _friction_data(friction.analyze_snapshot)}

#: published reference lines each figure draws: variable name -> published-table key (scalar),
#: {dimension: key} for a line per system, or (value, long name, citation) for a value outside the table
REFERENCE_LINES = {
    "phic_width": {"published_omega": "phic_width_omega", "published_nu": "finite_size_nu"},
    "dz_sqrt": {"published_beta": "dz_exponent", "published_z0": {2: "dz_prefactor_2d", 3: "dz_prefactor_3d"}},
    "gr_divergence": {"published_gamma": "gr_exponent_silbert", "mean_field_gamma": "gr_exponent_mean_field"},
}


def annotate(data, fig: str, refs) -> None:
    """Write each system's dimension and the figure's published reference lines into ``data``.

    Args:
        data: the figure's dataset (modified in place).
        fig: the figure name (a key of :data:`REFERENCE_LINES`, or none).
        refs: label -> EnsembleRef of the figure (for the dimension of each system).
    """
    dims = {ref.system: ref.dim for ref in refs.values()}
    if "system" in data.dims:
        data["dimension"] = (("system",), [dims[str(s)] for s in data.system.values],
                             {"long_name": "spatial dimension d", "units": "1"})
    for name, key in REFERENCE_LINES.get(fig, {}).items():
        if isinstance(key, tuple):
            value, quantity, citation = key
            data[name] = ((), value, {"long_name": quantity, "citation": citation, "units": "1"})
        elif isinstance(key, dict):
            pubs = [published(key[dims[str(s)]]) for s in data.system.values]
            data[name] = (("system",), [p.value for p in pubs],
                          {"long_name": pubs[0].quantity, "citation": pubs[0].citation, "units": "1"})
        else:
            p = published(key)
            data[name] = ((), p.value, {"long_name": p.quantity, "citation": p.citation, "units": "1"})
