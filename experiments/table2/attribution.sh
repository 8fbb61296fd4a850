#!/usr/bin/env bash
# Why vcgs's margin over graspnet moved when the shake test's pads became overdamped: the
# budget-100 constrained job with the judge fixed (the -v3 benchmark set) and one part of the
# sampler changed at a time. Writes experiments/table2/attribution/<job>/ (metrics.json,
# per_target.csv); compare two jobs with experiments/table2/paired.py.
#   old: the weights shipped before (trained on the dampratio 1.0 labels, commit 01eb69e)
#   new: the shipped weights; seed1: the shipped commands with seed=1;
#   long: the shipped commands (seed 0) trained twice as long (vcgs 20 epochs, graspnet 16)
set -euo pipefail
cd "$(dirname "$0")/../.."
PY=${PY:-.venv/bin/python}
export MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=100000000000 WANDB_MODE=offline
OUT=experiments/table2/attribution
OLD=$OUT/weights_01eb69e NEW=src/cgs/pretrained SEED1=$OUT/weights_seed1 LONG=$OUT/weights_long
mkdir -p "$OLD" "$SEED1" "$LONG"
for m in vcgs graspnet evaluator; do
  [ -f "$OLD/$m.ckpt" ] || git show "01eb69e:src/cgs/pretrained/$m.ckpt" > "$OLD/$m.ckpt"
done
train_pair() {  # tag seed vcgs-epochs graspnet-epochs: the shipped commands into $OUT/weights_<tag>
  local tag=$1 seed=$2 dir=$OUT/weights_$1
  [ -f "$OUT/vcgs_${tag}_evalnew/metrics.json" ] && [ -f "$OUT/graspnet_${tag}_evalnew/metrics.json" ] && return
  for me in vcgs:$3 graspnet:$4; do
    local m=${me%:*}
    [ -f "$dir/$m.ckpt" ] && continue
    "$PY" -m cgs.train model="$m" trainer.max_epochs="${me#*:}" +trainer.limit_train_batches=100 \
      +trainer.limit_val_batches=8 trainer.log_every_n_steps=5 logger=csv seed="$seed" \
      'data.extra_paths=["~/.cache/cgs/stores/acronym-mug-v3"]' \
      hydra.run.dir="runs/$tag/$m" logger.save_dir="runs/$tag/$m"
    cp "runs/$tag/$m/checkpoints/last.ckpt" "$dir/$m.ckpt"
  done
}
train_pair seed1 1 10 8
train_pair long 0 20 16
job() {  # name sampler weights-folder evaluator-folder
  [ -f "$OUT/$1/metrics.json" ] && return
  "$PY" -m cgs.benchmark benchmark_set=builtin14 sampler="$2" sampler.checkpoint="$3/$2.ckpt" sampler.evaluator="$4/evaluator.ckpt" \
    mode=constrained budget=100 progress=false hydra.run.dir="$OUT/$1"
  rm -f "$OUT/$1/executed.npz" "$OUT/$1/benchmark.png"
}
job vcgs_old_evalold vcgs "$OLD" "$OLD"
job graspnet_old_evalold graspnet "$OLD" "$OLD"
job vcgs_new_evalold vcgs "$NEW" "$OLD"
job graspnet_new_evalold graspnet "$NEW" "$OLD"
job vcgs_old_evalnew vcgs "$OLD" "$NEW"
job graspnet_old_evalnew graspnet "$OLD" "$NEW"
job vcgs_seed1_evalnew vcgs "$SEED1" "$NEW"
job graspnet_seed1_evalnew graspnet "$SEED1" "$NEW"
job vcgs_long_evalnew vcgs "$LONG" "$NEW"
job graspnet_long_evalnew graspnet "$LONG" "$NEW"
rm -rf "$OLD" "$SEED1" "$LONG"
