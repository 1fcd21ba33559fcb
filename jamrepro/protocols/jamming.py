"""How packings are made (O'Hern, Silbert, Liu, Nagel, PRE 68, 011306 (2003), Sec. II).

(a) :func:`quench`          fixed phi: uniformly random positions (T = infinity), minimized;
(b) :func:`find_phi_c`      phi_c of one packing by a named :class:`PhiCProtocol`: compress or
                            decompress (affine rescaling plus re-minimization) until E/N lies in
                            O'Hern's band 1e-16 < E/N < 2e-16;
(c) :func:`compress_to`     a packing at Delta phi = phi - phi_c above its own phi_c;
(d) :func:`at_pressure`     a packing at a requested pressure (fixed square cell);
(e) :func:`at_pressure_relaxed`  a packing at a requested pressure in a cell whose volume and
                            shears relax with it (enthalpy minimization, shear-stabilized:
                            Dagois-Bohy et al. PRL 109, 095703 (2012)).

The phi_c protocols (:data:`PHI_C_PROTOCOLS`):

``"ohern"`` (the default)   O'Hern's path: a random start *below* jamming (phi = 0.80 in 2D, 0.60
    in 3D), minimized, then compressed while E/N < 1e-16 and decompressed while E/N > 2e-16 in
    steps of 1e-3 halved at every reversal, each step re-minimized from the previous state.  No
    secant acceleration: jumping a jammed state straight to its own estimate of the band phi
    cut the minimizations by a third but cost more FIRE steps (a large rescaling of a nearly
    floppy state relaxes slowly; 2D N = 64 and 256, same phi_c to 1e-5 on every seed tried).
``"quench_decompress"``     the protocol before issue 13: a random start *above* jamming
    (0.86 / 0.66) quenched, then decompressed from the smallest-phi jammed state in secant jumps
    inside a bracket [largest unjammed phi, smallest jammed phi].

Pair laws with alpha < 2 (the Hernian 3/2) walk with the harmonic law and switch to their own
at the band (:func:`_phi_c_law_switched`: O'Hern's band lies at overlaps ~ 1e-11 for them).

The secant estimate.  Near J the energy per particle obeys E/N = c Delta phi^alpha and
P V = alpha phi E / Delta phi (from P = -dE/dV), so every jammed state gives an estimate of its
own distance to jamming, Delta phi ~ alpha phi E / (P V), and of the phi where E/N would sit at
the band's centre.  The packing fraction returned as ``phi_c`` is the band packing's phi minus
its own Delta phi estimate (a correction of ~1e-8); ``phi_band`` is O'Hern's definition.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..model import particles
from ..model.box import Box
from ..model.packing import Packing
from ..model.potentials import check_alpha
from ..solvers.enthalpy import EnthalpyResult, minimize_enthalpy
from ..solvers.minimize import MinimizeResult, minimize

#: the densest state the phi_c search compresses an unjammed start to before it gives up
PHI_CEILING = 0.95
#: O'Hern et al. (2003): 1e-16 < E/N < 2e-16 (units of eps)
ENERGY_BAND = (1e-16, 2e-16)
#: Newton polish in the phi_c search's minimizations: None = only for nonlinear contacts and for
#: particles with orientations (the default), True = always (the search before issue 12; tests/test_reference.py pins it),
#: False = never.  For harmonic contacts the FIRE-only search is 11-35 % faster in 2D
#: (N = 64, 256) and 11-27 % in 3D (N = 256, 512) (benchmarks/phic_search.py): the near-band trials sit on nearly floppy
#: networks where a Newton step that fails to be accepted still costs a sparse factorization
#: (3D N = 1000: 90 ms, ~1400 FIRE iterations).  Hertzian searches keep Newton: in 3D they were
#: 50 % slower without it (FIRE's step shrinks with the stiffness k ~ delta^(1/2) near J).
#: Ellipse searches keep it too: their soft rotational modes made the FIRE-only walk 2.3-4.7 times
#: slower (N = 64, aspect 1.3, the same phi_c).
SEARCH_NEWTON = None
#: a bracketing trial of the phi_c search stops once E/N < TRIAL_STOP * (the band's lower edge);
#: 1e-2 was the stop before issue 12 (the same packings, more FIRE steps)
TRIAL_STOP = 1.0
#: pair laws below this exponent (a stiffness diverging at contact) walk to the band with the
#: harmonic law and switch at the band (:func:`_phi_c_law_switched`)
WALK_ALPHA_MIN = 2.0
#: the phi_c protocols :func:`find_phi_c` knows (module docstring)
PHI_C_PROTOCOLS = ("ohern", "quench_decompress")
#: the laws a phi_c walk may run with (``PhiCProtocol.walk_law``)
WALK_LAWS = ("own", "harmonic")
#: O'Hern's start below jamming, by dimension (2D bidisperse phi_c ~ 0.84, 3D monodisperse ~ 0.64)
OHERN_PHI_START = {2: 0.80, 3: 0.60}
#: first step of each protocol: O'Hern's 1e-3 (halved at reversals); the compression step of an
#: unjammed start in the quench-decompress search
DEFAULT_STEP = {"ohern": 1e-3, "quench_decompress": 0.01}


@dataclass(frozen=True)
class PhiCProtocol:
    """A named phi_c protocol with its parameters (module docstring); datasets record both.

    Args:
        name: one of :data:`PHI_C_PROTOCOLS`.
        phi_start: phi of the random start (None: by protocol and dimension, :meth:`start_phi`).
        step: the first phi step (None: :data:`DEFAULT_STEP`), in (0, 0.1).
        cycle_depth: 0, or one decompress-recompress cycle: the band packing is decompressed to
            phi_band - cycle_depth, minimized, and brought back to the band by O'Hern's walk.
        walk_law: the pair law the walk runs with, one of :data:`WALK_LAWS`: "own" (the packing's,
            harmonic below :data:`WALK_ALPHA_MIN`) or "harmonic" (every law walks with alpha = 2
            and is switched at the band, :func:`_phi_c_law_switched`; issue 28: a Hertzian walk
            costs ~5 harmonic ones).
    """

    name: str = "ohern"
    phi_start: float | None = None
    step: float | None = None
    cycle_depth: float = 0.0
    walk_law: str = "own"

    def __post_init__(self):
        if self.name not in PHI_C_PROTOCOLS:
            raise ValueError(f"protocol must be one of {PHI_C_PROTOCOLS}, got {self.name!r}")
        if self.phi_start is not None and not (np.isfinite(self.phi_start) and 0 < self.phi_start < PHI_CEILING):
            raise ValueError(f"phi_start must lie in (0, {PHI_CEILING}), got {self.phi_start!r}")
        if self.step is not None and not (np.isfinite(self.step) and 0 < self.step < 0.1):
            raise ValueError(f"step must lie in (0, 0.1), got {self.step!r}")
        if not (np.isfinite(self.cycle_depth) and 0 <= self.cycle_depth < 0.2):
            raise ValueError(f"cycle_depth must lie in [0, 0.2), got {self.cycle_depth!r}")
        if self.walk_law not in WALK_LAWS:
            raise ValueError(f"walk_law must be one of {WALK_LAWS}, got {self.walk_law!r}")

    @property
    def first_step(self) -> float:
        """The first phi step (1)."""
        return DEFAULT_STEP[self.name] if self.step is None else float(self.step)

    def start_phi(self, dim: int, size_distribution: str | None = None) -> float:
        """phi of the random start: ``phi_start``, else O'Hern's below jamming (:data:`OHERN_PHI_START`)
        or the quench's above it (``particles.default_phi_start``).

        Args: dim, 2 or 3; size_distribution, default by dimension.  Returns: phi (1).
        """
        if self.phi_start is not None:
            return float(self.phi_start)
        if self.name == "ohern":
            return OHERN_PHI_START[particles.check_dim(dim)]
        return particles.default_phi_start(dim, size_distribution)

    def resolved(self, dim: int, size_distribution: str | None = None) -> "PhiCProtocol":
        """The protocol with its start and step filled in (what a dataset records)."""
        return replace(self, phi_start=self.start_phi(dim, size_distribution), step=self.first_step)


def as_protocol(protocol) -> PhiCProtocol:
    """A :class:`PhiCProtocol` from itself, its name, or its fields (a dict, as datasets store it).

    Args: protocol, a PhiCProtocol, a name of :data:`PHI_C_PROTOCOLS` or a dict of its fields.
    Returns: the PhiCProtocol (ValueError for an unknown name or field).
    """
    if isinstance(protocol, PhiCProtocol):
        return protocol
    if isinstance(protocol, str):
        return PhiCProtocol(protocol)
    if isinstance(protocol, dict):
        try:
            return PhiCProtocol(**protocol)
        except TypeError as err:
            raise ValueError(f"protocol fields: {err}") from None
    raise ValueError(f"protocol must be a PhiCProtocol, a name in {PHI_C_PROTOCOLS} or a dict, got {protocol!r}")


def random_packing(n: int, dim: int, phi: float, seed: int, alpha: float = 2.0,
                   size_distribution: str | None = None) -> Packing:
    """Uniformly random positions at packing fraction ``phi`` (the T = infinity start).

    Args:
        n: number of particles N.
        dim: 2 or 3.
        phi: packing fraction of the undeformed particles (1).
        seed: random seed of the positions.
        alpha: exponent of V = (eps/alpha) delta^alpha.
        size_distribution: default by dimension (2D bidisperse, 3D monodisperse).
    Returns: the Packing: radii (N,) and positions (N, d) in d_small, in a cubic box whose edge
        gives ``phi``.
    """
    dim = particles.check_dim(dim)
    n = particles.check_n(n)
    phi = particles.check_phi(phi)
    check_alpha(alpha)
    dist = size_distribution or particles.default_size_distribution(dim)
    R = particles.radii(n, dist)
    L = particles.box_length_for(R, phi, dim)
    box = Box.cubic(L, dim)
    return Packing(particles.random_positions(n, box.lengths, seed), R, box, alpha)


def quench(n: int, dim: int, phi: float, seed: int, alpha: float = 2.0,
           size_distribution: str | None = None, **minimize_kw) -> MinimizeResult:
    """Protocol (a): infinite-temperature quench to the nearest energy minimum at fixed phi.

    Args:
        n, dim, phi, seed, alpha, size_distribution: the start, as in :func:`random_packing`.
        **minimize_kw: passed to :func:`~jamrepro.solvers.minimize.minimize` (tol, ...).
    Returns: the minimized state.
    """
    return minimize(random_packing(n, dim, phi, seed, alpha, size_distribution), **minimize_kw)


@dataclass
class JammingResult:
    """A packing in the energy band just above its own jamming point.

    Args:
        result: the band packing.
        phi_c: phi_band minus the packing's own Delta phi estimate.
        phi_band: phi of the band packing (O'Hern's phi_c).
        minimizations: minimizations the search ran.
        fire_steps, newton_steps: FIRE and Newton steps, summed over them.
        wall_time: their wall time, s.
        in_band: False if the bracket closed without landing in the band.
        protocol: the :class:`PhiCProtocol` that made it (the start's phi and the step filled in).
        stability_restarts: kicks off unstable stationary points over the search's minimizations.
    """

    result: MinimizeResult
    phi_c: float
    phi_band: float
    minimizations: int
    fire_steps: int
    newton_steps: int
    wall_time: float
    in_band: bool
    protocol: PhiCProtocol = None
    stability_restarts: int = 0


def delta_phi_estimate(res: MinimizeResult) -> float:
    """Distance to jamming of a jammed state, Delta phi ~ alpha phi E / (P V).

    Args:
        res: a minimized state (energy in eps, pressure in eps/d_small^d).
    Returns: the estimate (1); 0 when P V <= 0.
    """
    p = res.packing
    pv = res.pressure * p.box.volume
    return p.alpha * p.phi * res.energy / pv if pv > 0 else 0.0


class _Search:
    """The minimizations of one phi_c search and what they cost (count, FIRE and Newton steps, s)."""

    def __init__(self, limit: int):
        self.limit, self.count, self.fire, self.newton, self.wall = limit, 0, 0, 0, 0.0
        self.restarts = 0

    def add(self, res: MinimizeResult) -> MinimizeResult:
        self.fire, self.newton, self.wall = self.fire + res.fire_steps, self.newton + res.newton_steps, \
            self.wall + res.wall_time
        self.restarts += res.stability_restarts
        return res

    def run(self, packing: Packing, **kw) -> MinimizeResult:
        if self.count >= self.limit:
            raise RuntimeError(f"find_phi_c: no state in the energy band after {self.count} minimizations")
        self.count += 1
        return self.add(minimize(packing, **kw))


def _band_guess(res: MinimizeResult, e_target: float) -> float:
    """phi where a jammed state's E/N would be e_target, from its own Delta phi estimate (E ~ Delta phi^alpha)."""
    dphi = delta_phi_estimate(res)
    e = res.energy / res.packing.n
    if dphi <= 0 or e <= 0:
        return -1.0
    return res.packing.phi - dphi + dphi * (e_target / e) ** (1.0 / res.packing.alpha)


def find_phi_c(start: Packing | MinimizeResult, protocol: PhiCProtocol | str = "ohern",
               band: tuple[float, float] = ENERGY_BAND, tol: float = 1e-12, max_minimizations: int = 400,
               **minimize_kw) -> JammingResult:
    """Protocol (b): phi_c of one packing by a named phi_c protocol (module docstring).

    Args:
        start: a packing (minimized here) at the protocol's start phi, or an already minimized result.
        protocol: a :class:`PhiCProtocol` or its name ("ohern" default, "quench_decompress").
        band: (low, high) of E/N, eps, with 0 < low < high.
        tol: force-residual target of every minimization.
        max_minimizations: limit of the whole search (RuntimeError beyond it).
        **minimize_kw: further arguments of :func:`~jamrepro.solvers.minimize.minimize`
            (``energy_zero`` is set here; ``newton`` defaults to :data:`SEARCH_NEWTON`'s rule:
            FIRE only for linear central contacts).
    Returns: the :class:`JammingResult` (band packing, phi_c, phi_band, cost of the search);
        RuntimeError when no jammed state exists below phi = 0.95.
    """
    proto = as_protocol(protocol)
    lo_e, hi_e = band
    if not (0 < lo_e < hi_e):
        raise ValueError(f"band must satisfy 0 < low < high, got {band}")
    first = start.packing if isinstance(start, MinimizeResult) else start
    if walk_alpha(first.alpha, proto.walk_law) != first.alpha:
        return _phi_c_law_switched(first, proto, band, tol, max_minimizations, minimize_kw)
    if "newton" not in minimize_kw:
        model = minimize_kw.get("model") or first.model
        minimize_kw = dict(minimize_kw, newton=SEARCH_NEWTON if SEARCH_NEWTON is not None
                           else model.nonlinear(first) or model.layout(first).n_orientation > 0)
    # a state counts as unjammed once E/N falls under the band (O'Hern's criterion); the
    # quench-decompress start and its compressions relax two decades further (the search before
    # issue 13, kept to the bit)
    mk_trial = dict(tol=tol, energy_zero=lo_e * TRIAL_STOP, **minimize_kw)
    search = _Search(max_minimizations)
    if proto.name == "ohern":
        res = search.add(start) if isinstance(start, MinimizeResult) else search.run(start, **mk_trial)
        hi, in_band = _ohern_walk(res, proto, band, search, mk_trial)
        if proto.cycle_depth > 0:
            down = search.run(hi.packing.scaled_to(hi.packing.phi - proto.cycle_depth), **mk_trial)
            hi, in_band = _ohern_walk(down, proto, band, search, mk_trial)
    else:
        mk = dict(mk_trial, energy_zero=lo_e * 1e-2)
        res = search.add(start) if isinstance(start, MinimizeResult) else search.run(start, **mk)
        hi, in_band = _quench_decompress(res, proto, band, search, mk, mk_trial)
        if proto.cycle_depth > 0:           # the way back is O'Hern's walk, with O'Hern's step
            down = search.run(hi.packing.scaled_to(hi.packing.phi - proto.cycle_depth), **mk_trial)
            hi, in_band = _ohern_walk(down, replace(proto, step=DEFAULT_STEP["ohern"]), band, search, mk_trial)
    phi_band = hi.packing.phi
    # the record names the start actually walked from (a caller may start elsewhere than the default)
    used = replace(proto, phi_start=proto.phi_start if proto.phi_start is not None else float(first.phi),
                   step=proto.first_step)
    return JammingResult(hi, phi_band - delta_phi_estimate(hi), phi_band, search.count, search.fire, search.newton,
                         search.wall, in_band, used, search.restarts)


def walk_alpha(alpha: float, walk_law: str = "own") -> float:
    """The pair-law exponent the phi_c walk of an alpha packing runs with: 2 below
    :data:`WALK_ALPHA_MIN` or with ``walk_law`` "harmonic" (:func:`_phi_c_law_switched`), alpha
    itself otherwise.

    Args: alpha, the packing's exponent; walk_law, ``PhiCProtocol.walk_law``.  Returns: the walk's exponent.
    """
    if walk_law not in WALK_LAWS:
        raise ValueError(f"walk_law must be one of {WALK_LAWS}, got {walk_law!r}")
    return 2.0 if (float(alpha) < WALK_ALPHA_MIN or walk_law == "harmonic") else float(alpha)


def _phi_c_law_switched(first: Packing, proto: PhiCProtocol, band, tol: float, max_minimizations: int,
                        minimize_kw: dict) -> JammingResult:
    """:func:`find_phi_c` for alpha < 2, or any alpha with ``walk_law`` "harmonic": the walk with
    the harmonic law, the law switched at the band.

    O'Hern's band E/N ~ 1e-16 lies at overlaps ~ 1e-11 for alpha = 3/2, where the stiffest
    contact's rounding (k ~ delta^(-1/2)) leaves relative force errors ~ 1e-4.  At phi_c the
    jammed network does not depend on the law (its contacts touch; an isostatic network's
    forces follow from its geometry alone), so the walk runs with alpha = 2 from the same start
    and the band packing is re-minimized with the packing's own law at the same phi.  phi_c and
    phi_band are the harmonic walk's; the cost counts both.
    """
    jam = find_phi_c(replace(first, alpha=walk_alpha(first.alpha, proto.walk_law)), proto, band, tol,
                     max_minimizations, **minimize_kw)
    kw = {k: v for k, v in minimize_kw.items() if k != "newton"}
    res = minimize(replace(jam.result.packing, alpha=first.alpha), tol=tol, **kw)
    return replace(jam, result=res, minimizations=jam.minimizations + 1, fire_steps=jam.fire_steps + res.fire_steps,
                   newton_steps=jam.newton_steps + res.newton_steps, wall_time=jam.wall_time + res.wall_time)


def _ohern_walk(res: MinimizeResult, proto: PhiCProtocol, band, search: _Search, mk: dict):
    """O'Hern's compress/decompress walk from a minimized state; returns (band state, in_band).

    Compress while E/N <= low, decompress while E/N >= high, by a step halved at every reversal,
    each trial minimized from the previous state.  Ends flagged (in_band False) on the last
    jammed state once the step falls below 1e-13 phi (a jump in E(phi) across the band).
    """
    lo_e, hi_e = band
    n = res.packing.n
    step, direction = proto.first_step, 0
    last_jammed = None
    while True:
        e = res.energy / n
        if lo_e < e < hi_e:
            return res, True
        want = 1 if e <= lo_e else -1
        if direction and want != direction:
            step *= 0.5
        direction = want
        phi = res.packing.phi
        if want < 0:
            last_jammed = res
        if last_jammed is not None and step < 1e-13 * phi:
            return last_jammed, False
        if phi + step >= PHI_CEILING:
            raise RuntimeError(f"find_phi_c: no jammed state below phi = {PHI_CEILING}")
        res = search.run(res.packing.scaled_to(phi + want * step), **mk)


def _quench_decompress(res: MinimizeResult, proto: PhiCProtocol, band, search: _Search, mk: dict, mk_trial: dict):
    """The quench-decompress search from a minimized start; returns (band state, in_band).

    Compresses an unjammed start in ``proto.first_step`` steps until jammed, then brackets phi
    between the largest unjammed and the smallest jammed phi, each trial rescaled from the
    smallest-phi jammed state to its secant estimate (bisection when that leaves the bracket).
    """
    lo_e, hi_e = band
    n = res.packing.n
    phi_step = proto.first_step
    phi_lo = 0.0
    while res.energy / n <= lo_e:          # compress until jammed
        phi_lo = max(phi_lo, res.packing.phi)
        if res.energy / n > 0 and res.jammed:
            break
        phi_new = res.packing.phi + phi_step
        if phi_new >= PHI_CEILING:
            raise RuntimeError(f"find_phi_c: no jammed state below phi = {PHI_CEILING}")
        res = search.run(res.packing.scaled_to(phi_new), **mk)
    hi = res                      # smallest-phi jammed state so far
    e_target = math.sqrt(lo_e * hi_e)
    in_band = lo_e < hi.energy / n < hi_e
    while not in_band:
        phi_hi = hi.packing.phi
        guess = _band_guess(hi, e_target)
        if not (phi_lo < guess < phi_hi):
            guess = 0.5 * (phi_lo + phi_hi) if phi_lo > 0 else phi_hi - phi_step
        if phi_hi - phi_lo < 1e-13 * phi_hi:
            break   # bracket closed across a jump in E(phi): keep the jammed side, flagged
        # a trial only needs to tell "above lo_e" from "at or below", so it stops as soon as its
        # energy falls under lo_e; that spares the slow creep of unjamming states toward zero.
        # A trial that dips under lo_e and then ends above it would be misread; FIRE's energy can
        # rise (on steps with F.v < 0), so this is an empirical property, not a theorem: on the
        # reference cases and 40 seeds (tests/test_protocols.py) every trial ends on the same side
        # as with the stop at lo_e / 100, and the searches are bit-identical
        trial = search.run(hi.packing.scaled_to(guess), **mk_trial)
        if trial.energy / n <= lo_e:
            phi_lo = guess
        else:
            hi = trial
            in_band = trial.energy / n < hi_e
    return hi, in_band


def compress_to(jam: JammingResult, delta_phi: float, **minimize_kw) -> MinimizeResult:
    """Protocol (c): affinely compress the band packing to phi_c + delta_phi and re-minimize.

    The result may be unjammed (``jammed`` False): a compression by a tiny delta_phi
    can fall into a different basin with no overlaps; callers must not record it as jammed.

    Args:
        jam: the result of :func:`find_phi_c`.
        delta_phi: Delta phi = phi - phi_c, in (0, 1).
        **minimize_kw: passed to :func:`~jamrepro.solvers.minimize.minimize`.
    Returns: the minimized state at phi_c + delta_phi.
    """
    return compress_packing(jam.result.packing, jam.phi_c, delta_phi, **minimize_kw)


def compress_packing(packing: Packing, phi_c: float, delta_phi: float, **minimize_kw) -> MinimizeResult:
    """:func:`compress_to` for a packing and phi_c read back from a dataset.

    Args:
        packing: the band packing.
        phi_c: its jamming packing fraction (1).
        delta_phi: Delta phi = phi - phi_c, in (0, 1) (ValueError otherwise).
        **minimize_kw: passed to :func:`~jamrepro.solvers.minimize.minimize`.
    Returns: the minimized state at phi_c + delta_phi.
    """
    if not (np.isfinite(delta_phi) and 0 < delta_phi < 1.0):
        raise ValueError(f"delta_phi must lie in (0, 1), got {delta_phi!r}")
    return minimize(packing.scaled_to(phi_c + delta_phi), **minimize_kw)


def at_pressure(jam: JammingResult, pressure: float, rtol: float = 1e-3, max_minimizations: int = 30,
                **minimize_kw) -> MinimizeResult:
    """Protocol (d): a packing at pressure ``pressure`` (units eps/d_small^d), to relative ``rtol``.

    Iterates Delta phi <- Delta phi (P_target/P)^(1/(alpha-1)) from the band packing (P ~ Delta phi^(alpha-1)),
    with Delta phi capped at 0.3; an unjammed trial doubles Delta phi and restarts from the band packing.

    Args:
        jam: the result of :func:`find_phi_c`.
        pressure: the target pressure, eps/d_small^d (> 0).
        rtol: accepted relative deviation |P / pressure - 1|, in (0, 1).
        max_minimizations: limit of the iteration (RuntimeError beyond it).
        **minimize_kw: passed to :func:`~jamrepro.solvers.minimize.minimize`.
    Returns: the jammed state at the target pressure.
    """
    return _pressure_walk(jam.result.packing, jam.phi_c, jam.phi_band - jam.phi_c, jam.result.pressure, pressure,
                          rtol, max_minimizations, minimize_kw)


def press_packing(packing, phi_c: float, pressure: float, rtol: float = 1e-3, max_minimizations: int = 30,
                  **minimize_kw) -> MinimizeResult:
    """:func:`at_pressure` for a band packing and its phi_c read back from a dataset.

    Args: packing, the band packing (any model state); phi_c, its jamming packing fraction;
    pressure, the target (eps/d_small^d, > 0); rtol, max_minimizations, **minimize_kw: as
    :func:`at_pressure`.  Returns: the jammed state at the target pressure.
    """
    from ..observables.stress import pressure as virial_pressure
    return _pressure_walk(packing, phi_c, packing.phi - phi_c, virial_pressure(packing), pressure, rtol,
                          max_minimizations, minimize_kw)


def _pressure_walk(packing, phi_c, band_excess, band_pressure, pressure, rtol, max_minimizations, minimize_kw):
    """The iteration of :func:`at_pressure` from a band packing with excess ``band_excess`` at
    pressure ``band_pressure``.

    y = P^(1/(alpha-1)) is linear in phi near jamming, but with an offset when the packing
    rearranges on compression (its phi_c moves), so after the first jammed trial the next Delta phi
    is the secant of y through the last two jammed trials, kept inside the bracket of Delta phi
    below and above the target (bisected when it leaves it): a proportional update
    Delta phi (P_target/P)^(1/(alpha-1)) oscillates with growing amplitude there (a 2D ellipse
    packing, a/b = 1.05, never reached P = 1e-3 in 30 trials).
    """
    if not (np.isfinite(pressure) and pressure > 0):
        raise ValueError(f"pressure must be > 0, got {pressure!r}")
    if not (0 < rtol < 1):
        raise ValueError(f"rtol must lie in (0, 1), got {rtol!r}")
    alpha = packing.alpha
    expo = 1.0 / (alpha - 1.0)
    y_target = pressure ** expo
    dphi = max(band_excess, 1e-12) * (pressure / band_pressure) ** expo
    start, lo, hi, last = packing, 0.0, np.inf, []
    for _ in range(max_minimizations):
        dphi = min(dphi, 0.3)
        res = minimize(start.scaled_to(phi_c + dphi), **minimize_kw)
        if res.jammed and abs(res.pressure / pressure - 1.0) < rtol:
            return res
        if res.jammed and res.pressure > 0:
            y = res.pressure ** expo
            lo, hi = (dphi, hi) if res.pressure < pressure else (lo, min(hi, dphi))
            last = (last + [(dphi, y)])[-2:]
            (d0, y0), (d1, y1) = last[0], last[-1]
            nxt = d1 + (y_target - y1) * (d1 - d0) / (y1 - y0) if len(last) == 2 and y1 != y0 \
                else dphi * y_target / y
            start = res.packing
        else:
            lo, nxt, start, last = max(lo, dphi), 2.0 * dphi, packing, []
        if not (lo < nxt < hi) and np.isfinite(hi):
            nxt = 0.5 * (lo + hi)
        dphi = nxt
    raise RuntimeError(f"at_pressure: pressure {pressure:g} not reached to rtol={rtol} "
                       f"in {max_minimizations} minimizations")


def at_pressure_relaxed(jam: JammingResult, pressure: float, **enthalpy_kw) -> EnthalpyResult:
    """Protocol (e): the band packing at pressure P0 in a relaxed cell (H = U + P0 V minimized over
    the particles and the cell's volume and shears).  See :func:`relax_at_pressure`.

    Args: jam, the result of :func:`find_phi_c`; pressure, P0 > 0 (eps/d_small^d);
    **enthalpy_kw: passed to :func:`~jamrepro.solvers.enthalpy.minimize_enthalpy`.
    Returns: the shear-stabilized packing (stress P0 I to ``stress_tol``).
    """
    return relax_at_pressure(jam.result.packing, jam.phi_c, pressure, **enthalpy_kw)


def relax_at_pressure(packing: Packing, phi_c: float, pressure: float, **enthalpy_kw) -> EnthalpyResult:
    """:func:`at_pressure_relaxed` for a band packing and its phi_c read back from a dataset.

    The start is the band packing affinely compressed to phi_c + Delta phi_0, Delta phi_0 the
    band's own excess scaled by (P0 / P_band)^(1/(alpha-1)) (P ~ Delta phi^(alpha-1)), capped at
    0.3; the enthalpy minimization then sets the cell.  Every rung of a ladder starts from the
    band packing, none from another rung.

    Args: packing, the band packing; phi_c, its jamming packing fraction; pressure, P0 > 0
    (eps/d_small^d); **enthalpy_kw: passed to :func:`~jamrepro.solvers.enthalpy.minimize_enthalpy`.
    """
    from ..observables.stress import pressure as virial_pressure

    if not (np.isfinite(pressure) and pressure > 0):
        raise ValueError(f"pressure must be > 0 (eps/d_small^d), got {pressure!r}")
    band = max(packing.phi - phi_c, 1e-12)
    p_band = virial_pressure(packing)
    dphi = band * (pressure / p_band) ** (1.0 / (packing.alpha - 1.0)) if p_band > 0 else 1e-3
    return minimize_enthalpy(packing.scaled_to(phi_c + min(dphi, 0.3)), pressure, **enthalpy_kw)
