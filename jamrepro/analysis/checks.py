"""A check: a measured value with its bootstrap interval against a published value.

status:
* ``pass``          |measured - published| <= tolerance and the 95 % interval is no wider than it;
* ``inconclusive``  not a pass (an unbounded interval is written as null), but the 95 % interval still reaches the band published +- tolerance
                    (too few packings, or too narrow a range, to decide);
* ``fail``          the whole 95 % interval lies outside published +- tolerance.
"""
from __future__ import annotations

import html
import math

from tabulate import tabulate

from .published import published


def make_check(key: str, value: float, low: float, high: float, regime: dict, note: str = "") -> dict:
    """A measured value judged against the published value ``key`` (status as in the module docstring).

    Args:
        key: a key of the published table (:func:`~.published.published`).
        value: the measured value, in the units of the published quantity (a non-finite value fails).
        low, high: its 95 % interval (bootstrap); +-inf where unbounded.
        regime: where it was measured (system, dim, alpha, N, packings, fit window, rules, ...).
        note: free text (fit method, side results).
    Returns: dict with key, quantity, measured, ci95 [low, high] (None where not finite),
        ci_halfwidth, published, published_error, citation, status_of_published_value, tolerance,
        tolerance_reason, deviation (measured - published), status, passed, regime and note.
    """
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


def _fmt(v) -> str:
    return "unbounded" if v is None else f"{v:.4g}"


def check_rows(checks: list[dict]) -> list[dict]:
    """One flat row per check for tables: what is checked, where, measured vs published, status.

    Args: checks, records of :func:`make_check`.  Returns: list of {column: text}.  A row of a
    diagnostic over several checks (``ci_cost_slope``) names the check it belongs to.
    """
    rows = []
    for c in checks:
        reg = c["regime"]
        pub = f"{c['published']:.4g}" + (f" ± {c['published_error']:.3g}" if c["published_error"] is not None else "")
        rows.append({"check": c["key"] + (f" ({reg['check']})" if reg.get("check") else ""),
                     "system": f"{reg.get('system', '')} alpha={reg.get('alpha', '')}",
                     "measured [95% CI]": f"{_fmt(c['measured'])} [{_fmt(c['ci95'][0])}, {_fmt(c['ci95'][1])}]",
                     "published": pub, "tolerance": f"±{c['tolerance']:.3g}", "status": c["status"],
                     "source": c["citation"], "note": c["note"]})
    return rows


def checks_html(checks: list[dict], figure: str) -> str:
    """The check table as a small HTML page (for ``snakemake --report``); every cell is escaped.

    Args:
        checks: records of :func:`make_check`.
        figure: the figure name, for the heading.
    Returns: the HTML text.
    """
    rows = check_rows(checks)
    table = tabulate(rows, headers="keys", tablefmt="html") if rows else "<p>no checks</p>"
    return f"<html><body><h2>{html.escape(figure)}: checks</h2>{table}</body></html>"
