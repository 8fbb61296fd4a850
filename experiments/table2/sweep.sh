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
# The shipped samplers as a user gets them: collision-aware ranking by the shipped evaluator,
# with the random-10 (10 kept grasps executed at random: the sampler's own success).
bench shipped sampler=vcgs,graspnet mode=constrained budget=100
# The rest executes the top 10 only (benchmark.random_k=0): the random-10 of the same samples
# is the job above's, and it halves the shake tests.
# The paper's protocol: the same samplers ranked by the evaluator's score alone.
bench paper sampler=vcgs,graspnet mode=constrained budget=100 sampler.collision_check=false benchmark.random_k=0
# A budget that pays.
bench shipped sampler=vcgs,graspnet mode=constrained budget=1000 benchmark.random_k=0
# Evaluator-guided refinement (5 steps) before the ranking.
bench refine sampler=vcgs,graspnet mode=constrained budget=100 sampler.refine=5 benchmark.random_k=0
bench shipped sampler=vcgs,graspnet mode=constrained budget=10000 benchmark.random_k=0
bench shipped sampler=graspnet_tai,antipodal mode=constrained budget=100 benchmark.random_k=0
bench shipped sampler=vcgs,graspnet mode=constrained budget=500,5000 benchmark.random_k=0
"$PY" -m cgs.report "$RUNS" --out experiments/table2
