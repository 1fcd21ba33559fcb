"""Energy minimization of a soft-sphere packing: FIRE 2.0, then a Newton polish.

Convergence is judged by the force residual

    residual = max_{i not rattler} |F_i| / <|f_ij|>_contacts ,

or, with ``criterion="absolute"``, by max_i |F_i| (all particles, units eps/d_small).
Float64 cannot balance forces better than the rounding of the overlaps: with
coordinates of size L each overlap carries an absolute error ~ eps_mach*L, so

    floor = eps_mach * L / <sigma_ij delta_ij>

(relative).  The minimizer converges to ``max(tol, floor_factor*floor)`` and
records both; it never loops on an unreachable target.
"""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass, replace

import numpy as np

from ..model.packing import Packing
from ..model.potentials import pair_stiffness
from ..model.spheres import flat_energy_forces, stress_sum
from . import fire
from .neighbors import NeighborList
from .newton import backbone_state, newton_step

EPS_MACH = np.finfo(np.float64).eps
CRITERIA = ("relative", "absolute")
log = logging.getLogger(__name__)
OVERLAP_ZERO = 1e-11     # typical overlap below which a state counts as unjammed
# Levenberg-Marquardt dampings tried per step (units of the mean contact stiffness); harmonic
# packings use the plain step only: there the damped retry rarely helps and each one costs a factorization
DAMPINGS = (0.0, 1e-2)
UNJAMMED_FLOOR = 1e-2   # a relative float64 floor this large means overlaps of ~100 eps_mach L
CHUNK = 5_000  # FIRE steps between re-evaluations of the convergence target


class NotConvergedError(RuntimeError):
    """Raised when a minimization hits its iteration limit (unless ``raise_on_fail=False``)."""


@dataclass
class MinimizeResult:
    packing: Packing
    energy: float
    residual: float            # relative force residual on non-rattlers
    fmax: float                # largest |F_i| over all particles (eps/d_small)
    floor: float               # float64 floor estimate of the relative residual
    target: float              # what the run converged to: max(tol, floor_factor*floor)
    converged: bool
    jammed: bool               # False when the energy vanished (E/N below energy_zero)
    fire_steps: int
    newton_steps: int
    list_builds: int
    wall_time: float
    stress: np.ndarray = None  # virial stress tensor (d, d), eps/d_small^d; P = trace/d
    message: str = ""

    @property
    def pressure(self) -> float:
        return float(np.trace(self.stress)) / self.stress.shape[0]


def float64_floor(packing: Packing, delta: np.ndarray, ci, cj) -> float:
    """eps_mach * L / <sigma delta> over contacts (inf without contacts)."""
    if delta.size == 0:
        return np.inf
    h = np.mean((packing.radii[ci] + packing.radii[cj]) * delta)
    return EPS_MACH * float(packing.box.lengths.max()) / h


def _measures(p: Packing, x, pi, pj):
    e, f, cdata, ratt = backbone_state(x, p.radii, p.box.lengths, p.box.shear, pi, pj, p.alpha, p.eps)
    ci, cj, delta, r, nvec = cdata
    fnorm = np.sqrt(np.sum(f * f, axis=1))
    fmax = float(fnorm.max())
    if delta.size:
        sig = p.radii[ci] + p.radii[cj]
        fbar = float(np.mean(p.eps / sig * delta ** (p.alpha - 1.0)))
        # without a backbone (all rattlers) nothing is balanced yet: judge every particle
        res = float(fnorm[~ratt].max() if not ratt.all() else fmax) / fbar
        floor = float64_floor(p, delta, ci, cj)
    else:
        fbar, res, floor = 0.0, 0.0, np.inf
    return dict(e=e, f=f, cdata=cdata, ratt=ratt, fmax=fmax, fbar=fbar, res=res, floor=floor,
                fnorm=fnorm)


def minimize(packing: Packing, tol: float = 1e-12, criterion: str = "relative",
             floor_factor: float = 10.0, max_steps: int = 1_000_000, newton: bool = True,
             newton_switch: float = 1e-4, skin: float = 0.3, energy_zero: float | None = None,
             params: fire.FireParameters | None = None, raise_on_fail: bool = True,
             precondition: bool | None = None) -> MinimizeResult:
    """Minimize the energy of ``packing`` at fixed box.

    tol        : target force residual (relative, or absolute per ``criterion``)
    floor_factor : converge to max(tol, floor_factor * float64 floor) (relative criterion)
    newton_switch : FIRE runs until the relative residual is below this, then Newton polishes
    precondition : FIRE masses proportional to the contact stiffness (Jacobi preconditioning);
                   default on for alpha != 2, where stiffnesses vary as delta^(alpha-2)
    energy_zero : energy per particle below which the state counts as unjammed
                  (default (eps/alpha) * (1e-11)^alpha: every overlap ~1e-11, a thousand times below
                  the smallest Delta phi the suite studies, 1e-8)
    """
    if criterion not in CRITERIA:
        raise ValueError(f"criterion must be one of {CRITERIA}, got {criterion!r}")
    if not (np.isfinite(tol) and tol > 0):
        raise ValueError(f"tol must be > 0, got {tol!r}")
    if not floor_factor >= 1:
        raise ValueError(f"floor_factor must be >= 1, got {floor_factor!r}")
    if int(max_steps) < 1:
        raise ValueError(f"max_steps must be >= 1, got {max_steps!r}")
    params = params or fire.FireParameters()
    if precondition is None:
        precondition = packing.alpha != 2.0
    t0 = time.perf_counter()
    p = packing
    n, d = p.n, p.dim
    L, shear = p.box.lengths, p.box.shear
    if energy_zero is None:
        energy_zero = p.eps / p.alpha * OVERLAP_ZERO ** p.alpha
    e_stop = energy_zero * n
    x = p.box.wrap_centered(p.positions)
    nl = NeighborList(2.0 * p.radii.max(), skin)
    pi, pj = nl.build(x, L, shear)
    _check_no_coincident(p, x, pi, pj)
    m = _measures(p, x, pi, pj)
    q = x.ravel()
    v, state = fire.new_state(_scaled_dt(params, p, m), q.size)
    inv_mass = _inverse_masses(p, m) if precondition else np.ones(q.size)
    fire_steps = newton_steps = 0
    switch = newton_switch
    status_msg = ""
    converged = jammed = False
    status_prev = fire.REBUILD
    # convergence target depends on the configuration (floor), re-evaluated at each stop
    while True:
        if criterion == "relative":
            target = max(tol, floor_factor * m["floor"]) if np.isfinite(m["floor"]) else tol
            fire_tol = max(switch, target) * m["fbar"] if newton else target * m["fbar"]
        else:
            target = tol
            fire_tol = max(tol, switch * m["fbar"]) if newton else tol
        fire_tol = max(fire_tol, 1e-300)
        pv = _scaled_dt(params, p, m).array()
        if precondition and status_prev != fire.REBUILD:
            # masses follow the contact stiffnesses; FIRE restarts from rest in the new metric
            inv_mass = _inverse_masses(p, m)
            v[:] = 0.0
        remaining = max_steps - fire_steps
        if remaining <= 0:
            status_msg = f"FIRE hit max_steps={max_steps}"
            break
        status, e, fm, steps = fire.fire_run(
            flat_energy_forces, (p.radii, L, shear, pi, pj, p.alpha, p.eps), q, v, state, inv_mass,
            q.size, d, nl.x_ref.ravel(), 0.5 * skin, fire_tol, e_stop, min(remaining, CHUNK), pv)
        fire_steps += steps
        status_prev = status
        log.debug("FIRE status %d after %d steps: fmax %.3e (tol %.3e), E/N %.3e", status, fire_steps,
                  fm, fire_tol, e / n)
        if status == fire.REBUILD:
            pi, pj = nl.build(x, L, shear)
            continue
        m = _measures(p, x, pi, pj)
        if status == fire.ZERO_ENERGY or m["e"] < e_stop or m["floor"] > UNJAMMED_FLOOR or \
                (m["cdata"][2].size and np.mean(m["cdata"][2]) < OVERLAP_ZERO):
            # zero energy, or overlaps at round-off level: no jammed state
            converged, jammed = True, False
            break
        if status == fire.MAX_STEPS:   # end of a chunk: refresh the tolerance from the new state
            continue
        if status == fire.STALLED:
            switch = min(switch, 1e-3)
        if newton and not _done(m, criterion, tol, 1.0):
            x_new, m_new, k = polish(p, x, pi, pj, m, criterion, tol, nl)
            newton_steps += k
            log.debug("Newton: %d steps, residual %.3e -> %.3e (target %.3e)", k, m["res"], m_new["res"],
                      max(tol, floor_factor * m_new["floor"]))
            if k:
                x[:] = x_new
                if nl.stale(x, L, shear):
                    pi, pj = nl.build(x, L, shear)
                m = _measures(p, x, pi, pj)
                v[:] = 0.0  # FIRE restarts from the polished state
        if _done(m, criterion, tol, floor_factor):
            converged, jammed = True, True
            break
        if _at_floor(m, criterion, tol, floor_factor):
            converged, jammed = True, True
            status_msg = "stopped at the float64 floor"
            break
        switch = max(switch * 1e-2, 1e-300)
    wall = time.perf_counter() - t0
    res_p = Packing(x.copy(), p.radii, p.box, p.alpha, p.eps)
    floor = m["floor"]
    target = max(tol, floor_factor * floor) if (criterion == "relative" and np.isfinite(floor)) else tol
    ci, cj, delta, r, nvec = m["cdata"]
    stress = stress_sum(ci, cj, p.radii, delta, r, nvec, p.alpha, p.eps) / p.box.volume
    out = MinimizeResult(res_p, float(m["e"]), m["res"], m["fmax"], floor, target, converged, jammed,
                         fire_steps, newton_steps, nl.builds, wall, stress, status_msg)
    if not converged and raise_on_fail:
        raise NotConvergedError(f"minimization did not converge: {status_msg}; residual {m['res']:.3g}, "
                                f"fmax {m['fmax']:.3g}, target {target:.3g}")
    return out


def _check_no_coincident(p: Packing, x, pi, pj) -> None:
    """Two particles at the same point have no force direction: refuse them (ValueError)."""
    if not pi.size:
        return
    d = p.box.displacement(x[pi], x[pj])
    r = np.sqrt(np.sum(d * d, axis=1))
    bad = np.flatnonzero(r < 1e-12 * (p.radii[pi] + p.radii[pj]))
    if bad.size:
        k = bad[0]
        raise ValueError(f"positions: particles {pi[k]} and {pj[k]} coincide (distance {r[k]:.3g}); "
                         "centre distances must be > 1e-12 contact diameters")


def _inverse_masses(p: Packing, m) -> np.ndarray:
    """Jacobi preconditioner for FIRE: masses proportional to each particle's summed contact stiffness.

    Normalized to mean 1 and clipped to a factor 100 either way; particles without contacts keep
    mass 1.  Equalizes the local vibration frequencies, which near J differ by orders of magnitude
    for Hertzian contacts (k ~ delta^(1/2)).
    """
    ci, cj, delta = m["cdata"][0], m["cdata"][1], m["cdata"][2]
    if not delta.size:
        return np.ones(p.n * p.dim)
    sig = p.radii[ci] + p.radii[cj]
    k = p.eps / sig ** 2 * (p.alpha - 1.0) * delta ** (p.alpha - 2.0)     # V''(r), vectorized
    dsum = np.bincount(ci, k, p.n) + np.bincount(cj, k, p.n)
    has = dsum > 0
    mass = np.ones(p.n)
    mass[has] = np.clip(dsum[has] / np.mean(dsum[has]), 1e-2, 1e2)
    return np.repeat(1.0 / mass, p.dim)


def _scaled_dt(params: fire.FireParameters, p: Packing, m) -> fire.FireParameters:
    """MD step scaled by the typical contact stiffness k(<delta>), re-evaluated at every FIRE stop.

    Hertzian contacts (alpha > 2) soften as delta -> 0 and allow ever larger steps near J;
    alpha < 2 contacts stiffen and need smaller ones.  Harmonic contacts keep ``params.dt``.
    """
    delta = m["cdata"][2]
    if not delta.size or p.alpha == 2.0:
        return params
    k = pair_stiffness(float(np.mean(delta)), 2.0 * np.mean(p.radii), p.alpha, p.eps) * (2.0 * np.mean(p.radii)) ** 2
    return replace(params, dt=float(np.clip(params.dt / np.sqrt(k), 1e-3, 1e3)))


def _done(m, criterion, tol, floor_factor) -> bool:
    if criterion == "relative":
        return m["res"] <= max(tol, floor_factor * m["floor"])
    return m["fmax"] <= tol


def _at_floor(m, criterion, tol, floor_factor) -> bool:
    """Absolute criterion below what float64 allows: accept the floor, flagged in the message."""
    return criterion == "absolute" and m["fbar"] > 0 and m["fmax"] <= floor_factor * m["floor"] * m["fbar"] \
        and m["res"] <= floor_factor * m["floor"]


def polish(p: Packing, x, pi, pj, m, criterion, tol, nl, max_steps: int = 20):
    """Newton iterations from x toward ``tol``; returns (x, measures, accepted steps).

    Plain Newton steps near the minimum; where a step fails to lower the force norm (H
    indefinite or the contact network still changing) it is first shortened (backtracking, which
    costs force evaluations only), then damped Levenberg-Marquardt style, (H + lambda I) dx = F
    with lambda in ``DAMPINGS`` (one factorization each); if none helps, FIRE takes over again.  Stops when a step no
    longer halves the force norm twice in a row (round-off floor).
    """
    x = x.copy()
    L, shear = p.box.lengths, p.box.shear
    key = "res" if criterion == "relative" else "fmax"
    best = (m[key], x, m)        # near the floor, round-off makes steps noisy: keep the best iterate
    k = 0
    stall = 0
    for _ in range(max_steps):
        # polish toward tol itself (not the floor-relaxed target): extra steps are cheap and
        # stop by themselves at the round-off floor
        if _done(m, criterion, tol, 1.0) or m["ratt"].all():
            break
        merit = np.linalg.norm(m["fnorm"])
        accepted = False
        for damping in (DAMPINGS if p.alpha != 2.0 else DAMPINGS[:1]):
            dx = newton_step(x, p.radii, L, shear, pi, pj, p.alpha, p.eps, m["cdata"], m["ratt"], m["f"],
                             damping)
            if dx is None or np.sum(dx * m["f"]) <= 0:   # not a descent direction of the energy
                continue
            step = np.sqrt(np.max(np.sum(dx * dx, axis=1)))
            if step > 0.25 * nl.skin:
                dx *= 0.25 * nl.skin / step
            lam = 1.0
            for _ in range(5):                           # backtracking costs force evaluations only
                xt = x + lam * dx
                mt = _measures(p, xt, pi, pj)
                if np.linalg.norm(mt["fnorm"]) < merit:
                    accepted = True
                    break
                lam *= 0.5
            if accepted:
                damped = damping > 0 or lam < 1.0
                break
        if not accepted:
            break
        # a full Newton step that no longer halves the force norm: round-off floor
        stall = stall + 1 if (not damped and np.linalg.norm(mt["fnorm"]) > 0.5 * merit) else 0
        x, m = xt, mt
        k += 1
        if m[key] < best[0]:
            best = (m[key], x, m)
        if stall >= 2:   # no longer quadratic: round-off floor reached
            break
    return best[1], best[2], k
