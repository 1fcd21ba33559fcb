"""Frictional packings at target pressures: quasi-static compression from a dilute random state.

Protocol ``"frictional_compression"`` (named in every dataset; review Sec. 4: the frictional z_J
depends on preparation, so it is compared only with itself):

1. uniformly random centres at ``phi_start`` (below any frictional jamming point), friction on
   from the start, relaxed at fixed box (FIRE-damped dynamics of translations and rotations with
   the tangential springs of ``model.frictional``; no barostat);
2. compression in affine steps (the springs carried along), each followed by a relaxation at
   fixed box, never larger than ``max_step`` in phi: the protocol's compression rate;
3. a trial that jams above the target by more than ``unload_factor`` is discarded and the
   compression goes on from the last state below it with a ten times smaller step: a frictional
   state arrests at a pressure set by the step that led to it (P ~ step^(alpha - 1): an unjammed
   state compressed by 2e-3 at mu = 1e3 jams at P = 3e-4 and one compressed by 1e-9 less does
   not jam at all), so reaching P = 1e-6 takes steps ~ 1e-6 near jamming; a static trial below
   the target lets the step grow by ``step_growth``; a jammed state below
   the target is compressed toward it by the secant of P^(1/(alpha - 1)) through the last two;
4. a trial above the target by less than ``unload_factor`` is decompressed affinely to it in secant
   steps, each from the last jammed state (an elastic unloading by less than half the pressure);
5. a packing within ``p_rtol`` of its target is kept and is the start of the next (higher) target.

Static criteria (:class:`StaticCriteria`; all required): max_i |F_i| and max_i |T_i|/R_i below
``force_tol`` times the mean normal force (or 10 times the float64 floor eps_mach L / <sigma delta>
when that is larger: harmonic contacts at P = 1e-6 overlap by ~1e-6, so the floor is ~3e-9), kinetic
energy per particle below ``ke_tol``, and every contact inside its Coulomb cone, |f_t| <= mu f_n (1 + 1e-12).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..geometry.neighbors import NeighborList
from ..model.frictional import FRICTIONAL, FrictionalPacking, frictional_contacts, random_frictional
from ..solvers.minimize import EPS_MACH, CreepCutoff, MinimizeResult, minimize

PROTOCOL = "frictional_compression"
#: the relaxation judges every disc that touches another: a frictional rattler with one contact
#: must lose it (the model's own rattler rule, fewer than 2 contacts, is the observables')
RELAXATION_MODEL = replace(FRICTIONAL, min_contacts=lambda dim: 1)
#: a relaxation stops as unjammed once its overlaps are ~1e-8 (the model's unjammed energy has
#: them at 1e-11): 100 times below those of the lowest target pressure (1e-6, harmonic), and a
#: frictional state creeping toward zero energy gets there sooner
UNJAMMED_OVERLAP_FACTOR = 1e3
#: the densest phi a compression visits before it gives up on a target
PHI_CEILING = 0.95
CREEP_MODES = ("on", "shadow", "off")


@dataclass(frozen=True)
class CompressionProtocol:
    """Parameters of the compression (module docstring).

    Args:
        phi_start: packing fraction of the random start, in (0, 0.8).
        max_step: largest affine compression step in phi (the compression rate), > 0.
        p_rtol: relative tolerance on the reached pressure, in (0, 0.5).
        force_tol: static force and torque criterion relative to the mean normal force.
        ke_tol: static kinetic energy per particle, eps.
        max_trials: relaxations per target pressure, once it has jammed or cut its step, before
            the walk gives up (the approach at full steps is bounded by :data:`PHI_CEILING`).
        max_steps: FIRE steps per relaxation; a trial that has not come to rest by then (a creeping
            state near jamming) is discarded and the step cut.
        max_target_steps: FIRE steps per target pressure (all its relaxations) before the walk
            records it unreached and goes on.
        unload_factor: a compression trial that lands above the target by less than this factor
            (> 1) is decompressed to it (:func:`_unload`).
        step_cut: one that lands further above is discarded and the compression goes on from lo
            with its step multiplied by this (in (0, 1)).
        step_growth: a trial that ends static below the target lets the step grow by this factor
            (up to max_step).
        min_step: below this step the trial above is decompressed anyway.
        creep: the creep cutoff of every relaxation (``solvers.minimize.CreepCutoff``): "on" stops a
            relaxation projected not to come to rest within max_steps, "shadow" only records the
            decision (validation: the same bits as "off"), "off" runs every one to max_steps.  A
            stopped relaxation is charged its whole max_steps against max_target_steps, so that a
            cutoff without false aborts leaves the walk as it was.  Off by default: on the quick
            ladder (benchmarks/creep_cutoff.py, 2026-12-25) every (window, margin) from (2e4, 2) to
            (8e4, inf) stopped at least one relaxation that would have come to rest (a slow creep
            decays like the ones that converge just inside max_steps).
        creep_window, creep_margin: the cutoff's window (FIRE steps) and margin.
    """

    phi_start: float = 0.70
    max_step: float = 2e-3
    p_rtol: float = 0.05
    force_tol: float = 1e-10
    ke_tol: float = 1e-24
    max_trials: int = 60
    max_steps: int = 300_000
    max_target_steps: int = 3_000_000
    unload_factor: float = 2.0
    step_cut: float = 0.1
    step_growth: float = 1.5
    min_step: float = 1e-10
    creep: str = "off"
    creep_window: int = 20_000
    creep_margin: float = 2.0

    def __post_init__(self):
        if not 0.0 < self.phi_start < 0.8:
            raise ValueError(f"phi_start must lie in (0, 0.8), got {self.phi_start!r}")
        if not 0.0 < self.max_step <= 0.05:
            raise ValueError(f"max_step must lie in (0, 0.05], got {self.max_step!r}")
        if not 0.0 < self.p_rtol < 0.5:
            raise ValueError(f"p_rtol must lie in (0, 0.5), got {self.p_rtol!r}")
        if not (self.force_tol > 0 and self.ke_tol > 0 and self.max_trials >= 1 and self.max_steps >= 1
                and self.max_target_steps >= 1):
            raise ValueError("force_tol, ke_tol must be > 0 and max_trials, max_steps, max_target_steps >= 1")
        if not (self.unload_factor > 1.0 and 0.0 < self.step_cut < 1.0 and self.step_growth >= 1.0
                and 0.0 < self.min_step < self.max_step):
            raise ValueError("unload_factor must be > 1, step_cut in (0, 1), step_growth >= 1 and "
                             f"min_step in (0, max_step), got {self.unload_factor}, {self.step_cut}, "
                             f"{self.step_growth}, {self.min_step}")
        if self.creep not in CREEP_MODES:
            raise ValueError(f"creep must be one of {CREEP_MODES}, got {self.creep!r}")
        CreepCutoff(self.creep_window, self.creep_margin)     # checks creep_window and creep_margin

    def cutoff(self) -> CreepCutoff | None:
        """The relaxations' :class:`~jamrepro.solvers.minimize.CreepCutoff` (None when off)."""
        if self.creep == "off":
            return None
        return CreepCutoff(self.creep_window, self.creep_margin, shadow=self.creep == "shadow")

    def charged(self, res: MinimizeResult) -> int:
        """FIRE steps a relaxation counts against ``max_target_steps``: its own, or the whole
        ``max_steps`` where the creep cutoff stopped it."""
        stopped = self.creep == "on" and res.creep_step is not None and not res.converged
        return self.max_steps if stopped else res.fire_steps


@dataclass(frozen=True)
class StaticCriteria:
    """How static a relaxed frictional state is (module docstring).

    Args: force: max_i |F_i| / <f_n>; torque: max_i |T_i| / (R_i <f_n>); target: what both must be
    below; kinetic: kinetic energy per particle (eps); ke_tol; cone: max over contacts of
    |f_t| / (mu f_n) - 1 (<= 1e-12 inside); n_contacts.
    """

    force: float
    torque: float
    target: float
    kinetic: float
    ke_tol: float
    cone: float
    n_contacts: int

    @property
    def static(self) -> bool:
        return (self.n_contacts > 0 and self.force <= self.target and self.torque <= self.target
                and self.kinetic <= self.ke_tol and self.cone <= 1e-12)


def static_criteria(res: MinimizeResult, force_tol: float = 1e-10, ke_tol: float = 1e-24) -> StaticCriteria:
    """The :class:`StaticCriteria` of a relaxed state.

    Args: res, the relaxation's result (its state's springs are anchored at its coordinates);
    force_tol, relative; ke_tol, eps per particle.
    """
    p = res.packing
    q = FRICTIONAL.coordinates(p)
    nl = NeighborList(FRICTIONAL.cutoff(p), 0.3, p.radii)
    pi, pj = nl.build(p.positions, p.box.lengths, p.box.tilt)
    c = frictional_contacts(p, pi, pj)
    if not c.size:
        return StaticCriteria(np.inf, np.inf, force_tol, res.kinetic_energy, ke_tol, 0.0, 0)
    g = np.empty_like(q)
    h = p.history.copy()
    h.reslot(nl.keys)
    FRICTIONAL.force_kernel(q, (FRICTIONAL.kernel_args(replace(p, history=h), pi, pj)), g)
    fbar = float(np.mean(c.f_n))
    n = p.n
    force = float(np.max(np.hypot(g[:2 * n:2], g[1:2 * n:2]))) / fbar
    torque = float(np.max(np.abs(g[2 * n:]) / p.radii)) / fbar
    floor = EPS_MACH * float(p.box.lengths.max()) / float(np.mean((p.radii[c.i] + p.radii[c.j]) * c.delta))
    cone = float(np.max(c.mobilization(p.mu)) - 1.0) if np.isfinite(p.mu) and p.mu > 0 else 0.0
    return StaticCriteria(force, torque, max(force_tol, 10.0 * floor), res.kinetic_energy, ke_tol, cone, c.size)


@dataclass
class FrictionalRecord:
    """One packing of a compression at its target pressure.

    Args: result: the relaxation (state, pressure, steps); target: the requested pressure;
    static: its :class:`StaticCriteria`; trials: relaxations this target took (all of them); fire_steps: FIRE
    steps over them; reached: within p_rtol of the target; mean_phi_step: the mean affine compression
    step in phi of its accepted compression trials (those it went on from: the rate the walk actually
    used; ``max_step`` only caps it, the secant toward the target and the step cuts shorten it;
    decompressions by :func:`_unload` not counted; NaN where it accepted none).
    """

    result: MinimizeResult
    target: float
    static: StaticCriteria
    trials: int
    fire_steps: int
    reached: bool
    mean_phi_step: float = float("nan")

    @property
    def packing(self) -> FrictionalPacking:
        return self.result.packing

    @property
    def pressure(self) -> float:
        return self.result.pressure


def relax(p: FrictionalPacking, proto: CompressionProtocol) -> MinimizeResult:
    """Relax a state at fixed box until static (its own copy of the springs; ``p`` is left as it is).

    Args: p, the state; proto, the protocol (force_tol, max_steps).
    """
    return minimize(p.copy(), tol=proto.force_tol, newton=False, max_steps=proto.max_steps,
                    raise_on_fail=False, model=RELAXATION_MODEL, creep=proto.cutoff(),
                    energy_zero=RELAXATION_MODEL.energy_zero(p) * UNJAMMED_OVERLAP_FACTOR ** p.alpha)


def _phi_j_estimate(a: tuple[float, float], b: tuple[float, float], alpha: float) -> float | None:
    """phi_J of P = c (phi - phi_J)^(alpha - 1) through two jammed (phi, P) points (None if degenerate)."""
    (f1, p1), (f2, p2) = sorted([a, b], key=lambda t: t[1])
    u = (p1 / p2) ** (1.0 / (alpha - 1.0))       # (phi1 - phi_J) / (phi2 - phi_J)
    if not (u < 1.0 and f2 > f1):
        return None
    return (f1 - u * f2) / (1.0 - u)


def _toward(phi_j: float, point: tuple[float, float], target: float, alpha: float) -> float:
    """The phi where P = c (phi - phi_J)^(alpha - 1) through ``point`` equals ``target``."""
    return phi_j + (point[0] - phi_j) * (target / point[1]) ** (1.0 / (alpha - 1.0))


def _next_phi(lo: MinimizeResult, prev: MinimizeResult | None, step: float, target: float, alpha: float) -> float:
    """The next compression trial from lo: ``step`` above it, or less where the secant through the
    last two jammed states (lo and prev) puts the target closer (module docstring, step 3)."""
    phi_lo = lo.packing.phi
    if lo.jammed and prev is not None and prev.jammed and lo.pressure > 0 and prev.pressure > 0:
        phi_j = _phi_j_estimate((phi_lo, lo.pressure), (prev.packing.phi, prev.pressure), alpha)
        if phi_j is not None:
            guess = _toward(phi_j, (phi_lo, lo.pressure), target, alpha)
            if guess > phi_lo:
                step = min(step, guess - phi_lo)
    return phi_lo + step


def _unload(hi: MinimizeResult, target: float, alpha: float, proto: CompressionProtocol,
            trials_left: int) -> tuple[MinimizeResult | None, int, int, int]:
    """Affine decompression of a jammed state whose pressure lies above the target, each step from
    the last jammed state of the chain, by secant steps in P^(1/(alpha - 1)) (the first assumes
    P = (phi - phi_J)^(alpha - 1), unit prefactor); an unjammed trial is discarded and bounds the
    next steps from below.  The chain's own phi_J can lie below the compression's last unjammed phi
    (a frictional state can jam at finite pressure), so no bound is taken from the compression.

    Returns: (the state within p_rtol, or None; relaxations; FIRE steps; FIRE steps charged, see
    :meth:`CompressionProtocol.charged`).
    """
    cur, prev = hi, None
    floor = -np.inf
    k = steps = charged = 0
    while k < trials_left:
        here = (cur.packing.phi, cur.pressure)
        phi_j = _phi_j_estimate(here, (prev.packing.phi, prev.pressure), alpha) if prev is not None else None
        if phi_j is None or not phi_j < here[0]:
            phi_j = here[0] - here[1] ** (1.0 / (alpha - 1.0))
        phi = _toward(phi_j, here, target, alpha)
        if not (floor < phi < here[0] * 1.01):
            phi = 0.5 * (max(floor, phi_j) + here[0])
        res = relax(cur.packing.scaled_to(phi), proto)
        k, steps, charged = k + 1, steps + res.fire_steps, charged + proto.charged(res)
        if not (res.converged and res.jammed):
            floor = max(floor, phi)
            continue
        if abs(res.pressure / target - 1.0) <= proto.p_rtol:
            return res, k, steps, charged
        prev, cur = cur, res
    return None, k, steps, charged


def compress_to_pressures(n: int, mu: float, pressures, seed: int, alpha: float = 2.0,
                          proto: CompressionProtocol | None = None, progress=None) -> list[FrictionalRecord]:
    """One compression from a random start through increasing target pressures (module docstring).

    Args: n discs (>= 16); mu (>= 0, inf allowed); pressures, increasing targets (eps/d_small^2,
    each in (0, 0.1)); seed; alpha, the normal law (2 or 5/2); proto, the protocol; progress,
    optional callable(str).  Returns: one :class:`FrictionalRecord` per target (a target the walk
    could not reach within ``max_trials`` is recorded with reached=False, and the walk goes on from
    its last state below it).
    """
    proto = proto or CompressionProtocol()
    targets = np.asarray(pressures, dtype=float)
    if targets.ndim != 1 or targets.size == 0 or not np.all((targets > 0) & (targets < 0.1)):
        raise ValueError(f"pressures must be a non-empty list in (0, 0.1), got {pressures!r}")
    if np.any(np.diff(targets) <= 0):
        raise ValueError("pressures must increase (a compression visits them in order)")
    if int(n) < 16:
        raise ValueError(f"n must be >= 16, got {n!r}")
    lo = relax(random_frictional(int(n), proto.phi_start, mu, seed, alpha), proto)
    records = []
    prev = None
    for target in targets:
        step = proto.max_step
        steps = charged = k = approach = 0
        kept = None
        dphi = []
        while k < proto.max_trials:
            phi = _next_phi(lo, prev, step, target, alpha)
            if phi > PHI_CEILING:
                break
            res = relax(lo.packing.scaled_to(phi), proto)
            steps += res.fire_steps
            charged += proto.charged(res)
            approach += 1
            if res.jammed or lo.jammed or step < proto.max_step:   # the plain approach: PHI_CEILING
                k += 1
            pr = res.pressure if res.jammed else 0.0
            if res.converged and res.jammed and abs(pr / target - 1.0) <= proto.p_rtol:
                dphi.append(res.packing.phi - lo.packing.phi)
                kept = res
                break
            if charged > proto.max_target_steps:
                break
            if not res.converged:
                step *= proto.step_cut     # a slow creep near jamming: not a static state to go on from
            elif pr < target:
                dphi.append(res.packing.phi - lo.packing.phi)   # an accepted step: the rate the walk used
                prev, lo = lo, res
                step = min(proto.step_growth * step, proto.max_step)
            elif pr <= proto.unload_factor * target or step < proto.min_step:
                kept, dk, ds, dc = _unload(res, target, alpha, proto, proto.max_trials - k)
                k, steps, charged, approach = k + dk, steps + ds, charged + dc, approach + dk
                break
            else:
                step *= proto.step_cut     # jammed too far above the target: back to lo, smaller steps
        reached = kept is not None
        rec = kept if reached else lo
        records.append(FrictionalRecord(rec, float(target), static_criteria(rec, proto.force_tol, proto.ke_tol),
                                        approach, steps, reached, float(np.mean(dphi)) if dphi else float("nan")))
        if reached:
            prev, lo = lo, kept
        if progress:
            progress(f"mu {mu:g} seed {seed}: P {target:.2e} -> {rec.pressure:.3e} in {approach} trials, "
                     f"{steps} FIRE steps, static {records[-1].static.static}")
    return records
