"""Alternative fit windows and the measured systematic of a check (issue 13).

Each fit window is fixed in the config with its reason, and so are its alternatives
(``alternative_windows``: one end moved by about half a decade, or one size more or less).  A
check's systematic is the largest shift of its estimate over the alternatives that count:

    tol_systematic = max_w |estimate(w) - estimate(central)|,

over windows w holding at least :data:`MIN_POINTS` points that span at least a factor
:data:`MIN_SPAN` in the fitted variable (Delta phi, N or h); a thinner window, or one that
selects the same points as the central window, is recorded with ``used`` False and no weight.
The estimates over the alternatives are point estimates (no bootstrap): the systematic is a
shift of the central value, the statistics stay in the interval.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

MIN_POINTS = 3       # a power law through two points has no residual to judge it by
MIN_SPAN = 3.0       # half a decade of the fitted variable


@dataclass(frozen=True)
class WindowResult:
    """One alternative window: its config entry, the estimates it gives, and whether it counts.

    Attributes:
        window: the config entry (bounds and ``reason``).
        values: estimate name -> value on this window (units of the estimate).
        points: points (Delta phi, sizes or h bins) inside it.
        span: largest over smallest fitted variable inside it (0 when empty).
        used: whether it counts toward the systematic (``points >= MIN_POINTS``, ``span >= MIN_SPAN``
            and not ``same_as_central``).
        same_as_central: it selects exactly the central window's points (no information).
    """

    window: dict
    values: dict = field(default_factory=dict)
    points: int = 0
    span: float = 0.0
    used: bool = False
    same_as_central: bool = False

    def record(self, key: str) -> dict:
        """The entry of a check JSON's ``windows`` list.

        Args: key, the estimate to report (a key of ``values``; NaN when the window had too few points).
        Returns: the config entry with ``key``, ``points``, ``used`` (and ``same_as_central`` when true).
        """
        out = {**self.window, key: float(self.values.get(key, np.nan)), "points": self.points, "used": self.used}
        if self.same_as_central:
            out["same_as_central"] = True
        return out


def evaluate(alternatives, mask_of, x, estimates, central=None) -> list[WindowResult]:
    """Each alternative window's estimates.

    Args:
        alternatives: the config's ``alternative_windows`` entries (dicts with bounds and ``reason``).
        mask_of: ``mask_of(window) -> (P,) bool`` the points of ``x`` inside a window.
        x: (P,) the fitted variable at each point (Delta phi, N or h), > 0.
        estimates: ``estimates(mask) -> {name: value}`` on the points of a mask (called when the
            window holds at least two points).
        central: (P,) bool, the central window's points; an alternative selecting the same points
            is flagged ``same_as_central`` and does not count.
    Returns: one :class:`WindowResult` per alternative, in config order.
    """
    x = np.asarray(x, float)
    out = []
    for w in alternatives:
        m = np.asarray(mask_of(w), bool)
        pts = int(m.sum())
        span = float(x[m].max() / x[m].min()) if pts else 0.0
        same = central is not None and np.array_equal(m, np.asarray(central, bool))
        values = {k: float(v) for k, v in estimates(m).items()} if pts >= 2 else {}
        out.append(WindowResult(dict(w), values, pts, span, bool(pts >= MIN_POINTS and span >= MIN_SPAN and not same),
                                bool(same)))
    return out


def systematic(results: list[WindowResult], key: str, central: float) -> float:
    """Largest |estimate - central| over the windows that count.

    Args: results, of :func:`evaluate`; key, the estimate's name; central, its value on the
    central window.  Returns: the systematic (units of the estimate); 0 when no window counts or
    ``central`` is not finite; NaN (unmeasured: the check's interval is then unbounded) when a
    window that counts gave no finite estimate: a shift not measured is not a shift of zero.
    """
    if not np.isfinite(central):
        return 0.0
    vals = [r.values.get(key, np.nan) for r in results if r.used]
    if not all(np.isfinite(v) for v in vals):
        return float("nan")
    return float(max((abs(v - central) for v in vals), default=0.0))


def check_terms(results: list[WindowResult], key: str, central: float) -> dict:
    """The ``tol_systematic`` and ``windows`` arguments of :func:`~.checks.make_check`.

    Args: as :func:`systematic`.  Returns: {"tol_systematic": float, "windows": [record, ...]}.
    """
    return {"tol_systematic": systematic(results, key, central), "windows": [r.record(key) for r in results]}
