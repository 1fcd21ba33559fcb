"""Figure "accuracy_cost": what a check's confidence costs in CPU time.

For three checks (Delta z exponent, phi_c width exponent Omega, Hertzian shear-modulus exponent)
the check is re-measured on subsets of the workflow's own ensembles while one knob is turned at a
time: packings per point, N (or the largest N), the smallest Delta phi reached, and the force
tolerance of the compressions.  Each point records the 95 % half-width, the deviation from the
published value and the CPU seconds its packings cost, taken from the workflow's ``benchmark:``
records (chunk CPU time per packing; a Delta phi ladder's CPU is split over its targets in
proportion to the per-packing wall times stored in the ensemble).  With more packings the
half-width should fall as cost^(-1/2); the check below fits that slope.

The paper-scale marks extrapolate the statistical half-width along that line and set it against
the band, the published tolerance alone (``checks``: the band is never widened): the measured
interval combines the half-width h with the systematic s measured at the quick configuration
(the largest shift over the config's alternative windows, :mod:`.windows`), which does not
shrink with more packings, so a check can pass only once |deviation| + sqrt(h^2 + s^2) is below
the band.  Measured at quick N, where the windows hold fewer points and sit nearer the
finite-size crossover, the systematic is an upper estimate at paper N.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from . import dz_sqrt, moduli, phic_width
from .checks import make_check
from .tables import at_targets


SUBSETS = 6       # random subsets averaged per point when fewer packings than the pool are used


def _first_seeds(ds: xr.Dataset, k: int) -> xr.Dataset:
    seeds = np.unique(ds.seed.values)[:k]
    return ds.isel(packing=np.flatnonzero(np.isin(ds.seed.values, seeds))).load()


def _subsets(ds: xr.Dataset, k: int, seed: int) -> list[xr.Dataset]:
    """SUBSETS random sets of k seeds (the whole pool once when k covers it): the half-width of one
    small subset is itself noisy, its mean over subsets is what a user with k packings can expect."""
    pool = np.unique(ds.seed.values)
    if k >= pool.size:
        return [ds.load()]
    rng = np.random.default_rng(seed)
    return [ds.isel(packing=np.flatnonzero(np.isin(ds.seed.values, rng.choice(pool, k, replace=False)))).load()
            for _ in range(SUBSETS)]


def _mean_check(checks: list[dict]) -> dict:
    """Mean measured value, half-width and deviation over subsets (as one check-like record)."""
    hw = [c["ci_halfwidth"] for c in checks if c["ci_halfwidth"] is not None]
    with np.errstate(all="ignore"):
        return dict(checks[0], measured=float(np.nanmean([c["measured"] for c in checks])),
                    deviation=float(np.nanmean([c["deviation"] for c in checks])),
                    ci_halfwidth=float(np.nanmean(hw)) if hw else None,
                    tol_systematic=float(np.nanmean([_window_part(c) for c in checks])))


def _window_part(c: dict) -> float:
    """A check's window systematic, NaN where it is unmeasured (``tol_systematic`` None)."""
    return np.nan if c["tol_systematic"] is None else float(c["tol_systematic"])


def _pick(checks, key, system=None):
    for c in checks:
        if c["key"] == key and (system is None or c["regime"].get("system") == system):
            return c
    raise KeyError(key)


def _point(rows, check, knob, setting, cost, c, quick=False):
    hw = c["ci_halfwidth"] if c["ci_halfwidth"] is not None else np.nan
    rows.append(dict(check=check, knob=knob, setting=float(setting), cost=float(cost), halfwidth=float(hw),
                     deviation=float(c["deviation"]), measured=float(c["measured"]),
                     published=float(c["published"]), systematic=_window_part(c),
                     tol_published=float(c["tol_published"]), quick=int(quick)))


def _power(ns, costs):
    """CPU s per packing = c N^x, least squares in log; returns a function of N and x."""
    x, lc = np.polyfit(np.log(ns), np.log(costs), 1)
    return (lambda n: float(np.exp(lc) * n ** x)), float(x)


def paper_marks(rows: list[dict], cost: dict, paper: dict, settings: dict, phic_sizes: list[int]) -> dict:
    """Extrapolated paper-scale cost of each check and the half-width it should reach there,
    following the statistical line hw ~ cost^(-1/2) from the quick configuration's point.

    Per-packing costs at the paper N come from power laws fitted over the quick sizes (dz and
    moduli: the Delta z ensembles at N = 64..256; phi_c: every phi_c size).  The moduli cost is
    the measured one scaled from N = 256 with the Delta z exponent.

    Args:
        rows: the points of :func:`analyze`, dicts with check, knob, setting, cost (CPU s),
            halfwidth, deviation, measured, published, systematic (the window systematic),
            tol_published and quick (1 at the quick configuration).
        cost: ensemble label -> CPU s per packing, phi_c search included ("dz|N<n>", "phic|<n>",
            "moduli", ...; see ``pipeline.plan.groups``).
        paper: the paper-scale workflow config (``config/paper.yaml``): N and packings per system
            of its dz_sqrt, phic_width and moduli blocks.
        settings: the ``accuracy_cost`` config block (knobs of "dz", "phic", "moduli").
        phic_sizes: the N of the phi_c ensembles.
    Returns: {check key: (paper-scale CPU s of its packings, expected statistical 95 % half-width,
        systematic measured at the quick configuration, band = tol_published)}, plus
        "_exponents": {"dz_cost_vs_N": x, "phic_cost_vs_N": x} of the fits CPU s per packing ~ N^x.
    """
    dzs = settings["dz"]
    dz_cpp, x_dz = _power(dzs["sizes"], [cost[f"dz|N{n}"] for n in dzs["sizes"]])
    ph_n = sorted(phic_sizes)
    ph_cpp, x_ph = _power(ph_n, [cost[f"phic|{n}"] for n in ph_n])
    sysd, sysm = dzs["system"], settings["moduli"]["system"]
    pd_, pm = paper["dz_sqrt"]["systems"][sysd], paper["moduli"]["systems"][sysm]
    out = {"dz_exponent": pd_["packings"] * dz_cpp(pd_["n"]),
           "phic_width_omega": sum(k * ph_cpp(int(n)) for n, k in paper["phic_width"]["packings"][sysd].items()),
           f"moduli_G_exponent_a{float(settings['moduli']['alpha']):g}":
               pm["packings"] * cost["moduli"] * (pm["n"] / 256.0) ** x_dz}
    marks = {}
    for chk, c_p in out.items():
        q = [r for r in rows if r["check"] == chk and r["quick"] and r["knob"] == "packings"][0]
        hw = q["halfwidth"] * (c_p / q["cost"]) ** -0.5
        marks[chk] = (c_p, hw, q["systematic"], float(q["tol_published"]))
    marks["_exponents"] = {"dz_cost_vs_N": x_dz, "phic_cost_vs_N": x_ph}
    return marks


def analyze(ens: dict, cost: dict, share: dict, settings: dict, quick: dict, packings_of, n_boot: int = 300,
            paper: dict | None = None):
    """Each check re-measured on subsets of the ensembles, one knob at a time (module docstring).

    Args:
        ens: label -> ensemble dataset (see ``pipeline.plan.groups``: "dz|N<n>", "dz|tol<t>",
            "phic|<n>", "moduli").
        cost: label -> CPU s per packing (its phi_c search included); "<label>|phic": the phi_c
            search's part alone.
        share: label -> {Delta phi: fraction of the ladder's CPU} (Delta phi ensembles only).
        settings: the ``accuracy_cost`` config block: the knob settings of "dz", "phic", "moduli".
        quick: the quick configuration's settings of each knob: "dz_settings" (its dz_sqrt block),
            "dz_packings", "dz_n", "tol", "moduli_settings" (its moduli block), "moduli_packings".
        packings_of: ``packings_of(ds, t)`` -> the jammed, converged [(seed, Packing), ...] at
            Delta phi t.
        n_boot: bootstrap replicas of every re-measured check.
        paper: the paper-scale config; when given, :func:`paper_marks` are added to the dataset.
    Returns: (dataset along ``point``: cost (s), halfwidth, deviation, measured, published, setting,
        quick, with coords check and knob, plus the fitted ci_cost_slope_<check> scalars (1);
        list of ci_cost_slope checks, one per check).
    """
    rows = []
    dzs = settings["dz"]
    system, alpha = dzs["system"], float(dzs["alpha"])
    dz_set = quick["dz_settings"]

    def dz_check(ds, min_dphi_n2=dz_set["min_dphi_n2"]):
        ds = ds.isel(packing=np.flatnonzero(at_targets(ds, dz_set["delta_phi"])))
        _, cs = dz_sqrt.analyze({(system, alpha): ds}, float(min_dphi_n2), float(dz_set["max_dphi"]), n_boot,
                                dz_set["alternative_windows"])
        return _pick(cs, "dz_exponent")

    base = ens[f"dz|N{dzs['n']}"]
    lab = f"dz|N{dzs['n']}"
    for k in dzs["packings"]:
        _point(rows, "dz_exponent", "packings", k, k * cost[lab],
               _mean_check([dz_check(sub) for sub in _subsets(base, k, seed=k)]), quick=k == quick["dz_packings"])
    for n in dzs["sizes"]:
        lab_n = f"dz|N{n}"
        k = dzs["size_packings"]
        _point(rows, "dz_exponent", "N", n, k * cost[lab_n], dz_check(_first_seeds(ens[lab_n], k)),
               quick=n == quick["dz_n"] and k == quick["dz_packings"])
    k = dzs["packings"][-1]
    sub = _first_seeds(base, k)
    phic_pp = cost[f"{lab}|phic"]
    for m in dzs["min_delta_phi"]:
        kept = sub.where(sub.delta_phi_target >= m * (1 - 1e-9), drop=True)
        frac = sum(v for t, v in share[lab].items() if t >= m * (1 - 1e-9) and t in dz_set["delta_phi"])
        c = dz_check(kept, min_dphi_n2=0.0) if m >= dz_set["min_dphi_n2"] / dzs["n"] ** 2 else dz_check(kept)
        _point(rows, "dz_exponent", "smallest_delta_phi", m, k * (phic_pp + (cost[lab] - phic_pp) * frac), c)
    for t in dzs["tols"]:
        lab_t = f"dz|tol{t:.0e}"
        k_t = dzs["tol_packings"]
        _point(rows, "dz_exponent", "force_tolerance", t, k_t * cost[lab_t], dz_check(_first_seeds(ens[lab_t], k_t)))
    _point(rows, "dz_exponent", "force_tolerance", quick["tol"], dzs["tol_packings"] * cost[lab],
           dz_check(_first_seeds(base, dzs["tol_packings"])))

    ph = settings["phic"]
    by_n = {ds.sizes["particle"]: ds for label, ds in ens.items() if label.startswith("phic|")}
    for f in ph["fractions"]:
        ks = {n: max(4, int(round(f * np.unique(ds.seed.values).size))) for n, ds in by_n.items()}
        draws = {n: _subsets(ds, ks[n], seed=n + int(1000 * f)) for n, ds in by_n.items()}
        n_min = quick["phic_settings"]["n_min"]
        cs = [_pick(phic_width.analyze({ph["system"]: {n: draws[n][r % len(draws[n])] for n in by_n}}, n_boot,
                                       n_min=n_min, width_only=True,
                                       alternatives=quick["phic_settings"]["alternative_windows"])[1],
                    "phic_width_omega") for r in range(max(len(v) for v in draws.values()))]
        _point(rows, "phic_width_omega", "packings", f, sum(ks[n] * cost[f"phic|{n}"] for n in by_n),
               _mean_check(cs), quick=f == 1.0)
    for n_max in ph["n_max"]:
        subs = {n: ds.load() for n, ds in by_n.items() if n <= n_max}
        c = _pick(phic_width.analyze({ph["system"]: subs}, n_boot, n_min=quick["phic_settings"]["n_min"],
                                     width_only=True, alternatives=quick["phic_settings"]["alternative_windows"])[1],
                  "phic_width_omega")
        _point(rows, "phic_width_omega", "N", n_max,
               sum(np.unique(s.seed.values).size * cost[f"phic|{n}"] for n, s in subs.items()), c,
               quick=n_max == max(by_n))

    ms = settings["moduli"]
    mod_set = quick["moduli_settings"]
    mds = ens["moduli"]
    key = f"moduli_G_exponent_a{float(ms['alpha']):g}"
    # read each packing and solve its linear response once; subsets select from these
    pool = {float(t): packings_of(mds, t) for t in mod_set["delta_phi"]}
    solved = {}

    def cached(p):
        if id(p) not in solved:             # ``pool`` keeps every packing alive, so ids stay unique
            solved[id(p)] = moduli.per_packing(p)
        return solved[id(p)]

    for k in ms["packings"]:
        cs = []
        for sub in _subsets(mds, k, seed=k):
            keep = set(np.unique(sub.seed.values))
            packs = {(ms["system"], float(ms["alpha"])): {t: [(s, p) for s, p in lst if s in keep]
                                                          for t, lst in pool.items()}}
            cs.append(_pick(moduli.analyze(packs, float(mod_set["min_dphi_n2"]), float(mod_set["max_dphi"]),
                                           float(mod_set["affine_max_dphi"]), n_boot, observable=cached,
                                           alternatives=mod_set["alternative_windows"])[1], key))
        _point(rows, key, "packings", k, k * cost["moduli"], _mean_check(cs), quick=k == quick["moduli_packings"])

    data = xr.Dataset(
        {"cost": (("point",), [r["cost"] for r in rows], {"long_name": "CPU time of the packings used", "units": "s"}),
         "halfwidth": (("point",), [r["halfwidth"] for r in rows],
                       {"long_name": "half-width of the 95 % bootstrap interval", "units": "1"}),
         "deviation": (("point",), [r["deviation"] for r in rows],
                       {"long_name": "measured minus published", "units": "1"}),
         "measured": (("point",), [r["measured"] for r in rows], {"long_name": "measured value", "units": "1"}),
         "published": (("point",), [r["published"] for r in rows], {"long_name": "published value", "units": "1"}),
         "systematic": (("point",), [r["systematic"] for r in rows],
                        {"long_name": "largest shift over the alternative fit windows", "units": "1"}),
         "setting": (("point",), [r["setting"] for r in rows], {"long_name": "knob setting", "units": "1"}),
         "quick": (("point",), [r["quick"] for r in rows],
                   {"long_name": "1 where the knob sits at the quick configuration", "units": "1"})},
        coords={"check": (("point",), [r["check"] for r in rows]), "knob": (("point",), [r["knob"] for r in rows])})
    if paper is not None:
        marks = paper_marks(rows, cost, paper, settings, list(by_n))
        names = [k for k in marks if not k.startswith("_")]
        data = data.assign_coords(check_name=names)
        data["paper_cost"] = (("check_name",), [marks[k][0] for k in names],
                              {"long_name": "paper-scale CPU s of the check's packings, extrapolated in N", "units": "s"})
        data["paper_halfwidth"] = (("check_name",), [marks[k][1] for k in names],
                                   {"long_name": "half-width expected at paper scale (statistical line from quick)",
                                    "units": "1"})
        data["paper_systematic"] = (("check_name",), [marks[k][2] for k in names],
                                    {"long_name": "window systematic measured at the quick configuration",
                                     "units": "1"})
        data["paper_band"] = (("check_name",), [marks[k][3] for k in names],
                              {"long_name": "tolerance band: the published tolerance (the measured interval "
                                            "adds the systematic in quadrature to the half-width)", "units": "1"})
        data.attrs["paper_cost_exponents"] = str(marks["_exponents"])
    # statistics: half-width against cost along each check's packings knob
    checks = []
    for chk in dict.fromkeys(r["check"] for r in rows):
        sel = [r for r in rows if r["check"] == chk and r["knob"] == "packings"]
        x, y = np.log([r["cost"] for r in sel]), np.log([r["halfwidth"] for r in sel])
        (b, _), cov = np.polyfit(x, y, 1, cov=True)
        se = float(np.sqrt(cov[0, 0]))
        regime = {"system": settings["dz"]["system"] if chk == "dz_exponent" else settings["phic"]["system"],
                  "check": chk, "settings": [r["setting"] for r in sel],
                  "fit": "log half-width against log CPU s, least squares; interval slope +- 2 standard errors",
                  "subsets": f"mean over {SUBSETS} random subsets below the full pool"}
        checks.append(make_check("ci_cost_slope", float(b), float(b - 2 * se), float(b + 2 * se), regime,
                                 f"{chk}: 95 % half-width against the CPU seconds of its packings"))
        data[f"ci_cost_slope_{chk}"] = ((), b, {"long_name": f"slope of log half-width against log cost, {chk}",
                                               "units": "1"})
    return data, checks
