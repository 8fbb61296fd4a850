# @package _global_
# One batch of train and val, no checkpoints or logger files: a smoke test of the wiring.
# Without data.path it trains on a tiny store (3 built-in objects, 2 views; about 10 s to
# generate the first time, cached beside the default store).
trainer:
  fast_dev_run: 1
  enable_progress_bar: false
  callbacks: []
logger: null
store:
  path: ~/.cache/cgs/stores/debug-tiny-v3
  workers: 1
  objects: {kind: builtin, count: 3, seed: 0, families: [box, cylinder, mug]}
  grasps: {num_candidates: 64, hard_negatives: 12, collision_points: 1500}
  render: {views: 2, tabletop_views: 0, width: 160, height: 120}
  cong: {num_queries: 16}
  split: {val_fraction: 0.34, test_fraction: 0.34}
  label: {cache: null}   # the default store's label cache is of another recipe
data:
  num_workers: 0
  batch_size: 4
  grasps_per_example: 4
# No model.* fields: this overlay goes with every model (model=evaluator takes no val_samples,
# for one); tests/test_config_matrix.py builds each model under it.
