# Paper scale on a SLURM cluster (snakemake-executor-plugin-slurm):
#   pip install snakemake-executor-plugin-slurm
#   snakemake --profile profiles/slurm --configfile config/paper.yaml
# Account and partition are yours: add `slurm_account: ...` and `slurm_partition: ...` under
# default-resources in a copy of this profile (or pass --default-resources slurm_account=...).
executor: slurm
jobs: 200
latency-wait: 60
retries: 1
rerun-incomplete: true
default-resources:
  mem_mb: 1000
  runtime: 30          # minutes
  cpus_per_task: 1
# Per-rule resources from the quick-scale benchmark records (peak RSS ~250 MB per job; the
# paper-scale chunk jobs hold ~4096 particles x up to 100 packings, so time, not memory, grows):
set-resources:
  ensemble_phic:
    mem_mb: 1000
    runtime: 120
  ensemble_dphi:
    mem_mb: 1000
    runtime: 120
  phic_width_data:
    mem_mb: 4000
    runtime: 60
  dz_sqrt_data:
    mem_mb: 4000
    runtime: 60
  gr_divergence_data:
    mem_mb: 4000
    runtime: 60
  dos_data:
    mem_mb: 8000        # paper scale: dense eigh of 3D N = 1024 (3072 DOF), see benchmarks/linear_response.py
    runtime: 240
  moduli_data:
    mem_mb: 4000
    runtime: 60
  p_alpha_data:
    mem_mb: 4000
    runtime: 60
  ensemble_dphi_tol:
    mem_mb: 1000
    runtime: 120
  merge_ensemble:       # streams one chunk at a time
    mem_mb: 1000
    runtime: 30
  accuracy_cost_data:   # re-runs the Delta z, phi_c and moduli analyses on subsets (quick: 45 CPU s)
    mem_mb: 4000
    runtime: 120
