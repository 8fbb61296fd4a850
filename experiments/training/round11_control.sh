#!/usr/bin/env bash
# Eleventh round, the baselines' control (run after the decision, to read round11_follow.sh's
# gain): graspnet fine-tuned exactly as r11e_graspnet but without everyday120-v1, then its
# budget-100 row on the default set beside the shipped and round-11 rows
# (experiments/table2/round11/), paired by area. Tells how much of graspnet's gain is the new
# shapes and how much is 1,200 more steps on procedural650-v3.
#   bash experiments/training/round11_control.sh     # resumable
set -euo pipefail
cd "$(dirname "$0")/../.."
PY=${PY:-.venv/bin/python}
export MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=100000000000 WANDB_MODE=offline MUJOCO_GL=egl
R=runs/r11
S=~/.cache/cgs/stores
RUNS=experiments/table2/round11_control
mkdir -p $R
[ -f $R/shipped_graspnet.ckpt ] || git show dc2fa51:src/cgs/pretrained/graspnet.ckpt > $R/shipped_graspnet.ckpt
run=$R/r11c_graspnet
. experiments/training/train_run.sh
train_run $run model=graspnet train_store=procedural650_v3 \
  "data.extra_paths=[\"$S/builtin48-v3\", \"$S/acronym-mug-v3\"]" \
  trainer.max_epochs=12 +trainer.limit_train_batches=100 +trainer.limit_val_batches=8 \
  trainer.log_every_n_steps=5 logger=csv seed=0 init_weights=$R/shipped_graspnet.ckpt \
  model.constant_epochs=4 model.decay_epochs=8 data.num_workers=1
"$PY" -m cgs.benchmark -m hydra.sweep.dir="$RUNS" progress=false benchmark_set=default \
  sampler=graspnet sampler.checkpoint=$run/checkpoints/last.ckpt \
  sampler.evaluator=src/cgs/pretrained/evaluator.ckpt mode=constrained budget=100 \
  benchmark.num_areas=500 benchmark.pick=keyed benchmark.random_k=0
B=graspnet_constrained_budget100
{
  for other in experiments/table2/procedural49_v2/shipped experiments/table2/round11; do
    echo "\$ python experiments/table2/paired.py $RUNS/$B $other/$B"
    "$PY" experiments/table2/paired.py "$RUNS/$B" "$other/$B"; echo
  done
} > $RUNS/paired.txt
cat $RUNS/paired.txt
