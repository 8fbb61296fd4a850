defaults:
  - benchmark_schema
  - _self_
split: test
num_areas: 20
top_k: 10
on_target_d: 0.02
constrained: true
workers: 2
