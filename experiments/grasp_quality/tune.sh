#!/usr/bin/env bash
# Picks the shipped occlusion cost on the tuning set (conf/benchmark_set/tune.yaml: 31 stored
# objects of the training families, master seed 3000), never on the default benchmark set:
#  1. pool.py shake-tests every kept grasp of the shipped vcgs and graspnet on 160 of its
#     targets (about 20 min on 2 cores; resumable: finished objects are kept);
#  2. rank.py replays rankings on that pool offline over a grid of depth and weight;
#  3. the benchmark, refinement included, with the picked setting against none (200 areas),
#     and with the cost in the ranking only.
# The benchmark runs here predate the re-ranker (sampler.rerank=false reproduces them; make reranker
# fits it on pool_tune and a second pool with the camera).
# bash experiments/grasp_quality/tune.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
PY=${PY:-.venv/bin/python}
export MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=100000000000 WANDB_MODE=offline
HERE=experiments/grasp_quality
"$PY" $HERE/pool.py $HERE/pool_tune --set tune --areas 160
"$PY" $HERE/rank.py $HERE/pool_tune --depths 0.03 0.05 0.1 0.3 --min-points 20 \
  --weights 2 4 8 16 32 --json $HERE/rank_tune.json > $HERE/rank_tune.txt
cat $HERE/rank_tune.txt
"$PY" -m cgs.benchmark -m benchmark_set=tune sampler.rerank=false sampler=vcgs,graspnet sampler.occlusion_depth=0,0.05 \
  mode=constrained budget=100 benchmark.num_areas=200 progress=false hydra.sweep.dir=$HERE/tune \
  'hydra.sweep.subdir=${hydra:runtime.choices.sampler}_occl${sampler.occlusion_depth}'
# The cost in the ranking only (refinement climbs the score alone).
"$PY" -m cgs.benchmark -m benchmark_set=tune sampler.rerank=false sampler=vcgs sampler.occlusion_in_refinement=false \
  mode=constrained budget=100 benchmark.num_areas=200 progress=false hydra.sweep.dir=$HERE/tune \
  'hydra.sweep.subdir=${hydra:runtime.choices.sampler}_occl${sampler.occlusion_depth}_rankonly'
{
  "$PY" experiments/table2/paired.py $HERE/tune/vcgs_occl0.05 $HERE/tune/vcgs_occl0
  "$PY" experiments/table2/paired.py $HERE/tune/vcgs_occl0.05_rankonly $HERE/tune/vcgs_occl0.05
  "$PY" experiments/table2/paired.py $HERE/tune/graspnet_occl0.05 $HERE/tune/graspnet_occl0
} > $HERE/tune/paired.txt
# Ten refinement steps instead of the shipped five (the same 200 areas).
"$PY" -m cgs.benchmark -m benchmark_set=tune sampler.rerank=false sampler=vcgs sampler.refine=10 \
  mode=constrained budget=100 benchmark.num_areas=200 progress=false hydra.sweep.dir=$HERE/tune \
  'hydra.sweep.subdir=${hydra:runtime.choices.sampler}_refine${sampler.refine}'
