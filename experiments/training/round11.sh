#!/usr/bin/env bash
# Eleventh round: vcgs fine-tuned on procedural650-v3 with and without everyday120-v1 (the six
# everyday families: animal figures, loaves, produce, drills, spray bottles, rolls of tape),
# measured on the val objects of both stores by experiments/training/round11/rule.txt.
#
# Both candidates start from the shipped vcgs of commit dc2fa51 and train 12 epochs x 100 steps
# (4 at 1e-3, 8 decaying) with the shipped recipe's extra stores, side by side: r11e with
# everyday120-v1 as one more extra store, r11c without. Then each and the shipped vcgs, in the
# shipped pipeline: the kept ratio (round10_kept.py) on both stores' val objects, and the top-10
# success of the ranked grasps (cgs.data.onpolicy --ranked 100) on procedural650-v1's val
# objects among the ninth round's 251 rows (hulls cached) and on everyday120-v1's val objects
# (hulls cached when the store was labelled).
#   bash experiments/training/round11.sh     # resumable: each step skips what is done
# Needs the stores procedural650-v3 and everyday120-v1 (train_store=...; built from their
# shipped labels). Writes runs/r11/ (gitignored) and experiments/training/round11/.
set -euo pipefail
cd "$(dirname "$0")/../.."
PY=${PY:-.venv/bin/python}
export MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=100000000000 WANDB_MODE=offline MUJOCO_GL=egl
R=runs/r11
OUT=experiments/training/round11
S=~/.cache/cgs/stores
mkdir -p $R $OUT
[ -f $R/shipped_vcgs.ckpt ] || git show dc2fa51:src/cgs/pretrained/vcgs.ckpt > $R/shipped_vcgs.ckpt
BASE="\"$S/builtin48-v3\", \"$S/acronym-mug-v3\""
COMMON=(model=vcgs train_store=procedural650_v3 trainer.max_epochs=12
  +trainer.limit_train_batches=100 +trainer.limit_val_batches=8 trainer.log_every_n_steps=5
  logger=csv seed=0 init_weights=$R/shipped_vcgs.ckpt model.constant_epochs=4
  model.decay_epochs=8 data.num_workers=1)
. experiments/training/train_run.sh
train() { # train NAME [OVERRIDES...]: side by side, a thread each
  local name=$1
  shift
  OMP_NUM_THREADS=1 train_run $R/$name "${COMMON[@]}" "$@"
}
train r11e "data.extra_paths=[$BASE, \"$S/everyday120-v1\"]" &
train r11c "data.extra_paths=[$BASE]" &
wait
WEIGHTS=(shipped=shipped r11e=$R/r11e/checkpoints/last.ckpt r11c=$R/r11c/checkpoints/last.ckpt)
for store in procedural650-v1 everyday120-v1; do
  [ -f $OUT/kept_val_$store.json ] || "$PY" experiments/training/round10_kept.py $S/$store \
    "${WEIGHTS[@]}" --areas 3 --json $OUT/kept_val_$store.json 2> /dev/null > $OUT/kept_val_$store.txt
done
CANDIDATES=(--samplers vcgs $R/r11e/checkpoints/last.ckpt $R/r11c/checkpoints/last.ckpt)
RANKED=(--splits val --examples 6 --grasps 10 --seed 0 --ranked 100)
[ -f $R/ranked_v1/onpolicy.npz ] || "$PY" -m cgs.data.onpolicy $S/procedural650-v1 $R/ranked_v1 \
  "${CANDIDATES[@]}" --objects 251 "${RANKED[@]}"
[ -f $R/ranked_everyday/onpolicy.npz ] || "$PY" -m cgs.data.onpolicy $S/everyday120-v1 \
  $R/ranked_everyday "${CANDIDATES[@]}" "${RANKED[@]}"
"$PY" experiments/training/round10_ranked.py $R/ranked_v1 > $OUT/ranked_val_procedural650-v1.txt
"$PY" experiments/training/round10_ranked.py $R/ranked_everyday > $OUT/ranked_val_everyday120-v1.txt
"$PY" experiments/training/round10_ranked.py $R/ranked_v1 $R/ranked_everyday > $OUT/ranked_val_pooled.txt
cat $OUT/kept_val_*.txt $OUT/ranked_val_*.txt
