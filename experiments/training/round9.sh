#!/usr/bin/env bash
# Ninth round: the evaluator fine-tuned on the ranking's own hard negatives.
#
# The eighth round's evaluator learned the samplers' raw (snapped) grasps. The grasps it has to
# tell apart in use are those the shipped pipeline ranks best (after the snap, refinement and the
# re-ranker), and its failures there are what the benchmark executes. This round labels, on 251
# evenly spaced objects of the default training store (r7's rows; every split, so the val and
# test objects measure it), (1) each shipped sampler's snapped raw grasps as the eighth round did
# and (2) the 24 best-ranked grasps on the area of vcgs and graspnet as a user runs them (camera
# and table known) at budget 100 on one area and 1000 on another, then fine-tunes the shipped
# evaluator on both (the fourth evaluator_mix share): main stage and settle stage (r9), and, after
# r9 failed its rule, the settle stage alone from the eighth round's weights (r9b, rule_r9b.txt).
# Then both and the eighth round's evaluator are measured on the val and test objects' grasps
# (raw and ranked pools apart) and on the tuning pools (the re-ranker refitted on r9's scores).
#   bash experiments/training/round9.sh         # resumable: each step skips what is done
# Writes runs/r9/ and runs/r9b/ (gitignored) and experiments/training/round9/; nothing is
# exported: rule_r9.txt and rule_r9b.txt decide that (neither evaluator passed).
# The store is rebuilt from the shipped labels on first use (8.8 min on 2026-12-25).
set -euo pipefail
cd "$(dirname "$0")/../.."
PY=${PY:-.venv/bin/python}
export MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=100000000000 WANDB_MODE=offline MUJOCO_GL=egl
STORE=~/.cache/cgs/stores/procedural650-v1
R=runs/r9
mkdir -p $R
OBJ="--objects 251 --examples 2 --grasps 24 --seed 0"
[ -f $R/raw/onpolicy.npz ] || "$PY" -m cgs.data.onpolicy $STORE $R/raw \
  --samplers vcgs graspnet graspnet_tai $OBJ --snap
[ -f $R/ranked/onpolicy.npz ] || "$PY" -m cgs.data.onpolicy $STORE $R/ranked \
  --samplers vcgs graspnet $OBJ --ranked 100 1000
[ -f $R/onpolicy/onpolicy.npz ] || "$PY" -m cgs.data.onpolicy merge $R/onpolicy $R/raw $R/ranked
COMMON=(model=evaluator +trainer.limit_train_batches=100 +trainer.limit_val_batches=8
  trainer.log_every_n_steps=5 logger=csv seed=0 data.grasps_per_example=512
  'data.evaluator_mix=[0.2,0.25,0.2,0.35]' data.onpolicy_path=$R/onpolicy)
git show 978cb8a:src/cgs/pretrained/evaluator.ckpt > $R/r8_evaluator.ckpt
main=$R/evaluator
if [ ! -f $main/done ]; then
  "$PY" -m cgs.train "${COMMON[@]}" trainer.max_epochs=6 logger.save_dir=$main \
    hydra.run.dir=$main init_weights=$R/r8_evaluator.ckpt
  touch $main/done
fi
settle=$R/evaluator_settle
if [ ! -f $settle/done ]; then
  "$PY" -m cgs.train "${COMMON[@]}" trainer.max_epochs=2 logger.save_dir=$settle \
    hydra.run.dir=$settle init_weights=$main/checkpoints/last.ckpt \
    model.constant_epochs=0 model.decay_epochs=2
  touch $settle/done
fi
b=runs/r9b/evaluator_settle
if [ ! -f $b/done ]; then
  "$PY" -m cgs.train "${COMMON[@]}" trainer.max_epochs=2 logger.save_dir=$b hydra.run.dir=$b \
    init_weights=$R/r8_evaluator.ckpt model.constant_epochs=0 model.decay_epochs=2
  touch $b/done
fi
OUT=experiments/training/round9
mkdir -p $OUT
"$PY" experiments/training/round9_ranked.py $R/ranked > $OUT/ranked.txt
heldout() { # heldout SPLIT NAME CKPT: the evaluator's AUROC on the split's raw and ranked grasps
  [ -f $OUT/heldout_$1_$2.json ] && return 0
  "$PY" experiments/training/heldout.py --store $STORE --split $1 --samplers --onpolicy $R/onpolicy \
    --evaluator-ckpt $3 --out $OUT/heldout_$1_$2.json | grep -v '^{' > $OUT/heldout_$1_$2.txt
}
for split in val test; do
  heldout $split r8 $R/r8_evaluator.ckpt
  heldout $split r9 $settle/checkpoints/last.ckpt
done
heldout val r9b $b/checkpoints/last.ckpt
[ -f $OUT/reranker_r9.txt ] || "$PY" experiments/grasp_quality/reranker.py \
  experiments/grasp_quality/pool_tune experiments/grasp_quality/pool_tune_cam \
  --out $R/reranker.json --card $R/reranker.md --json $R/reranker_eval.json \
  --evaluator $settle/checkpoints/last.ckpt > $OUT/reranker_r9.txt
tail -n +1 $OUT/heldout_val_*.txt
