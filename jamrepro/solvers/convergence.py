"""When a minimization has converged: one rule for the fixed cell (``minimize``) and the relaxed
cell (``minimize_enthalpy``).

The force residual is judged relative to the mean contact force, res = max_{i not rattler} |F_i|
/ <|f_ij|>, or, with ``criterion="absolute"``, as max_i |F_i| (eps/d_small).  Float64 cannot
balance forces better than the rounding of the overlaps (``minimize.float64_floor``), so a
relative run converges to

    target = max(tol, floor_factor * floor)

(tol where the floor is not finite: no contacts), and a relaxed cell's stress residual
max |sigma - P0 I| / P0 to max(stress_tol, floor_factor * floor).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

CRITERIA = ("relative", "absolute")


@dataclass(frozen=True)
class Convergence:
    """The convergence rule of one minimization.

    Args:
        tol: target force residual (relative, or eps/d_small with the absolute criterion), > 0.
        criterion: "relative" or "absolute".
        floor_factor: the relative target is at least this many float64 floors, >= 1.
        stress_tol: target stress residual of a relaxed cell, > 0 (None: a fixed cell).
    Raises ValueError, naming the parameter, on a value outside these ranges.
    """

    tol: float
    criterion: str = "relative"
    floor_factor: float = 10.0
    stress_tol: float | None = None

    def __post_init__(self):
        if self.criterion not in CRITERIA:
            raise ValueError(f"criterion must be one of {CRITERIA}, got {self.criterion!r}")
        for name, val in (("tol", self.tol), ("stress_tol", self.stress_tol)):
            if name == "stress_tol" and val is None:
                continue
            if not (isinstance(val, (int, float, np.floating, np.integer)) and np.isfinite(val) and val > 0):
                raise ValueError(f"{name} must be > 0, got {val!r}")
        if not self.floor_factor >= 1:
            raise ValueError(f"floor_factor must be >= 1, got {self.floor_factor!r}")

    def target(self, floor: float) -> float:
        """The force residual to reach at a float64 floor ``floor`` (module docstring)."""
        if self.criterion == "relative" and np.isfinite(floor):
            return max(self.tol, self.floor_factor * floor)
        return self.tol

    def stress_target(self, floor: float) -> float:
        """The stress residual a relaxed cell must reach at a float64 floor ``floor``."""
        return max(self.stress_tol, self.floor_factor * floor) if np.isfinite(floor) else self.stress_tol

    def fire_tol(self, m, switch: float, newton: bool) -> float:
        """FIRE's stop on the largest per-particle force (eps/d_small) for the measures ``m``: the
        target, or the Newton switch ``switch`` (relative) where Newton polishes after FIRE."""
        if self.criterion == "relative":
            target = self.target(m.floor)
            return max(switch, target) * m.fbar if newton else target * m.fbar
        return max(self.tol, switch * m.fbar) if newton else self.tol

    def done(self, m, floor_factor: float | None = None) -> bool:
        """The measures ``m`` meet the target, with ``floor_factor`` in place of the rule's where
        given (1 for Newton, which aims at max(tol, floor)).  An infinite floor (no contacts, so
        res = 0) is met, a NaN floor counts as none (``max`` keeps tol)."""
        if self.criterion == "relative":
            ff = self.floor_factor if floor_factor is None else floor_factor
            return m.res <= max(self.tol, ff * m.floor)
        return m.fmax <= self.tol

    def at_floor(self, m) -> bool:
        """Absolute criterion below what float64 allows: the state is at floor_factor floors in
        both the absolute and the relative measure (accepted, flagged in the message)."""
        return self.criterion == "absolute" and m.fbar > 0 and m.fmax <= self.floor_factor * m.floor * m.fbar \
            and m.res <= self.floor_factor * m.floor

    @property
    def measure(self) -> str:
        """The Measures field the criterion reads: "res" or "fmax"."""
        return "res" if self.criterion == "relative" else "fmax"
