# @package _global_
# One batch of train and val, no checkpoints or logger files: a smoke test of the wiring.
trainer:
  fast_dev_run: 1
  enable_progress_bar: false
  callbacks: []
logger: null
data:
  num_workers: 0
