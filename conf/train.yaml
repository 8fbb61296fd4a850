# python -m cgs.train model=vcgs [data.path=PATH] [trainer=ddp] [experiment=...] [debug=fast]
# Inspect the composed config with `--cfg job`, the defaults tree with `--info defaults-tree`.
defaults:
  - data: cong
  - model: vcgs
  - trainer: default
  - logger: wandb
  - _self_
  - experiment: null
  - debug: null

seed: 0
# Resume an interrupted run: ckpt_path=<old run dir>/checkpoints/last.ckpt
ckpt_path: null
# Run the test split after fitting.
test: false

# The default training store: 48 built-in objects (14 families), 700 grasps each labelled by
# the shake test (conf/sim/<store.sim>.yaml; v2 trained the shipped weights, with the ACRONYM
# mug beside it: make pretrained), 16 views, 50 target areas per view; 10 % of the objects
# held out for val, 10 % for test. Generated on first use when data.path is left at its
# default (resumable; see the README for its size and generation time). Fields are those of
# `python -m cgs.generate` (conf/generate.yaml).
store:
  path: ~/.cache/cgs/stores/builtin48-v3
  sim: paper            # conf/sim preset that labels the grasps (its settings are hashed)
  workers: 2
  objects: {kind: builtin, count: 48, seed: 0}
  grasps: {num_candidates: 600, hard_negatives: 100}
  render: {views: 16}
  split: {val_fraction: 0.1, test_fraction: 0.1}

# The DataModule serves what the model was built for (vcgs | graspnet | tai | evaluator).
data:
  path: ${store.path}
  mode: ${model.input_mode}

hydra:
  run:
    dir: runs/train/${hydra:runtime.choices.model}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: runs/train/multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra:job.num}
