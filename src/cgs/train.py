"""Train a grasp network: ``python -m cgs.train model=vcgs data.path=PATH``.

Composes ``conf/train.yaml`` (data, model, trainer, logger groups), fits, and prints the final
metrics as JSON. Checkpoints land in ``<run dir>/checkpoints`` (``last.ckpt`` every epoch);
resume with ``ckpt_path=.../last.ckpt``. Logging is wandb offline unless ``logger.offline=false``.
"""

from __future__ import annotations

import json
from typing import Any

import hydra
import lightning as L
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from cgs.schemas import register_all


def run(cfg: DictConfig) -> dict[str, float]:
    """Fit the configured model on the configured data and return the final metrics."""
    L.seed_everything(int(cfg.seed), workers=True)
    datamodule = instantiate(cfg.data)
    model = instantiate(cfg.model)
    logger: Any = instantiate(cfg.logger) if cfg.get("logger") else False
    trainer: L.Trainer = instantiate(cfg.trainer, logger=logger)
    if logger:
        logger.log_hyperparams(OmegaConf.to_container(cfg, resolve=True))
    trainer.fit(model, datamodule=datamodule, ckpt_path=cfg.get("ckpt_path"))
    metrics = {k: float(v) for k, v in trainer.callback_metrics.items()}
    if cfg.get("test"):
        for row in trainer.test(model, datamodule=datamodule):
            metrics.update({k: float(v) for k, v in row.items()})
    return metrics


@hydra.main(config_path="pkg://cgs.conf", config_name="train", version_base="1.3")
def main(cfg: DictConfig) -> float | None:
    """Hydra entry point; returns ``val/loss`` for sweepers."""
    metrics = run(cfg)
    print(json.dumps(metrics, sort_keys=True))
    return metrics.get("val/loss")


if __name__ == "__main__":
    register_all()
    main()
