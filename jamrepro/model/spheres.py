"""Numba kernels for soft frictionless spheres: energy, forces, stress, contacts, Hessian.

Every kernel takes positions ``x`` (N, d), radii ``R`` (N,), the box as
``(L, shear)`` and a candidate pair list ``(pi, pj)`` (from
:mod:`jamrepro.solvers.neighbors`); only pairs with overlap delta > 0 interact.
The pair potential is that of :mod:`jamrepro.model.potentials`.
"""
from __future__ import annotations

import numba as nb
import numpy as np

from .box import minimum_image
from .potentials import pair_energy, pair_force, pair_stiffness


@nb.njit(cache=True, error_model="numpy")
def energy_forces(x, R, L, shear, pi, pj, alpha, eps, f):
    """Total energy; writes the forces F_i = -dE/dx_i into ``f`` (N, d).

    The hot loop of every minimization: specialized by hand for d = 2 and 3.
    """
    f[:] = 0.0
    if x.shape[1] == 2:
        return _energy_forces_2d(x, R, L, shear, pi, pj, alpha, eps, f)
    return _energy_forces_3d(x, R, L, shear, pi, pj, alpha, eps, f)


@nb.njit(cache=True, error_model="numpy", inline="always")
def _fold(u, length, inv_length):
    return u - length * np.rint(u * inv_length)


@nb.njit(cache=True, error_model="numpy")
def _energy_forces_2d(x, R, L, shear, pi, pj, alpha, eps, f):
    Lx, Ly = L[0], L[1]
    iLx, iLy = 1.0 / Lx, 1.0 / Ly
    gL = shear * Ly
    e = 0.0
    for k in range(pi.shape[0]):
        i = pi[k]
        j = pj[k]
        dy = x[j, 1] - x[i, 1]
        ny = np.rint(dy * iLy)
        dy -= Ly * ny
        dx = _fold(x[j, 0] - x[i, 0] - gL * ny, Lx, iLx)
        r2 = dx * dx + dy * dy
        sig = R[i] + R[j]
        if r2 >= sig * sig:
            continue
        r = np.sqrt(r2)
        delta = 1.0 - r / sig
        e += pair_energy(delta, alpha, eps)
        fm = pair_force(delta, sig, alpha, eps) / r
        f[i, 0] -= fm * dx
        f[i, 1] -= fm * dy
        f[j, 0] += fm * dx
        f[j, 1] += fm * dy
    return e


@nb.njit(cache=True, error_model="numpy")
def _energy_forces_3d(x, R, L, shear, pi, pj, alpha, eps, f):
    Lx, Ly, Lz = L[0], L[1], L[2]
    iLx, iLy, iLz = 1.0 / Lx, 1.0 / Ly, 1.0 / Lz
    gL = shear * Ly
    e = 0.0
    for k in range(pi.shape[0]):
        i = pi[k]
        j = pj[k]
        dy = x[j, 1] - x[i, 1]
        ny = np.rint(dy * iLy)
        dy -= Ly * ny
        dx = _fold(x[j, 0] - x[i, 0] - gL * ny, Lx, iLx)
        dz = _fold(x[j, 2] - x[i, 2], Lz, iLz)
        r2 = dx * dx + dy * dy + dz * dz
        sig = R[i] + R[j]
        if r2 >= sig * sig:
            continue
        r = np.sqrt(r2)
        delta = 1.0 - r / sig
        e += pair_energy(delta, alpha, eps)
        fm = pair_force(delta, sig, alpha, eps) / r
        f[i, 0] -= fm * dx
        f[i, 1] -= fm * dy
        f[i, 2] -= fm * dz
        f[j, 0] += fm * dx
        f[j, 1] += fm * dy
        f[j, 2] += fm * dz
    return e


@nb.njit(cache=True)
def flat_energy_forces(q, args, g):
    """:func:`energy_forces` on flat coordinate and force vectors (the FIRE interface)."""
    R, L, shear, pi, pj, alpha, eps = args
    d = L.shape[0]
    n = q.shape[0] // d
    return energy_forces(q.reshape((n, d)), R, L, shear, pi, pj, alpha, eps, g.reshape((n, d)))


@nb.njit(cache=True)
def contacts(x, R, L, shear, pi, pj):
    """Contacts (delta > 0): indices ``(ci, cj)``, overlaps, separations r and unit vectors n_ij."""
    n, d = x.shape
    m = pi.shape[0]
    keep = np.zeros(m, dtype=np.bool_)
    rr = np.empty(m)
    nn = np.empty((m, d))
    dr = np.empty(d)
    for k in range(m):
        i = pi[k]
        j = pj[k]
        for a in range(d):
            dr[a] = x[j, a] - x[i, a]
        minimum_image(dr, L, shear)
        r2 = 0.0
        for a in range(d):
            r2 += dr[a] * dr[a]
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
def stress_sum(ci, cj, R, delta, r, nvec, alpha, eps):
    """Virial sum  S_ab = sum_contacts f_ij r_ij n_a n_b  (stress tensor = S / V, review Sec. 3)."""
    d = nvec.shape[1]
    s = np.zeros((d, d))
    for k in range(ci.shape[0]):
        sig = R[ci[k]] + R[cj[k]]
        fr = pair_force(delta[k], sig, alpha, eps) * r[k]
        for a in range(d):
            for b in range(d):
                s[a, b] += fr * nvec[k, a] * nvec[k, b]
    return s


@nb.njit(cache=True)
def hessian_blocks(ci, cj, R, delta, r, nvec, alpha, eps):
    """d x d stiffness block K of every contact,  K = V'' n n^T + (V'/r)(I - n n^T).

    The Hessian has +K on the (i,i) and (j,j) blocks and -K on (i,j), (j,i);
    the second term is the stress (tension) term of the dynamical matrix.
    """
    m = ci.shape[0]
    d = nvec.shape[1]
    K = np.empty((m, d, d))
    for k in range(m):
        sig = R[ci[k]] + R[cj[k]]
        kr = pair_stiffness(delta[k], sig, alpha, eps)
        t = -pair_force(delta[k], sig, alpha, eps) / r[k]
        for a in range(d):
            for b in range(d):
                nab = nvec[k, a] * nvec[k, b]
                K[k, a, b] = kr * nab + t * ((1.0 if a == b else 0.0) - nab)
    return K


def sparse_hessian(n: int, ci: np.ndarray, cj: np.ndarray, K: np.ndarray):
    """Assemble the dN x dN Hessian (CSR) from the contact blocks K of :func:`hessian_blocks`."""
    import scipy.sparse as sp

    d = K.shape[1]
    a = np.arange(d)
    ra = (ci[:, None] * d + a)[:, :, None]          # rows of particle i, (m, d, 1)
    rb = (cj[:, None] * d + a)[:, :, None]
    ca = (ci[:, None] * d + a)[:, None, :]          # columns of particle i, (m, 1, d)
    cb = (cj[:, None] * d + a)[:, None, :]
    rows = np.concatenate([np.broadcast_to(r, K.shape).ravel() for r in (ra, rb, ra, rb)])
    cols = np.concatenate([np.broadcast_to(c, K.shape).ravel() for c in (ca, cb, cb, ca)])
    vals = np.concatenate([K.ravel(), K.ravel(), -K.ravel(), -K.ravel()])
    return sp.csr_matrix((vals, (rows, cols)), shape=(n * d, n * d))
