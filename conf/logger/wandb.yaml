# Offline by default: no account, no network. Sync later with `wandb sync <run dir>/wandb`,
# or log online with `logger.offline=false` after `wandb login`.
_target_: lightning.pytorch.loggers.WandbLogger
project: cgs
offline: true
save_dir: ${hydra:runtime.output_dir}
log_model: false
