# jamrepro: one rule per review figure (van Hecke, JPCM 22, 033101 (2010)).
#   snakemake --cores 2                               quick scale (default)
#   snakemake --cores 2 --config scale=paper          paper scale (or --configfile config/paper.yaml)
#   snakemake --report report.html                    figures and check tables
# Ensembles are made once, in canonical seed chunks, and shared by every figure that needs them.
import json
from snakemake.utils import validate

# config files live beside the Snakefile, so `--directory` elsewhere still finds them
configfile: f"{workflow.basedir}/config/quick.yaml"
if config.get("scale") == "paper":
    configfile: f"{workflow.basedir}/config/paper.yaml"
validate(config, "config/schema.yaml")

FIGURES = ["phic_width", "dz_sqrt", "gr_divergence", "dos", "moduli", "p_alpha"]
SYSTEMS = config["systems"]

wildcard_constraints:
    system="[a-z0-9]+-[a-z]+",
    alpha="[0-9.]+",
    n="[0-9]+",
    seed0="[0-9]+",
    seed1="[0-9]+",


def chunk_size(n):
    """Packings per ensemble job: ~chunk_work particles per job, between 4 and 100 packings."""
    return max(4, min(100, config["chunk_work"] // int(n)))


def chunks(kind, system, alpha, n, packings):
    """Canonical chunk files covering the first `packings` seeds (rounded up to whole chunks)."""
    c = chunk_size(n)
    return [f"results/ensembles/{kind}/{system}_a{float(alpha):g}_N{int(n)}_s{a}-{a + c}.nc"
            for a in range(0, int(packings), c)]


def job_name(path):
    return path.split("/")[-2] + "_" + path.split("/")[-1].removesuffix(".nc")


def phic_groups():
    pw = config["phic_width"]
    return {f"{s}|{n}": chunks("phic", s, pw["alpha"], n, k) for s, by_n in pw["packings"].items()
            for n, k in by_n.items()}


def dz_groups():
    dz = config["dz_sqrt"]
    return {f"{s}|{a:g}": chunks("dphi", s, a, v["n"], v["packings"]) for s, v in dz["systems"].items()
            for a in dz["alphas"]}


def ladder(system, alpha, n):
    """The Delta phi values some figure needs from the (system, alpha, N) ensemble, and no others."""
    need = set()
    dz, gr, dos, mod, pa = (config[k] for k in ("dz_sqrt", "gr_divergence", "dos", "moduli", "p_alpha"))
    if alpha in dz["alphas"] and dz["systems"].get(system, {}).get("n") == n:
        need |= set(dz["delta_phi"])
    if alpha == 2.0 and gr["systems"].get(system, {}).get("n") == n:
        need |= set(gr["delta_phi"])
    if alpha == 2.0 and dos["systems"].get(system, {}).get("n") == n:
        need |= set(dos["delta_phi"])
    if alpha in mod["alphas"] and mod["systems"].get(system, {}).get("n") == n:
        need |= set(mod["delta_phi"])
    if alpha == pa["alpha"] and pa["systems"].get(system, {}).get("n") == n:
        need |= set(pa["delta_phi"])
    return sorted(need)


def gr_groups():
    return {s: chunks("dphi", s, 2.0, v["n"], v["packings"]) for s, v in config["gr_divergence"]["systems"].items()}


def dos_groups():
    return {s: chunks("dphi", s, 2.0, v["n"], v["packings"]) for s, v in config["dos"]["systems"].items()}


def moduli_groups():
    m = config["moduli"]
    return {f"{s}|{a:g}": chunks("dphi", s, a, v["n"], v["packings"]) for s, v in m["systems"].items()
            for a in m["alphas"]}


def p_alpha_groups():
    pa = config["p_alpha"]
    return {s: chunks("dphi", s, pa["alpha"], v["n"], v["packings"]) for s, v in pa["systems"].items()}


GROUPS = {"phic_width": phic_groups(), "dz_sqrt": dz_groups(), "gr_divergence": gr_groups(),
          "dos": dos_groups(), "moduli": moduli_groups(), "p_alpha": p_alpha_groups()}


def figure_deps(fig):
    """Benchmark job names of every job a figure's data depends on (for the cost table)."""
    files = [f for fs in GROUPS[fig].values() for f in fs]
    jobs = {job_name(f) for f in files}
    jobs |= {job_name(f.replace("/dphi/", "/phic/")) for f in files if "/dphi/" in f}
    return sorted(jobs | {f"{fig}_data"})


def benchmark_path(job):
    producer = job if job.endswith("_data") else {"phic": "ensemble_phic", "dphi": "ensemble_dphi"}[job.split("_")[0]]
    return f"results/benchmarks/{producer}/{job}.tsv"


localrules: all, phic_width, dz_sqrt, gr_divergence, dos, moduli, p_alpha, summary


rule all:
    input:
        expand("figures/{fig}.{ext}", fig=FIGURES, ext=["pdf", "png"]),
        "results/summary.nc",


rule ensemble_phic:
    """Random (T = infinity) starts minimized and brought to their own phi_c (O'Hern 2003)."""
    output: "results/ensembles/phic/{system}_a{alpha}_N{n}_s{seed0}-{seed1}.nc"
    params:
        n=lambda w: int(w.n), alpha=lambda w: float(w.alpha), seed0=lambda w: int(w.seed0),
        seed1=lambda w: int(w.seed1), dim=lambda w: SYSTEMS[w.system]["dim"],
        size_distribution=lambda w: SYSTEMS[w.system]["size_distribution"],
        phi_start=lambda w: SYSTEMS[w.system]["phi_start"], tol=config["tol"],
    threads: 1
    resources:
        mem_mb=lambda w: 500 + int(w.n) // 2,
        runtime=lambda w: 10 + int(w.n) // 20,
    log: "results/logs/ensemble_phic/{system}_a{alpha}_N{n}_s{seed0}-{seed1}.log"
    benchmark: "results/benchmarks/ensemble_phic/phic_{system}_a{alpha}_N{n}_s{seed0}-{seed1}.tsv"
    script: "jamrepro/pipeline/ensemble_phic.py"


rule ensemble_dphi:
    """The phi_c packings of one chunk compressed to every Delta phi of the ladder."""
    input: "results/ensembles/phic/{system}_a{alpha}_N{n}_s{seed0}-{seed1}.nc"
    output: "results/ensembles/dphi/{system}_a{alpha}_N{n}_s{seed0}-{seed1}.nc"
    params: delta_phi=lambda w: ladder(w.system, float(w.alpha), int(w.n)), tol=config["tol"]
    threads: 1
    resources:
        mem_mb=lambda w: 500 + int(w.n) // 2,
        runtime=lambda w: 10 + int(w.n) // 20,
    log: "results/logs/ensemble_dphi/{system}_a{alpha}_N{n}_s{seed0}-{seed1}.log"
    benchmark: "results/benchmarks/ensemble_dphi/dphi_{system}_a{alpha}_N{n}_s{seed0}-{seed1}.tsv"
    script: "jamrepro/pipeline/ensemble_dphi.py"


def figure_data_params(fig):
    return dict(figure=fig, scale=config["scale"], n_boot=config["n_boot"],
                groups=json.dumps(GROUPS[fig], sort_keys=True),
                settings=json.dumps(config[fig], sort_keys=True))


for _fig in FIGURES:
    rule:
        name: f"{_fig}_data"
        input: lambda w, fig=_fig: [f for fs in GROUPS[fig].values() for f in fs]
        output:
            nc=f"results/{_fig}.nc",
            check=f"results/{_fig}.check.json",
            html=report(f"results/{_fig}.check.html", category="checks"),
        params: **figure_data_params(_fig)
        threads: 1
        resources: mem_mb=2000, runtime=30
        log: f"results/logs/{_fig}_data.log"
        benchmark: f"results/benchmarks/{_fig}_data/{_fig}_data.tsv"
        script: "jamrepro/pipeline/figure_data.py"


# plotting rules (one per review figure; `script:` is evaluated at run time, so no loop here)
rule phic_width:
    input: nc="results/phic_width.nc"
    output:
        pdf="figures/phic_width.pdf",
        png=report("figures/phic_width.png", category="figures", caption="report/phic_width.rst"),
    script: "figures/phic_width.py"


rule dz_sqrt:
    input: nc="results/dz_sqrt.nc"
    output:
        pdf="figures/dz_sqrt.pdf",
        png=report("figures/dz_sqrt.png", category="figures", caption="report/dz_sqrt.rst"),
    script: "figures/dz_sqrt.py"


rule gr_divergence:
    input: nc="results/gr_divergence.nc"
    output:
        pdf="figures/gr_divergence.pdf",
        png=report("figures/gr_divergence.png", category="figures", caption="report/gr_divergence.rst"),
    script: "figures/gr_divergence.py"


rule dos:
    input: nc="results/dos.nc"
    output:
        pdf="figures/dos.pdf",
        png=report("figures/dos.png", category="figures", caption="report/dos.rst"),
    script: "figures/dos.py"


rule moduli:
    input: nc="results/moduli.nc"
    output:
        pdf="figures/moduli.pdf",
        png=report("figures/moduli.png", category="figures", caption="report/moduli.rst"),
    script: "figures/moduli.py"


rule p_alpha:
    input: nc="results/p_alpha.nc"
    output:
        pdf="figures/p_alpha.pdf",
        png=report("figures/p_alpha.png", category="figures", caption="report/p_alpha.rst"),
    script: "figures/p_alpha.py"


rule summary:
    """Cost (CPU s, peak memory from the benchmark records) and checks of every figure."""
    input:
        benchmarks=[benchmark_path(j) for j in sorted({j for f in FIGURES for j in figure_deps(f)})],
        checks=expand("results/{fig}.check.json", fig=FIGURES),
    output: nc="results/summary.nc", txt=report("results/summary.txt", category="summary")
    params: deps={f: figure_deps(f) for f in FIGURES}, scale=config["scale"]
    script: "jamrepro/pipeline/summary.py"
