"""A check: a measured value with its 95 % interval against a published value.

The band is the published value +- the published error (or, where the source gives none, the
allowance stated with the entry in :mod:`.published`): ``tolerance`` = ``tol_published``, never
widened.  The measured interval carries every uncertainty measured: the statistical 95 %
interval [low, high] (``ci95_stat``, bootstrap) combined, on each side, in quadrature with the
systematic s (``systematic``: its parts, the spread over pre-registered windows, selection rules
and estimators, combined in quadrature),

    ci95 = [value - sqrt((value - low)^2 + s^2),  value + sqrt((high - value)^2 + s^2)]

(with [low, high] kept whole where the estimate lies outside its bootstrap interval).  A part
that could not be measured (NaN: an alternative selection or estimator that gave no finite
estimate) is listed in ``systematic["unmeasured"]`` and leaves ``ci95`` unbounded: a shift not
measured is not a shift of zero.

status (of ``ci95``, the combined interval):
* ``pass``          it lies wholly inside the band;
* ``fail``          it lies wholly outside it (or the value is not finite);
* ``inconclusive``  it straddles an edge of the band, or is unbounded;
* ``report``        kind "report": the value is recorded beside the published one, never judged.

kind (from the published entry): ``published`` (a measured or predicted number of the
literature: the only kind that counts as a confirmation of physics), ``consistency`` (an
identity of the contact law: it can only fail through a bug), ``sanity`` (a geometric
necessity), ``identity`` (holds by construction of the method: a bug detector), ``diagnostic``
(a property of the method, not of the physics), ``report`` (a model comparison reported, not
judged).
"""
from __future__ import annotations

import html
import math

import numpy as np

from tabulate import tabulate

from .published import KINDS, published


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


def combined_interval(value: float, low: float, high: float, systematic: float) -> tuple[float, float]:
    """The statistical interval [low, high] widened on each side by the systematic in quadrature
    (module docstring): each end moves out by sqrt(a^2 + s^2) - a, a its distance from the value
    (0 where the value lies beyond it: a bootstrap interval need not hold its estimate, and then
    that end moves by s); an unbounded side stays unbounded, and s = 0 leaves [low, high].

    Args: value, the estimate; low, high, its statistical 95 % interval; systematic, s >= 0.
    """
    a, b = max(value - low, 0.0), max(high - value, 0.0)
    lo = low - (math.hypot(a, systematic) - a) if math.isfinite(low) else low
    hi = high + (math.hypot(b, systematic) - b) if math.isfinite(high) else high
    return lo, hi


def largest_shift(estimate, alternatives) -> np.ndarray:
    """A systematic as the largest |alternative - estimate| over the estimates of the other selection
    rules or estimators; NaN (unmeasured: :func:`make_check` then leaves the interval unbounded)
    where a rule gave no finite estimate but the seed-complete one is finite, 0 where the estimate
    itself is not finite (the check fails on that).

    Args: estimate, the seed-complete estimates (any shape); alternatives, the same estimates under
    each alternative (None for one that does not apply, e.g. no re-jam was run).
    Returns: (shape of estimate) >= 0 or NaN.
    """
    est = np.asarray(estimate, float)
    out = np.zeros_like(est)
    for alt in alternatives:
        if alt is None:
            continue
        a = np.asarray(alt, float)
        with np.errstate(invalid="ignore"):
            out = np.where(np.isfinite(a), np.maximum(out, np.abs(a - est)), np.nan)   # NaN stays NaN
    return np.where(np.isfinite(est), out, 0.0)


MIN_FIT_POINTS = 3


def few_points_reason(points: int) -> str:
    """The report reason of a power-law fit through fewer than :data:`MIN_FIT_POINTS` points ("" if
    enough): a straight line through two points has no residual, so it cannot test the law."""
    return "" if points >= MIN_FIT_POINTS else (
        f"{points} point(s) in the fit window: a log-log line through fewer than {MIN_FIT_POINTS} points has no "
        "residual and cannot test the power law (reported, not judged)")


def check_packings(regime: dict) -> float | None:
    """The packings a check scales with: ``regime["packings"]`` (summed where it is a list per size),
    else ``regime["packings_per_mu"]`` (frictional checks: seeds per friction coefficient); None."""
    n = regime.get("packings", regime.get("packings_per_mu"))
    if isinstance(n, (list, tuple)):
        return float(sum(n))
    return float(n) if isinstance(n, (int, float)) else None


def packings_to_decide(value: float, half: float | None, systematic: float, centre: float, tolerance: float,
                       packings: float | None) -> tuple[float | None, str]:
    """Packings after which the measured interval would lie wholly inside or wholly outside the band,
    if the central value stayed put and the statistical half-width fell as packings^(-1/2).

    Decided inside when |value - centre| + sqrt(h^2 + s^2) <= tolerance, outside when
    |value - centre| - sqrt(h^2 + s^2) > tolerance; so the half-width must fall to
    h* = sqrt((tolerance - |dev|)^2 - s^2) (or with |dev| - tolerance), and packings * (h / h*)^2
    are needed (fewer than today's where the check is decided already).

    Args: value, the estimate; half, its statistical 95 % half-width (None: unbounded); systematic,
    s; centre, tolerance: the band; packings, the check's packings (None: not recorded).
    Returns: (packings, or inf where the systematic alone straddles an edge, or None where nothing
    is recorded to scale; the reason in words).
    """
    if packings is None or half is None or not math.isfinite(value) or not packings > 0:
        return None, "no packing count or no finite interval to scale"
    dev = abs(value - centre)
    room = max(tolerance - dev, dev - tolerance)
    if not math.isfinite(systematic):
        return math.inf, "a systematic is unmeasured: more packings cannot decide it"
    if room <= systematic:
        return math.inf, "the systematic alone straddles an edge of the band: more packings cannot decide it"
    target = math.sqrt(room * room - systematic * systematic)
    if half <= 0:
        return float(packings), "no statistical spread"
    side = "inside" if dev < tolerance else "outside"
    return float(packings) * (half / target) ** 2, f"half-width {half:.3g} -> {target:.3g} ({side} the band)"


def make_check(key: str, value: float, low: float, high: float, regime: dict, note: str = "",
               tol_systematic: float = 0.0, windows: list | None = None,
               systematic: dict | None = None, report_reason: str = "") -> dict:
    """A measured value judged against the published value ``key`` (status as in the module docstring).

    Args:
        key: a key of the published table (:func:`~.published.published`).
        value: the measured value, in the units of the published quantity (a non-finite value fails).
        low, high: its statistical 95 % interval (bootstrap); +-inf where unbounded.
        regime: where it was measured (system, dim, alpha, N, packings, fit window, rules, ...).
        note: free text (fit method, side results).
        tol_systematic: the window systematic (>= 0), the spread over ``windows`` (NaN: a window
            that counts gave no finite estimate, unmeasured as below).
        windows: the pre-registered alternative windows and their results ([{...}, ...]), or None.
        systematic: further measured systematics by name ({"selection": s, "estimator": s}, each
            finite and >= 0, or NaN where the alternative gave no finite estimate: unmeasured, and
            the combined interval is then unbounded), combined in quadrature with the window part.
        report_reason: where set, the measurement cannot test the published value as it stands (e.g.
            a slope through two points cannot test a power law): status "report" with this reason
            in ``report_reason``, whatever the kind.
    Returns: dict with key, kind, quantity, measured, ci95_stat [low, high], ci95 (combined, as the
        module docstring; None where not finite), ci_halfwidth (statistical), systematic
        {"total": s, "parts": {name: s}, "unmeasured": [name, ...]}, published, published_error, citation,
        status_of_published_value, tol_published and tolerance (both the band half-width),
        tol_systematic (the window part, kept for readers of that name), tolerance_reason,
        windows, windows_used (how many count toward the window part: 0 means none did and it
        is 0 for want of a window, not for want of a shift), deviation (measured - published),
        deviation_over_error (None without a published error), status, passed, regime and note;
        for kind "published", packings_to_decide and its reason (:func:`packings_to_decide`, from
        :func:`check_packings` of the regime).
    """
    pub = published(key)
    parts = {"windows": tol_systematic, **(systematic or {})}
    unmeasured = [name for name, s_ in parts.items() if isinstance(s_, float) and math.isnan(s_)]
    for name, s_ in parts.items():
        if name not in unmeasured and not (isinstance(s_, (int, float)) and math.isfinite(s_) and s_ >= 0):
            arg = "tol_systematic" if name == "windows" else f"systematic[{name!r}]"
            raise ValueError(f"{arg} must be finite and >= 0 (or NaN: unmeasured), got {s_!r}")
    total = math.inf if unmeasured else math.sqrt(sum(s_ * s_ for s_ in parts.values()))
    dev = value - pub.value
    half = 0.5 * (high - low)
    tol_pub = pub.error if pub.error is not None else pub.tolerance
    lo_c, hi_c = combined_interval(value, low, high, total) if math.isfinite(value) else (low, high)
    status = "report" if pub.kind == "report" or report_reason else \
        band_status(value, lo_c, hi_c, pub.value, tol_pub)

    def bounded(v):
        return v if math.isfinite(v) else None
    decide = packings_to_decide(value, half if math.isfinite(half) else None, total, pub.value, tol_pub,
                                check_packings(regime)) \
        if pub.kind == "published" and not report_reason else \
        (None, report_reason or f"kind {pub.kind}: not a comparison with the literature")
    return {"key": key, "kind": pub.kind, "quantity": pub.quantity, "measured": value,
            "ci95_stat": [bounded(low), bounded(high)], "ci95": [bounded(lo_c), bounded(hi_c)],
            "ci_halfwidth": half if math.isfinite(half) else None,
            "systematic": {"total": bounded(total),
                           "parts": {k: (None if k in unmeasured else float(v)) for k, v in parts.items()},
                           "unmeasured": unmeasured},
            "published": pub.value, "published_error": pub.error,
            "citation": pub.citation, "status_of_published_value": pub.status,
            "tol_published": tol_pub, "tol_systematic": None if "windows" in unmeasured else tol_systematic,
            "tolerance": tol_pub,
            "tolerance_reason": pub.why, "windows": windows or [],
            "windows_used": sum(bool(w.get("used", False)) for w in windows or []), "deviation": dev,
            "deviation_over_error": dev / pub.error if pub.error else None,
            "status": status, "passed": status == "pass", "report_reason": report_reason, "regime": regime,
            "note": note,
            "packings_to_decide": decide[0], "packings_to_decide_reason": decide[1]}


STATUSES = ("pass", "fail", "inconclusive", "report")


def status_counts(checks: list[dict]) -> dict[str, dict[str, int]]:
    """How many checks of each kind have each status: {kind: {status: n}} (kinds and statuses in
    the order of ``published.KINDS`` and :data:`STATUSES`, absent ones left out).

    Args: checks, records of :func:`make_check`.
    """
    out: dict[str, dict[str, int]] = {}
    for c in checks:
        out.setdefault(c["kind"], dict.fromkeys(STATUSES, 0))[c["status"]] += 1
    return {k: {s_: n for s_, n in out[k].items() if n} for k in KINDS if k in out}


def counts_text(counts: dict[str, dict[str, int]]) -> str:
    """'published 3 pass / 1 fail / 4 inconclusive; identity 2 pass' of :func:`status_counts`."""
    return "; ".join(f"{k} " + " / ".join(f"{n} {s_}" for s_, n in v.items()) for k, v in counts.items())


def _fmt(v) -> str:
    return "unbounded" if v is None else f"{v:.4g}"


def _to_decide(c: dict) -> str:
    """'3.2e+03 packings, 1.1e+04 CPU s' (or 'never': the systematic straddles an edge; '' unrecorded)."""
    n = c.get("packings_to_decide")
    if n is None:
        return ""
    if math.isinf(n):
        return "never (systematic)"
    cpu = c.get("cpu_s_to_decide")
    return f"{n:.2g} packings" + (f", {cpu:.2g} CPU s" if cpu is not None else "")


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
                     "measured [95% CI, stat + sys]": f"{_fmt(c['measured'])} [{_fmt(c['ci95'][0])}, "
                                                      f"{_fmt(c['ci95'][1])}]",
                     "systematic": "unmeasured: " + ", ".join(c["systematic"]["unmeasured"])
                                   if c["systematic"].get("unmeasured") else f"{c['systematic']['total']:.2g}",
                     "published": pub, "band": f"±{c['tolerance']:.3g}", "kind": c.get("kind", ""),
                     "status": c["status"], "to decide": _to_decide(c),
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
