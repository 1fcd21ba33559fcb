"""Periodic simulation box, optionally under simple shear (Lees-Edwards images).

The box is the parallelepiped spanned by the columns of

    h = [[Lx, gamma*Ly, 0], [0, Ly, 0], [0, 0, Lz]]      (3D; the 2D box drops z)

so a simple-shear strain ``gamma`` displaces the periodic image one box up in
y by ``gamma*Ly`` along x.  Callers only see :class:`Box`; numba kernels take
the pair ``(lengths, shear)`` and call :func:`minimum_image` on each separation.
Lengths are in units of the small particle diameter.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np


@dataclass(frozen=True)
class Box:
    """Periodic box (a parallelepiped under xy simple shear, Lees-Edwards images).

    Args:
        lengths: edge lengths (d,), d = 2 or 3, d_small.
        shear: xy simple-shear strain gamma in [-0.5, 0.5] (the image one box up in y is
            displaced by gamma L_y along x).
    """

    lengths: np.ndarray
    shear: float = 0.0

    def __post_init__(self):
        L = np.array(self.lengths, dtype=np.float64).reshape(-1)
        if L.size not in (2, 3):
            raise ValueError(f"box: dimension must be 2 or 3, got {L.size}")
        if not np.all(np.isfinite(L)) or np.any(L <= 0):
            raise ValueError(f"box: lengths must be finite and > 0, got {L}")
        if not np.isfinite(self.shear) or abs(self.shear) > 0.5:
            raise ValueError(f"box: shear strain must lie in [-0.5, 0.5], got {self.shear}")
        L.setflags(write=False)
        object.__setattr__(self, "lengths", L)
        object.__setattr__(self, "shear", float(self.shear))

    @classmethod
    def cubic(cls, length: float, dim: int, shear: float = 0.0) -> "Box":
        """A square (2D) or cubic (3D) box.  Args: length, the edge (d_small); dim; shear, xy strain."""
        if dim not in (2, 3):
            raise ValueError(f"dim must be 2 or 3, got {dim}")
        return cls(np.full(dim, float(length)), shear)

    @property
    def dim(self) -> int:
        return self.lengths.size

    @property
    def volume(self) -> float:
        """Box volume (area in 2D); simple shear preserves it."""
        return float(np.prod(self.lengths))

    def scaled(self, factor: float) -> "Box":
        """The box with every length multiplied by ``factor`` (affine compression < 1).  Args: factor > 0."""
        return Box(self.lengths * factor, self.shear)

    def with_shear(self, shear: float) -> "Box":
        """The same lengths under xy shear strain ``shear`` (in [-0.5, 0.5])."""
        return Box(self.lengths, shear)

    def wrap(self, x: np.ndarray) -> np.ndarray:
        """Positions folded into the primary cell.  Args: x (..., d), d_small.  Returns: (..., d)."""
        s = fractional(x, self.lengths, self.shear)
        s -= np.floor(s)
        return cartesian(s, self.lengths, self.shear)

    def wrap_centered(self, x: np.ndarray) -> np.ndarray:
        """Positions folded into the cell centred on the origin, s in [-1/2, 1/2).

        Coordinates of magnitude <= L/2 carry half the rounding error of those in [0, L):
        the minimizer works in this cell.  Folding an already folded position is exact.

        Args: x (..., d) positions, d_small.  Returns: a new (..., d) array.
        """
        s = fractional(x, self.lengths, self.shear)
        s -= np.floor(s + 0.5)
        if np.all(s == fractional(x, self.lengths, self.shear)):
            return np.array(x, dtype=np.float64, copy=True)
        return cartesian(s, self.lengths, self.shear)

    def displacement(self, xi: np.ndarray, xj: np.ndarray) -> np.ndarray:
        """Minimum-image separation x_j - x_i (vectorized over leading axes).

        Args: xi, xj (..., d) positions, d_small.  Returns: (..., d).
        """
        d = np.asarray(xj, float) - np.asarray(xi, float)
        L = self.lengths
        ny = np.round(d[..., 1] / L[1])
        d[..., 0] -= self.shear * L[1] * ny
        d[..., 1] -= L[1] * ny
        for k in (0,) + tuple(range(2, self.dim)):
            d[..., k] -= L[k] * np.round(d[..., k] / L[k])
        return d


def fractional(x: np.ndarray, L: np.ndarray, shear: float) -> np.ndarray:
    """Fractional coordinates s = h^-1 x.

    Args: x (..., d) positions in d_small; L (d,) edge lengths; shear the xy strain.
    Returns: s (..., d), dimensionless (the primary cell is [0, 1)^d).
    """
    s = np.array(x, dtype=np.float64, copy=True)
    s[..., 0] -= shear * s[..., 1]
    return s / L


def cartesian(s: np.ndarray, L: np.ndarray, shear: float) -> np.ndarray:
    """Cartesian coordinates x = h s.

    Args: s (..., d) fractional coordinates; L (d,) edge lengths; shear the xy strain.
    Returns: x (..., d) in d_small.
    """
    x = s * L
    x[..., 0] += shear * x[..., 1]
    return x


@nb.njit(inline="always", cache=True)
def minimum_image(dr, L, shear):
    """Fold the separation ``dr`` (d,) in place onto its nearest periodic image.

    Args: dr (d,) separation in d_small (overwritten); L (d,) edge lengths; shear the xy strain.
    """
    ny = np.round(dr[1] / L[1])
    dr[0] -= shear * L[1] * ny
    dr[1] -= L[1] * ny
    dr[0] -= L[0] * np.round(dr[0] / L[0])
    for k in range(2, dr.shape[0]):
        dr[k] -= L[k] * np.round(dr[k] / L[k])


@nb.njit(inline="always", cache=True)
def separation2(x, i, j, L, shear, dr):
    """Squared minimum-image distance |x_j - x_i|^2 (d_small^2).

    Args: x (N, d) positions; i, j particle indices; L (d,) edge lengths; shear the xy strain;
    dr (d,) scratch array that receives the minimum-image separation x_j - x_i.
    """
    for a in range(dr.shape[0]):
        dr[a] = x[j, a] - x[i, a]
    minimum_image(dr, L, shear)
    r2 = 0.0
    for a in range(dr.shape[0]):
        r2 += dr[a] * dr[a]
    return r2
