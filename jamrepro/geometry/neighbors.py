"""Cell list and Verlet pair list with a skin, for periodic (optionally sheared) boxes.

Cells are built in fractional coordinates s = h^-1 x, with at least ``r_list``
of perpendicular width each, so every pair closer than ``r_list`` lies in
adjacent cells also under shear.  A pair is listed when it is closer than its own reach,
reach_i + reach_j + skin (per-particle reaches: the radii of spheres), so a bidisperse or
polydisperse list holds no pair that cannot touch before the next rebuild (the 2D bidisperse
system: 22 % fewer pairs than with the largest cutoff for all; a monodisperse one: none fewer;
the dropped pairs never interact, so forces are summed over the same contacts in the same
order).  The half list (i < j) is rebuilt only when some particle has moved more than half
the skin since the last build (:meth:`NeighborList.stale`).

Pair identity: every pair i < j carries the key i N + j (:func:`pair_keys`), so per-pair state
(a tangential spring, a contact age) survives a rebuild through :func:`carry`, which moves it
to the pair's new slot and drops it for pairs that left the list.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..model.box import minimum_image, separation2, tilt_of
from ..model.pair_identity import carry, pair_keys  # noqa: F401  (re-exported: the list names its pairs)


@nb.njit(cache=True)
def _wrapped_fractional(x, L, tilt):
    """s = h^-1 x folded into [0, 1)^d (back substitution in the upper-triangular cell)."""
    n, d = x.shape
    s = np.empty((n, d))
    for i in range(n):
        if d == 3:
            y = x[i, 1] - tilt[2] * x[i, 2]
            s[i, 0] = (x[i, 0] - tilt[0] * y - tilt[1] * x[i, 2]) / L[0]
            s[i, 1] = y / L[1]
            s[i, 2] = x[i, 2] / L[2]
        else:
            s[i, 0] = (x[i, 0] - tilt[0] * x[i, 1]) / L[0]
            s[i, 1] = x[i, 1] / L[1]
        for a in range(d):
            s[i, a] -= math.floor(s[i, a])
            if s[i, a] >= 1.0:  # floor rounding at the upper edge
                s[i, a] = 0.0
    return s


@nb.njit(cache=True)
def _pairs_brute(x, L, tilt, reach, skin):
    n, d = x.shape
    dr = np.empty(d)
    cnt = 0
    for sweep in range(2):
        if sweep == 1:
            pi = np.empty(cnt, dtype=np.int64)
            pj = np.empty(cnt, dtype=np.int64)
            cnt = 0
        for i in range(n):
            for j in range(i + 1, n):
                for a in range(d):
                    dr[a] = x[j, a] - x[i, a]
                minimum_image(dr, L, tilt)
                r2 = 0.0
                for a in range(d):
                    r2 += dr[a] * dr[a]
                rc = reach[i] + reach[j] + skin
                if r2 < rc * rc:
                    if sweep == 1:
                        pi[cnt] = i
                        pj[cnt] = j
                    cnt += 1
    return pi, pj


@nb.njit(cache=True)
def _pairs_cells(x, L, tilt, reach, skin, nc, capacity):
    """One sweep over the cells; returns (pi, pj, count) with the first min(count, capacity) pairs
    filled (count > capacity: the caller retries with capacity = count; same pair order)."""
    n, d = x.shape
    s = _wrapped_fractional(x, L, tilt)
    ncell = 1
    for a in range(d):
        ncell *= nc[a]
    cell = np.empty(n, dtype=np.int64)
    for i in range(n):
        c = 0
        for a in range(d - 1, -1, -1):
            c = c * nc[a] + min(int(s[i, a] * nc[a]), nc[a] - 1)
        cell[i] = c
    # counting sort of particles by cell
    start = np.zeros(ncell + 1, dtype=np.int64)
    for i in range(n):
        start[cell[i] + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
    order = np.empty(n, dtype=np.int64)
    fill = start[:-1].copy()
    for i in range(n):
        order[fill[cell[i]]] = i
        fill[cell[i]] += 1
    noff = 3 ** d
    ci = np.empty(d, dtype=np.int64)
    cn = np.empty(d, dtype=np.int64)
    dr = np.empty(d)
    cnt = 0
    pi = np.empty(capacity, dtype=np.int64)
    pj = np.empty(capacity, dtype=np.int64)
    # the 3^d neighbor cells of every cell, once (integer division is what a per-particle
    # computation would spend most of its time on)
    nbr = np.empty((ncell, noff), dtype=np.int64)
    for c0 in range(ncell):
        c = c0
        for a in range(d):
            ci[a] = c % nc[a]
            c //= nc[a]
        for o in range(noff):
            oo = o
            cc = 0
            for a in range(d):
                cn[a] = (ci[a] + (oo % 3) - 1) % nc[a]
                oo //= 3
            for a in range(d - 1, -1, -1):
                cc = cc * nc[a] + cn[a]
            nbr[c0, o] = cc
    for i in range(n):
        for o in range(noff):
            cc = nbr[cell[i], o]
            for t in range(start[cc], start[cc + 1]):
                j = order[t]
                if j <= i:
                    continue
                for a in range(d):
                    dr[a] = x[j, a] - x[i, a]
                minimum_image(dr, L, tilt)
                r2 = 0.0
                for a in range(d):
                    r2 += dr[a] * dr[a]
                rc = reach[i] + reach[j] + skin
                if r2 < rc * rc:
                    if cnt < capacity:
                        pi[cnt] = i
                        pj[cnt] = j
                    cnt += 1
    return pi, pj, cnt


def cell_counts(lengths: np.ndarray, shear, rc: float) -> np.ndarray:
    """Cells per dimension such that each cell is at least ``rc`` wide perpendicular to its faces.

    The widths are 1 / |row a of h^-1|: L_x / sqrt(1 + g_xy^2 + (g_xy g_yz - g_xz)^2),
    L_y / sqrt(1 + g_yz^2) and L_z.

    Args: lengths (d,) box edges, d_small; shear, the tilt strains (3,) or the xy strain;
    rc, cutoff in d_small.  Returns: cell counts (d,), int64.
    """
    g = tilt_of(shear)
    width = np.array(lengths, dtype=float)
    width[0] /= math.sqrt(1.0 + g[0] * g[0] + (g[0] * g[2] - g[1]) ** 2)
    if width.size == 3:
        width[1] /= math.sqrt(1.0 + g[2] * g[2])
    return np.floor(width / rc).astype(np.int64)


def pair_list(x: np.ndarray, lengths: np.ndarray, shear: float, rc: float, capacity: int | None = None,
              reach: np.ndarray | None = None, skin: float = 0.0):
    """All pairs i < j closer than ``rc`` (minimum image), as index arrays ``(pi, pj)``.

    Args:
        x: positions (N, d), d_small.
        lengths: box edge lengths (d,); shear: the tilt strains [g_xy, g_xz, g_yz] (3,) (a float:
            the xy strain alone; a :class:`~jamrepro.model.box.Box`'s ``tilt``).
        rc: cutoff distance, d_small (with ``reach``: the cell width, >= 2 max(reach) + skin).
        capacity: expected number of pairs (default: 1.5 times the ideal-gas count); a cell-list
            build that finds more sweeps once more with the exact size.
        reach, skin: optional per-particle reaches (N,) and a skin, d_small: then pair (i, j) is
            listed when closer than its own cutoff reach_i + reach_j + skin.
    """
    n, d = x.shape
    if reach is None:
        reach, skin = np.full(n, 0.5 * rc), 0.0       # (rc/2 + rc/2) + 0 == rc exactly
    else:
        reach = np.ascontiguousarray(reach, dtype=float)
        if reach.shape != (n,) or 2.0 * float(reach.max()) + skin > rc * (1 + 1e-12):
            raise ValueError(f"reach must be (N,) = ({n},) with 2 max(reach) + skin <= rc = {rc}, "
                             f"got shape {reach.shape}, max {reach.max()}, skin {skin}")
    tilt = tilt_of(shear)
    nc = cell_counts(lengths, tilt, rc)
    if np.any(nc < 3):
        return _pairs_brute(x, lengths, tilt, reach, skin)
    if capacity is None:
        ball = np.pi * rc * rc if d == 2 else 4.0 / 3.0 * np.pi * rc ** 3
        capacity = int(1.5 * 0.5 * n * n * ball / float(np.prod(lengths))) + 16
    pi, pj, count = _pairs_cells(x, lengths, tilt, reach, skin, nc, capacity)
    if count > capacity:
        pi, pj, count = _pairs_cells(x, lengths, tilt, reach, skin, nc, count)
    return pi[:count], pj[:count]


@nb.njit(cache=True)
def max_displacement2(x, x_ref):
    """Largest squared displacement of any particle since the list was built (d_small^2).

    Args: x, x_ref (N, d) current and reference positions (unwrapped), d_small.
    """
    n, d = x.shape
    m = 0.0
    for i in range(n):
        s = 0.0
        for a in range(d):
            u = x[i, a] - x_ref[i, a]
            s += u * u
        if s > m:
            m = s
    return m


@nb.njit(cache=True)
def _shell_pairs(x, L, tilt, pi, pj, reach, shell):
    """The pairs of (pi, pj), in their order, closer than reach_i + reach_j + shell."""
    d = x.shape[1]
    dr = np.empty(d)
    keep = np.empty(pi.shape[0], dtype=np.bool_)
    for k in range(pi.shape[0]):
        rc = reach[pi[k]] + reach[pj[k]] + shell
        keep[k] = separation2(x, pi[k], pj[k], L, tilt, dr) < rc * rc
    return pi[keep], pj[keep]


class NeighborList:
    """Verlet half list with cutoff ``r_cut + skin`` (per pair ``reach_i + reach_j + skin`` when
    reaches are given); rebuild with :meth:`build` when :meth:`stale`.

    Args:
        r_cut: largest interaction distance (d_small); skin: extra list range (d_small).
        reach: optional per-particle reaches (N,), d_small, with 2 max(reach) <= r_cut: i and j
            interact only closer than reach_i + reach_j (for spheres, the radii).
    After :meth:`build`, ``pi, pj`` hold the pairs and ``keys`` their :func:`pair_keys`.
    """

    def __init__(self, r_cut: float, skin: float, reach: np.ndarray | None = None):
        if not (r_cut > 0 and skin > 0):
            raise ValueError(f"r_cut and skin must be > 0, got {r_cut}, {skin}")
        self.r_cut = float(r_cut)
        self.skin = float(skin)
        if reach is not None:
            reach = np.asarray(reach, dtype=float)
            if not (reach.ndim == 1 and np.all(reach > 0) and 2.0 * reach.max() <= self.r_cut * (1 + 1e-12)):
                raise ValueError(f"reach must be positive (N,) with 2 max(reach) <= r_cut = {r_cut}")
        self.reach = reach
        self.builds = 0
        self.x_ref = None
        self.box_key = None
        self.shell_ref = None
        self.shell_builds = 0

    def build(self, x: np.ndarray, lengths: np.ndarray, shear: float):
        """Rebuild the list.  Args: x (N, d) positions, d_small; lengths (d,); shear, the tilt
        strains (3,) or the xy strain.
        Returns: (pi, pj) pairs i < j in cell order (``keys`` name them; the list is not sorted by
        key, since sorting would change the order in which forces are summed)."""
        hint = int(1.1 * self.pi.size) + 16 if self.x_ref is not None else None
        if self.reach is not None and self.reach.shape != (x.shape[0],):
            raise ValueError(f"reach has {self.reach.size} entries for {x.shape[0]} particles")
        self.pi, self.pj = pair_list(x, lengths, shear, self.r_cut + self.skin, hint, self.reach, self.skin)
        self.keys = pair_keys(self.pi, self.pj, x.shape[0])
        self.x_ref = x.copy()
        self.box_key = (tuple(lengths), tuple(tilt_of(shear)))
        self.builds += 1
        return self.pi, self.pj

    def shell(self, x: np.ndarray, lengths: np.ndarray, shear: float, width: float):
        """A shell list: the list's pairs closer than r_cut + width (per pair reach_i + reach_j +
        width), in the list's order, valid until a particle moves width / 2 from here (or the list
        goes stale).  A kernel that skips non-overlapping pairs sums the same forces in the same
        order over it: the same bits as over the whole list, at the cost of the pairs it holds.

        Args: x (N, d) positions, d_small (the list's own build must still be valid); lengths,
        shear: the box, as :meth:`build`; width: the shell, 0 < width <= skin, d_small.
        Returns: (pi, pj); ``shell_ref`` holds a copy of x.
        """
        if not 0.0 < width <= self.skin:
            raise ValueError(f"width must lie in (0, skin = {self.skin}], got {width!r}")
        reach = self.reach if self.reach is not None else np.full(x.shape[0], 0.5 * self.r_cut)
        self.shell_ref = x.copy()
        self.shell_builds += 1
        return _shell_pairs(x, np.asarray(lengths, dtype=float), tilt_of(shear), self.pi, self.pj, reach, width)

    def stale(self, x: np.ndarray, lengths: np.ndarray, shear: float) -> bool:
        """True when the box changed or a particle moved more than half the skin since the build.

        Args: x (N, d) positions, d_small; lengths (d,); shear, as :meth:`build`.
        """
        if self.x_ref is None or self.box_key != (tuple(lengths), tuple(tilt_of(shear))):
            return True
        return max_displacement2(x, self.x_ref) > (0.5 * self.skin) ** 2
