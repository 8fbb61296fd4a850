# The default set as it was until 2026-12-25 (`benchmark_set=procedural49_v1`): the same 49
# objects, labels and recipe, its tabletop views posed by trimesh's own stable-pose order and
# turn, which floating-point noise can change (experiments/table2/README.md, eighth round): a
# rebuild on another machine may differ in a few tabletop views. The rows of
# experiments/table2/procedural/ up to the eighth round were measured on it.
defaults:
  - default
  - _self_
path: ~/.cache/cgs/stores/bench-procedural49-v1
render: {stable_poses: trimesh}
