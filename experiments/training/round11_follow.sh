#!/usr/bin/env bash
# Eleventh round, second part (round11/rule.txt: r11e passed, and it saw data the shipped
# graspnet and graspnet_tai did not): both fine-tuned the same way on the same stores, from
# their shipped weights (commit dc2fa51), 12 epochs x 100 steps (4 at 1e-3, 8 decaying), side
# by side (about 16 min wall); then their top-10 success on the same val areas as round11.sh,
# each against its shipped weights, reported (the rule ships them with r11e whatever it is).
# The exported weights of all three: experiments/training/round11/weights/ (cgs.models.
# export_checkpoint of each run's last.ckpt).
#   bash experiments/training/round11_follow.sh     # resumable: each step skips what is done
set -euo pipefail
cd "$(dirname "$0")/../.."
PY=${PY:-.venv/bin/python}
export MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=100000000000 WANDB_MODE=offline MUJOCO_GL=egl
R=runs/r11
OUT=experiments/training/round11
S=~/.cache/cgs/stores
mkdir -p $R $OUT
for n in graspnet graspnet_tai; do
  [ -f $R/shipped_$n.ckpt ] || git show dc2fa51:src/cgs/pretrained/$n.ckpt > $R/shipped_$n.ckpt
done
EXTRA="data.extra_paths=[\"$S/builtin48-v3\", \"$S/acronym-mug-v3\", \"$S/everyday120-v1\"]"
. experiments/training/train_run.sh
train() { # train NAME MODEL: side by side, a thread each
  OMP_NUM_THREADS=1 train_run $R/$1 model=$2 train_store=procedural650_v3 "$EXTRA" \
    trainer.max_epochs=12 +trainer.limit_train_batches=100 +trainer.limit_val_batches=8 \
    trainer.log_every_n_steps=5 logger=csv seed=0 init_weights=$R/shipped_$2.ckpt \
    model.constant_epochs=4 model.decay_epochs=8 data.num_workers=1
}
train r11e_graspnet graspnet &
train r11e_graspnet_tai graspnet_tai &
wait
CANDIDATES=(--samplers graspnet $R/r11e_graspnet/checkpoints/last.ckpt
  graspnet_tai $R/r11e_graspnet_tai/checkpoints/last.ckpt)
RANKED=(--splits val --examples 6 --grasps 10 --seed 0 --ranked 100)
[ -f $R/ranked_v1_follow/onpolicy.npz ] || "$PY" -m cgs.data.onpolicy $S/procedural650-v1 \
  $R/ranked_v1_follow "${CANDIDATES[@]}" --objects 251 "${RANKED[@]}"
[ -f $R/ranked_everyday_follow/onpolicy.npz ] || "$PY" -m cgs.data.onpolicy $S/everyday120-v1 \
  $R/ranked_everyday_follow "${CANDIDATES[@]}" "${RANKED[@]}"
PAIRS=(--pair r11e_graspnet graspnet --pair r11e_graspnet_tai graspnet_tai)
"$PY" experiments/training/round10_ranked.py $R/ranked_v1_follow $R/ranked_everyday_follow \
  "${PAIRS[@]}" > $OUT/ranked_val_follow_pooled.txt
"$PY" experiments/training/round10_ranked.py $R/ranked_v1_follow "${PAIRS[@]}" \
  > $OUT/ranked_val_follow_procedural650-v1.txt
"$PY" experiments/training/round10_ranked.py $R/ranked_everyday_follow "${PAIRS[@]}" \
  > $OUT/ranked_val_follow_everyday120-v1.txt
cat $OUT/ranked_val_follow_*.txt
