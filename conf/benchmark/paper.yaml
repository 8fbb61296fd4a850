# The paper's Table II protocol: every target area of the held-out objects, top-10 executed.
defaults:
  - benchmark_schema
  - _self_
split: test
num_areas: 100000
top_k: 10
on_target_d: 0.02
constrained: true
workers: 2
