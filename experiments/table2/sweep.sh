#!/usr/bin/env bash
# The Table II runs committed under experiments/table2/runs, in the order they ran
# (bash experiments/table2/sweep.sh; finished jobs are skipped, so a rerun adds only what is missing).
# `make table2` runs the full grid instead: every sampler x mode x budget.
set -euo pipefail
cd "$(dirname "$0")/../.."
PY=${PY:-.venv/bin/python}
export MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=100000000000 WANDB_MODE=offline
RUNS=experiments/table2/runs
bench() { # bench SUBFOLDER OVERRIDES...: one sweep into RUNS/SUBFOLDER
  local dir=$1; shift
  "$PY" -m cgs.benchmark -m hydra.sweep.dir="$RUNS/$dir" progress=false "$@"
}
# The shipped samplers as a user gets them: collision-aware ranking by the shipped evaluator.
bench shipped sampler=vcgs,graspnet mode=constrained budget=100
# The paper's protocol: the same samplers ranked by the evaluator's score alone.
bench paper sampler=vcgs,graspnet mode=constrained budget=100 sampler.collision_check=false
# Evaluator-guided refinement (5 steps) before the ranking.
bench refine sampler=vcgs,graspnet mode=constrained budget=100 sampler.refine=5
# A budget that pays, and the baselines.
bench shipped sampler=vcgs,graspnet mode=constrained budget=1000,10000
bench shipped sampler=graspnet_tai,antipodal mode=constrained budget=100
bench shipped sampler=vcgs,graspnet mode=constrained budget=500,5000
"$PY" -m cgs.report "$RUNS" --out experiments/table2
