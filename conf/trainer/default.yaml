# Lightning Trainer. Checkpoints go to <run dir>/checkpoints, with last.ckpt refreshed every
# epoch and every `checkpoint_every_n_steps` training steps (conf/train.yaml), so an
# interrupted run resumes with `ckpt_path=<run dir>/checkpoints/last.ckpt`.
_target_: lightning.Trainer
accelerator: auto
devices: 1
precision: 32-true
max_epochs: 100
log_every_n_steps: 10
gradient_clip_val: null
deterministic: false
enable_progress_bar: true
default_root_dir: ${hydra:runtime.output_dir}
callbacks:
  # The best epoch by val/loss ...
  - _target_: lightning.pytorch.callbacks.ModelCheckpoint
    dirpath: ${hydra:runtime.output_dir}/checkpoints
    filename: "epoch{epoch:03d}"
    auto_insert_metric_name: false
    save_top_k: 1
    monitor: val/loss
    mode: min
  # ... and last.ckpt after every epoch, improved or not (what ckpt_path= resumes from;
  # ModelCheckpoint's own save_last only refreshes it when a best checkpoint is written).
  - _target_: lightning.pytorch.callbacks.ModelCheckpoint
    dirpath: ${hydra:runtime.output_dir}/checkpoints
    filename: last
    monitor: null
    save_top_k: 1
    every_n_epochs: 1
    enable_version_counter: false
  # ... and within an epoch, every checkpoint_every_n_steps steps (one epoch of the default
  # store is about 34,000 steps at the default batch: hours on a CPU). Lightning lets one
  # callback save by epochs or by steps, not both: two callbacks share the file.
  - _target_: lightning.pytorch.callbacks.ModelCheckpoint
    dirpath: ${hydra:runtime.output_dir}/checkpoints
    filename: last
    monitor: null
    save_top_k: 1
    every_n_train_steps: ${checkpoint_every_n_steps}
    enable_version_counter: false
  - _target_: lightning.pytorch.callbacks.LearningRateMonitor
    logging_interval: epoch
