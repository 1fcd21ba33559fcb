"""FIRE 2.0 minimizer (Guénolé et al., Comput. Mater. Sci. 175, 109584 (2020), Algorithm 2).

Generic over the degrees of freedom: the kernel sees a flat coordinate
vector ``q``, per-coordinate inverse masses, and a force callback
``force_fn(q, args, f) -> energy`` (any numba-jitted function).  The first
``n_pos`` entries of ``q`` are particle positions in blocks of ``d``; they
decide convergence (largest per-particle force norm) and when the neighbor
list is stale; a run also stops once the energy falls below ``e_stop``
(an unjammed state).  Any further entries (orientations, spins) use their own
absolute value (times a weight, 1/l for torques).  A run returns when it converges, when the neighbor list must
be rebuilt, when it hits ``max_steps``, or when the power stays negative for
``n_neg_max`` steps; the FIRE state (``v`` and ``state``) carries over calls.

Per-contact state (a tangential spring with history) must be *anchored to the coordinates*:
FIRE moves ``q`` without calling the force function (the half step back after an uphill step),
so a state advanced with ``v dt`` inside the force function would fall out of step with the
positions.  The hook is the force function itself: ``args`` may carry mutable arrays holding
the per-pair state and the coordinates ``q_anchor`` at which it was last advanced; each call
advances the state by the displacement ``q - q_anchor`` (whatever moved q in between) and sets
``q_anchor = q``.  Then the state is a function of the path of evaluated coordinates, and every
displacement, half steps back included, reaches it (tests/test_seam.py).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np
from numba import types

CONVERGED, REBUILD, MAX_STEPS, STALLED, ZERO_ENERGY, SHELL = 0, 1, 2, 3, 4, 5
#: no shell list (:func:`_fire_run`'s q_shell)
NO_SHELL = np.zeros(0)


@dataclass(frozen=True)
class FireParameters:
    """FIRE 2.0 parameters, Guénolé et al. (2020), Table 1.

    Args: dt, the MD step in sqrt(m d_small^2/eps); dt_max_factor, dt_min_factor: its bounds in
    units of dt; n_delay: steps before dt may grow; f_inc, f_dec: dt growth and cut; alpha_start,
    f_alpha: velocity mixing and its decay; n_neg_max: uphill steps in a row before FIRE stops.
    """

    dt: float = 0.05
    dt_max_factor: float = 10.0
    dt_min_factor: float = 0.02
    n_delay: int = 20
    f_inc: float = 1.1
    f_dec: float = 0.5
    alpha_start: float = 0.25
    f_alpha: float = 0.99
    n_neg_max: int = 2000

    def array(self) -> np.ndarray:
        """The parameters as the kernel reads them: [dt_max, dt_min, n_delay, f_inc, f_dec,
        alpha_start, f_alpha, n_neg_max]."""
        return np.array([self.dt * self.dt_max_factor, self.dt * self.dt_min_factor, self.n_delay,
                         self.f_inc, self.f_dec, self.alpha_start, self.f_alpha, self.n_neg_max])


def new_state(params: FireParameters, n_dof: int):
    """Zero velocities and the FIRE state vector.

    Args: params, :class:`FireParameters`; n_dof, the length of q.
    Returns: (v (n_dof,) zeros, state [dt, alpha, n_pos, n_neg, steps, uphill restarts]).
    """
    return np.zeros(n_dof), np.array([params.dt, params.alpha_start, 0.0, 0.0, 0.0, 0.0])


@nb.njit(cache=True, error_model="numpy")
def _power_fmax_kick(f, v, n_pos, d, w, dt, inv_mass, vk):
    """P = F.v, the convergence measure and |F|^2 in one pass, with the next step's kick: the
    largest per-particle force norm over positions, the largest |f_k| w_k over any other
    coordinates (w: one weight per entry beyond n_pos), sum_k f_k^2, and vk = v + dt F/m with
    sum_k vk_k^2 (every sum in the order k = 0, 1, ...; the kick with the dt the step takes when
    P > 0, so that it needs no pass of its own: four independent sums in one loop)."""
    P = 0.0
    m = 0.0
    fn = 0.0
    vn = 0.0
    for i in range(n_pos // d):
        s = 0.0
        for a in range(d):
            k = i * d + a
            s += f[k] * f[k]
            fn += f[k] * f[k]
            P += f[k] * v[k]
            u = v[k] + dt * f[k] * inv_mass[k]
            vk[k] = u
            vn += u * u
        if s > m:
            m = s
    m = math.sqrt(m)
    for k in range(n_pos, f.shape[0]):
        P += f[k] * v[k]
        fn += f[k] * f[k]
        if abs(f[k]) * w[k - n_pos] > m:
            m = abs(f[k]) * w[k - n_pos]
        u = v[k] + dt * f[k] * inv_mass[k]
        vk[k] = u
        vn += u * u
    return P, m, fn, vn


def _fire_run(force_fn, args, q, v, state, inv_mass, n_pos, d, q_ref, max_disp, q_shell, shell_disp,
              fmax_tol, e_stop, max_steps, p):
    """Run FIRE 2.0 from (q, v, state) in place.

    Args:
        force_fn: numba function (q, args, f) -> E writing f = -dE/dq; args: its arguments.
        q, v: (n_dof,) coordinates and velocities; state: from :func:`new_state`.
        inv_mass: (n_dof,) inverse masses.
        n_pos, d: the first n_pos entries of q are positions in blocks of d.
        q_ref: (n_pos,) positions at the last neighbor-list build; max_disp: displacement
            (d_small) that makes the list stale.  A q_ref of length n_dof also holds a reference
            for the entries beyond n_pos, whose joint displacement |q - q_ref| over them makes
            the list stale at the same max_disp (the cell coordinates of ``solvers.enthalpy``).
        q_shell: (n_pos,) positions at the last build of a shell list (the pairs of ``args``, a
            subset of the neighbor list's, ``geometry.neighbors.NeighborList.shell``), or
            :data:`NO_SHELL`; shell_disp: displacement from q_shell that makes it stale (status
            SHELL; REBUILD comes first when both are due in one step).  Splitting a run at a
            shell refresh changes no bit: the next call starts from the same q, v and state and
            recomputes the forces over a list that holds every overlapping pair.
        fmax_tol: convergence threshold on the largest per-particle force norm (eps/d_small).
        e_stop: energy (eps) below which the run stops (unjammed).
        max_steps: iteration limit of this call; p: ``FireParameters.array()``, optionally with a
            ninth entry w: entries beyond n_pos count as |f| w in the convergence measure
            (w = 1/l for torques and an orientation length l), or with one weight per entry
            beyond n_pos (orientations, then the cell coordinates of ``solvers.enthalpy``).
    Returns: (status, energy, fmax, steps taken); status one of CONVERGED, REBUILD, MAX_STEPS,
    STALLED, ZERO_ENERGY, SHELL.
    """
    dt_max, dt_min, n_delay, f_inc, f_dec, a_start, f_a, n_neg_max = (
        p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7])
    n_extra = q.shape[0] - n_pos
    w = np.ones(n_extra)                     # torques count as forces divided by the orientation length
    if p.shape[0] == 8 + n_extra and n_extra > 1:
        w[:] = p[8:]
    elif p.shape[0] > 8:
        w[:] = p[8]
    dt, a, n_p, n_n, total, restarts = state[0], state[1], state[2], state[3], state[4], state[5]
    n_dof = q.shape[0]
    f = np.empty_like(q)
    vk = np.empty_like(q)                    # v after the kick
    e = force_fn(q, args, f)
    dt_up = min(dt * f_inc, dt_max) if n_p + 1 > n_delay else dt      # the dt of a step with P > 0
    P, fm, fn, vn = _power_fmax_kick(f, v, n_pos, d, w, dt_up, inv_mass, vk)
    disp2 = max_disp * max_disp
    shell2 = shell_disp * shell_disp
    has_shell = q_shell.shape[0] == n_pos
    if q_shell.shape[0] != 0 and not has_shell:
        raise ValueError("q_shell must hold the n_pos positions of the shell list's build, or nothing")
    status = MAX_STEPS
    steps = 0
    while steps < max_steps:
        if fm <= fmax_tol:
            status = CONVERGED
            break
        if e < e_stop:
            status = ZERO_ENERGY
            break
        if P > 0.0:
            n_p += 1
            n_n = 0
            if n_p > n_delay:
                dt = min(dt * f_inc, dt_max)
                a *= f_a
        else:
            n_p = 0
            n_n += 1
            if n_n > n_neg_max:
                status = STALLED
                break
            if total >= n_delay:  # "initial delay": no dt decrease during the first steps
                if dt * f_dec >= dt_min:
                    dt *= f_dec
                a = a_start
            vn = 0.0
            for k in range(n_dof):  # half step back, then stop, and kick from rest
                q[k] -= 0.5 * dt * v[k]
                v[k] = 0.0
                u = v[k] + dt * f[k] * inv_mass[k]
                vk[k] = u
                vn += u * u
            restarts += 1
        # semi-implicit Euler with FIRE mixing of v toward F (the kick vk made with P above)
        mix = a * math.sqrt(vn / fn) if fn > 0.0 else 0.0
        far = False
        out = False
        for i in range(n_pos // d):
            s = 0.0
            t = 0.0
            for b in range(d):
                k = i * d + b
                v[k] = (1.0 - a) * vk[k] + mix * f[k]
                q[k] += dt * v[k]
                u = q[k] - q_ref[k]
                s += u * u
                if has_shell:
                    u = q[k] - q_shell[k]
                    t += u * u
            far = far or s > disp2
            out = out or t > shell2
        s = 0.0
        for k in range(n_pos, n_dof):
            v[k] = (1.0 - a) * vk[k] + mix * f[k]
            q[k] += dt * v[k]
            if q_ref.shape[0] == n_dof:
                u = q[k] - q_ref[k]
                s += u * u
        far = far or s > disp2
        e = force_fn(q, args, f)
        dt_up = min(dt * f_inc, dt_max) if n_p + 1 > n_delay else dt
        P, fm, fn, vn = _power_fmax_kick(f, v, n_pos, d, w, dt_up, inv_mass, vk)
        steps += 1
        total += 1
        if far:  # neighbor list must be rebuilt before the next step
            status = REBUILD
            break
        if out:  # the shell list must be refreshed from the neighbor list
            status = SHELL
            break
    state[0], state[1], state[2], state[3], state[4], state[5] = dt, a, n_p, n_n, total, restarts
    return status, e, fm, steps


#: :func:`_fire_run` with the force kernel typed by the call: a dispatcher argument makes numba
#: recompile it in every process (a dispatcher type cannot be cached: 3.2 s per process on the
#: 2-core CI machine, 2026-12-18, paid by each of the workflow's ~120 minimization jobs)
fire_run = nb.njit(error_model="numpy")(_fire_run)
_RESULT = types.Tuple((types.int64, types.float64, types.float64, types.int64))
_COMPILED: dict = {}
_LAST: dict = {}          # kernel -> its last compilation (:func:`run`)


def run(force_fn, args, q, v, state, inv_mass, n_pos, d, q_ref, max_disp, q_shell, shell_disp, fmax_tol, e_stop,
        max_steps, p):
    """:func:`fire_run` compiled once per (kernel, argument types) and cached on disk.

    The kernel enters as a first-class function type (``numba.types.FunctionType`` of
    ``(q, args, f) -> E``), called through its address, so the compiled loop depends only on the
    argument types and numba caches it; a kernel that cannot be typed so (a Python closure, an
    unusual return type) runs through the generic :func:`fire_run`.  Same arguments and results
    as :func:`fire_run`; the same bits (tests/test_minimize.py).
    """
    # the scalars as the compiled loop takes them: a last compilation would otherwise convert a
    # float max_steps to an int silently, where a fresh typing would have compiled a float loop
    argv = (args, q, v, state, inv_mass, int(n_pos), int(d), q_ref, float(max_disp), q_shell, float(shell_disp),
            float(fmax_tol), float(e_stop), int(max_steps), p)
    last = _LAST.get(force_fn)
    if last is not None:
        # the kernel's last compilation first: numba's dispatcher matches the types itself, in a
        # third of the time nb.typeof takes (115 against 339 us a call, 2026-12-25)
        try:
            return last(force_fn, *argv)
        except TypeError as err:
            if "No matching definition" not in str(err):
                raise
    tys = tuple(nb.typeof(a) for a in argv)
    key = (force_fn, tys)
    fn = _COMPILED.get(key)
    if fn is None:
        try:
            kernel = types.FunctionType(types.float64(tys[1], tys[0], tys[1]))
            fn = nb.njit(_RESULT(kernel, *tys), cache=True, error_model="numpy")(_fire_run)
        except Exception:           # numba's typing errors are of several classes
            fn = fire_run
        _COMPILED[key] = fn
    if fn is not fire_run:
        _LAST[force_fn] = fn
    return fn(force_fn, *argv)
