#!/usr/bin/env bash
# What the ranking and the on-policy evaluator each add: the budget-100 constrained job of vcgs
# and graspnet with the previous shipped evaluator (commit 5a38afa, trained on the dataset's
# candidates only), ranked by its score alone (the paper's protocol) and collision-aware.
# The same two rankings with the shipped (on-policy) evaluator are sweep.sh's runs/paper and
# runs/shipped jobs. Writes experiments/table2/ranking/<job>/; compare with paired.py.
set -euo pipefail
cd "$(dirname "$0")/../.."
PY=${PY:-.venv/bin/python}
export MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=100000000000 WANDB_MODE=offline
OUT=experiments/table2/ranking
OLD=runs/weights_5a38afa
mkdir -p "$OLD"
[ -f "$OLD/evaluator.ckpt" ] || git show "5a38afa:src/cgs/pretrained/evaluator.ckpt" > "$OLD/evaluator.ckpt"
job() {  # name sampler collision_check
  [ -f "$OUT/$1/metrics.json" ] && return
  "$PY" -m cgs.benchmark benchmark_set=builtin14 sampler="$2" sampler.checkpoint="src/cgs/pretrained/$2.ckpt" \
    sampler.evaluator="$OLD/evaluator.ckpt" sampler.collision_check="$3" sampler.refine=0 \
    mode=constrained budget=100 benchmark.random_k=0 progress=false hydra.run.dir="$OUT/$1"
  rm -f "$OUT/$1/executed.npz" "$OUT/$1/benchmark.png"
}
job vcgs_evalold_paper vcgs false
job graspnet_evalold_paper graspnet false
job vcgs_evalold_collision vcgs true
job graspnet_evalold_collision graspnet true
