"""A check: a measured value with its bootstrap interval against a published value.

The band is published +- tolerance, with the tolerance the published error (or, where the source
gives none, the allowance stated with the entry in :mod:`.published`) combined in quadrature with a
systematic the analysis measured (the spread of the result over its alternative fit windows):
tolerance = sqrt(tol_published^2 + tol_systematic^2); both parts are recorded.

status:
* ``pass``          the whole 95 % interval lies inside the band;
* ``fail``          the whole 95 % interval lies outside it (or the value is not finite);
* ``inconclusive``  the interval straddles an edge of the band, or is unbounded;
* ``report``        kind "report": the value is recorded beside the published one, never judged.

kind (from the published entry): ``published`` (a measured or predicted number of the
literature), ``consistency`` (an identity of the contact law: it can only fail through a bug),
``sanity`` (a geometric necessity), ``diagnostic`` (a property of the method, not of the physics),
``report`` (a model comparison reported, not judged).
"""
from __future__ import annotations

import html
import math

from tabulate import tabulate

from .published import published


def band_status(value: float, low: float, high: float, centre: float, tolerance: float) -> str:
    """Status of an interval [low, high] against the band centre +- tolerance (module docstring).

    Args: value, the estimate; low, high: its 95 % interval (+-inf where unbounded); centre,
    tolerance: the band.  Returns: "pass", "fail" or "inconclusive".
    """
    lo_band, hi_band = centre - tolerance, centre + tolerance
    if not math.isfinite(value) or high < lo_band or low > hi_band:
        return "fail"
    if lo_band <= low and high <= hi_band:
        return "pass"
    return "inconclusive"


def make_check(key: str, value: float, low: float, high: float, regime: dict, note: str = "",
               tol_systematic: float = 0.0, windows: list | None = None) -> dict:
    """A measured value judged against the published value ``key`` (status as in the module docstring).

    Args:
        key: a key of the published table (:func:`~.published.published`).
        value: the measured value, in the units of the published quantity (a non-finite value fails).
        low, high: its 95 % interval (bootstrap); +-inf where unbounded.
        regime: where it was measured (system, dim, alpha, N, packings, fit window, rules, ...).
        note: free text (fit method, side results).
        tol_systematic: the measured systematic (>= 0), e.g. the spread over ``windows``.
        windows: the pre-registered alternative windows and their results ([{...}, ...]), or None.
    Returns: dict with key, kind, quantity, measured, ci95 [low, high] (None where not finite),
        ci_halfwidth, published, published_error, citation, status_of_published_value,
        tol_published, tol_systematic, tolerance, tolerance_reason, windows, windows_used (how many
        count toward the systematic: 0 means none did and tol_systematic is 0 for want of a
        window, not for want of a shift), deviation (measured - published), deviation_over_error
        (None without a published error), status, passed, regime and note.
    """
    pub = published(key)
    if not (math.isfinite(tol_systematic) and tol_systematic >= 0):
        raise ValueError(f"tol_systematic must be finite and >= 0, got {tol_systematic!r}")
    dev = value - pub.value
    half = 0.5 * (high - low)
    tol_pub = pub.error if pub.error is not None else pub.tolerance
    tol = math.hypot(tol_pub, tol_systematic)
    status = "report" if pub.kind == "report" else band_status(value, low, high, pub.value, tol)
    return {"key": key, "kind": pub.kind, "quantity": pub.quantity, "measured": value,
            "ci95": [low if math.isfinite(low) else None, high if math.isfinite(high) else None],
            "ci_halfwidth": half if math.isfinite(half) else None, "published": pub.value, "published_error": pub.error,
            "citation": pub.citation, "status_of_published_value": pub.status,
            "tol_published": tol_pub, "tol_systematic": tol_systematic, "tolerance": tol,
            "tolerance_reason": pub.why, "windows": windows or [],
            "windows_used": sum(bool(w.get("used", False)) for w in windows or []), "deviation": dev,
            "deviation_over_error": dev / pub.error if pub.error else None,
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
                     "published": pub, "tolerance": f"±{c['tolerance']:.3g}", "kind": c.get("kind", ""),
                     "status": c["status"],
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
