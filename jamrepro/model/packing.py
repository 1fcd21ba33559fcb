"""A packing: positions, radii, box and pair potential (the full model state)."""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .box import Box
from .particles import packing_fraction
from .potentials import check_alpha, check_dreg, check_eps
from .spheres import SPHERES


@dataclass(frozen=True)
class Packing:
    """Soft frictionless spheres in a periodic box: the state of the :data:`~.spheres.SPHERES` model.

    Args:
        positions: centres (N, d), d_small.
        radii: (N,), d_small.
        box: the periodic :class:`~.box.Box`.
        alpha, eps: the pair law V = (eps/alpha) delta^alpha (alpha > 1; eps in energy units).
        dreg: overlap below which the law is regularized (``model.potentials``): only the
            minimizer's continuation for alpha < 2 sets it; every packing it returns, and every
            stored one, has the exact law, dreg = 0.
    """

    positions: np.ndarray
    radii: np.ndarray
    box: Box
    alpha: float = 2.0
    eps: float = 1.0
    dreg: float = 0.0

    def __post_init__(self):
        x = np.ascontiguousarray(self.positions, dtype=np.float64)
        R = np.ascontiguousarray(self.radii, dtype=np.float64).reshape(-1)
        if x.ndim != 2 or x.shape[1] != self.box.dim:
            raise ValueError(f"positions must have shape (N, {self.box.dim}), got {x.shape}")
        if x.shape[0] < 2:
            raise ValueError(f"N (number of particles) must be >= 2, got {x.shape[0]}")
        if R.shape[0] != x.shape[0]:
            raise ValueError(f"radii must have length N={x.shape[0]}, got {R.shape[0]}")
        if not np.all(np.isfinite(x)):
            raise ValueError("positions must be finite (found NaN or inf)")
        if not np.all(np.isfinite(R)) or np.any(R <= 0):
            raise ValueError("radii must be finite and > 0")
        if np.min(self.box.lengths) < 4.0 * R.max():
            raise ValueError(
                f"box lengths must be at least two largest diameters ({4 * R.max():g}), "
                f"got {self.box.lengths.min():g}")
        object.__setattr__(self, "positions", x)
        object.__setattr__(self, "radii", R)
        object.__setattr__(self, "alpha", check_alpha(self.alpha))
        object.__setattr__(self, "eps", check_eps(self.eps))
        object.__setattr__(self, "dreg", check_dreg(self.dreg))
        if self.dreg > 0.0 and self.alpha > 3.0:
            # the regularized force (3 - alpha) x + (alpha - 2) x^2 turns attractive at small x
            raise ValueError(f"dreg (regularization overlap) > 0 needs alpha <= 3, got alpha = {self.alpha}")

    @property
    def model(self):
        """The particle model these states belong to (:data:`~.spheres.SPHERES`)."""
        return SPHERES

    @property
    def n(self) -> int:
        return self.positions.shape[0]

    @property
    def dim(self) -> int:
        return self.box.dim

    @property
    def phi(self) -> float:
        """Packing fraction of the undeformed particles, rattlers included."""
        return packing_fraction(self.radii, self.box.volume, self.dim)

    def with_positions(self, x: np.ndarray) -> "Packing":
        """The same particles, box and pair law at positions ``x`` (N, d), d_small."""
        return replace(self, positions=x)

    def scaled_to(self, phi: float) -> "Packing":
        """Affine rescaling of box and positions to packing fraction ``phi``.

        phi counts undeformed particle volumes, so soft packings compressed far above jamming
        exceed 1; values up to 2 are accepted.

        Args: phi in (0, 2).  Returns: the rescaled Packing.
        """
        if not (np.isfinite(phi) and 0.0 < phi < 2.0):
            raise ValueError(f"phi (packing fraction) must lie in (0, 2), got {phi!r}")
        s = (self.phi / phi) ** (1.0 / self.dim)
        return replace(self, positions=self.positions * s, box=self.box.scaled(s))
