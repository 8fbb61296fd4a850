#!/usr/bin/env bash
# The paired differences quoted in experiments/table2/README.md, written to paired.txt
# (bash experiments/table2/paired.sh, after sweep.sh and ranking.sh).
set -euo pipefail
cd "$(dirname "$0")/../.."
PY=${PY:-.venv/bin/python}
R=experiments/table2/runs
pair() { echo "\$ python experiments/table2/paired.py $1 $2"; "$PY" experiments/table2/paired.py "$1" "$2"; echo; }
{
  pair $R/shipped/vcgs_constrained_budget100 $R/shipped/graspnet_constrained_budget100
  pair $R/shipped/vcgs_constrained_budget100 $R/shipped/graspnet_constrained_budget1000
  [ -f $R/shipped/graspnet_constrained_budget10000/per_target.csv ] && \
    pair $R/shipped/vcgs_constrained_budget100 $R/shipped/graspnet_constrained_budget10000
  pair $R/shipped/vcgs_constrained_budget100 $R/shipped/antipodal_constrained_budget100
  pair $R/shipped/vcgs_constrained_budget100 $R/shipped/graspnet_tai_constrained_budget100
  pair $R/shipped/vcgs_constrained_budget100 $R/collision/vcgs_constrained_budget100
  pair $R/collision/vcgs_constrained_budget100 $R/paper/vcgs_constrained_budget100
  pair $R/paper/vcgs_constrained_budget100 experiments/table2/ranking/vcgs_evalold_paper
  pair $R/collision/vcgs_constrained_budget100 $R/collision/graspnet_constrained_budget100
  pair $R/paper/vcgs_constrained_budget100 $R/paper/graspnet_constrained_budget100
} > experiments/table2/paired.txt
