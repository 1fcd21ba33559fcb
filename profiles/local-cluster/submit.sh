#!/usr/bin/env bash
# Submit script for Snakemake's generic cluster executor that "submits" each job as a separate
# local background process (used by tests/test_cluster.py to prove the DAG distributes).
jobscript="${@: -1}"
nohup bash "$jobscript" > "$jobscript.out" 2>&1 &
echo "local-$!"
