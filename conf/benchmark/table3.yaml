# The paper's real-robot protocol (Table III) in simulation: per target, sample 10 grasps at a
# time, execute the best on-target one, stop at a success or after 50 sampled.
defaults:
  - default
  - _self_
protocol: table3
round_size: 10
max_sampled: 50
# 140 of the default set's areas (benchmark.pick: every object's first by key, then by key; the
# paper: 32 targets on a real robot).
num_areas: 140
