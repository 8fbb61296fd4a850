# @package _global_
# Overfit a handful of batches: the loss must fall, or something is wired wrong.
trainer:
  overfit_batches: 4
  max_epochs: 50
  callbacks: []
data:
  num_workers: 0
