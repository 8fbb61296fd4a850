# python -m cgs.benchmark store=PATH [sampler=antipodal] [sim=paper] [budget=100]
# Sweep budgets: python -m cgs.benchmark -m budget=100,500,5000,10000 store=PATH
defaults:
  - benchmark: default
  - sampler: antipodal
  - sim: paper
  - _self_
  - experiment: null
  - debug: null

# CONG store to evaluate (its held-out split by default).
store: ???
# Grasps sampled per target area.
budget: 100
seed: 0
# Folder for metrics.json, per_area.csv and the plot; defaults to the Hydra run folder.
out: null
progress: true

hydra:
  run:
    dir: runs/benchmark/${hydra:runtime.choices.sampler}/budget${budget}_${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: runs/benchmark/multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra:runtime.choices.sampler}_budget${budget}
