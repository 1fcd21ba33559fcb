"""A check: a measured value with its bootstrap interval against a published value.

status:
* ``pass``          |measured - published| <= tolerance and the 95 % interval is no wider than it;
* ``inconclusive``  not a pass (an unbounded interval is written as null), but the 95 % interval still reaches the band published +- tolerance
                    (too few packings, or too narrow a range, to decide);
* ``fail``          the whole 95 % interval lies outside published +- tolerance.
"""
from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path

from .published import published


def make_check(key: str, value: float, low: float, high: float, regime: dict, note: str = "") -> dict:
    pub = published(key)
    dev = value - pub.value
    half = 0.5 * (high - low)
    band = (pub.value - pub.tolerance, pub.value + pub.tolerance)
    if not math.isfinite(value):
        status = "fail"
    elif abs(dev) <= pub.tolerance and half <= pub.tolerance:
        status = "pass"
    elif high >= band[0] and low <= band[1]:
        status = "inconclusive"
    else:
        status = "fail"
    return {"key": key, "quantity": pub.quantity, "measured": value,
            "ci95": [low if math.isfinite(low) else None, high if math.isfinite(high) else None],
            "ci_halfwidth": half if math.isfinite(half) else None, "published": pub.value, "published_error": pub.error,
            "citation": pub.citation, "status_of_published_value": pub.status,
            "tolerance": pub.tolerance, "tolerance_reason": pub.why, "deviation": dev,
            "status": status, "passed": status == "pass", "regime": regime, "note": note}


def write_checks(checks: list[dict], path, figure: str, cost: dict | None = None) -> None:
    """Write the check summary JSON atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    doc = {"figure": figure, "checks": checks, "all_passed": all(c["passed"] for c in checks),
           "cost": cost or {}}
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        json.dump(doc, fh, indent=2, default=float)
    os.replace(tmp, path)
