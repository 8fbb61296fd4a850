#!/usr/bin/env bash
# Generation throughput at paper settings (2000 candidates + 200 perturbed per object, 100 views,
# K = 50), builtin objects, sim labels (conf/sim/paper.yaml), 2 worker processes on 2 cores.
# Writes the store under /tmp (not in git) and copies its stats report here.
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=${OUT:-/tmp/cgs_bench_generate}
N=${N:-4}
export MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=100000000000
/usr/bin/time -v .venv/bin/python -m cgs.generate objects=builtin objects.count=$N out=$OUT overwrite=true workers=2 \
  hydra.run.dir=/tmp/cgs_bench_hydra 2>&1 | grep -v "it/s\]\|obj/s\]" | tee experiments/data/generate_log.txt
cp $OUT/stats.json experiments/data/generate_stats.json
cp $OUT/grasps_per_area.png docs/data_grasps_per_area.png
du -sb $OUT --exclude=shards --exclude=cache | tee -a experiments/data/generate_log.txt
