#!/usr/bin/env bash
# Table II on the default benchmark set as first built (benchmark_set=procedural49_v1; today's
# default is its rebuild with canonical stable poses, v2: procedural49_v2.sh): procedural objects of
# every family, 7 of them held out from training, free and tabletop views, with the shipped
# weights (all four fine-tuned on procedural650 + builtin48 + the
# ACRONYM mug; the fourth round's rows, commit fcf030b, and the third's, bb6b492, come from git) beside the weights shipped
# before them (commit 8866ee4: builtin48 + the mug; commit 2c33fa0: procedural100, whose rows
# come from git and are paired below), and the shipped weights on the previous
# default set (benchmark_set=builtin14). bash experiments/table2/procedural.sh (PAIRS_ONLY=1: only
# the tables and paired.txt from the runs already there; ONLY="shipped builtin14": only those
# sweeps, then the tables and paired.txt); finished jobs
# are skipped (a job's key holds its weights' hashes), so a rerun adds only what is missing.
# 500 of the set's areas, spread evenly over its objects and views (benchmark.num_areas), keep
# each job to about 5-10 min on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/../.."
PY=${PY:-.venv/bin/python}
export MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=100000000000 WANDB_MODE=offline
RUNS=experiments/table2/procedural
OLD=runs/weights-8866ee4  # the weights shipped before, from git
mkdir -p "$OLD"
for n in vcgs evaluator; do
  [ -s "$OLD/$n.ckpt" ] || git show "8866ee4:src/cgs/pretrained/$n.ckpt" > "$OLD/$n.ckpt"
done
# The rows here are the set's first build (v1: trimesh's own stable-pose order, 500 targets spread
# over the store's order); today's default set is v2 (procedural49_v2.sh).
AREAS="benchmark_set=procedural49_v1 benchmark.num_areas=500 benchmark.pick=spread"
bench() { # bench SUBFOLDER OVERRIDES...: one sweep into RUNS/SUBFOLDER (PAIRS_ONLY=1: skip;
  # ONLY="shipped collision": only the sweeps of those names, a sweep's name being its
  # subfolder or the KEY it is called with)
  [ -n "${PAIRS_ONLY:-}" ] && return 0
  local dir=$1; shift
  if [ -n "${ONLY:-}" ] && [[ " $ONLY " != *" ${KEY:-$dir} "* ]]; then return 0; fi
  "$PY" -m cgs.benchmark -m hydra.sweep.dir="$RUNS/$dir" progress=false "$@"
}
# The shipped samplers as a user gets them (raw grasps snapped free, collision-aware ranking,
# the occlusion cost with the camera known, 5 refinement steps, the re-ranker).
# SHIPPED_SAMPLERS / SHIPPED1000_SAMPLERS / B14_SAMPLERS=vcgs rerun only the samplers whose
# weights or settings changed (the sixth round: vcgs alone; the others' folders keep their rows).
bench shipped sampler=${SHIPPED_SAMPLERS:-vcgs,graspnet,graspnet_tai} mode=constrained budget=100 $AREAS benchmark.random_k=0
# The same without the snap (cgs.sampling.snap: sampler.snap=false), the ranking before it.
bench nosnap sampler=vcgs,graspnet,graspnet_tai mode=constrained budget=100 $AREAS benchmark.random_k=0 \
  sampler.snap=false
# The same without the re-ranker (the ranking shipped before it: sampler.rerank=false).
bench norerank sampler=vcgs,graspnet mode=constrained budget=100 $AREAS benchmark.random_k=0 \
  sampler.rerank=false
# Without the re-ranker and the occlusion cost (the ranking before both: sampler.occlusion_depth=0).
bench noocclusion sampler=vcgs,graspnet mode=constrained budget=100 $AREAS benchmark.random_k=0 \
  sampler.occlusion_depth=0 sampler.rerank=false
# vcgs as shipped with the random 10 too: a random 10 of the kept grasps as a user gets them
# (snapped and refined; collision/ below has the raw ones).
bench shipped_random sampler=vcgs mode=constrained budget=100 $AREAS
# graspnet at a budget of 10,000 as shipped (does vcgs at 100 reach it?): about 1 h on the 2
# cores (6.5 s per area), the longest job here.
bench shipped10k sampler=graspnet mode=constrained budget=10000 $AREAS benchmark.random_k=0
# A budget of 1000 as shipped, and with one refinement round (the best 100 kept grasps only).
KEY=shipped1000 bench shipped sampler=${SHIPPED1000_SAMPLERS:-vcgs,graspnet} mode=constrained budget=1000 $AREAS benchmark.random_k=0
bench rounds1 sampler=vcgs,graspnet mode=constrained budget=1000 $AREAS benchmark.random_k=0 \
  sampler.refine_rounds=1
# vcgs's own grasps: collision-aware ranking without refinement, with the random-10, snapped
# as shipped and as sampled.
bench collision sampler=vcgs mode=constrained budget=100 $AREAS sampler.refine=0
bench collision_nosnap sampler=vcgs mode=constrained budget=100 $AREAS sampler.refine=0 \
  sampler.snap=false
# The vcgs weights shipped before (and their evaluator), ranked and refined the same way.
bench before sampler=vcgs sampler.checkpoint="$OLD/vcgs.ckpt" sampler.evaluator="$OLD/evaluator.ckpt" \
  mode=constrained budget=100 $AREAS benchmark.random_k=0
# The shipped weights on the previous default set (all of its 419 areas), with and without the
# re-ranker.
bench builtin14 benchmark_set=builtin14 sampler=${B14_SAMPLERS:-vcgs,graspnet} mode=constrained budget=100 benchmark.random_k=0
bench builtin14_nosnap benchmark_set=builtin14 sampler=vcgs,graspnet mode=constrained budget=100 \
  benchmark.random_k=0 sampler.snap=false
bench builtin14_norerank benchmark_set=builtin14 sampler=vcgs,graspnet mode=constrained budget=100 \
  benchmark.random_k=0 sampler.rerank=false
if [ -z "${PAIRS_ONLY:-}" ]; then
  for d in shipped shipped_random shipped10k nosnap norerank noocclusion collision collision_nosnap before builtin14 \
      builtin14_nosnap builtin14_norerank; do
    if [ -n "${ONLY:-}" ] && [[ " $ONLY " != *" $d "* ]]; then continue; fi
    "$PY" -m cgs.report "$RUNS/$d" --out "$RUNS/$d"
  done
fi
# Paired differences on the same areas (experiments/table2/paired.py), into paired.txt: the jobs
# of one store only (collision/ and before/ hold rows of the store of 2026-12-18 until rerun).
pair() {
  if [ ! -f "$1/per_target.csv" ] || [ ! -f "$2/per_target.csv" ]; then
    echo "(not run yet: $1 or $2)"; echo; return 0
  fi
  echo "\$ python experiments/table2/paired.py $1 $2"; "$PY" experiments/table2/paired.py "$1" "$2"; echo
}
B100=constrained_budget100
# The rows of the weights shipped before this round (commit 2c33fa0: procedural100 + builtin48 +
# the mug), as committed then: the same store and areas, so they pair with today's.
from_git() { # from_git COMMIT DIR JOB...: each JOB's per_target.csv as committed in COMMIT,
  # into DIR/JOB (a job that commit lacks is skipped)
  local commit=$1 dir=$2; shift 2
  for j in "$@"; do
    if git cat-file -e "$commit:$RUNS/$j/per_target.csv" 2>/dev/null; then
      mkdir -p "$dir/$j"; git show "$commit:$RUNS/$j/per_target.csv" > "$dir/$j/per_target.csv"
    fi
  done
}
against() { # against DIR JOB...: each of today's JOBs paired with DIR's (the rows from_git put there)
  local dir=$1; shift
  for j in "$@"; do pair "$RUNS/$j" "$dir/$j"; done
}
PREV=runs/previous-2c33fa0
from_git 2c33fa0 $PREV shipped/vcgs_$B100 shipped/graspnet_$B100 shipped/graspnet_tai_$B100 \
  shipped/vcgs_constrained_budget1000 norerank/vcgs_$B100 norerank/graspnet_$B100 builtin14/vcgs_$B100
# The rows of the weights shipped before the fourth round (commit bb6b492: vcgs on procedural250),
# as committed then: the same store and areas, so they pair with today's.
PREV4=runs/previous-bb6b492
R4_JOBS="shipped/vcgs_$B100 collision/vcgs_$B100 builtin14/vcgs_$B100"
from_git bb6b492 $PREV4 $R4_JOBS
# The rows of the weights shipped before the fifth round (commit fcf030b: vcgs on procedural650,
# the other three networks on procedural250), as committed then.
PREV5=runs/previous-fcf030b
R5_JOBS="shipped/vcgs_$B100 shipped/graspnet_$B100 shipped/graspnet_tai_$B100 collision/vcgs_$B100
  builtin14/vcgs_$B100 builtin14/graspnet_$B100 shipped/vcgs_constrained_budget1000
  shipped/graspnet_constrained_budget1000"
from_git fcf030b $PREV5 $R5_JOBS
# The rows of the weights shipped before the sixth round (commit 4c8b0f0: vcgs without the
# collision penalty), as committed then.
PREV6=runs/previous-4c8b0f0
R6_JOBS="shipped/vcgs_$B100 collision/vcgs_$B100 builtin14/vcgs_$B100 shipped/vcgs_constrained_budget1000"
from_git 4c8b0f0 $PREV6 $R6_JOBS
# The rows of the evaluator shipped before the seventh round (commit 7703b3c: on-policy grasps
# of 126 objects), as committed then.
PREV7=runs/previous-7703b3c
R7_JOBS="shipped/vcgs_$B100 shipped/graspnet_$B100 shipped/graspnet_tai_$B100 shipped_random/vcgs_$B100
  builtin14/vcgs_$B100 builtin14/graspnet_$B100 shipped/vcgs_constrained_budget1000
  shipped/graspnet_constrained_budget1000"
from_git 7703b3c $PREV7 $R7_JOBS
# The rows of the evaluator shipped before the eighth round (commit a696c68: on-policy grasps
# of 251 objects), as committed then; the jobs rerun in the eighth round (graspnet at 1000 was
# not).
PREV8=runs/previous-a696c68
R8_JOBS="shipped/vcgs_$B100 shipped/graspnet_$B100 shipped/graspnet_tai_$B100 shipped_random/vcgs_$B100
  shipped/vcgs_constrained_budget1000 builtin14/vcgs_$B100 builtin14/graspnet_$B100"
from_git a696c68 $PREV8 $R8_JOBS
{
  # The eighth round (the evaluator on the on-policy grasps of all 502 objects, the re-ranker
  # refitted, 2026-12-24) against the seventh (a696c68).
  against $PREV8 $R8_JOBS
  # The seventh round (the evaluator on the on-policy grasps of 251 objects, the re-ranker
  # refitted, 2026-12-24) against the sixth (7703b3c).
  against $PREV7 $R7_JOBS
  # The sixth round (vcgs with the collision penalty, 2026-12-24) against the fifth (4c8b0f0).
  against $PREV6 $R6_JOBS
  # The fifth round (graspnet, graspnet_tai, the evaluator and the re-ranker on procedural650,
  # 2026-12-24) against the fourth (fcf030b), whose graspnet rows are the third round's networks.
  against $PREV5 $R5_JOBS
  # The fourth round (vcgs fine-tuned on procedural650, 2026-12-24) against the third (bb6b492).
  against $PREV4 $R4_JOBS
  # A budget that pays (both with the snap, since 2026-12-24): 1000 against 100, vcgs at 100
  # against graspnet at 1000, and the two at 1000.
  pair $RUNS/shipped/vcgs_constrained_budget1000 $RUNS/shipped/vcgs_$B100
  pair $RUNS/shipped/graspnet_constrained_budget1000 $RUNS/shipped/graspnet_$B100
  pair $RUNS/shipped/vcgs_$B100 $RUNS/shipped/graspnet_constrained_budget1000
  pair $RUNS/shipped/vcgs_constrained_budget1000 $RUNS/shipped/graspnet_constrained_budget1000
  # graspnet at 10,000 against its 1000, and vcgs at 100 against it.
  pair $RUNS/shipped10k/graspnet_constrained_budget10000 $RUNS/shipped/graspnet_constrained_budget1000
  pair $RUNS/shipped/vcgs_$B100 $RUNS/shipped10k/graspnet_constrained_budget10000
  # The snap (commit 3f5d406's weights, with and without it; vcgs's rows with it are bb6b492's).
  pair $PREV4/shipped/vcgs_$B100 $RUNS/nosnap/vcgs_$B100
  pair $RUNS/shipped/graspnet_$B100 $RUNS/nosnap/graspnet_$B100
  pair $RUNS/shipped/graspnet_tai_$B100 $RUNS/nosnap/graspnet_tai_$B100
  pair $PREV4/collision/vcgs_$B100 $RUNS/collision_nosnap/vcgs_$B100
  pair $PREV4/builtin14/vcgs_$B100 $RUNS/builtin14_nosnap/vcgs_$B100
  pair $RUNS/builtin14/graspnet_$B100 $RUNS/builtin14_nosnap/graspnet_$B100
  pair $RUNS/shipped/vcgs_$B100 $RUNS/shipped/graspnet_$B100
  pair $RUNS/shipped/vcgs_$B100 $RUNS/shipped/graspnet_tai_$B100
  pair $RUNS/nosnap/vcgs_$B100 $RUNS/nosnap/graspnet_$B100
  pair $RUNS/builtin14/vcgs_$B100 $RUNS/builtin14/graspnet_$B100
  # The retrain of 2026-12-24 (commit 3f5d406's weights against 2c33fa0's), both without the snap.
  pair $RUNS/nosnap/vcgs_$B100 $PREV/shipped/vcgs_$B100
  pair $RUNS/nosnap/graspnet_$B100 $PREV/shipped/graspnet_$B100
  pair $RUNS/nosnap/graspnet_tai_$B100 $PREV/shipped/graspnet_tai_$B100
  # A partial rerun leaves older rows in the folders it skipped: on 2026-12-24 (the snap's day)
  # norerank/, noocclusion/, rounds1/, before/, builtin14_norerank/ and shipped/*budget1000 held
  # rows without the snap (noocclusion/, rounds1/ and builtin14_norerank/ also of commit
  # 2c33fa0's weights), so the pairs below compared those too until the whole script is rerun.
  echo "# The pairs below involve norerank/, noocclusion/, rounds1/, builtin14_norerank/, the"
  echo "# budget-1000 rows or the rows of commit 2c33fa0, which a partial rerun can leave without"
  echo "# the snap or with older weights (as on 2026-12-24): then they compare those as well."
  echo "# Since the fourth round (vcgs on procedural650) only shipped/, collision/ and builtin14/"
  echo "# hold its vcgs; the other folders' vcgs rows are the third round's."
  echo
  pair $RUNS/builtin14/vcgs_$B100 $PREV/builtin14/vcgs_$B100
  pair $RUNS/shipped/vcgs_constrained_budget1000 $PREV/shipped/vcgs_constrained_budget1000
  pair $RUNS/shipped/vcgs_constrained_budget1000 $RUNS/nosnap/vcgs_$B100
  pair $RUNS/shipped/vcgs_$B100 $RUNS/norerank/vcgs_$B100
  pair $RUNS/shipped/graspnet_$B100 $RUNS/norerank/graspnet_$B100
  pair $RUNS/norerank/vcgs_$B100 $RUNS/noocclusion/vcgs_$B100
  pair $RUNS/norerank/graspnet_$B100 $RUNS/noocclusion/graspnet_$B100
  pair $RUNS/shipped/vcgs_constrained_budget1000 $RUNS/rounds1/vcgs_constrained_budget1000
  pair $RUNS/rounds1/vcgs_constrained_budget1000 $RUNS/shipped/vcgs_$B100
  pair $RUNS/rounds1/graspnet_constrained_budget1000 $RUNS/shipped/graspnet_$B100
  pair $RUNS/builtin14/vcgs_$B100 $RUNS/builtin14_norerank/vcgs_$B100
  pair $RUNS/builtin14/graspnet_$B100 $RUNS/builtin14_norerank/graspnet_$B100
} > $RUNS/paired.txt
