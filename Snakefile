# jamrepro: one rule per review figure (van Hecke, JPCM 22, 033101 (2010)).
#   snakemake --cores 2                               quick scale (default)
#   snakemake --cores 2 --config scale=paper          paper scale (or --configfile config/paper.yaml)
#   snakemake --report report.html                    figures and check tables
# Ensembles are made once, in canonical seed chunks, and shared by every figure that needs them.
import dataclasses
import json

import yaml
from snakemake.utils import validate

from jamrepro.pipeline import plan

# config files live beside the Snakefile, so `--directory` elsewhere still finds them.  A user's
# --configfile replaces the default one whole (it can remove systems and sizes, not only add them);
# without one, `--config scale=paper` picks config/paper.yaml, also whole.
if not workflow.overwrite_configfiles:
    configfile: f"{workflow.basedir}/config/{config.get('scale', 'quick')}.yaml"
with open(f"{workflow.basedir}/config/schema.yaml") as _fh:
    plan.unknown_keys(config, yaml.safe_load(_fh))       # a misspelt key: one line naming it
validate(config, f"{workflow.basedir}/config/schema.yaml")
plan.check_config(config)

with open(f"{workflow.basedir}/config/paper.yaml") as _fh:
    PAPER = yaml.safe_load(_fh)          # accuracy_cost marks the paper configuration on its curves

FIGURES = plan.FIGURES
SYSTEMS = config["systems"]
GROUPS = plan.groups(config)
R = plan.root(config)       # results/<scale>: quick and paper results live side by side
FIG = f"figures/{config['scale']}"

wildcard_constraints:
    system="[a-z0-9]+-[a-z]+",
    alpha="[0-9.]+",
    n="[0-9]+",
    seed0="[0-9]+",
    seed1="[0-9]+",
    tol="[0-9.e+-]+",
    kind="phic|dphi|dphi-tol[0-9.e+-]+|prelax|ellipse-phic|ellipse-pressure",
    mu="[0-9.e+-]+|inf",
    eps="[0-9.]+",
    proto="[a-z0-9_.]+",
    fproto="frictional_compression|frictional_compression_slow",
    p="[0-9]+",


def figure_deps(fig):
    """Benchmark job names of every job a figure's data depends on (for the cost table)."""
    return [job for _, job in plan.figure_jobs(config, fig)]


ALL_JOBS = sorted({rj for f in FIGURES for rj in plan.figure_jobs(config, f)})


localrules: all, phic_width, phic_protocols, dz_sqrt, gr_divergence, dos, moduli, p_alpha, accuracy_cost, ellipse_z_phi,
    ellipse_bands, friction_zc, generalized_isostaticity, friction_scaling, friction_snapshot, summary


rule all:
    input:
        expand(f"{FIG}/{{fig}}.{{ext}}", fig=FIGURES, ext=["pdf", "png"]),
        f"{R}/summary.nc",


rule ensemble_phic:
    """Random (T = infinity) starts brought to their own phi_c by the named protocol (O'Hern 2003 by default)."""
    output: f"{R}/ensembles/phic/{{proto}}/{{system}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.nc"
    params:
        n=lambda w: int(w.n), alpha=lambda w: float(w.alpha), seed0=lambda w: int(w.seed0),
        seed1=lambda w: int(w.seed1), dim=lambda w: SYSTEMS[w.system]["dim"],
        size_distribution=lambda w: SYSTEMS[w.system]["size_distribution"],
        phi_c_protocol=lambda w: config["phi_c_protocols"][w.proto], tol=config["tol"],
    threads: 1
    resources:
        mem_mb=lambda w: 500 + int(w.n) // 2,
        runtime=lambda w: 10 + int(w.n) // 20,
    log: f"{R}/logs/ensemble_phic/{{proto}}/{{system}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.log"
    benchmark: f"{R}/benchmarks/ensemble_phic/phic_{{proto}}_{{system}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.tsv"
    script: "jamrepro/pipeline/ensemble_phic.py"


# Priorities make the run depth first: once a phi_c chunk is done, its Delta phi ladders, the
# merges and the figure data that wait on them start before further phi_c chunks, so the long
# chains (Hertzian ladders -> moduli and accuracy_cost) do not end the run alone on one core.
PRIORITY = dict(dphi=10, merge=20, data=30, friction=-10)


rule ensemble_dphi:
    """The phi_c packings of one chunk compressed to every Delta phi of the ladder (alpha < 2: the
    harmonic phi_c chunk of the same seeds, the law switched at the band)."""
    input: lambda w: plan.phic_chunk_path(config, w.proto, w.system, float(w.alpha), w.n, w.seed0, w.seed1)
    output: f"{R}/ensembles/dphi/{{proto}}/{{system}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.nc"
    params:
        delta_phi=lambda w: plan.ladder(config, w.system, float(w.alpha), int(w.n), w.proto),
        tol=config["tol"],
        # unjammed rungs re-jammed with their own phi_c (the third selection rule, issue 27):
        # O'Hern-walk ensembles only (a re-jam by O'Hern's walk would mix protocols elsewhere)
        rejam=lambda w: bool(config["rejam_unjammed"]) and config["phi_c_protocols"][w.proto]["name"] == "ohern",
    threads: 1
    priority: PRIORITY["dphi"]
    resources:
        mem_mb=lambda w: 500 + int(w.n) // 2,
        runtime=lambda w: 10 + int(w.n) // 20,
    log: f"{R}/logs/ensemble_dphi/{{proto}}/{{system}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.log"
    benchmark: f"{R}/benchmarks/ensemble_dphi/dphi_{{proto}}_{{system}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.tsv"
    script: "jamrepro/pipeline/ensemble_dphi.py"


rule ensemble_dphi_tol:
    """The same compressions at a looser force tolerance (the accuracy_cost figure's tolerance knob)."""
    input: lambda w: plan.phic_chunk_path(config, w.proto, w.system, float(w.alpha), w.n, w.seed0, w.seed1)
    output: f"{R}/ensembles/dphi-tol{{tol}}/{{proto}}/{{system}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.nc"
    params:
        delta_phi=config["dz_sqrt"]["delta_phi"],
        tol=lambda w: float(w.tol),
        rejam=False,   # the tolerance knob compares the central fit; its re-jammed selection is the main ladder's
    threads: 1
    priority: PRIORITY["dphi"]
    resources:
        mem_mb=lambda w: 500 + int(w.n) // 2,
        runtime=lambda w: 10 + int(w.n) // 20,
    log: f"{R}/logs/ensemble_dphi_tol/{{tol}}_{{proto}}_{{system}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.log"
    benchmark: f"{R}/benchmarks/ensemble_dphi_tol/dphi-tol{{tol}}_{{proto}}_{{system}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.tsv"
    script: "jamrepro/pipeline/ensemble_dphi.py"


rule ensemble_prelax:
    """The phi_c packings of one chunk's seeds (read from the phi_c chunk of the same alpha that
    holds them: relax_ensemble keeps the stored law) brought to every pressure of the ladder in a
    relaxed cell (shear-stabilized)."""
    input: lambda w: plan.phic_chunk_path(config, w.proto, w.system, float(w.alpha), w.n, w.seed0, w.seed1, "prelax")
    output: f"{R}/ensembles/prelax/{{proto}}/{{system}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.nc"
    params: pressure=lambda w: plan.pressures(config, w.system, float(w.alpha), int(w.n), w.proto), tol=config["tol"]
    threads: 1
    priority: PRIORITY["dphi"]
    resources:
        mem_mb=lambda w: 500 + int(w.n) // 2,
        runtime=lambda w: 10 + int(w.n) // 10,
    log: f"{R}/logs/ensemble_prelax/{{proto}}/{{system}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.log"
    benchmark: f"{R}/benchmarks/ensemble_prelax/prelax_{{proto}}_{{system}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.tsv"
    script: "jamrepro/pipeline/ensemble_prelax.py"


rule ellipse_phic:
    """Soft ellipses (a/b = 1 + eps) from random centres and orientations to their own phi_c (O'Hern's walk with rotations)."""
    output: f"{R}/ensembles/ellipse-phic/{{proto}}/{{system}}_e{{eps}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.nc"
    params:
        n=lambda w: int(w.n), alpha=lambda w: float(w.alpha), seed0=lambda w: int(w.seed0),
        seed1=lambda w: int(w.seed1), aspect_excess=lambda w: float(w.eps),
        size_distribution=lambda w: SYSTEMS[w.system]["size_distribution"],
        phi_c_protocol=lambda w: config["phi_c_protocols"][w.proto], tol=config["tol"],
    threads: 1
    resources:
        mem_mb=lambda w: 500 + int(w.n) // 2,
        runtime=lambda w: 10 + int(w.n) // 4,
    log: f"{R}/logs/ellipse_phic/{{proto}}/{{system}}_e{{eps}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.log"
    benchmark: f"{R}/benchmarks/ellipse_phic/ellipse-phic_{{proto}}_{{system}}_e{{eps}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.tsv"
    script: "jamrepro/pipeline/ellipse_phic.py"


rule ellipse_pressure:
    """The ellipse phi_c packings of one chunk brought to every pressure of ellipse_bands (fixed cell)."""
    input: f"{R}/ensembles/ellipse-phic/{{proto}}/{{system}}_e{{eps}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.nc"
    output: f"{R}/ensembles/ellipse-pressure/{{proto}}/{{system}}_e{{eps}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.nc"
    params: pressure=lambda w: plan.ellipse_pressures(config, int(w.n), float(w.eps)), tol=config["tol"]
    threads: 1
    priority: PRIORITY["dphi"]
    resources:
        mem_mb=lambda w: 500 + int(w.n) // 2,
        runtime=lambda w: 10 + int(w.n) // 10,
    log: f"{R}/logs/ellipse_pressure/{{proto}}/{{system}}_e{{eps}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.log"
    benchmark: f"{R}/benchmarks/ellipse_pressure/ellipse-pressure_{{proto}}_{{system}}_e{{eps}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.tsv"
    script: "jamrepro/pipeline/ellipse_pressure.py"


rule merge_ellipse_ensemble:
    """Chunks of one ellipse ensemble into one file (as merge_ensemble)."""
    input: lambda w: plan.chunks(config, w.kind, w.system, float(w.alpha), int(w.n), int(w.p), w.proto, float(w.eps))
    output: f"{R}/ensembles/merged/{{kind}}/{{proto}}/{{system}}_e{{eps}}_a{{alpha}}_N{{n}}_p{{p}}.nc"
    threads: 1
    priority: PRIORITY["merge"]
    resources: mem_mb=1000, runtime=30
    log: f"{R}/logs/merge_ellipse_ensemble/{{kind}}_{{proto}}_{{system}}_e{{eps}}_a{{alpha}}_N{{n}}_p{{p}}.log"
    benchmark: f"{R}/benchmarks/merge_ellipse_ensemble/merged-{{kind}}_{{proto}}_{{system}}_e{{eps}}_a{{alpha}}_N{{n}}_p{{p}}.tsv"
    script: "jamrepro/pipeline/merge.py"


rule friction_compression:
    """Frictional discs (mu, alpha) from dilute random starts compressed quasi-statically through the
    pressure ladder (protocols.frictional); every packing's network, ranks and response measured."""
    output: f"{R}/ensembles/friction/{{fproto}}/{{system}}_m{{mu}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.nc"
    params:
        n=lambda w: int(w.n), alpha=lambda w: float(w.alpha), mu=lambda w: float(w.mu),
        seed0=lambda w: int(w.seed0), seed1=lambda w: int(w.seed1), pressure=config["friction"]["pressure"],
        compression=lambda w: plan.friction_compression(config, w.fproto),
    threads: 1
    # independent of every frictionless chain: they fill cores the long chains leave idle
    priority: PRIORITY["friction"]
    resources:
        mem_mb=lambda w: 500 + int(w.n),
        runtime=lambda w: 10 + int(w.n) // 4,
    log: f"{R}/logs/friction_compression/{{fproto}}_{{system}}_m{{mu}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.log"
    benchmark: f"{R}/benchmarks/friction_compression/friction_{{fproto}}_{{system}}_m{{mu}}_a{{alpha}}_N{{n}}_s{{seed0}}-{{seed1}}.tsv"
    script: "jamrepro/pipeline/friction_compression.py"


rule merge_friction_ensemble:
    """Chunks of one frictional ensemble into one file (as merge_ensemble)."""
    input: lambda w: plan.chunks(config, "friction", w.system, float(w.alpha), int(w.n), int(w.p), w.fproto, mu=float(w.mu))
    output: f"{R}/ensembles/merged/friction/{{fproto}}/{{system}}_m{{mu}}_a{{alpha}}_N{{n}}_p{{p}}.nc"
    threads: 1
    priority: PRIORITY["merge"]
    resources: mem_mb=1000, runtime=30
    log: f"{R}/logs/merge_friction_ensemble/{{fproto}}_{{system}}_m{{mu}}_a{{alpha}}_N{{n}}_p{{p}}.log"
    benchmark: f"{R}/benchmarks/merge_friction_ensemble/merged-friction_{{fproto}}_{{system}}_m{{mu}}_a{{alpha}}_N{{n}}_p{{p}}.tsv"
    script: "jamrepro/pipeline/merge.py"


rule merge_ensemble:
    """Chunks of one ensemble into one file, streamed chunk by chunk (never all in memory)."""
    input: lambda w: plan.chunks(config, w.kind, w.system, float(w.alpha), int(w.n), int(w.p), w.proto)
    output: f"{R}/ensembles/merged/{{kind}}/{{proto}}/{{system}}_a{{alpha}}_N{{n}}_p{{p}}.nc"
    threads: 1
    priority: PRIORITY["merge"]
    resources: mem_mb=1000, runtime=30
    log: f"{R}/logs/merge_ensemble/{{kind}}_{{proto}}_{{system}}_a{{alpha}}_N{{n}}_p{{p}}.log"
    benchmark: f"{R}/benchmarks/merge_ensemble/merged-{{kind}}_{{proto}}_{{system}}_a{{alpha}}_N{{n}}_p{{p}}.tsv"
    script: "jamrepro/pipeline/merge.py"


def figure_data_params(fig):
    return dict(figure=fig, scale=config["scale"], n_boot=config["n_boot"],
                # the frictional figures' ensembles name their compression as their protocol
                protocols=json.dumps({**config["phi_c_protocols"],
                                      **{f: plan.friction_compression(config, f)
                                         for f in (plan.FRICTION_PROTOCOL, plan.FRICTION_SLOW_PROTOCOL)}},
                                     sort_keys=True),
                groups=json.dumps({k: dataclasses.asdict(r) for k, r in GROUPS[fig].items()}, sort_keys=True),
                settings=json.dumps({**config[fig], "friction": config["friction"]} if fig in plan.FRICTION_FIGURES
                                    else config[fig], sort_keys=True),
                # accuracy_cost re-runs other figures' analyses on subsets: it needs their settings
                context=json.dumps({"config": dict(config), "paper": PAPER} if fig == "accuracy_cost" else {},
                                   sort_keys=True))


for _fig in FIGURES:
    rule:
        name: f"{_fig}_data"
        input:
            ensembles=[r.path for r in GROUPS[_fig].values()],
            # the costs of its ensembles, from the workflow's benchmark records (each check's
            # cpu_s_to_decide; accuracy_cost's knobs)
            benchmarks=[plan.benchmark_path(config, r, j) for r, j in plan.figure_jobs(config, _fig)
                        if not r.endswith("_data")],
        output:
            nc=f"{R}/{_fig}.nc",
            check=f"{R}/{_fig}.check.json",
            html=report(f"{R}/{_fig}.check.html", category="checks"),
        params: **figure_data_params(_fig)
        threads: 1
        priority: PRIORITY["data"]
        resources: mem_mb=2000, runtime=30
        log: f"{R}/logs/{_fig}_data.log"
        benchmark: f"{R}/benchmarks/{_fig}_data/{_fig}_data.tsv"
        script: "jamrepro/pipeline/figure_data.py"


# plotting rules (one per review figure; `script:` is evaluated at run time, so no loop here)
rule phic_width:
    input: nc=f"{R}/phic_width.nc"
    output:
        pdf=f"{FIG}/phic_width.pdf",
        png=report(f"{FIG}/phic_width.png", category="figures", caption="report/phic_width.rst"),
    log: f"{R}/logs/phic_width.log"
    script: "figures/phic_width.py"


rule phic_protocols:
    input: nc=f"{R}/phic_protocols.nc"
    output:
        pdf=f"{FIG}/phic_protocols.pdf",
        png=report(f"{FIG}/phic_protocols.png", category="figures", caption="report/phic_protocols.rst"),
    log: f"{R}/logs/phic_protocols.log"
    script: "figures/phic_protocols.py"


rule dz_sqrt:
    input: nc=f"{R}/dz_sqrt.nc"
    output:
        pdf=f"{FIG}/dz_sqrt.pdf",
        png=report(f"{FIG}/dz_sqrt.png", category="figures", caption="report/dz_sqrt.rst"),
    log: f"{R}/logs/dz_sqrt.log"
    script: "figures/dz_sqrt.py"


rule gr_divergence:
    input: nc=f"{R}/gr_divergence.nc"
    output:
        pdf=f"{FIG}/gr_divergence.pdf",
        png=report(f"{FIG}/gr_divergence.png", category="figures", caption="report/gr_divergence.rst"),
    log: f"{R}/logs/gr_divergence.log"
    script: "figures/gr_divergence.py"


rule dos:
    input: nc=f"{R}/dos.nc"
    output:
        pdf=f"{FIG}/dos.pdf",
        png=report(f"{FIG}/dos.png", category="figures", caption="report/dos.rst"),
    log: f"{R}/logs/dos.log"
    script: "figures/dos.py"


rule moduli:
    input: nc=f"{R}/moduli.nc"
    output:
        pdf=f"{FIG}/moduli.pdf",
        png=report(f"{FIG}/moduli.png", category="figures", caption="report/moduli.rst"),
    log: f"{R}/logs/moduli.log"
    script: "figures/moduli.py"


rule p_alpha:
    input: nc=f"{R}/p_alpha.nc"
    output:
        pdf=f"{FIG}/p_alpha.pdf",
        png=report(f"{FIG}/p_alpha.png", category="figures", caption="report/p_alpha.rst"),
    log: f"{R}/logs/p_alpha.log"
    script: "figures/p_alpha.py"


rule accuracy_cost:
    input: nc=f"{R}/accuracy_cost.nc"
    output:
        pdf=f"{FIG}/accuracy_cost.pdf",
        png=report(f"{FIG}/accuracy_cost.png", category="figures", caption="report/accuracy_cost.rst"),
    log: f"{R}/logs/accuracy_cost.log"
    script: "figures/accuracy_cost.py"


rule ellipse_z_phi:
    input: nc=f"{R}/ellipse_z_phi.nc"
    output:
        pdf=f"{FIG}/ellipse_z_phi.pdf",
        png=report(f"{FIG}/ellipse_z_phi.png", category="figures", caption="report/ellipse_z_phi.rst"),
    log: f"{R}/logs/ellipse_z_phi.log"
    script: "figures/ellipse_z_phi.py"


rule ellipse_bands:
    input: nc=f"{R}/ellipse_bands.nc"
    output:
        pdf=f"{FIG}/ellipse_bands.pdf",
        png=report(f"{FIG}/ellipse_bands.png", category="figures", caption="report/ellipse_bands.rst"),
    log: f"{R}/logs/ellipse_bands.log"
    script: "figures/ellipse_bands.py"


rule friction_zc:
    input: nc=f"{R}/friction_zc.nc"
    output:
        pdf=f"{FIG}/friction_zc.pdf",
        png=report(f"{FIG}/friction_zc.png", category="figures", caption="report/friction_zc.rst"),
    log: f"{R}/logs/friction_zc.log"
    script: "figures/friction_zc.py"


rule generalized_isostaticity:
    input: nc=f"{R}/generalized_isostaticity.nc"
    output:
        pdf=f"{FIG}/generalized_isostaticity.pdf",
        png=report(f"{FIG}/generalized_isostaticity.png", category="figures", caption="report/generalized_isostaticity.rst"),
    log: f"{R}/logs/generalized_isostaticity.log"
    script: "figures/generalized_isostaticity.py"


rule friction_scaling:
    input: nc=f"{R}/friction_scaling.nc"
    output:
        pdf=f"{FIG}/friction_scaling.pdf",
        png=report(f"{FIG}/friction_scaling.png", category="figures", caption="report/friction_scaling.rst"),
    log: f"{R}/logs/friction_scaling.log"
    script: "figures/friction_scaling.py"


rule friction_snapshot:
    input: nc=f"{R}/friction_snapshot.nc"
    output:
        pdf=f"{FIG}/friction_snapshot.pdf",
        png=report(f"{FIG}/friction_snapshot.png", category="figures", caption="report/friction_snapshot.rst"),
    log: f"{R}/logs/friction_snapshot.log"
    script: "figures/friction_snapshot.py"


rule summary:
    """Cost (CPU s, peak memory from the benchmark records) and checks of every figure."""
    input:
        benchmarks=[plan.benchmark_path(config, r, j) for r, j in ALL_JOBS],
        checks=expand(f"{R}/{{fig}}.check.json", fig=FIGURES),
    output: nc=f"{R}/summary.nc", txt=report(f"{R}/summary.txt", category="summary")
    params: deps={f: figure_deps(f) for f in FIGURES}, scale=config["scale"]
    log: f"{R}/logs/summary.log"
    script: "jamrepro/pipeline/summary.py"
