# python -m cgs.train model=vcgs data.path=PATH [trainer=gpu] [experiment=...] [debug=fast]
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

# The DataModule serves what the model was built for (vcgs | graspnet | tai | evaluator).
data:
  mode: ${model.input_mode}

hydra:
  run:
    dir: runs/train/${hydra:runtime.choices.model}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: runs/train/multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra:job.num}
