"""Train a grasp network: ``python -m cgs.train model=vcgs [data.path=PATH]``.

Composes ``conf/train.yaml`` (data, model, trainer, logger groups), fits, and prints the final
metrics as JSON. Without ``data.path`` it trains on the default built-in store (``store`` in
``conf/train.yaml``), generated on first use into ``~/.cache/cgs/stores/<name>`` (resumable:
interrupt it and run again). Checkpoints land in ``<run dir>/checkpoints`` (``last.ckpt``
every epoch); resume with ``ckpt_path=.../last.ckpt``. Logging is wandb offline unless
``logger.offline=false``.
"""

from __future__ import annotations

import json
import logging
import os
import sys
from pathlib import Path
from typing import Any

import hydra
import lightning as L
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from cgs.schemas import register_all

log = logging.getLogger("cgs.train")


def store_config(store: Any) -> Any:
    """The :class:`~cgs.data.config.GenerateConfig` of the ``store`` node of ``conf/train.yaml``."""
    from cgs.data.config import to_generate_config

    d = (
        OmegaConf.to_container(store, resolve=True)
        if isinstance(store, DictConfig)
        else dict(store)
    )
    assert isinstance(d, dict)
    import dataclasses

    from cgs.sim import load_sim_config

    path = str(Path(str(d.pop("path"))).expanduser())
    # The simulator's settings go into the store's config hash: a store labelled by another
    # shake test is not taken for this one.
    sim = dataclasses.asdict(load_sim_config(str(d.pop("sim", "paper"))))
    return to_generate_config({**d, "out": path, "sim": sim})


def ensure_store(store: Any, command: str = "") -> Path:
    """Generate the store that ``store`` describes unless it is already complete; its path.

    Resumable (the pipeline keeps finished objects); shows a progress bar.
    """
    from cgs.data.pipeline import config_hash, generate
    from cgs.data.store import StoreFormatError, read_store_attrs
    from cgs.generate import code_version

    gcfg = store_config(store)
    out = Path(gcfg.out)
    try:
        attrs = read_store_attrs(out)
    except (StoreFormatError, FileNotFoundError, OSError):
        attrs = {}
    wanted = config_hash(gcfg)
    if "summary" in attrs:
        if attrs.get("config_hash") == wanted:
            return out
        # A finished cache of another config (an older cgs, another shake test): say so here,
        # where the user knows the folder only as a cache, not as a generate out= folder.
        raise ValueError(
            f"{out}: this cached store was generated with another config (hash "
            f"{attrs.get('config_hash')}, expected {wanted}: made by another cgs version or "
            "shake test); delete the folder to regenerate it, or give the store another path"
        )
    log.info("building the store at %s for %s (first use; resumable)", out, command or "cgs")
    generate(gcfg, code_version=code_version(), command=command)
    return out


def _check_checkpoint(cfg: DictConfig, key: str, hint: str = "") -> str | None:
    """The checkpoint path at ``cfg[key]`` (None when unset), refused when it is not of the
    configured model's kind and architecture; ``hint`` ends the architecture message."""
    from cgs.models import CheckpointError, read_checkpoint

    path = cfg.get(key)
    if not path:
        return None
    hp = read_checkpoint(path, expected=[str(cfg.model.input_mode)])["hyper_parameters"]
    if hp["arch"] != cfg.model.get("arch", "paper"):
        raise CheckpointError(
            f"{key} {path}: expected a checkpoint of arch {cfg.model.arch!r} (model.arch), "
            f"got arch {hp['arch']!r}{hint.format(arch=hp['arch'])}"
        )
    return str(path)


def check_resume(cfg: DictConfig) -> None:
    """Refuse ``ckpt_path`` when it is not a checkpoint of the configured model."""
    _check_checkpoint(cfg, "ckpt_path", "; resume with model.arch={arch}")


def init_weights(model: Any, cfg: DictConfig) -> None:
    """Start ``model`` from the weights of ``cfg.init_weights`` (a checkpoint of the same kind
    and architecture; optimiser state and epochs are not taken: that is ``ckpt_path``)."""
    from cgs.models import CheckpointError, load_model

    path = _check_checkpoint(cfg, "init_weights")
    if path is None:
        return
    source = load_model(path)
    try:
        model.load_state_dict(source.state_dict())
    except RuntimeError as e:  # another layout (widths, latent size, ...)
        raise CheckpointError(
            f"init_weights {path}: its weights do not fit the configured model: "
            f"{str(e).splitlines()[0]}"
        ) from None
    log.info("starting from the weights of %s", path)


def run(cfg: DictConfig, command: str = "") -> dict[str, float]:
    """Fit the configured model on the configured data and return the final metrics.

    ``data.path`` equal to ``store.path`` (the default) builds that store first when needed.
    """
    every = cfg.get("checkpoint_every_n_steps")
    if every is not None and (isinstance(every, bool) or not isinstance(every, int) or every < 1):
        raise ValueError(
            f"checkpoint_every_n_steps: expected an integer >= 1 (steps between the "
            f"last.ckpt refreshes within an epoch), got {every!r}"
        )
    data_path = Path(str(cfg.data.path)).expanduser()
    if cfg.get("store") is not None and data_path == Path(str(cfg.store.path)).expanduser():
        ensure_store(cfg.store, command)
    cfg.data.path = str(data_path)
    check_resume(cfg)
    L.seed_everything(int(cfg.seed), workers=True)
    datamodule = instantiate(cfg.data)
    model = instantiate(cfg.model)
    init_weights(model, cfg)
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
    path = Path(str(cfg.data.path)).expanduser()
    if not path.is_absolute():  # relative to where the command was run, not Hydra's run dir
        path = Path(hydra.utils.get_original_cwd()) / path
    if cfg.get("store") is not None:
        cfg.store.path = str(Path(str(cfg.store.path)).expanduser())
    cfg.data.path = str(path)
    for key in ("ckpt_path", "init_weights"):
        ckpt = cfg.get(key)
        if ckpt and not Path(str(ckpt)).expanduser().is_absolute():
            cfg[key] = str(Path(hydra.utils.get_original_cwd()) / str(ckpt))
    # Only the first process of a multi-process (DDP) run generates a missing store.
    if int(os.environ.get("LOCAL_RANK", "0")) != 0 or int(os.environ.get("NODE_RANK", "0")) != 0:
        cfg.store = None
    metrics = run(cfg, command=" ".join(["python -m cgs.train", *sys.argv[1:]]))
    print(json.dumps(metrics, sort_keys=True))
    return metrics.get("val/loss")


if __name__ == "__main__":
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    register_all()
    main()
