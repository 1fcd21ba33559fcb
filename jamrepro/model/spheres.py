"""Soft frictionless spheres: numba kernels (energy, forces, stress, contacts, Hessian blocks)
and the :data:`SPHERES` model bundle that the solvers and observables ask.

Every kernel takes positions ``x`` (N, d), the parameter tuple :class:`SphereParams`
(radii, box, pair law) and a candidate pair list ``(pi, pj)`` (from
:mod:`jamrepro.geometry.neighbors`); only pairs with overlap delta > 0 interact.
The pair law is that of :mod:`jamrepro.model.potentials`.  Degrees of freedom: the N d
centre coordinates (no orientations).
"""
from __future__ import annotations

from dataclasses import replace
from typing import NamedTuple

import numba as nb
import numpy as np

from .box import separation2
from .particle_model import OVERLAP_ZERO, ContactBlocks, DofLayout, ParticleModel
from .potentials import (contact_force_array, contact_stiffness_array, pair_energy, pair_force, pair_force_scaled,
                         pair_stiffness)


class SphereParams(NamedTuple):
    """What every sphere kernel needs besides positions and pairs (numba accepts it as is).

    Args:
        R: radii (N,), d_small.
        L: box edge lengths (the cell's diagonal) (d,), d_small.
        tilt: the cell's tilt strains [g_xy, g_xz, g_yz] (3,) (``model.box``).
        alpha: exponent of V = (eps/alpha) delta^alpha.
        eps: energy scale, eps.
        dreg: overlap below which the law is regularized (``model.potentials``; 0: exact).
    """

    R: np.ndarray
    L: np.ndarray
    tilt: np.ndarray
    alpha: float
    eps: float
    dreg: float = 0.0


def _dreg(p) -> float:
    """The state's regularization overlap; 0 (the exact law) for a state that has none (a model
    derived from this one with its own state class)."""
    return getattr(p, "dreg", 0.0)


def sphere_params(p) -> SphereParams:
    """The :class:`SphereParams` of a :class:`~.packing.Packing`.

    Args: p, the packing.  Returns: SphereParams(radii, box lengths, tilt, alpha, eps, dreg).
    """
    return SphereParams(p.radii, p.box.lengths, p.box.tilt, p.alpha, p.eps, _dreg(p))


def pair_terms(p, pi, pj):
    """What the force kernel reads per candidate pair, made with its kernel arguments (once per
    FIRE run over a list or a shell, not per step): sigma_ij = R_i + R_j and eps/sigma_ij (the
    same roundings as inside the loop), and the kernel's scratch.

    Args: p, a Packing (radii, eps, dim); pi, pj (m,) candidate pairs.
    Returns: (sigma (m,), eps_sigma (m,), work (d + 3, m)), the tail of :data:`SPHERES`'s kernel
    arguments (:func:`flat_energy_forces`).
    """
    sig = p.radii[pi] + p.radii[pj]
    return sig, p.eps / sig, np.empty((p.dim + 3, pi.shape[0]))


@nb.njit(cache=True, error_model="numpy")
def energy_forces(x, prm, pi, pj, f):
    """Total energy (eps); writes the forces F_i = -dE/dx_i (eps/d_small) into ``f`` (N, d).

    Args: x (N, d) positions, d_small; prm, :class:`SphereParams`; pi, pj (m,) candidate pairs
    i < j; f (N, d) output.  (The per-pair terms of :func:`pair_terms` are made here; FIRE's
    :func:`flat_energy_forces` takes them from its arguments.)
    """
    sig = prm.R[pi] + prm.R[pj]
    return pair_energy_forces(x, prm, pi, pj, sig, prm.eps / sig, np.empty((x.shape[1] + 3, pi.shape[0])), f)


@nb.njit(cache=True, error_model="numpy")
def pair_energy_forces(x, prm, pi, pj, sig, esig, w, f):
    """:func:`energy_forces` with the per-pair terms of :func:`pair_terms` given: the hot loop of
    every minimization.

    Args: x (N, d) positions; prm, :class:`SphereParams`; pi, pj (m,) candidate pairs; sig (m,)
    sigma_ij; esig (m,) eps/sigma_ij; w (d + 3, m) scratch; f (N, d) output.  Returns E (eps).

    Three passes over the pairs (issue 28): their minimum-image separations (rows 0..d-1 of w)
    and squares (row d); |f|/r of every pair and its overlap (its energy for the harmonic law)
    (rows d + 2, d + 1) in a loop without a branch, so that its square roots and divisions run four
    to a vector instruction, f set to 0 where the one loop's test skips the pair (r^2 >= sigma^2;
    a NaN goes through); the energy and the forces summed in pair order over the pairs with f != 0.
    The same operations on the same operands in the same order as one loop over the pairs: the same
    bits (tests/test_model.py).
    Specialized by hand for d = 2 and 3; pass 2 also for the exact law (dreg = 0) at alpha = 2 and
    5/2, passed as constants so that the law's branches fold away.  (Pass 2 of any other alpha may
    call pow, which numba's LLVM vectorizes only with Intel's SVML, not correctly rounded: the
    suite installs none, tests/test_model.py checks.)
    """
    _check_terms(x.shape[1], pi, pj, sig, esig, w)
    f[:] = 0.0
    alpha, eps, dreg = prm.alpha, prm.eps, prm.dreg
    d = x.shape[1]
    if d == 2:
        _separations_2d(x, prm.L, prm.tilt[0], pi, pj, w)
    elif prm.tilt[1] != 0.0 or prm.tilt[2] != 0.0:
        _separations_triclinic(x, prm.L, prm.tilt, pi, pj, w)
    else:
        _separations_3d(x, prm.L, prm.tilt[0], pi, pj, w)
    _pair_law(sig, esig, alpha, eps, dreg, w)
    if d == 2:
        return _sum_2d(pi, pj, alpha, eps, dreg, w, f)
    return _sum_3d(pi, pj, alpha, eps, dreg, w, f)


@nb.njit(cache=True)
def _check_terms(d, pi, pj, sig, esig, w):
    """The per-pair terms must be :func:`pair_terms` of these pairs (numba checks no bounds)."""
    m = pi.shape[0]
    if pj.shape[0] != m or sig.shape[0] != m or esig.shape[0] != m or w.shape[0] != d + 3 or w.shape[1] != m:
        raise ValueError("sphere kernel: sig, esig and w must be pair_terms(p, pi, pj) of these pairs and dimension")


@nb.njit(cache=True, error_model="numpy", inline="always")
def _fold(u, length, inv_length):
    return u - length * np.rint(u * inv_length)


@nb.njit(cache=True, error_model="numpy")
def _separations_2d(x, L, shear, pi, pj, w):
    """Pass 1 in 2D (an xy-sheared cell): x_j - x_i into w[0], w[1], its square into w[2]."""
    Lx, Ly = L[0], L[1]
    iLx, iLy = 1.0 / Lx, 1.0 / Ly
    gL = shear * Ly
    for k in range(pi.shape[0]):
        i = pi[k]
        j = pj[k]
        dy = x[j, 1] - x[i, 1]
        ny = np.rint(dy * iLy)
        dy -= Ly * ny
        dx = _fold(x[j, 0] - x[i, 0] - gL * ny, Lx, iLx)
        w[0, k] = dx
        w[1, k] = dy
        w[2, k] = dx * dx + dy * dy


@nb.njit(cache=True, error_model="numpy")
def _separations_3d(x, L, shear, pi, pj, w):
    """Pass 1 in 3D (an orthorhombic or xy-sheared cell): x_j - x_i into w[0:3], its square into w[3]."""
    Lx, Ly, Lz = L[0], L[1], L[2]
    iLx, iLy, iLz = 1.0 / Lx, 1.0 / Ly, 1.0 / Lz
    gL = shear * Ly
    for k in range(pi.shape[0]):
        i = pi[k]
        j = pj[k]
        dy = x[j, 1] - x[i, 1]
        ny = np.rint(dy * iLy)
        dy -= Ly * ny
        dx = _fold(x[j, 0] - x[i, 0] - gL * ny, Lx, iLx)
        dz = _fold(x[j, 2] - x[i, 2], Lz, iLz)
        w[0, k] = dx
        w[1, k] = dy
        w[2, k] = dz
        w[3, k] = dx * dx + dy * dy + dz * dz


@nb.njit(cache=True, error_model="numpy")
def _separations_triclinic(x, L, tilt, pi, pj, w):
    """Pass 1 in a 3D cell whose z vector is tilted (g_xz, g_yz != 0): z is folded first."""
    dr = np.empty(3)
    for k in range(pi.shape[0]):
        w[3, k] = separation2(x, pi[k], pj[k], L, tilt, dr)
        w[0, k], w[1, k], w[2, k] = dr[0], dr[1], dr[2]


@nb.njit(cache=True, error_model="numpy", inline="always")
def _pair_forces(sig, esig, alpha, eps, dreg, w):
    """Pass 2: |f|/r of every pair (row d + 2 of w), 0 where the one loop's test (r^2 >= sigma^2)
    skips it, and in row d + 1 its energy where the law is harmonic, else its overlap: the energy's
    delta**alpha, a call to pow for alpha = 5/2, waits for pass 3 (:func:`_energy`)."""
    d = w.shape[0] - 3
    r2s, es, fms = w[d], w[d + 1], w[d + 2]
    for k in range(sig.shape[0]):
        s = sig[k]
        skip = r2s[k] >= s * s          # False for a NaN, which the one loop let through
        r = np.sqrt(r2s[k])
        delta = 1.0 - r / s
        fm = pair_force_scaled(delta, esig[k], alpha, dreg) / r
        es[k] = pair_energy(delta, alpha, eps, dreg) if _harmonic(alpha, dreg) else delta
        fms[k] = 0.0 if skip else fm


@nb.njit(cache=True, inline="always")
def _harmonic(alpha, dreg):
    """Whether pass 2 computes the energy (the exact harmonic law: no call to pow)."""
    return alpha == 2.0 and dreg == 0.0


@nb.njit(cache=True, error_model="numpy", inline="always")
def _energy(u, alpha, eps, dreg):
    """Pass 3's energy of a pair from row d + 1 of pass 2 (its energy or its overlap)."""
    return u if _harmonic(alpha, dreg) else pair_energy(u, alpha, eps, dreg)


@nb.njit(cache=True, error_model="numpy")
def _pair_law(sig, esig, alpha, eps, dreg, w):
    """Pass 2 with the law's constants folded for the exact law at alpha = 2 and 5/2."""
    if dreg == 0.0 and alpha == 2.0:
        _pair_forces_harmonic(sig, esig, eps, w)
    elif dreg == 0.0 and alpha == 2.5:
        _pair_forces_hertzian(sig, esig, eps, w)
    else:
        _pair_forces_any(sig, esig, alpha, eps, dreg, w)


# one compiled function per folded law (inlined into one dispatcher, the copies ran 1.1x slower)

@nb.njit(cache=True, error_model="numpy")
def _pair_forces_harmonic(sig, esig, eps, w):
    _pair_forces(sig, esig, 2.0, eps, 0.0, w)


@nb.njit(cache=True, error_model="numpy")
def _pair_forces_hertzian(sig, esig, eps, w):
    _pair_forces(sig, esig, 2.5, eps, 0.0, w)


@nb.njit(cache=True, error_model="numpy")
def _pair_forces_any(sig, esig, alpha, eps, dreg, w):
    _pair_forces(sig, esig, alpha, eps, dreg, w)


# Pass 3 sums over the pairs with f != 0: a contact with f = 0 (delta = 0; a zero of the
# regularized force inside contact exists only for alpha > 3, which Packing refuses) adds +-0 to
# sums that, starting at +0, are never -0, so skipping it changes no bit; a NaN passes.

@nb.njit(cache=True, error_model="numpy")
def _sum_2d(pi, pj, alpha, eps, dreg, w, f):
    """Pass 3 in 2D: E and the forces summed in pair order over the contacts."""
    e = 0.0
    for k in range(pi.shape[0]):
        fm = w[4, k]
        if fm == 0.0:
            continue
        i = pi[k]
        j = pj[k]
        e += _energy(w[3, k], alpha, eps, dreg)
        u = fm * w[0, k]
        f[i, 0] -= u
        f[j, 0] += u
        u = fm * w[1, k]
        f[i, 1] -= u
        f[j, 1] += u
    return e


@nb.njit(cache=True, error_model="numpy")
def _sum_3d(pi, pj, alpha, eps, dreg, w, f):
    """Pass 3 in 3D (:func:`_sum_2d`)."""
    e = 0.0
    for k in range(pi.shape[0]):
        fm = w[5, k]
        if fm == 0.0:
            continue
        i = pi[k]
        j = pj[k]
        e += _energy(w[4, k], alpha, eps, dreg)
        u = fm * w[0, k]
        f[i, 0] -= u
        f[j, 0] += u
        u = fm * w[1, k]
        f[i, 1] -= u
        f[j, 1] += u
        u = fm * w[2, k]
        f[i, 2] -= u
        f[j, 2] += u
    return e


@nb.njit(cache=True)
def flat_energy_forces(q, args, g):
    """:func:`pair_energy_forces` on flat coordinate and force vectors (the FIRE interface).

    Args: q (N d,) coordinates; args = (prm, pi, pj, sig, esig, w), the pairs and their
    :func:`pair_terms`; g (N d,) output forces.  Returns: E (eps).
    """
    prm, pi, pj, sig, esig, w = args
    d = prm.L.shape[0]
    n = q.shape[0] // d
    return pair_energy_forces(q.reshape((n, d)), prm, pi, pj, sig, esig, w, g.reshape((n, d)))


@nb.njit(cache=True, error_model="numpy")
def energy_forces_virial(x, R, L, tilt, alpha, eps, dreg, pi, pj, f, s):
    """Energy (eps), forces F_i = -dE/dx_i into ``f`` (N, d) and the virial sum
    S_ab = sum_contacts |f_ij| r_ij n_a n_b (eps; stress = S / V) into ``s`` (d, d), in the cell
    (L, tilt): the kernel of a deformable cell (``solvers.enthalpy``).

    Args: x (N, d) positions, d_small; R (N,) radii; L (d,) cell diagonal; tilt (3,) tilt
    strains; alpha, eps the pair law; pi, pj (m,) candidate pairs; f (N, d), s (d, d) outputs.
    """
    sig = R[pi] + R[pj]
    return pair_energy_forces_virial(x, L, tilt, alpha, eps, dreg, pi, pj, sig, eps / sig,
                                     np.empty((x.shape[1] + 3, pi.shape[0])), f, s)


@nb.njit(cache=True, error_model="numpy")
def pair_energy_forces_virial(x, L, tilt, alpha, eps, dreg, pi, pj, sig, esig, w, f, s):
    """:func:`energy_forces_virial` with the :func:`pair_terms` (sig, esig, w) given.

    The three passes of :func:`pair_energy_forces`, the virial summed in pair order with the forces
    (in 3D z folded first, which moves x and y by the tilted z vector, in every cell).
    """
    _check_terms(x.shape[1], pi, pj, sig, esig, w)
    f[:] = 0.0
    s[:] = 0.0
    if x.shape[1] == 2:
        _separations_2d(x, L, tilt[0], pi, pj, w)
        _pair_law(sig, esig, alpha, eps, dreg, w)
        return _virial_sum_2d(pi, pj, alpha, eps, dreg, w, f, s)
    _separations_z_first(x, L, tilt, pi, pj, w)
    _pair_law(sig, esig, alpha, eps, dreg, w)
    return _virial_sum_3d(pi, pj, alpha, eps, dreg, w, f, s)


@nb.njit(cache=True, error_model="numpy")
def _separations_z_first(x, L, tilt, pi, pj, w):
    """Pass 1 of the deformable cell in 3D: z folded first (:func:`_separations_3d`'s rows)."""
    Lx, Ly, Lz = L[0], L[1], L[2]
    iLx, iLy, iLz = 1.0 / Lx, 1.0 / Ly, 1.0 / Lz
    gxy, gxz, gyz = tilt[0] * Ly, tilt[1] * Lz, tilt[2] * Lz
    for k in range(pi.shape[0]):
        i = pi[k]
        j = pj[k]
        dz = x[j, 2] - x[i, 2]
        nz = np.rint(dz * iLz)
        dz -= Lz * nz
        dy = x[j, 1] - x[i, 1] - gyz * nz
        ny = np.rint(dy * iLy)
        dy -= Ly * ny
        dx = _fold(x[j, 0] - x[i, 0] - gxz * nz - gxy * ny, Lx, iLx)
        w[0, k] = dx
        w[1, k] = dy
        w[2, k] = dz
        w[3, k] = dx * dx + dy * dy + dz * dz


@nb.njit(cache=True, error_model="numpy")
def _virial_sum_2d(pi, pj, alpha, eps, dreg, w, f, s):
    """Pass 3 of :func:`pair_energy_forces_virial` in 2D (:func:`_sum_2d` and the virial)."""
    e = 0.0
    sxx = sxy = syy = 0.0
    for k in range(pi.shape[0]):
        fm = w[4, k]
        if fm == 0.0:
            continue
        i = pi[k]
        j = pj[k]
        e += _energy(w[3, k], alpha, eps, dreg)
        dx, dy = w[0, k], w[1, k]
        ux, uy = fm * dx, fm * dy
        f[i, 0] -= ux
        f[i, 1] -= uy
        f[j, 0] += ux
        f[j, 1] += uy
        sxx += ux * dx
        sxy += ux * dy
        syy += uy * dy
    s[0, 0], s[0, 1], s[1, 0], s[1, 1] = sxx, sxy, sxy, syy
    return e


@nb.njit(cache=True, error_model="numpy")
def _virial_sum_3d(pi, pj, alpha, eps, dreg, w, f, s):
    """Pass 3 of :func:`pair_energy_forces_virial` in 3D."""
    e = 0.0
    sxx = sxy = sxz = syy = syz = szz = 0.0
    for k in range(pi.shape[0]):
        fm = w[5, k]
        if fm == 0.0:
            continue
        i = pi[k]
        j = pj[k]
        e += _energy(w[4, k], alpha, eps, dreg)
        dx, dy, dz = w[0, k], w[1, k], w[2, k]
        ux, uy, uz = fm * dx, fm * dy, fm * dz
        f[i, 0] -= ux
        f[i, 1] -= uy
        f[i, 2] -= uz
        f[j, 0] += ux
        f[j, 1] += uy
        f[j, 2] += uz
        sxx += ux * dx
        sxy += ux * dy
        sxz += ux * dz
        syy += uy * dy
        syz += uy * dz
        szz += uz * dz
    s[0, 0], s[0, 1], s[0, 2] = sxx, sxy, sxz
    s[1, 0], s[1, 1], s[1, 2] = sxy, syy, syz
    s[2, 0], s[2, 1], s[2, 2] = sxz, syz, szz
    return e


@nb.njit(cache=True)
def flat_cell_energy_forces(q, L, tilt, args, g, s):
    """:func:`energy_forces_virial` on flat vectors, in the cell (L, tilt) rather than the one in
    ``args`` (the deformable-cell interface, ``ParticleModel.cell_kernel``).

    Args: q (N d,) coordinates; L (d,), tilt (3,) the cell; args, the model's kernel arguments (prm,
    pi, pj, *:func:`pair_terms`); g (N d,) output forces; s (d, d) output virial sum.  Returns: E (eps).
    """
    prm, pi, pj, sig, esig, w = args
    d = L.shape[0]
    n = q.shape[0] // d
    return pair_energy_forces_virial(q.reshape((n, d)), L, tilt, prm.alpha, prm.eps, prm.dreg, pi, pj, sig, esig, w,
                                     g.reshape((n, d)), s)


@nb.njit(cache=True, parallel=True, error_model="numpy")
def energy_forces_blocked(x, prm, pi, pj, f, work):
    """:func:`energy_forces` over B fixed blocks of the pair list, the blocks on parallel threads.

    Pair block b = [m b / B, m (b+1) / B) accumulates into its own slab ``work[b]``; the slabs
    are then summed per coordinate in the order b = 0, 1, ..., B - 1, and the block energies
    likewise.  The blocks are fixed by B, not by the thread count, so the result is the same to
    the last bit on any number of threads (one included); B = 1 is :func:`energy_forces` exactly.

    Args: x (N, d) positions, d_small; prm, :class:`SphereParams`; pi, pj (m,) pairs; f (N, d)
    output forces (eps/d_small); work (B, N, d) scratch.  Returns: E (eps).
    """
    nblock = work.shape[0]
    m = pi.shape[0]
    n, d = x.shape
    eb = np.zeros(nblock)
    for b in nb.prange(nblock):
        lo = m * b // nblock
        hi = m * (b + 1) // nblock
        eb[b] = energy_forces(x, prm, pi[lo:hi], pj[lo:hi], work[b])
    for i in nb.prange(n):
        for a in range(d):
            s = work[0, i, a]
            for b in range(1, nblock):
                s += work[b, i, a]
            f[i, a] = s
    e = eb[0]
    for b in range(1, nblock):
        e += eb[b]
    return e


@nb.njit(cache=True)
def flat_energy_forces_blocked(q, args, g):
    """:func:`energy_forces_blocked` on flat vectors (the FIRE interface of :func:`blocked_spheres`).

    Args: q (N d,) coordinates; args = (prm, pi, pj, work (B, N, d)); g (N d,) output.
    Returns: E (eps).
    """
    prm, pi, pj, work = args
    d = prm.L.shape[0]
    n = q.shape[0] // d
    return energy_forces_blocked(q.reshape((n, d)), prm, pi, pj, g.reshape((n, d)), work)


@nb.njit(cache=True)
def contacts(x, prm, pi, pj):
    """Contacts (delta > 0) among candidate pairs.

    Args: x (N, d) positions, d_small; prm, :class:`SphereParams`; pi, pj (m,) candidate pairs.
    Returns: (ci, cj) indices (c,), overlaps delta (c,), centre distances r (c,) in d_small and
    unit normals n_ij from i to j (c, d).
    """
    R, L, tilt = prm.R, prm.L, prm.tilt
    n, d = x.shape
    m = pi.shape[0]
    keep = np.zeros(m, dtype=np.bool_)
    rr = np.empty(m)
    nn = np.empty((m, d))
    dr = np.empty(d)
    for k in range(m):
        i = pi[k]
        j = pj[k]
        r2 = separation2(x, i, j, L, tilt, dr)
        sig = R[i] + R[j]
        if r2 < sig * sig:
            keep[k] = True
            r = np.sqrt(r2)
            rr[k] = r
            for a in range(d):
                nn[k, a] = dr[a] / r
    idx = np.nonzero(keep)[0]
    ci = pi[idx]
    cj = pj[idx]
    r = rr[idx]
    delta = 1.0 - r / (R[ci] + R[cj])
    return ci, cj, delta, r, nn[idx]


@nb.njit(cache=True)
def stress_sum(ci, cj, delta, r, nvec, prm):
    """Virial sum  S_ab = sum_contacts f_ij r_ij n_a n_b  (stress tensor = S / V, review Sec. 3).

    Args: contact indices ci, cj (m,), overlaps delta, distances r (m,), normals nvec (m, d),
    prm the :class:`SphereParams` (radii and pair law).  Returns S (d, d) in eps.
    """
    R, alpha, eps, dreg = prm.R, prm.alpha, prm.eps, prm.dreg
    d = nvec.shape[1]
    s = np.zeros((d, d))
    for k in range(ci.shape[0]):
        sig = R[ci[k]] + R[cj[k]]
        fr = pair_force(delta[k], sig, alpha, eps, dreg) * r[k]
        for a in range(d):
            for b in range(d):
                s[a, b] += fr * nvec[k, a] * nvec[k, b]
    return s


@nb.njit(cache=True)
def hessian_blocks(ci, cj, delta, r, nvec, prm):
    """d x d stiffness block K of every contact,  K = V'' n n^T + (V'/r)(I - n n^T)  (m, d, d).

    The Hessian has +K on the (i,i) and (j,j) blocks and -K on (i,j), (j,i);
    the second term is the stress (tension) term of the dynamical matrix.
    Args as :func:`stress_sum`; units eps/d_small^2.
    """
    R, alpha, eps, dreg = prm.R, prm.alpha, prm.eps, prm.dreg
    m = ci.shape[0]
    d = nvec.shape[1]
    K = np.empty((m, d, d))
    for k in range(m):
        sig = R[ci[k]] + R[cj[k]]
        kr = pair_stiffness(delta[k], sig, alpha, eps, dreg)
        t = -pair_force(delta[k], sig, alpha, eps, dreg) / r[k]
        for a in range(d):
            for b in range(d):
                nab = nvec[k, a] * nvec[k, b]
                K[k, a, b] = kr * nab + t * ((1.0 if a == b else 0.0) - nab)
    return K


def _coordinates(p) -> np.ndarray:
    return p.positions.ravel().copy()


def _with_coordinates(p, q):
    return p.with_positions(q.reshape(p.n, p.dim).copy())


def _contact_kernel(p, q, pi, pj):
    return contacts(q.reshape(p.n, p.dim), sphere_params(p), pi, pj)


def _contact_sigma(p, c) -> np.ndarray:
    return p.radii[c.i] + p.radii[c.j]


def _overlap_gradient(p, c):
    """sigma d delta/dx of both particles: +n on i, -n on j (sigma delta = sigma - r)."""
    return c.normal.copy(), -c.normal


def _contact_blocks(p, c) -> ContactBlocks:
    K = hessian_blocks(c.i, c.j, c.delta, c.r, c.normal, sphere_params(p))
    return ContactBlocks(K, -K, K)


def energy_zero(p) -> float:
    """E/N = (eps/alpha) OVERLAP_ZERO^alpha (eps): every overlap ~1e-11, a thousand times below
    the smallest Delta phi the suite studies (1e-8).

    Args: p, a :class:`~.packing.Packing`.
    """
    return p.eps / p.alpha * OVERLAP_ZERO ** p.alpha


def typical_stiffness(p, c) -> float:
    """k(<delta>) sigma^2 at the mean overlap and the mean diameter sigma (eps).

    Args: p, a Packing; c, its contacts (``geometry.contacts.Contacts``).
    """
    sig = 2.0 * np.mean(p.radii)
    return pair_stiffness(float(np.mean(c.delta)), sig, p.alpha, p.eps, _dreg(p)) * sig ** 2


#: Soft frictionless spheres (discs in 2D) through the model seam.  Rattlers have fewer than
#: d + 1 contacts; a rigid periodic packing of N' particles needs d(N'-1) + 1 contacts
#: (Goodrich, Liu, Nagel, PRL 109, 095704 (2012)).
SPHERES = ParticleModel(
    name="soft_spheres",
    force_kernel=flat_energy_forces,
    kernel_args=lambda p, pi, pj: (sphere_params(p), pi, pj, *pair_terms(p, pi, pj)),
    cell_kernel=flat_cell_energy_forces,
    layout=lambda p: DofLayout(p.n, p.dim),
    coordinates=_coordinates,
    with_coordinates=_with_coordinates,
    cutoff=lambda p: 2.0 * float(p.radii.max()),
    reach=lambda p: p.radii,
    contact_kernel=_contact_kernel,
    contact_force=lambda p, c: contact_force_array(c.delta, _contact_sigma(p, c), p.alpha, p.eps, _dreg(p)),
    contact_stiffness=lambda p, c: contact_stiffness_array(c.delta, _contact_sigma(p, c), p.alpha, p.eps, _dreg(p)),
    overlap_length=lambda p, c: _contact_sigma(p, c) * c.delta,
    contact_blocks=_contact_blocks,
    stress_sum=lambda p, c: stress_sum(c.i, c.j, c.delta, c.r, c.normal, sphere_params(p)),
    min_contacts=lambda dim: dim + 1,
    isostatic_count=lambda n_prime, dim: dim * (n_prime - 1) + 1,
    energy_zero=energy_zero,
    nonlinear=lambda p: p.alpha != 2.0,
    typical_stiffness=typical_stiffness,
    overlap_gradient=_overlap_gradient,
    singular_stiffness=lambda p: p.alpha < 2.0 and hasattr(p, "dreg"),   # a derived model's own state: the plain path
    regularized=lambda p, dreg: replace(p, dreg=dreg),
    shell_list=True,       # the kernel skips non-overlapping pairs and keeps no per-pair state
)


#: particles from which two force threads pay, by dimension, on the 2-core machine CI runs on
#: (benchmarks/threads.py: 3D 1.3-1.5x from N = 4096; in 2D no size up to 65536 gained reliably;
#: measured against the one-loop kernel before issue 28's three passes, not since)
THREADED_MIN_N = {3: 4096}


def blocked_spheres(blocks: int = 2) -> ParticleModel:
    """:data:`SPHERES` with forces summed over ``blocks`` fixed pair blocks on parallel threads.

    Deterministic to the last bit for any thread count (numba's, ``NUMBA_NUM_THREADS`` or
    ``numba.set_num_threads``), but not bit-equal to the serial :data:`SPHERES`: the force on
    a particle is summed in a different grouping.  Pays from :data:`THREADED_MIN_N` particles
    (3D); a workflow job that runs on one core (every job at quick and paper scale, N <= 1024)
    keeps SPHERES.

    Args: blocks, the number of pair blocks B >= 1 (B = 1 gives SPHERES's bits, serially).
    Returns: the ParticleModel.
    """
    blocks = int(blocks)
    if blocks < 1:
        raise ValueError(f"blocks must be >= 1, got {blocks}")
    # no shell list: the blocks split the pair array by index, so a shorter list regroups the sums
    # no deformable cell: its kernel reads SPHERES's arguments (minimize_enthalpy refuses the model)
    return replace(SPHERES, name=f"soft_spheres_blocked{blocks}", force_kernel=flat_energy_forces_blocked,
                   shell_list=False, cell_kernel=None,
                   kernel_args=lambda p, pi, pj: (sphere_params(p), pi, pj, np.empty((blocks, p.n, p.dim))))


def force_model(n: int, dim: int, threads: int = 1) -> ParticleModel:
    """The sphere model a job with ``threads`` cores should minimize with: :func:`blocked_spheres`
    with two blocks where two threads pay (:data:`THREADED_MIN_N`), else the serial :data:`SPHERES`.

    Args: n, particles; dim, 2 or 3; threads, cores the job may use (>= 1).
    Returns: the ParticleModel.
    """
    if int(threads) < 1:
        raise ValueError(f"threads must be >= 1, got {threads}")
    if threads >= 2 and n >= THREADED_MIN_N.get(dim, np.inf):
        return blocked_spheres(2)
    return SPHERES
