# python -m cgs.benchmark [sampler=vcgs] [mode=constrained] [budget=100] [store=PATH]
# Sweep: python -m cgs.benchmark -m budget=100,500,5000,10000 sampler=vcgs,graspnet mode=constrained,unconstrained
# Parallel jobs: hydra/launcher=joblib (local) or hydra/launcher=slurm (cluster).
defaults:
  - benchmark: default
  - benchmark_set: default
  - sampler: vcgs
  - sim: paper
  - _self_
  - experiment: null
  - debug: null

# A CONG store to evaluate (its benchmark.split); null: the default benchmark set below.
store: null
# constrained (rank only the grasps on the target area) | unconstrained (the whole cloud).
mode: constrained
# Grasps sampled per target (Table II).
budget: 100
seed: 0
# Folder for metrics.json, per_target.csv and benchmark.png; defaults to the Hydra job folder.
out: null
# Rerun a job whose folder already holds its finished results.
force: false
progress: true

# The default benchmark set (conf/benchmark_set/default.yaml): 49 procedural objects of every
# family, 7 families never trained on, free and tabletop views; generated on first use
# (resumable) and cached. benchmark_set=builtin14 is the previous default, benchmark_set=demo
# make demo's 5 objects, benchmark_set=tune the tuning set settings are picked on.

hydra:
  run:
    dir: runs/benchmark/${hydra:runtime.choices.sampler}_${mode}_budget${budget}
  sweep:
    dir: runs/benchmark/multirun
    subdir: ${hydra:runtime.choices.sampler}_${mode}_budget${budget}
