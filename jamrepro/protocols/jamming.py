"""How packings are made (O'Hern, Silbert, Liu, Nagel, PRE 68, 011306 (2003), Sec. II).

(a) :func:`quench`          fixed phi: uniformly random positions (T = infinity), minimized;
(b) :func:`find_phi_c`      phi_c of one packing: decompress/compress (affine rescaling plus
                            re-minimization) until E/N lies in a narrow band above zero;
(c) :func:`compress_to`     a packing at Delta phi = phi - phi_c above its own phi_c;
(d) :func:`at_pressure`     a packing at a requested pressure.

Root finding for (b).  Near J the energy per particle obeys E/N = c Delta phi^alpha
and P V = alpha phi E / Delta phi (from P = -dE/dV), so every jammed state gives an
estimate of its own distance to jamming, Delta phi ~ alpha phi E / (P V).  Each trial
phi is that estimate shifted to the centre of the band, kept inside the bracket
[largest unjammed phi, smallest jammed phi] and replaced by bisection when it falls
outside.  This converges in a handful of minimizations instead of O'Hern's ~30 halvings
and lands in the same band.  The packing fraction returned as ``phi_c`` is the band
packing's phi minus its own Delta phi estimate (a correction of ~1e-8); ``phi_band`` is
O'Hern's definition.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model import particles
from ..model.box import Box
from ..model.packing import Packing
from ..model.potentials import check_alpha
from ..solvers.minimize import MinimizeResult, minimize

#: the densest state the phi_c search compresses an unjammed start to before it gives up
PHI_CEILING = 0.95
#: O'Hern et al. (2003): 1e-16 < E/N < 2e-16 (units of eps)
ENERGY_BAND = (1e-16, 2e-16)
#: Newton polish in the phi_c search's minimizations: None = only for nonlinear contacts (the
#: default), True = always (the search before issue 12; tests/test_reference.py pins it),
#: False = never.  For harmonic contacts the FIRE-only search is 11-35 % faster in 2D
#: (N = 64, 256) and 11-27 % in 3D (N = 256, 512) (benchmarks/phic_search.py): the near-band trials sit on nearly floppy
#: networks where a Newton step that fails to be accepted still costs a sparse factorization
#: (3D N = 1000: 90 ms, ~1400 FIRE iterations).  Hertzian searches keep Newton: in 3D they were
#: 50 % slower without it (FIRE's step shrinks with the stiffness k ~ delta^(1/2) near J).
SEARCH_NEWTON = None
#: a bracketing trial of the phi_c search stops once E/N < TRIAL_STOP * (the band's lower edge);
#: 1e-2 was the stop before issue 12 (the same packings, more FIRE steps)
TRIAL_STOP = 1.0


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
    """

    result: MinimizeResult
    phi_c: float
    phi_band: float
    minimizations: int
    fire_steps: int
    newton_steps: int
    wall_time: float
    in_band: bool


def delta_phi_estimate(res: MinimizeResult) -> float:
    """Distance to jamming of a jammed state, Delta phi ~ alpha phi E / (P V).

    Args:
        res: a minimized state (energy in eps, pressure in eps/d_small^d).
    Returns: the estimate (1); 0 when P V <= 0.
    """
    p = res.packing
    pv = res.pressure * p.box.volume
    return p.alpha * p.phi * res.energy / pv if pv > 0 else 0.0


def find_phi_c(start: Packing | MinimizeResult, band: tuple[float, float] = ENERGY_BAND,
               tol: float = 1e-12, max_minimizations: int = 80, phi_step: float = 0.01,
               **minimize_kw) -> JammingResult:
    """Protocol (b): phi_c of one packing by bracketing on phi with affine rescaling.

    Args:
        start: a packing (minimized here) or an already minimized result.
        band: (low, high) of E/N, eps, with 0 < low < high.
        tol: force-residual target of every minimization.
        max_minimizations: limit of the bracketing (RuntimeError beyond it).
        phi_step: phi increment while compressing an unjammed start, and the fallback step down
            from a jammed state while no unjammed phi is known (1).
        **minimize_kw: further arguments of :func:`~jamrepro.solvers.minimize.minimize`
            (``energy_zero`` is set here: low / 100 for the start and its compressions, low for
            the bracketing trials; ``newton`` defaults to :data:`SEARCH_NEWTON`'s rule: FIRE
            only for linear contacts).
    Returns: the :class:`JammingResult` (band packing, phi_c, phi_band, cost of the search);
        RuntimeError when no jammed state exists below phi = 0.95.
    """
    lo_e, hi_e = band
    if not (0 < lo_e < hi_e):
        raise ValueError(f"band must satisfy 0 < low < high, got {band}")
    # the start and its compressions count as unjammed two decades below the band: stopping there
    # spares FIRE the slow relaxation of nearly floppy states
    first = start.packing if isinstance(start, MinimizeResult) else start
    if "newton" not in minimize_kw:
        model = minimize_kw.get("model") or first.model
        minimize_kw = dict(minimize_kw, newton=SEARCH_NEWTON if SEARCH_NEWTON is not None
                           else model.nonlinear(first))
    mk = dict(tol=tol, energy_zero=lo_e * 1e-2, **minimize_kw)
    mk_trial = dict(mk, energy_zero=lo_e * TRIAL_STOP)
    res = start if isinstance(start, MinimizeResult) else minimize(start, **mk)
    count = 0 if isinstance(start, MinimizeResult) else 1
    steps, newton, wall = res.fire_steps, res.newton_steps, res.wall_time
    n = res.packing.n
    phi_lo = 0.0
    # compress until jammed
    while res.energy / n <= lo_e:
        phi_lo = max(phi_lo, res.packing.phi)
        if res.energy / n > 0 and res.jammed:
            break
        phi_new = res.packing.phi + phi_step
        if phi_new >= PHI_CEILING:
            raise RuntimeError(f"find_phi_c: no jammed state below phi = {PHI_CEILING}")
        res = minimize(res.packing.scaled_to(phi_new), **mk)
        count += 1
        steps, newton, wall = steps + res.fire_steps, newton + res.newton_steps, wall + res.wall_time
    hi = res                      # smallest-phi jammed state so far
    e_target = math.sqrt(lo_e * hi_e)
    in_band = lo_e < hi.energy / n < hi_e
    while not in_band:
        if count >= max_minimizations:
            raise RuntimeError(f"find_phi_c: no state in the band {band} after {count} minimizations")
        phi_hi = hi.packing.phi
        dphi = delta_phi_estimate(hi)
        guess = phi_hi - dphi + dphi * (e_target / (hi.energy / n)) ** (1.0 / hi.packing.alpha)
        if not (phi_lo < guess < phi_hi) or dphi <= 0:
            guess = 0.5 * (phi_lo + phi_hi) if phi_lo > 0 else phi_hi - phi_step
        if phi_hi - phi_lo < 1e-13 * phi_hi:
            break   # bracket closed across a jump in E(phi): keep the jammed side, flagged
        # a trial only needs to tell "above lo_e" from "at or below", so it stops as soon as its
        # energy falls under lo_e; that spares the slow creep of unjamming states toward zero.
        # A trial that dips under lo_e and then ends above it would be misread; FIRE's energy can
        # rise (on steps with F.v < 0), so this is an empirical property, not a theorem: on the
        # reference cases and 40 seeds (tests/test_protocols.py) every trial ends on the same side
        # as with the stop at lo_e / 100, and the searches are bit-identical
        trial = minimize(hi.packing.scaled_to(guess), **mk_trial)
        count += 1
        steps, newton, wall = steps + trial.fire_steps, newton + trial.newton_steps, wall + trial.wall_time
        e = trial.energy / n
        if e <= lo_e:
            phi_lo = guess
        else:
            hi = trial
            in_band = e < hi_e
    phi_band = hi.packing.phi
    return JammingResult(hi, phi_band - delta_phi_estimate(hi), phi_band, count, steps, newton, wall,
                         in_band)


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
    if not (np.isfinite(pressure) and pressure > 0):
        raise ValueError(f"pressure must be > 0, got {pressure!r}")
    if not (0 < rtol < 1):
        raise ValueError(f"rtol must lie in (0, 1), got {rtol!r}")
    base = jam.result
    alpha = base.packing.alpha
    dphi = max(jam.phi_band - jam.phi_c, 1e-12) * (pressure / base.pressure) ** (1.0 / (alpha - 1.0))
    res = base
    for _ in range(max_minimizations):
        dphi = min(dphi, 0.3)
        res = minimize(res.packing.scaled_to(jam.phi_c + dphi), **minimize_kw)
        if res.jammed and abs(res.pressure / pressure - 1.0) < rtol:
            return res
        if res.jammed and res.pressure > 0:
            dphi *= (pressure / res.pressure) ** (1.0 / (alpha - 1.0))
        else:
            dphi *= 2.0
            res = base
    raise RuntimeError(f"at_pressure: pressure {pressure:g} not reached to rtol={rtol} "
                       f"in {max_minimizations} minimizations")
