"""The workflow configuration: strict schema (misspelt keys rejected with a message naming them),
cross-field rules at parse time, and the quick/paper plans living side by side."""
import copy
import re
from pathlib import Path

import pytest
import yaml
from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from jamrepro.pipeline import plan

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = str(ROOT / "config" / "schema.yaml")


def _load(scale):
    return yaml.safe_load((ROOT / "config" / f"{scale}.yaml").read_text())


@pytest.mark.parametrize("scale", ["quick", "paper"])
def test_shipped_configs_pass(scale):
    cfg = _load(scale)
    validate(copy.deepcopy(cfg), SCHEMA)
    plan.check_config(cfg)


def _renamed(cfg, path, new):
    """cfg with the key at ``path`` (a tuple) renamed to ``new``."""
    cfg = copy.deepcopy(cfg)
    d = cfg
    for k in path[:-1]:
        d = d[k]
    d[new] = d.pop(path[-1])
    return cfg


@pytest.mark.parametrize("path,typo", [(("dz_sqrt",), "dz_sqtr"), (("dz_sqrt", "alphas"), "alpha"),
                                       (("moduli", "max_dphi"), "max_dphy"), (("tol",), "tolerance"),
                                       (("systems", "2d-bi", "dim"), "dimension"),
                                       (("accuracy_cost", "dz", "tols"), "tol")])
def test_misspelt_keys_are_rejected_by_name(path, typo):
    cfg = _renamed(_load("quick"), path, typo)
    where = ".".join(path[:-1] + (typo,))
    with pytest.raises(ValueError, match=rf"^config: unknown key {re.escape(where)}; did you mean '{path[-1]}'\?$"):
        plan.unknown_keys(cfg, yaml.safe_load(Path(SCHEMA).read_text()))
    with pytest.raises(WorkflowError):            # and the schema itself refuses it too
        validate(cfg, SCHEMA)


@pytest.mark.parametrize("edit,match", [
    (lambda c: c["moduli"]["systems"].update({"3d-bi": {"n": 64, "packings": 4}}), "'3d-bi', which is not defined"),
    (lambda c: c["gr_divergence"]["systems"]["2d-bi"].update(h_min=0.1), "h_min must be < h_max"),
    (lambda c: c["dos"].update(omega_range=[10.0, 1.0]), "dos.omega_range must increase"),
    (lambda c: c["accuracy_cost"]["dz"].update(sizes=[256, 128]), "accuracy_cost.dz.sizes must increase"),
    (lambda c: c["dz_sqrt"].update(delta_phi=[1e-3, 1e-3, 1e-2, 1e-1]), "dz_sqrt.delta_phi repeats"),
    (lambda c: c["accuracy_cost"]["moduli"].update(alpha=3.0), "accuracy_cost.moduli must name"),
    (lambda c: c["moduli"]["relaxed"].update(system="3d-bi"), "moduli.relaxed.system names system '3d-bi'"),
    (lambda c: c["moduli"]["relaxed"].update(pressure=[1e-3, 1e-4, 1e-2, 1e-1]), "moduli.relaxed.pressure must increase"),
    (lambda c: c["moduli"]["relaxed"]["collapse"].update(alpha=1.5), "collapse.alpha 1.5 must be one of"),
    (lambda c: c["friction"].update(mu=[0.1, 1.0, 10.0]), "friction.mu must hold 0"),
    (lambda c: c["friction_snapshot"].update(mu=3.0), "friction_snapshot.mu = 3.0 must be one of friction.mu"),
    (lambda c: c["friction"].update(pressure=[1e-3, 1e-4, 1e-2]), "friction.pressure must increase"),
    (lambda c: c["friction"]["slow"].update(mu=[0.2]), "friction.slow.mu must lie in friction.mu"),
    (lambda c: c["friction"]["slow"].update(packings=100), "friction.slow.packings"),
])
def test_cross_field_rules_fail_at_parse_time(edit, match):
    cfg = _load("quick")
    edit(cfg)
    with pytest.raises(ValueError, match=match):
        plan.check_config(cfg)


def test_quick_and_paper_never_share_a_file():
    """The same (system, alpha, N, seeds) chunk of the two scales has two paths (their ladders
    differ), and so has every record and merged file."""
    q, p = _load("quick"), _load("paper")
    assert plan.chunks(q, "dphi", "2d-bi", 2.0, 256, 16) != plan.chunks(p, "dphi", "2d-bi", 2.0, 256, 16)
    assert plan.ladder(q, "2d-bi", 2.0, 256) != plan.ladder(p, "2d-bi", 2.0, 256)
    files = lambda c: {r.path for g in plan.groups(c).values() for r in g.values()} | {  # noqa: E731
        plan.benchmark_path(c, r, j) for f in plan.FIGURES for r, j in plan.figure_jobs(c, f)} | {
        ch.path for f in plan.FIGURES for ch in plan.figure_chunks(c, f)}
    fq, fp = files(q), files(p)
    assert fq and fp and not fq & fp
    assert all(f.startswith("results/quick/") for f in fq) and all(f.startswith("results/paper/") for f in fp)


def test_a_users_configfile_replaces_the_default_whole(tmp_path):
    """--configfile with the 3D system removed: no 3D job is planned (a merge over quick.yaml would
    keep them), and everything lands under the config's own scale folder."""
    import subprocess
    import sys
    cfg = _load("quick")
    cfg["scale"] = "mine"
    del cfg["systems"]["3d-mono"]
    del cfg["phic_width"]["packings"]["3d-mono"]
    for fig in ("dz_sqrt", "gr_divergence"):
        del cfg[fig]["systems"]["3d-mono"]
    cfg["dos"]["systems"] = {"2d-bi": {"n": 64, "packings": 4}}
    path = tmp_path / "mine.yaml"
    path.write_text(yaml.safe_dump(cfg))
    run = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--cores", "1", "--configfile", str(path)],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    out = run.stdout + run.stderr
    assert "results/mine/ensembles/phic/ohern/2d-bi" in out and "3d-mono" not in out and "results/quick" not in out


def test_rule_logs_carry_the_traceback(tmp_path):
    import logging
    import sys
    from types import SimpleNamespace

    from jamrepro.pipeline.common import setup_logging
    log = tmp_path / "rule.log"
    hook = sys.excepthook
    try:
        setup_logging(SimpleNamespace(log=[str(log)], rule="dz_sqrt_data"))
        try:
            raise KeyError("delta_phi")
        except KeyError:
            kind, value, tb = sys.exc_info()
        sys.excepthook(kind, value, tb)          # what Python calls for an uncaught exception
    finally:
        sys.excepthook = hook
        logging.shutdown()
    text = log.read_text()
    assert "rule dz_sqrt_data failed" in text and "Traceback" in text and "KeyError: 'delta_phi'" in text


def test_job_seconds_does_not_trust_snakemakes_sampled_cpu_time(tmp_path):
    """Snakemake samples cpu_time (every 30 s after the first 15 s): a single-threaded job's cost
    is its wall time when that is larger, and its wall time when cpu_time is NA."""
    import pandas as pd
    f = tmp_path / "job.tsv"
    pd.DataFrame({"s": [34.27], "h:m:s": ["0:00:34"], "max_rss": [231.8], "cpu_time": [15.18]}).to_csv(f, sep="\t", index=False)
    assert plan.job_seconds(f) == 34.27
    pd.DataFrame({"s": [0.4], "max_rss": [100.0], "cpu_time": ["NA"]}).to_csv(f, sep="\t", index=False)
    assert plan.job_seconds(f) == 0.4
    assert plan.job_seconds(pd.DataFrame({"s": [2.0], "cpu_time": [3.5]})) == 3.5


def test_relaxed_cell_ensembles_are_planned_once_and_shared():
    """The relaxed-cell ("prelax") ladders: the union of the pressures the moduli and p_alpha figures
    ask of one (system, alpha, N); the Hertzian N of p_alpha is the moduli one (the same chunks)."""
    cfg = _load("quick")
    rel, pa = cfg["moduli"]["relaxed"], cfg["p_alpha"]["relaxed"]
    assert plan.pressures(cfg, "2d-bi", 2.5, rel["n"]) == sorted(set(rel["pressure"]) | set(pa["pressure"]))
    assert plan.pressures(cfg, "2d-bi", 2.0, 64) == sorted(rel["pressure"])      # a collapse size
    assert plan.pressures(cfg, "2d-bi", 2.5, 64) == []                           # no collapse at alpha = 5/2
    assert plan.pressures(cfg, "3d-mono", 2.0, 256) == []
    groups = plan.groups(cfg)
    mod = {k: r for k, r in groups["moduli"].items() if r.kind == "prelax"}
    assert set(mod) == {f"relaxed|2d-bi|2|{n}" for n in rel["collapse"]["packings"]} | {f"relaxed|2d-bi|2.5|{rel['n']}"}
    (p_ref,) = [r for r in groups["p_alpha"].values() if r.kind == "prelax"]
    assert p_ref.chunks(cfg) == mod[f"relaxed|2d-bi|2.5|{rel['n']}"].chunks(cfg)
    assert plan.producer("prelax") == "ensemble_prelax"
    assert all(c.rule == "ensemble_prelax" and "/prelax/" in c.path for c in p_ref.chunks(cfg))


def test_frictional_ensembles_are_made_once_shared_and_run_no_frictionless_code():
    """The four friction figures read one merged ensemble per (alpha, mu) (the snapshot's and the
    small-mu ones among friction_zc's); no frictionless figure depends on a friction job and no
    friction figure on a frictionless one (a scene simulates only what it calls for)."""
    cfg = _load("quick")
    groups = plan.groups(cfg)
    zc = {r.path for r in groups["friction_zc"].values()}
    gi = groups["generalized_isostaticity"]
    slow = {k: r for k, r in gi.items() if r.protocol == plan.FRICTION_SLOW_PROTOCOL}
    assert zc == {r.path for k, r in gi.items() if k not in slow}
    # the slow preparation: its own protocol's files, the first seeds of the same ensembles, at its mu only
    assert sorted(r.mu for r in slow.values()) == sorted(cfg["friction"]["slow"]["mu"])
    for r in slow.values():
        assert f"/{plan.FRICTION_SLOW_PROTOCOL}/" in r.path and r.packings >= cfg["friction"]["slow"]["packings"]
        assert plan.friction_compression(cfg, r.protocol)["max_step"] < plan.friction_compression(
            cfg, plan.FRICTION_PROTOCOL)["max_step"]
    with pytest.raises(ValueError, match="protocol must be"):
        plan.friction_compression(cfg, "ohern")
    assert zc < {r.path for r in groups["friction_scaling"].values()}
    assert {r.path for r in groups["friction_snapshot"].values()} <= zc
    assert len(zc) == len(cfg["friction"]["mu"])
    for fig in plan.FIGURES:
        rules = {rule for rule, _ in plan.figure_jobs(cfg, fig)}
        friction_rules = {"friction_compression", "merge_friction_ensemble"}
        if fig in plan.FRICTION_FIGURES:
            assert rules - {f"{fig}_data"} <= friction_rules, (fig, rules)
        else:
            assert not rules & friction_rules, fig
    (c,) = [c for c in plan.figure_chunks(cfg, "friction_snapshot")][:1]
    assert c.rule == "friction_compression" and "_m10_a2.5_N128_" in c.path and c.mu == 10.0
