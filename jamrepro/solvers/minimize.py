"""Energy minimization of any particle model (a :class:`~jamrepro.model.particle_model.ParticleModel`):
FIRE 2.0, then a Newton polish.

Convergence is judged by the force residual

    residual = max_{i not rattler} |F_i| / <|f_ij|>_contacts ,

or, with ``criterion="absolute"``, by max_i |F_i| (all particles, units eps/d_small; torques
count divided by the model's orientation length).  Float64 cannot balance forces better than
the rounding of the overlaps: with coordinates of size L each overlap carries an absolute error
~ eps_mach*L, so

    floor = eps_mach * L / <sigma_ij delta_ij>

(relative; sigma delta is the model's overlap length).  The minimizer converges to
``max(tol, floor_factor*floor)`` (``solvers.convergence``, one rule with ``minimize_enthalpy``) and records
both; it never loops on an unreachable target.
The driver knows no pair law: forces, contacts, stiffnesses and Hessian blocks come from the
model, degrees of freedom from its :class:`~jamrepro.model.particle_model.DofLayout`.  A law
whose stiffness diverges at contact (alpha < 2, ``ParticleModel.singular_stiffness``) is relaxed
by a continuation in a regularized law (:func:`_minimize_continued`) and its floor is set by the
stiffest contact (:func:`float64_floor`).

A converged jammed state must also be a stable minimum (``solvers.stability``: no negative mode
of the backbone dynamical matrix, and no zero mode beyond the d translations that the model does
not predict).  A stationary point that fails is kicked along its offending mode (:func:`kick_size`:
the largest particle displacement one mean overlap, or along a negative mode enough for its force
to be 100 force targets, doubled and of alternating sign at each further kick), and
re-minimized without Newton (whose merit |F| is minimized by saddles too), at most
``MAX_STABILITY_RESTARTS`` times; then it is flagged not converged.  History models (friction)
are judged by their own static criterion instead.
"""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass, replace

import numpy as np

from ..geometry.contacts import Contacts, check_no_coincident, find_contacts, rattler_mask
from ..geometry.neighbors import NeighborList, max_displacement2, pair_list
from ..model.particle_model import OVERLAP_ZERO, DofLayout, ParticleModel
from . import fire
from .convergence import Convergence
from .descent import descend
from .newton import ForceState, force_state, newton_step
from .stability import Stability, backbone_stability

EPS_MACH = np.finfo(np.float64).eps
log = logging.getLogger(__name__)
# Levenberg-Marquardt dampings tried per step (units of the mean contact stiffness); linear
# (harmonic) contacts use the plain step only: there the damped retry rarely helps and each one
# costs a factorization
DAMPINGS = (0.0, 1e-2)
UNJAMMED_FLOOR = 1e-2   # a relative float64 floor this large means overlaps of ~100 eps_mach L
CHUNK = 5_000  # FIRE steps between re-evaluations of the convergence target
#: the shell list's width (d_small): FIRE sums forces over the pairs closer than their reach plus
#: this, refreshed from the skin's pair list each time a particle has moved half of it
#: (benchmarks/kernel_variants.py: 0.02 made the force loop 1.4-1.5x faster on band packings)
SHELL_WIDTH = 0.02
#: a shell that lasted fewer FIRE steps than this is not refreshed until the next list build (its
#: refresh would cost more than it saves)
SHELL_MIN_STEPS = 20
ORIENTED_BOUND = np.sqrt(2.0)   # per-particle |(f, tau/l)| over FIRE's max(|f|, |tau|/l)
# continuation for laws with a singular stiffness (_minimize_continued): dreg falls by this
# factor per stage, down to this many times the rounding eps_mach L / sigma of an overlap
DREG_STEP = 10.0
DREG_START = 0.1     # the first stage's dreg, in units of the median overlap
DREG_MIN_ROUNDING = 1e3
#: kicks off an unstable stationary point before the minimization is flagged not converged
MAX_STABILITY_RESTARTS = 5
#: the first kick's largest particle displacement, in units of the mean overlap sigma delta ...
KICK_OVERLAP = 1.0
#: ... and, along a negative mode, at least so far that its force is this many force targets
KICK_FORCE = 100.0


@dataclass(frozen=True)
class CreepCutoff:
    """Stop a relaxation projected not to reach its target within ``max_steps`` (a creeping state).

    At every chunk end the residual (relative, or max |F_i| with the absolute criterion) is
    recorded; once ``window`` FIRE steps have passed, its decay rate r = -d ln(res)/d(step) is the
    least-squares slope over the records of the last ``window`` steps, and the relaxation stops
    when ln(res/target) / r > ``margin`` x (steps left), or r <= 0.  With ``shadow`` the decision
    is only recorded (``MinimizeResult.creep_step``) and the run goes on: a shadow run counts false
    aborts (a decided relaxation that converged) with the same bits as no cutoff.

    Args: window, FIRE steps (>= 3 CHUNK); margin, > 1; shadow.
    """

    window: int = 20_000
    margin: float = 2.0
    shadow: bool = False

    def __post_init__(self):
        if not self.window >= 3 * CHUNK:
            raise ValueError(f"window must be >= {3 * CHUNK} FIRE steps (three chunks), got {self.window!r}")
        if not self.margin > 1.0:
            raise ValueError(f"margin must be > 1, got {self.margin!r}")

    def creeping(self, steps: list, residuals: list, target: float, remaining: int) -> bool:
        """True when the records (FIRE steps, residual) project the target beyond the budget.

        Args: steps, residuals: the chunk-end records so far (same length); target: the residual
        to reach; remaining: FIRE steps left.
        """
        s = np.asarray(steps, dtype=float)
        if s.size < 3 or s[-1] < self.window or not residuals[-1] > target or remaining <= 0:
            return False
        keep = s >= s[-1] - self.window
        if np.count_nonzero(keep) < 3:
            return False
        rate = -np.polyfit(s[keep], np.log(np.asarray(residuals)[keep]), 1)[0]
        if np.isnan(rate):
            return False
        return not rate > 0 or np.log(residuals[-1] / target) / rate > self.margin * remaining


class NotConvergedError(RuntimeError):
    """Raised when a minimization hits its iteration limit (unless ``raise_on_fail=False``).

    Args: the message (residual, fmax and target reached).
    """


@dataclass
class MinimizeResult:
    """A minimized state and how it was reached.

    Args:
        packing: the minimized model state (a :class:`~jamrepro.model.packing.Packing` for spheres).
        energy: eps.  residual: max non-rattler |F_i| / <|f_ij|>.  fmax: max |F_i|, eps/d_small.
        floor: float64 floor of the residual.  target: what the run converged to.
        converged, jammed: flags.  fire_steps, newton_steps, list_builds: work done.
        wall_time: s.  stress: virial stress (d, d), eps/d_small^d.  message: why it stopped.
        kinetic_energy: FIRE's last velocities' kinetic energy per particle, with the model's
            unit masses (moments of inertia m l^2), eps: what a static criterion asks of a
            history model, whose state is not a minimum of any energy.
    """

    packing: object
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
    kinetic_energy: float = 0.0
    stable: bool | None = None
    lowest_eigenvalue: float = float("nan")
    stability_restarts: int = 0
    descent_steps: int = 0
    creep_step: int | None = None    # FIRE step where the creep cutoff decided (CreepCutoff)

    @property
    def pressure(self) -> float:
        return float(np.trace(self.stress)) / self.stress.shape[0]


@dataclass(frozen=True)
class Measures:
    """Convergence measures of one configuration (on top of its :class:`~.newton.ForceState`).

    Args:
        fs: energy, forces, contacts, rattlers.
        fnorm: per-particle force norms (N,), eps/d_small.
        fmax: largest of them; fbar: mean contact force <|f_ij|>.
        res: relative residual max_{non-rattler} |F_i| / fbar; floor: its float64 floor.
    """

    fs: ForceState
    fnorm: np.ndarray
    fmax: float
    fbar: float
    res: float
    floor: float

    @property
    def energy(self) -> float:
        return self.fs.energy

    @property
    def contacts(self) -> Contacts:
        return self.fs.contacts


def float64_floor(model: ParticleModel, state, contacts: Contacts) -> float:
    """eps_mach * L / <sigma delta> over contacts (inf without contacts); L the largest box edge.

    For a law whose stiffness diverges at contact (``model.singular_stiffness``, alpha < 2) the
    stiffest contact rounds worst: its force carries an error k_max eps_mach L, so the floor is
    the larger of the above and eps_mach L k_max / <|f|>.

    Args: model, a ParticleModel; state, its state; contacts, the state's Contacts.
    """
    if contacts.size == 0:
        return np.inf
    h = np.mean(model.overlap_length(state, contacts))
    L = float(state.box.lengths.max())
    floor = EPS_MACH * L / h
    if model.singular_stiffness is not None and model.singular_stiffness(state):
        # an overlap is known to its rounding eta = eps_mach L / r_c at best: stiffnesses at
        # smaller overlaps are not resolved (delta may even round to 0)
        eta = EPS_MACH * L / model.cutoff(state)
        resolved = replace(contacts, delta=np.maximum(contacts.delta, eta))
        k_max = float(np.max(model.contact_stiffness(state, resolved)))
        floor = max(floor, EPS_MACH * L * k_max / float(np.mean(model.contact_force(state, contacts))))
    return floor


def measures(model: ParticleModel, state, q, pi, pj) -> Measures:
    """Convergence measures of one configuration.

    Args: model; state (parameters and box); q (n_dof,) coordinates; pi, pj candidate pairs.
    Returns: :class:`Measures`.
    """
    fs = force_state(model, state, q, pi, pj)
    fnorm = model.layout(state).particle_force_norms(fs.f)
    fmax = float(fnorm.max())
    ratt = fs.rattler
    if fs.contacts.size:
        fbar = float(np.mean(model.contact_force(state, fs.contacts)))
        # without a backbone (all rattlers) nothing is balanced yet: judge every particle
        res = float(fnorm[~ratt].max() if not ratt.all() else fmax) / fbar
        floor = float64_floor(model, state, fs.contacts)
    else:
        fbar, res, floor = 0.0, 0.0, np.inf
    return Measures(fs, fnorm, fmax, fbar, res, floor)


def minimize(packing, tol: float = 1e-12, criterion: str = "relative",
             floor_factor: float = 10.0, max_steps: int = 1_000_000, newton: bool = True,
             newton_switch: float = 1e-4, skin: float = 0.3, energy_zero: float | None = None,
             params: fire.FireParameters | None = None, raise_on_fail: bool = True,
             precondition: bool | None = None, model: ParticleModel | None = None,
             descent_first: bool = False, creep: CreepCutoff | None = None) -> MinimizeResult:
    """Minimize the energy of a state at fixed box: FIRE 2.0, then Newton.

    Args:
        packing: the state (its ``box`` and the model's coordinates); for spheres a Packing.
        tol: target force residual (relative, or absolute per ``criterion``).
        criterion: "relative" (residual over the mean contact force) or "absolute" (max |F_i|).
        floor_factor: converge to max(tol, floor_factor * float64 floor) (relative criterion).
        max_steps: FIRE iteration limit (NotConvergedError, or flagged with raise_on_fail=False).
        newton, newton_switch: FIRE runs until the relative residual is below newton_switch,
            then Newton polishes.
        skin: neighbor-list skin, d_small.
        energy_zero: energy per particle (eps) below which the state counts as unjammed
            (default: the model's, for spheres (eps/alpha)(1e-11)^alpha).
        params: FIRE parameters.
        precondition: FIRE masses proportional to the contact stiffness (Jacobi preconditioning);
            default on for nonlinear contacts (alpha != 2), whose stiffnesses vary with overlap.
        model: the particle model; default ``packing.model``.
        descent_first: relax by steepest descent until the contact network stops changing before
            FIRE starts (``solvers.descent``: non-inertial, for the first relaxation after an
            affine jump).
        creep: a :class:`CreepCutoff` (None: run to ``max_steps``); a relaxation it stops is not
            converged, with ``creep_step`` set and the reason in its message.
    """
    convergence = Convergence(tol, criterion, floor_factor)
    if int(max_steps) < 1:
        raise ValueError(f"max_steps must be >= 1, got {max_steps!r}")
    model = model or packing.model
    kw = dict(convergence=convergence, max_steps=max_steps, newton=newton,
              newton_switch=newton_switch, skin=skin, energy_zero=energy_zero, params=params,
              raise_on_fail=False, precondition=precondition, model=model, descent_first=descent_first,
              creep=creep)
    res = _stable_minimum(_relax(packing, kw), kw)
    if not res.converged and raise_on_fail:
        raise NotConvergedError(f"minimization did not converge: {res.message}; residual {res.residual:.3g}, "
                                f"fmax {res.fmax:.3g}, target {res.target:.3g}")
    return res


def _relax(packing, kw: dict) -> MinimizeResult:
    """One relaxation to a stationary point at the caller's tolerance (no stability test)."""
    model = kw["model"]
    if model.singular_stiffness is not None and model.singular_stiffness(packing):
        return _minimize_continued(packing, **kw)
    return _minimize(packing, **kw)


def stability_of(model: ParticleModel, state) -> tuple[Stability, float, float]:
    """The stability test (``solvers.stability``) of a state on its own fresh contact list.

    Args: model; state, a model state.
    Returns: (:class:`~.stability.Stability`, the mean overlap sigma delta of its contacts, d_small,
    and their mean force <|f|>, eps/d_small).
    """
    q = model.coordinates(state)
    layout = model.layout(state)
    pi, pj = pair_list(layout.translations(q), state.box.lengths, state.box.tilt, model.cutoff(state))
    c = find_contacts(model, state, q, pi, pj)
    rattler = rattler_mask(c.i, c.j, layout.n_particles, model.min_contacts(layout.dim))
    if not c.size:
        return backbone_stability(model, state, c, rattler), 0.0, 0.0
    return (backbone_stability(model, state, c, rattler), float(np.mean(model.overlap_length(state, c))),
            float(np.mean(model.contact_force(state, c))))


def kick_size(st: Stability, mean_overlap: float, force_target: float, kick: int) -> float:
    """Largest particle displacement of the ``kick``-th kick (1, 2, ...) off an unstable state.

    KICK_OVERLAP mean overlaps, and along a negative mode at least so far that its force
    |lambda| s reaches KICK_FORCE times the force target (a kick that FIRE could balance at once
    leaves it on the saddle); doubled at each further kick, and of alternating sign: the saddles
    met near J sit where a missing contact is about to close, so that the energy falls along -v
    while along +v the closing contact walls the mode off and FIRE returns to the saddle.

    Args: st, the state's Stability; mean_overlap, d_small; force_target, the largest |F_i| the
    minimization accepts, eps/d_small; kick, the kick's number.
    Returns: the signed size s (the kick is s times the mode), d_small.
    """
    lam = abs(min(float(st.lowest[0]), 0.0))
    s = KICK_OVERLAP * mean_overlap
    if lam > st.threshold:
        s = max(s, KICK_FORCE * force_target / lam)
    return s * 2.0 ** (kick - 1) * (1.0 if kick % 2 else -1.0)


def _stable_minimum(res: MinimizeResult, kw: dict) -> MinimizeResult:
    """``res`` if it is a stable minimum; else kicked off its unstable mode and relaxed without
    Newton until it is one (module docstring), the work of every try summed and the kicks counted."""
    model = kw["model"]
    if model.history or not (res.converged and res.jammed):
        return res
    t0 = time.perf_counter() - res.wall_time
    steps = [0, 0, 0]
    restarts = 0
    while True:
        st, mean_overlap, mean_force = stability_of(model, res.packing)
        res.lowest_eigenvalue = st.lowest_beyond / st.threshold if st.threshold > 0 else float("nan")
        if st.stable:
            res.stable = True
            break
        if restarts == MAX_STABILITY_RESTARTS:
            res.stable, res.converged = False, False
            res.message = (f"not a stable minimum after {restarts} kicks ({st.n_negative} negative, "
                           f"{st.n_extra_zero} extra zero modes)")
            break
        restarts += 1
        p = res.packing
        steps = [steps[0] + res.fire_steps, steps[1] + res.newton_steps, steps[2] + res.list_builds]
        force_target = res.target * mean_force if kw["convergence"].criterion == "relative" else res.target
        size = kick_size(st, mean_overlap, force_target, restarts)
        q = model.coordinates(p) + size * st.mode
        log.info("unstable stationary point (%d negative, %d extra zero modes, lowest %.3g, threshold %.3g): "
                 "kick %d of size %.3g", st.n_negative, st.n_extra_zero, st.lowest[0], st.threshold, restarts, size)
        res = _relax(model.with_coordinates(p, q), {**kw, "newton": False, "descent_first": False})
        if not (res.converged and res.jammed):
            break
    res.fire_steps += steps[0]
    res.newton_steps += steps[1]
    res.list_builds += steps[2]
    res.stability_restarts = restarts
    res.wall_time = time.perf_counter() - t0
    return res


def _minimize_continued(packing, **kw) -> MinimizeResult:
    """:func:`minimize` for a law whose stiffness diverges at contact (alpha < 2).

    There a contact that forms is infinitely stiff at first, so neither FIRE's step nor
    Newton's quadratic model survives a change of the contact network.  The state is relaxed
    instead with the law regularized below an overlap dreg (``model.potentials``: exact force
    and stiffness above dreg, a bounded stiffness below), starting at dreg = a tenth of the
    median overlap and dividing it by ``DREG_STEP`` until every contact of the relaxed state
    overlaps by at least dreg (or dreg reaches ``DREG_MIN_ROUNDING`` times the rounding
    eps_mach L / sigma of an overlap); that state is a minimum of the exact law up to the
    contacts still below dreg, and a last minimization with the exact law, started there,
    polishes it.  Every stage uses the caller's tolerance; the result reports the steps of all
    of them and, in its message, the stages.
    """
    model = kw["model"]
    raise_on_fail = kw.pop("raise_on_fail")
    t0 = time.perf_counter()
    p = model.regularized(packing, 0.0)
    dreg_min = DREG_MIN_ROUNDING * EPS_MACH * float(p.box.lengths.max()) / model.cutoff(p)
    fire_steps = newton_steps = builds = stages = 0
    dreg, last = None, 0.0
    while True:
        layout = model.layout(p)
        x = layout.translations(model.coordinates(p))
        nl = NeighborList(model.cutoff(p), kw["skin"], None if model.reach is None else model.reach(p))
        pi, pj = nl.build(x, p.box.lengths, p.box.tilt)
        c = find_contacts(model, p, model.coordinates(p), pi, pj)
        if c.size == 0:
            break
        dreg = DREG_START * float(np.median(c.delta)) if dreg is None else dreg / DREG_STEP
        if dreg < dreg_min or (stages and float(np.min(c.delta)) >= DREG_STEP * dreg):
            break          # every contact above the last stage's dreg, or at the rounding limit
        res = _minimize(model.regularized(p, dreg), raise_on_fail=False, **kw)
        stages, last = stages + 1, dreg
        fire_steps, newton_steps, builds = fire_steps + res.fire_steps, newton_steps + res.newton_steps, \
            builds + res.list_builds
        p = model.regularized(res.packing, 0.0)
        log.debug("continuation stage %d: dreg %.3e, residual %.3e, jammed %s, FIRE %d, Newton %d", stages, dreg,
                  res.residual, res.jammed, res.fire_steps, res.newton_steps)
        if res.converged and not res.jammed:
            break          # unjammed (a stage that did not converge hands on to a smaller dreg)
    res = _minimize(p, raise_on_fail=False, **kw)
    res.fire_steps += fire_steps
    res.newton_steps += newton_steps
    res.list_builds += builds
    res.wall_time = time.perf_counter() - t0
    res.message = (res.message + "; " if res.message else "") + \
        f"{stages} regularized stages down to dreg {last:.2e}"
    if not res.converged and raise_on_fail:
        raise NotConvergedError(f"minimization did not converge: {res.message}; residual {res.residual:.3g}, "
                                f"fmax {res.fmax:.3g}, target {res.target:.3g}")
    return res


def _unjammed(m, e_stop: float) -> bool:
    """No jammed state: the energy below ``e_stop`` (eps), the float64 floor beyond
    :data:`UNJAMMED_FLOOR`, or overlaps at round-off level (mean below ``OVERLAP_ZERO``)."""
    return bool(m.energy < e_stop or m.floor > UNJAMMED_FLOOR or
                (m.contacts.size and np.mean(m.contacts.delta) < OVERLAP_ZERO))


def _minimize(packing, convergence: Convergence, max_steps, newton, newton_switch, skin, energy_zero,
              params, raise_on_fail, precondition, model, descent_first=False, creep=None) -> MinimizeResult:
    """:func:`minimize` at a fixed pair law (arguments checked there)."""
    params = params or fire.FireParameters()
    nonlinear = model.nonlinear(packing)
    if precondition is None:
        precondition = nonlinear
    t0 = time.perf_counter()
    p = packing
    layout = model.layout(p)
    n, d = layout.n_particles, layout.dim
    L, shear = p.box.lengths, p.box.tilt
    if energy_zero is None:
        energy_zero = model.energy_zero(p)
    e_stop = energy_zero * n
    q = model.coordinates(p)
    x = layout.translations(q)          # a view: FIRE and Newton move q, the list sees x
    x[:] = p.box.wrap_centered(x)       # half the rounding error of coordinates in [0, L)
    reach = None if model.reach is None else model.reach(p)
    if reach is not None and not np.isclose(2.0 * float(np.max(reach)), model.cutoff(p), rtol=1e-12, atol=0.0):
        # a model derived with dataclasses.replace that changed the range but kept the reaches
        # would silently lose pairs: the two must describe the same interaction range
        raise ValueError(f"model {model.name!r}: 2 max(reach) = {2 * np.max(reach):.6g} must equal the "
                         f"cutoff {model.cutoff(p):.6g} (set reach=None or both)")
    nl = NeighborList(model.cutoff(p), skin, reach)
    newton = newton and not model.history   # Newton's trial points would advance per-pair history
    # FIRE over a shell of the list: the model's leave, never with per-pair state (a model derived
    # from spheres with a history keeps their shell_list flag)
    shelled = model.shell_list and model.on_rebuild is None and not model.history and SHELL_WIDTH < skin
    # a particle may move half the width before the shell is refreshed (a hair less: rounding)
    shell_move = 0.5 * SHELL_WIDTH * (1.0 - 1e-9)
    shell = None            # the shell list's pairs; None: to be refreshed before FIRE goes on
    shell_on = shelled      # off until the next rebuild once a shell lasts < SHELL_MIN_STEPS

    def rebuild():
        """A fresh pair list; per-pair state is carried to it by the model's hook."""
        nonlocal shell, shell_on
        old = nl.keys if nl.builds else np.zeros(0, dtype=np.int64)
        lists = nl.build(x, L, shear)
        if model.on_rebuild is not None:
            model.on_rebuild(p, q, old, nl.keys)
        shell, shell_on = None, shelled
        return lists

    def fire_chunk(max_chunk, fire_tol, pv):
        """FIRE for up to ``max_chunk`` steps over the shell list, refreshed from the pair list as
        often as it goes stale (the same bits as one run over the pair list: ``fire._fire_run``)."""
        nonlocal shell, shell_on
        done = 0
        while True:
            if shell_on and shell is not None and max_displacement2(x, nl.shell_ref) > shell_move ** 2:
                shell = None       # moved outside FIRE (a Newton step)
            if shell is None:
                shell = nl.shell(x, L, shear, SHELL_WIDTH) if shell_on else (pi, pj)
            status, e, fm, k = fire.run(
                model.force_kernel, model.kernel_args(p, *shell), q, v, state, inv_mass, layout.n_translation, d,
                nl.x_ref.ravel(), 0.5 * skin, nl.shell_ref.ravel() if shell_on else fire.NO_SHELL, shell_move,
                fire_tol, e_stop, max_chunk - done, pv)
            done += k
            if status != fire.SHELL:
                return status, e, fm, done
            shell = None
            shell_on = k >= SHELL_MIN_STEPS
            if done >= max_chunk:
                return fire.MAX_STEPS, e, fm, done

    pi, pj = rebuild()
    check_no_coincident(p.box, x, pi, pj, model.cutoff(p))
    descent_steps = 0
    if descent_first and not model.history:
        descent_steps, _ = descend(model, p, q, layout.inverse_masses(), rebuild, nl, skin, e_stop)
        pi, pj = rebuild()
    m = measures(model, p, q, pi, pj)
    v, state = fire.new_state(_scaled_dt(params, model, p, m), q.size)
    base_inv_mass = layout.inverse_masses()
    inv_mass = _inverse_masses(model, p, layout, m) if precondition else base_inv_mass
    fire_steps = newton_steps = 0
    switch = newton_switch
    status_msg = ""
    converged = jammed = False
    status_prev = fire.REBUILD
    idle = 0
    creep_steps, creep_res, creep_step = [], [], None
    # convergence target depends on the configuration (floor), re-evaluated at each stop
    while True:
        fire_tol = convergence.fire_tol(m, switch, newton)
        # FIRE judges translations and each torque / l apart; the residual combines them per
        # particle, |F_i| = sqrt(|f_i|^2 + (tau_i / l)^2) <= sqrt 2 max(|f_i|, |tau_i| / l)
        fire_tol = max(fire_tol / (ORIENTED_BOUND if layout.n_orientation else 1.0), 1e-300)
        pv = _scaled_dt(params, model, p, m).array()
        if layout.n_orientation:
            pv = np.append(pv, 1.0 / layout.orientation_length)
        if precondition and status_prev != fire.REBUILD:
            # masses follow the contact stiffnesses; FIRE restarts from rest in the new metric
            inv_mass = _inverse_masses(model, p, layout, m)
            v[:] = 0.0
        remaining = max_steps - fire_steps
        if remaining <= 0:
            status_msg = f"FIRE hit max_steps={max_steps}"
            break
        status, e, fm, steps = fire_chunk(min(remaining, CHUNK), fire_tol, pv)
        fire_steps += steps
        # a stalled FIRE keeps its uphill count and stalls again at once: that is idle too
        idle = idle + 1 if (steps == 0 and status in (fire.CONVERGED, fire.STALLED)) else 0
        if idle > 3:          # FIRE has nothing left to do and nothing else moves the state
            status_msg = "FIRE and Newton stopped moving above the target"
            break
        status_prev = status
        log.debug("FIRE status %d after %d steps: fmax %.3e (tol %.3e), E/N %.3e", status, fire_steps,
                  fm, fire_tol, e / n)
        if status == fire.REBUILD:
            pi, pj = rebuild()
            continue
        m = measures(model, p, q, pi, pj)
        if status == fire.ZERO_ENERGY or _unjammed(m, e_stop):
            converged, jammed = True, False
            break
        if creep is not None and creep_step is None:
            creep_steps.append(fire_steps)
            creep_res.append(getattr(m, convergence.measure))
            if creep.creeping(creep_steps, creep_res, convergence.target(m.floor), max_steps - fire_steps):
                creep_step = fire_steps
                if not creep.shadow:
                    status_msg = f"creep cutoff at {fire_steps} FIRE steps: projected beyond max_steps={max_steps}"
                    break
        if status == fire.MAX_STEPS:   # end of a chunk: refresh the tolerance from the new state
            continue
        if status == fire.STALLED:
            switch = min(switch, 1e-3)
            if steps == 0:    # stalled again at once: FIRE restarts from rest with a fresh step
                v[:] = 0.0
                state[:] = fire.new_state(_scaled_dt(params, model, p, m), q.size)[1]
        if newton and not convergence.done(m, floor_factor=1.0):
            q_new, m_new, k = polish(model, p, layout, q, pi, pj, m, convergence, nl, nonlinear)
            newton_steps += k
            log.debug("Newton: %d steps, residual %.3e -> %.3e (target %.3e)", k, m.res, m_new.res,
                      convergence.target(m_new.floor))
            if k:
                idle = 0      # Newton moved the state: FIRE gets another go
                q[:] = q_new
                if nl.stale(x, L, shear):
                    pi, pj = rebuild()
                m = measures(model, p, q, pi, pj)
                v[:] = 0.0  # FIRE restarts from the polished state
                if _unjammed(m, e_stop):   # a Newton step can land where every overlap is gone
                    converged, jammed = True, False
                    break
        if convergence.done(m):
            converged, jammed = True, True
            break
        if convergence.at_floor(m):
            converged, jammed = True, True
            status_msg = "stopped at the float64 floor"
            break
        switch = max(switch * 1e-2, 1e-300)
    wall = time.perf_counter() - t0
    res_p = model.with_coordinates(p, q)
    floor = m.floor
    target = convergence.target(floor)
    stress = model.stress_sum(p, m.contacts) / p.box.volume
    out = MinimizeResult(res_p, float(m.energy), m.res, m.fmax, floor, target, converged, jammed,
                         fire_steps, newton_steps, nl.builds, wall, stress, status_msg,
                         float(0.5 * np.sum(v * v / base_inv_mass)) / n, descent_steps=descent_steps,
                         creep_step=creep_step)
    if not converged and raise_on_fail:
        raise NotConvergedError(f"minimization did not converge: {status_msg}; residual {m.res:.3g}, "
                                f"fmax {m.fmax:.3g}, target {target:.3g}")
    return out


def _inverse_masses(model: ParticleModel, p, layout: DofLayout, m: Measures) -> np.ndarray:
    """Jacobi preconditioner for FIRE: masses proportional to each particle's summed contact stiffness.

    Normalized to mean 1 and clipped to a factor 100 either way; particles without contacts keep
    mass 1.  Equalizes the local vibration frequencies, which near J differ by orders of magnitude
    for Hertzian contacts (k ~ delta^(1/2)).
    """
    c = m.contacts
    if not c.size:
        return layout.inverse_masses()
    k = model.contact_stiffness(p, c)
    n = layout.n_particles
    dsum = np.bincount(c.i, k, n) + np.bincount(c.j, k, n)
    has = dsum > 0
    mass = np.ones(n)
    mass[has] = np.clip(dsum[has] / np.mean(dsum[has]), 1e-2, 1e2)
    return layout.inverse_masses(mass)


def _scaled_dt(params: fire.FireParameters, model: ParticleModel, p, m: Measures) -> fire.FireParameters:
    """MD step scaled by the model's typical contact stiffness, re-evaluated at every FIRE stop.

    Hertzian contacts (alpha > 2) soften as delta -> 0 and allow ever larger steps near J;
    alpha < 2 contacts stiffen and need smaller ones.  Linear contacts keep ``params.dt``.
    """
    if not m.contacts.size or not model.nonlinear(p):
        return params
    k = model.typical_stiffness(p, m.contacts)
    return replace(params, dt=float(np.clip(params.dt / np.sqrt(k), 1e-3, 1e3)))


def _orientation_scale(layout: DofLayout) -> np.ndarray:
    """Per-entry factors that turn a step dq into displacements: 1 on translations, l^2 on
    orientations (``particle_force_norms`` divides those by l), so a turn counts as l dtheta."""
    scale = np.ones(layout.n_dof)
    scale[layout.n_translation:] = layout.orientation_length ** 2
    return scale


def polish(model: ParticleModel, p, layout: DofLayout, q, pi, pj, m: Measures, conv: Convergence, nl,
           damped_retry: bool, max_steps: int = 20):
    """Newton iterations from q toward ``tol``; returns (q, measures, accepted steps).

    Args: model; p, the state; layout, its DofLayout; q (n_dof,) start; pi, pj candidate pairs;
    m, the Measures of q; conv, the run's Convergence (Newton aims at max(tol, floor)); nl, the
    NeighborList (its skin caps a step at a quarter skin, a turn counting as l dtheta);
    damped_retry: try Levenberg-Marquardt dampings.

    Plain Newton steps near the minimum; where a step fails to lower the force norm (H
    indefinite or the contact network still changing) it is first shortened (backtracking, which
    costs force evaluations only), then, with ``damped_retry``, damped Levenberg-Marquardt style,
    (H + lambda I) dq = F with lambda in ``DAMPINGS`` (one factorization each); if none helps,
    FIRE takes over again.  Stops when a step no longer halves the force norm twice in a row
    (round-off floor).
    """
    q = q.copy()
    key = conv.measure
    best = (getattr(m, key), q, m)   # near the floor, round-off makes steps noisy: keep the best iterate
    k = 0
    stall = 0
    for _ in range(max_steps):
        # polish toward tol itself (not the floor-relaxed target): extra steps are cheap and
        # stop by themselves at the round-off floor
        if conv.done(m, floor_factor=1.0) or m.fs.rattler.all():
            break
        merit = np.linalg.norm(m.fnorm)
        accepted = False
        for damping in (DAMPINGS if damped_retry else DAMPINGS[:1]):
            dq = newton_step(model, p, layout, m.fs, damping)
            if dq is None or np.sum(dq * m.fs.f) <= 0:   # not a descent direction of the energy
                continue
            step = float(np.max(layout.particle_force_norms(dq * _orientation_scale(layout))))
            if step > 0.25 * nl.skin:
                dq *= 0.25 * nl.skin / step
            lam = 1.0
            for _ in range(5):                           # backtracking costs force evaluations only
                qt = q + lam * dq
                mt = measures(model, p, qt, pi, pj)
                if np.linalg.norm(mt.fnorm) < merit:
                    accepted = True
                    break
                lam *= 0.5
            if accepted:
                damped = damping > 0 or lam < 1.0
                break
        if not accepted:
            break
        # a full Newton step that no longer halves the force norm: round-off floor
        stall = stall + 1 if (not damped and np.linalg.norm(mt.fnorm) > 0.5 * merit) else 0
        q, m = qt, mt
        k += 1
        if getattr(m, key) < best[0]:
            best = (getattr(m, key), q, m)
        if stall >= 2:   # no longer quadratic: round-off floor reached
            break
    return best[1], best[2], k
