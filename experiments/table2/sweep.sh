#!/usr/bin/env bash
# The Table II runs committed under experiments/table2/runs, in the order they ran
# (bash experiments/table2/sweep.sh; finished jobs are skipped, so a rerun adds only what is missing).
# `make table2` runs the full grid instead: every sampler x mode x budget.
set -euo pipefail
cd "$(dirname "$0")/../.."
PY=${PY:-.venv/bin/python}
export MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=100000000000 WANDB_MODE=offline
bench() { "$PY" -m cgs.benchmark -m hydra.sweep.dir=experiments/table2/runs progress=false "$@"; }
bench sampler=oracle mode=constrained,unconstrained budget=100
bench sampler=vcgs,graspnet,graspnet_tai mode=constrained budget=100,500,5000,10000
bench sampler=vcgs,graspnet mode=unconstrained budget=100,500,5000,10000
bench sampler=antipodal,antipodal_free mode=constrained,unconstrained budget=100
bench sampler=antipodal,antipodal_free mode=constrained budget=500
"$PY" -m cgs.report experiments/table2/runs --out experiments/table2
