# @package _global_
# vcgs trained as the released VCGS code trains it: Adam lr 2e-4 (beta1 0.9), batch 64,
# 100 epochs at constant LR, then a linear decay over 100 more. Sized for a GPU:
#   python -m cgs.train experiment=vcgs_paper data.path=PATH
defaults:
  - override /model: vcgs
  - override /trainer: gpu

model:
  lr: 2.0e-4
  constant_epochs: 100
  decay_epochs: 100
trainer:
  max_epochs: 200
data:
  batch_size: 64
