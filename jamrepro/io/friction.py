"""Frictional ensembles: one compression per seed through a pressure ladder
(``protocols.frictional``), every packing's contact network, equilibrium-matrix ranks and linear
response (``observables.friction``) measured where it is made, written as one dataset per chunk.

Dimensions: ``packing`` (one per (seed, target pressure), merged along it like every ensemble),
``particle``, ``dim``, ``contact`` (padded to 3N; i = -1 marks padding), ``mode`` (padded with
NaN to 3N).  The variables a figure needs are scalars per packing; positions, angles and the
contact forces are kept for the snapshot and for re-analysis.
"""
from __future__ import annotations

import json
import time

import numpy as np
import xarray as xr

from ..model.frictional import MINDLIN_RATIO
from ..observables.friction import (RATTLER_RULES, NegativeEigenvalueError, equilibrium_ranks, frictional_network,
                                    frictional_response, mobilized_gap)
from ..protocols.frictional import PROTOCOL, CompressionProtocol, compress_to_pressures
from .provenance import provenance

#: per-packing scalars: name -> (long_name, units)
SCALARS = {
    "seed": ("random seed of the start", "1"),
    "target_pressure": ("target pressure", "eps/d_small^2"),
    "pressure": ("pressure reached", "eps/d_small^2"),
    "phi": ("packing fraction, rattlers included", "1"),
    "reached": ("pressure within p_rtol of its target (1) or not (0)", "1"),
    "static": ("static by every criterion (1) or not (0)", "1"),
    "static_force": ("max |F_i| / <f_n>", "1"),
    "static_torque": ("max |T_i| / (R_i <f_n>)", "1"),
    "static_target": ("what static_force and static_torque must be below", "1"),
    "kinetic_energy": ("kinetic energy per particle of FIRE's last velocities", "eps"),
    "cone_excess": ("max over contacts of |f_t| / (mu f_n) - 1", "1"),
    "trials": ("relaxations this target took", "1"),
    "fire_steps": ("FIRE steps this target took", "1"),
    "mean_phi_step": ("mean affine compression step in phi of this target's accepted compression trials (the rate "
                      "used; max_step only caps it)", "1"),
    "wall_time": ("wall time of this target's relaxations and analysis", "s"),
    "z": ("contact number of the backbone, frictional rattler rule (< 2 contacts)", "1"),
    "n_prime": ("non-rattlers N', frictional rule", "1"),
    "n_contacts": ("backbone contacts N_c, frictional rule", "1"),
    "n_mobilized": ("fully mobilized backbone contacts N_m", "1"),
    "n_m": ("fully mobilized contacts per non-rattler, N_m / N'", "1"),
    "isostatic_excess": ("2 N_c - N_m - (3 N' - 1): free force components less what a static backbone needs", "1"),
    "equilibrium_residual": ("|A f| / |f|: force and torque imbalance of the measured contact forces", "1"),
    "z_frictionless_rule": ("contact number of the backbone, rattler rule < 3 contacts", "1"),
    "n_prime_frictionless_rule": ("non-rattlers N', rule < 3 contacts", "1"),
    "gap_below": ("largest log10(1 - xi) below the mobilization threshold", "1"),
    "gap_above": ("smallest log10(1 - xi) at or above the threshold", "1"),
    "rank_frictionless": ("rank of the 2N' x N_c frictionless equilibrium matrix", "1"),
    "rank_frictional": ("rank of the 3N' x 2N_c frictional equilibrium matrix", "1"),
    "rank_generalized": ("rank of the 3N' x (2N_c - N_m) matrix with mobilized f_t = +-mu f_n", "1"),
    "K_elastic": ("bulk modulus, mobilized contacts elastic", "eps/d_small^2"),
    "G_elastic": ("shear modulus, mobilized contacts elastic", "eps/d_small^2"),
    "K_slipping": ("bulk modulus, mobilized contacts slipping (k_t = 0)", "eps/d_small^2"),
    "G_slipping": ("shear modulus, mobilized contacts slipping (k_t = 0)", "eps/d_small^2"),
    "zero_modes_elastic": ("zero modes of the dynamical matrix, mobilized contacts elastic", "1"),
    "zero_modes_slipping": ("zero modes of the dynamical matrix, mobilized contacts slipping", "1"),
    "response_elastic": ("linear response computed (1), no backbone (0) or a negative eigenvalue (-1), elastic", "1"),
    "response_slipping": ("linear response computed (1), no backbone (0) or a negative eigenvalue (-1), slipping",
                          "1"),
}
ARRAYS = {
    "position": (("packing", "particle", "dim"), "disc centres", "d_small"),
    "theta": (("packing", "particle"), "disc rotation angles", "rad"),
    "is_rattler": (("packing", "particle"), "rattler by the frictional rule (< 2 contacts)", "1"),
    "box_length": (("packing", "dim"), "box edge lengths", "d_small"),
    "contact_i": (("packing", "contact"), "first disc of each contact (-1: padding)", "1"),
    "contact_j": (("packing", "contact"), "second disc of each contact (-1: padding)", "1"),
    "f_n": (("packing", "contact"), "normal contact force", "eps/d_small"),
    "f_t": (("packing", "contact"), "tangential force on j along t = z x n", "eps/d_small"),
    "mobilization": (("packing", "contact"), "|f_t| / (mu f_n)", "1"),
    "omega_elastic": (("packing", "mode"), "non-zero frequencies, mobilized contacts elastic (NaN: padding)",
                      "sqrt(eps/m)/d_small"),
    "omega_slipping": (("packing", "mode"), "non-zero frequencies, mobilized contacts slipping (NaN: padding)",
                       "sqrt(eps/m)/d_small"),
}


def _row(rec, n: int, seed: int, wall: float) -> dict:
    p = rec.packing
    out = {"seed": seed, "target_pressure": rec.target, "pressure": rec.pressure, "phi": p.phi,
           "reached": int(rec.reached), "static": int(rec.static.static), "static_force": rec.static.force,
           "static_torque": rec.static.torque, "static_target": rec.static.target,
           "kinetic_energy": rec.static.kinetic, "cone_excess": rec.static.cone, "trials": rec.trials,
           "fire_steps": rec.fire_steps, "mean_phi_step": rec.mean_phi_step}
    net = frictional_network(p)
    three = frictional_network(p, "frictionless")
    ranks = equilibrium_ranks(p, net)
    below, above = mobilized_gap(net)
    out.update(z=net.z, n_prime=net.n_prime, n_contacts=net.n_contacts, n_mobilized=net.n_mobilized, n_m=net.n_m,
               isostatic_excess=net.isostatic_excess, z_frictionless_rule=three.z,
               n_prime_frictionless_rule=three.n_prime, gap_below=below, gap_above=above,
               rank_frictionless=ranks.frictionless, rank_frictional=ranks.frictional,
               rank_generalized=ranks.generalized, equilibrium_residual=ranks.residual)
    omegas = {}
    for kind, slip in (("elastic", False), ("slipping", True)):
        status = 1
        if slip and net.n_mobilized == 0 and out["response_elastic"] == 1:
            # no mobilized contact: the slipping matrix is the elastic one (same modes and moduli)
            out.update({"K_slipping": out["K_elastic"], "G_slipping": out["G_elastic"],
                        "zero_modes_slipping": out["zero_modes_elastic"], "response_slipping": 1})
            omegas["slipping"] = omegas["elastic"]
            continue
        if net.n_prime < 2:
            status = 0                                   # no rigid backbone
        else:
            try:
                r = frictional_response(p, net, slip)
            except NegativeEigenvalueError:
                status = -1                              # recorded, and counted by the analyses
        if status == 1:
            out.update({f"K_{kind}": r.K, f"G_{kind}": r.G, f"zero_modes_{kind}": r.n_zero})
            omegas[kind] = r.omega
        else:
            out.update({f"K_{kind}": np.nan, f"G_{kind}": np.nan, f"zero_modes_{kind}": -1})
            omegas[kind] = np.zeros(0)
        out[f"response_{kind}"] = status
    c = net.contacts
    m = 3 * n
    ci = np.full(m, -1, np.int64)
    cj = np.full(m, -1, np.int64)
    fn, ft, xi = (np.full(m, np.nan) for _ in range(3))
    k = min(c.size, m)
    ci[:k], cj[:k], fn[:k], ft[:k], xi[:k] = c.i[:k], c.j[:k], c.f_n[:k], c.f_t[:k], net.xi[:k]
    arrays = {"position": p.box.wrap(p.positions), "theta": p.theta, "is_rattler": net.rattler.astype(np.int8),
              "box_length": p.box.lengths, "contact_i": ci, "contact_j": cj, "f_n": fn, "f_t": ft,
              "mobilization": xi}
    for kind, w in omegas.items():
        pad = np.full(m, np.nan)
        pad[:min(w.size, m)] = w[:m]
        arrays[f"omega_{kind}"] = pad
    out["wall_time"] = wall
    return out, arrays


def friction_ensemble(n: int, mu: float, alpha: float, seeds, pressures, proto: CompressionProtocol | None = None,
                      progress=None, name: str = PROTOCOL) -> xr.Dataset:
    """One chunk of a frictional ensemble: every seed compressed through ``pressures``.

    Args: n discs; mu (>= 0, inf allowed); alpha, the normal law (2 linear, 2.5 Hertz); seeds;
    pressures, the increasing targets; proto, the protocol; progress, optional callable(done, total);
    name, the protocol's name as the workflow knows it ("frictional_compression", or
    "frictional_compression_slow" for the slow preparation of the same protocol family).
    Returns: the dataset (module docstring), the protocol's name in its attributes.
    """
    proto = proto or CompressionProtocol()
    seeds = [int(s) for s in seeds]
    rows, arrays = [], []
    for k, seed in enumerate(seeds):
        t0 = time.perf_counter()
        recs = compress_to_pressures(n, mu, pressures, seed, alpha, proto)
        t_walk = (time.perf_counter() - t0) / len(recs)
        for rec in recs:
            t1 = time.perf_counter()
            r, a = _row(rec, n, seed, 0.0)
            r["wall_time"] = t_walk + time.perf_counter() - t1
            rows.append(r)
            arrays.append(a)
        if progress:
            progress(k + 1, len(seeds))
    data = {}
    for key, (long_name, units) in SCALARS.items():
        data[key] = (("packing",), np.array([r[key] for r in rows]), {"long_name": long_name, "units": units})
    for key, (dims, long_name, units) in ARRAYS.items():
        data[key] = (dims, np.stack([a[key] for a in arrays]), {"long_name": long_name, "units": units})
    ds = xr.Dataset(data, coords={"packing": np.arange(len(rows))})
    ds["radius"] = (("particle",), _radii(n), {"long_name": "disc radii", "units": "d_small"})
    params = {"n": int(n), "mu": float(mu), "alpha": float(alpha), "seeds": seeds,
              "values": [float(x) for x in pressures], "protocol": name,
              "compression": {k: getattr(proto, k) for k in proto.__dataclass_fields__},
              "kappa": MINDLIN_RATIO}
    ds.attrs.update(
        title=f"jamrepro frictional ensemble: 2D bidisperse discs N={n} mu={mu:g} alpha={alpha:g}",
        dimension=2, alpha=float(alpha), eps=1.0, size_distribution="bidisperse", protocol=name,
        tolerance=proto.force_tol, seed=np.array(seeds, dtype=np.int64), failed_seeds=np.zeros(0, np.int64),
        phi_c_protocol=name, phi_c_protocol_parameters=json.dumps(params["compression"], sort_keys=True),
        mu=float(mu), kappa=MINDLIN_RATIO, rattler_rules=json.dumps(RATTLER_RULES, sort_keys=True),
        units_note="lengths in small diameters, energies in eps, forces eps/d_small",
        **provenance(params))
    return ds


def _radii(n: int) -> np.ndarray:
    from ..model.particles import radii
    return radii(n, "bidisperse")
