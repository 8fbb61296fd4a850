#!/usr/bin/env bash
# Table II's budget-100 row on the default set (procedural49_v2.sh's `shipped` job: 500 areas
# picked by key, the shipped pipeline) with the eleventh round's weights in place of the shipped
# samplers' (experiments/training/round11/weights/: vcgs r11e and graspnet / graspnet_tai
# fine-tuned on the same stores; the shipped evaluator, re-ranker and settings), measured after
# the round's decision; each paired by area against the shipped row.
#   bash experiments/table2/round11.sh                  # resumable: a finished job is skipped
#   SAMPLERS=vcgs bash experiments/table2/round11.sh    # one sampler's row
set -euo pipefail
cd "$(dirname "$0")/../.."
PY=${PY:-.venv/bin/python}
export MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=100000000000 WANDB_MODE=offline
RUNS=experiments/table2/round11
W=experiments/training/round11/weights
EVAL=src/cgs/pretrained/evaluator.ckpt
SHIPPED=experiments/table2/procedural49_v2/shipped
AREAS=(benchmark.num_areas=500 benchmark.pick=keyed benchmark.random_k=0)
SAMPLERS=${SAMPLERS:-vcgs graspnet graspnet_tai}
for s in $SAMPLERS; do
  "$PY" -m cgs.benchmark -m hydra.sweep.dir="$RUNS" progress=false benchmark_set=default \
    sampler=$s sampler.checkpoint=$W/$s.ckpt sampler.evaluator=$EVAL mode=constrained budget=100 \
    "${AREAS[@]}"
done
"$PY" -m cgs.report "$RUNS" --out "$RUNS"
B=constrained_budget100
{
  for s in $SAMPLERS; do
    echo "\$ python experiments/table2/paired.py $RUNS/${s}_$B $SHIPPED/${s}_$B"
    "$PY" experiments/table2/paired.py "$RUNS/${s}_$B" "$SHIPPED/${s}_$B"; echo
  done
  if [ -f "$RUNS/vcgs_$B/per_target.csv" ] && [ -f "$RUNS/graspnet_$B/per_target.csv" ]; then
    echo "\$ python experiments/table2/paired.py $RUNS/vcgs_$B $RUNS/graspnet_$B"
    "$PY" experiments/table2/paired.py "$RUNS/vcgs_$B" "$RUNS/graspnet_$B"
  fi
} > $RUNS/paired.txt
cat $RUNS/table.md $RUNS/paired.txt
