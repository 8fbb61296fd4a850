#!/usr/bin/env bash
# Picks the shipped samplers' prior temperature (sampler.latent_scale: latents drawn from
# N(0, s^2 I)) on the tuning set (conf/benchmark_set/tune.yaml, master seed 3000), never on the
# default benchmark set: each learned sampler as shipped, budget 100, 200 areas, at s = 1 (the
# prior) and 0.75 (SCALES=1.0,0.75,0.5 adds more), paired over the same areas. Resumable.
# bash experiments/grasp_quality/latent.sh            (SAMPLERS="vcgs" for one sampler)
set -euo pipefail
cd "$(dirname "$0")/../.."
PY=${PY:-.venv/bin/python}
export MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=100000000000 WANDB_MODE=offline
HERE=experiments/grasp_quality
OUT=$HERE/latent
SCALES=${SCALES:-1.0,0.75}
for s in ${SAMPLERS:-vcgs graspnet graspnet_tai}; do
  "$PY" -m cgs.benchmark -m benchmark_set=tune sampler=$s sampler.latent_scale=$SCALES \
    mode=constrained budget=100 benchmark.num_areas=200 progress=false hydra.sweep.dir=$OUT \
    'hydra.sweep.subdir=${hydra:runtime.choices.sampler}_scale${sampler.latent_scale}'
  for x in ${SCALES//,/ }; do
    [ "$x" = 1.0 ] && continue
    "$PY" experiments/table2/paired.py $OUT/${s}_scale$x $OUT/${s}_scale1.0
  done > $OUT/paired_$s.txt
  cat $OUT/paired_$s.txt
done
