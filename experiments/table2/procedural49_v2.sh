#!/usr/bin/env bash
# Table II on the default set as a user rebuilds it today (bench-procedural49-v2: canonical
# stable poses, so its tabletop views do not depend on floating-point noise) with the targets
# picked by key (benchmark.pick=keyed: a rebuild with an area more or less elsewhere keeps every
# other target). The shipped samplers as a user gets them, 500 of the set's areas:
#   bash experiments/table2/procedural49_v2.sh             # every job, then paired.txt
#   ONLY="shipped" bash experiments/table2/procedural49_v2.sh   # one job folder
#   PAIRS_ONLY=1 bash experiments/table2/procedural49_v2.sh     # paired.txt from the rows
# Rows go to experiments/table2/procedural49_v2/; the rows of the set's first build (v1, spread
# targets) stay in experiments/table2/procedural/ (procedural.sh).
set -euo pipefail
cd "$(dirname "$0")/../.."
PY=${PY:-.venv/bin/python}
export MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=100000000000 WANDB_MODE=offline
RUNS=experiments/table2/procedural49_v2
AREAS="benchmark.num_areas=500 benchmark.pick=keyed"
bench() { # bench SUBFOLDER OVERRIDES...: one sweep into RUNS/SUBFOLDER and its table
  [ -n "${PAIRS_ONLY:-}" ] && return 0
  local dir=$1; shift
  if [ -n "${ONLY:-}" ] && [[ " $ONLY " != *" ${KEY:-$dir} "* ]]; then return 0; fi
  "$PY" -m cgs.benchmark -m hydra.sweep.dir="$RUNS/$dir" progress=false benchmark_set=default "$@"
  "$PY" -m cgs.report "$RUNS/$dir" --out "$RUNS/$dir"
}
bench shipped sampler=vcgs,graspnet,graspnet_tai mode=constrained budget=100 $AREAS benchmark.random_k=0
bench shipped_random sampler=vcgs mode=constrained budget=100 $AREAS
bench shipped1000 sampler=vcgs,graspnet mode=constrained budget=1000 $AREAS benchmark.random_k=0
bench shipped500 sampler=vcgs,graspnet mode=constrained budget=500 $AREAS benchmark.random_k=0
bench shipped5000 sampler=vcgs mode=constrained budget=5000 $AREAS benchmark.random_k=0
bench shipped10k sampler=graspnet mode=constrained budget=10000 $AREAS benchmark.random_k=0
pair() {
  if [ ! -f "$1/per_target.csv" ] || [ ! -f "$2/per_target.csv" ]; then
    echo "(not run yet: $1 or $2)"; echo; return 0
  fi
  echo "\$ python experiments/table2/paired.py $1 $2"; "$PY" experiments/table2/paired.py "$1" "$2"; echo
}
B100=constrained_budget100
B1000=constrained_budget1000
{
  pair $RUNS/shipped/vcgs_$B100 $RUNS/shipped/graspnet_$B100
  pair $RUNS/shipped/vcgs_$B100 $RUNS/shipped/graspnet_tai_$B100
  pair $RUNS/shipped1000/vcgs_$B1000 $RUNS/shipped/vcgs_$B100
  pair $RUNS/shipped1000/graspnet_$B1000 $RUNS/shipped/graspnet_$B100
  pair $RUNS/shipped1000/vcgs_$B1000 $RUNS/shipped1000/graspnet_$B1000
  pair $RUNS/shipped/vcgs_$B100 $RUNS/shipped1000/graspnet_$B1000
  pair $RUNS/shipped500/vcgs_constrained_budget500 $RUNS/shipped/vcgs_$B100
  pair $RUNS/shipped500/graspnet_constrained_budget500 $RUNS/shipped/graspnet_$B100
  pair $RUNS/shipped500/vcgs_constrained_budget500 $RUNS/shipped500/graspnet_constrained_budget500
  pair $RUNS/shipped1000/vcgs_$B1000 $RUNS/shipped500/vcgs_constrained_budget500
  pair $RUNS/shipped1000/graspnet_$B1000 $RUNS/shipped500/graspnet_constrained_budget500
  pair $RUNS/shipped5000/vcgs_constrained_budget5000 $RUNS/shipped1000/vcgs_$B1000
  pair $RUNS/shipped5000/vcgs_constrained_budget5000 $RUNS/shipped/vcgs_$B100
  pair $RUNS/shipped10k/graspnet_constrained_budget10000 $RUNS/shipped1000/graspnet_$B1000
  pair $RUNS/shipped10k/graspnet_constrained_budget10000 $RUNS/shipped/graspnet_$B100
  pair $RUNS/shipped5000/vcgs_constrained_budget5000 $RUNS/shipped10k/graspnet_constrained_budget10000
  pair $RUNS/shipped/vcgs_$B100 $RUNS/shipped10k/graspnet_constrained_budget10000
} > $RUNS/paired.txt
cat $RUNS/paired.txt
dirs=()
for d in shipped shipped500 shipped1000 shipped5000 shipped10k; do
  if [ -f "$RUNS/$d/table.md" ]; then dirs+=("$RUNS/$d"); fi
done
if [ ${#dirs[@]} -gt 0 ]; then
  "$PY" -m cgs.report "${dirs[@]}" --out "$RUNS/budgets" > /dev/null
  echo "the budgets side by side: $RUNS/budgets/table.md"
fi
