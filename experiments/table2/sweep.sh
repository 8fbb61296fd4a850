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
  "$PY" -m cgs.benchmark -m hydra.sweep.dir="$RUNS/$dir" progress=false benchmark_set=builtin14 "$@"
}
# The shipped samplers as a user gets them (jobs named vcgs+refine5, ...): collision-aware
# ranking by the shipped evaluator and 5 steps of refinement (conf/sampler/vcgs.yaml).
# Only the top 10 are executed (benchmark.random_k=0): the sampler's own success, the random-10,
# is measured once, on its unrefined grasps (runs/collision).
bench shipped sampler=vcgs,graspnet mode=constrained budget=100,1000 benchmark.random_k=0
# The paper's protocol: the same samplers ranked by the evaluator's score alone (vcgs-paper).
bench paper sampler=vcgs,graspnet mode=constrained budget=100 sampler.collision_check=false sampler.refine=0 benchmark.random_k=0
# Collision-aware ranking without refinement (vcgs), with the random-10 at budget 100.
bench collision sampler=vcgs,graspnet mode=constrained budget=100 sampler.refine=0
bench collision sampler=vcgs,graspnet mode=constrained budget=1000 sampler.refine=0 benchmark.random_k=0
# The other samplers, and the budget sweep.
bench shipped sampler=graspnet_tai,antipodal mode=constrained budget=100 benchmark.random_k=0
bench shipped sampler=vcgs,graspnet mode=constrained budget=10000 benchmark.random_k=0
bench shipped sampler=vcgs,graspnet mode=constrained budget=500,5000 benchmark.random_k=0
"$PY" -m cgs.report "$RUNS" --out experiments/table2
