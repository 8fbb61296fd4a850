# @package _global_
# A small store for tests and smoke runs: 4 built-in objects, 2 views each, few grasps
# (python -m cgs.generate preset=tiny out=PATH; under 3 minutes on 2 cores).
objects:
  count: 4
grasps:
  num_candidates: 150
  hard_negatives: 30
render:
  views: 2
cong:
  num_queries: 50
split:
  val_fraction: 0.25
  test_fraction: 0.25
