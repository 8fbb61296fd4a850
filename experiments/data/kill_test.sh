#!/usr/bin/env bash
# Resumability under SIGKILL: start `cgs.generate preset=tiny`, kill -9 its whole process group
# after T seconds, for several T, then let a last run finish; the store must equal an
# uninterrupted run's, array for array. Output: experiments/data/kill_test.txt.
set -uo pipefail
cd "$(dirname "$0")/../.."
export MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=100000000000
PY=.venv/bin/python
REF=/tmp/cgs_kill_ref OUT=/tmp/cgs_kill_run
rm -rf $REF $OUT
$PY -m cgs.generate preset=tiny out=$REF progress=false hydra.run.dir=/tmp/cgs_kill_h >/dev/null 2>&1
for T in ${TIMES:-10 12 13 14 15 16}; do
  setsid $PY -m cgs.generate preset=tiny out=$OUT progress=false hydra.run.dir=/tmp/cgs_kill_h >/dev/null 2>&1 &
  PID=$!
  sleep $T
  if kill -9 -- -$PID 2>/dev/null; then
    shards=$(ls $OUT/shards 2>/dev/null | grep -c '\.json$')
    echo "killed after ${T}s: $shards shard manifests on disk, committed: $($PY -c "import json;print(json.load(open('$OUT/zarr.json'))['attributes'].get('next_object'))" 2>/dev/null)"
  else
    echo "run finished before ${T}s"
  fi
  wait $PID 2>/dev/null
done
$PY -m cgs.generate preset=tiny out=$OUT progress=false hydra.run.dir=/tmp/cgs_kill_h 2>/dev/null | grep "objects:"
$PY - <<PYEOF
import numpy as np, zarr
a = zarr.open_group("$REF", mode="r"); b = zarr.open_group("$OUT", mode="r")
bad = [f"{g}/{n}" for g in ("objects", "grasps", "views", "examples") for n, x in a[g].arrays()
       if not np.array_equal(np.asarray(x[:]), np.asarray(b[g][n][:]))]
print("final store identical to the uninterrupted run" if not bad else f"DIFFERENT: {bad}")
PYEOF
