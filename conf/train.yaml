# python -m cgs.train model=vcgs [data.path=PATH] [trainer=ddp] [experiment=...] [debug=fast]
# Inspect the composed config with `--cfg job`, the defaults tree with `--info defaults-tree`.
defaults:
  - train_store: procedural650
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
# last.ckpt is also written every this many training steps within an epoch (an integer >= 1).
checkpoint_every_n_steps: 1000
# Start from another run's weights (same model kind and arch; a fresh optimiser and schedule):
# init_weights=src/cgs/pretrained/vcgs.ckpt fine-tunes the shipped vcgs on your store.
init_weights: null
# Run the test split after fitting.
test: false

# The training store (conf/train_store/, read as `store`): procedural650 (default: 650 procedural
# objects of 31 families, about 500 stored, free and tabletop views; its shake-test labels ship,
# so a first build takes minutes), procedural250 (its first 250), procedural100 (its first 100)
# or builtin48 (the 48 built-in objects the first shipped weights learned from;
# `train_store=builtin48`). Generated on first use when data.path is left at its default.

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
