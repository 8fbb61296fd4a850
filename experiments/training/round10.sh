#!/usr/bin/env bash
# Tenth round: vcgs fine-tuned on procedural650-v2, with and without half its examples from
# tabletop views, measured on the val objects by experiments/training/round10/rule.txt.
#
# procedural650-v2 holds procedural650's objects and labels with the 37 flat sheets, holed
# plates and wrenches kept (their free views) and canonical tabletop poses (539 objects; built
# from the shipped label cache in about 11 min). Both candidates start from the shipped vcgs of
# commit dc2fa51 and train 12 epochs x 100 steps (4 at 1e-3, 8 decaying), the shipped recipe's
# extra stores beside it: r10t with data.tabletop_share=0.5, r10n with the store's own share.
# Then each and the shipped vcgs, in the shipped pipeline, on procedural650-v1's val objects:
# the kept ratio (round10_kept.py) and the top-10 success of the ranked grasps
# (cgs.data.onpolicy --ranked 100 on the val objects among the ninth round's 251 rows, whose
# CoACD hulls are cached in the store's folder; others are decomposed first).
#   bash experiments/training/round10.sh     # resumable: each step skips what is done
# Writes runs/r10/ (gitignored) and experiments/training/round10/.
set -euo pipefail
cd "$(dirname "$0")/../.."
PY=${PY:-.venv/bin/python}
export MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=100000000000 WANDB_MODE=offline MUJOCO_GL=egl
R=runs/r10
OUT=experiments/training/round10
mkdir -p $R $OUT
[ -f $R/shipped_vcgs.ckpt ] || git show dc2fa51:src/cgs/pretrained/vcgs.ckpt > $R/shipped_vcgs.ckpt
EXTRA='data.extra_paths=["~/.cache/cgs/stores/builtin48-v3", "~/.cache/cgs/stores/acronym-mug-v3"]'
COMMON=(model=vcgs train_store=procedural650_v2 "$EXTRA" trainer.max_epochs=12
  +trainer.limit_train_batches=100 +trainer.limit_val_batches=8 trainer.log_every_n_steps=5
  logger=csv seed=0 init_weights=$R/shipped_vcgs.ckpt model.constant_epochs=4
  model.decay_epochs=8 data.num_workers=1)
. experiments/training/train_run.sh
train() { # train NAME [OVERRIDES...]: side by side, a thread each
  local name=$1
  shift
  OMP_NUM_THREADS=1 train_run $R/$name "${COMMON[@]}" "$@"
}
train r10t data.tabletop_share=0.5 &
train r10n &
wait
V1=~/.cache/cgs/stores/procedural650-v1
WEIGHTS=(shipped=shipped r10t=$R/r10t/checkpoints/last.ckpt r10n=$R/r10n/checkpoints/last.ckpt)
[ -f $OUT/kept_val.json ] || "$PY" experiments/training/round10_kept.py $V1 "${WEIGHTS[@]}" \
  --areas 3 --json $OUT/kept_val.json 2> /dev/null > $OUT/kept_val.txt
[ -f $R/ranked_val/onpolicy.npz ] || "$PY" -m cgs.data.onpolicy $V1 $R/ranked_val \
  --samplers vcgs $R/r10t/checkpoints/last.ckpt $R/r10n/checkpoints/last.ckpt \
  --objects 251 --splits val --examples 6 --grasps 10 --seed 0 --ranked 100
"$PY" experiments/training/round10_ranked.py $R/ranked_val > $OUT/ranked_val.txt
cat $OUT/kept_val.txt $OUT/ranked_val.txt
