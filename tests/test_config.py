"""Every config group composes, validates against its schema, and instantiates what it names.

Renaming a class or a field cannot silently break a YAML file: this test walks ``conf/`` itself,
so a new option is covered the moment it is added.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from hydra import compose
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf, open_dict

import cgs.conf

CONF = Path(cgs.conf.__file__).parent
PRIMARY = sorted(p.stem for p in CONF.glob("*.yaml"))
GROUPS = {
    d.name: sorted(p.stem for p in d.glob("*.yaml"))
    for d in sorted(CONF.iterdir())
    if d.is_dir() and not d.name.startswith(("_", ".")) and d.name != "hydra"
}
# Groups whose options are whole-config overlays (``# @package _global_``).
GLOBAL_GROUPS = {"experiment", "debug", "preset"}
# The primary config each group is composed under.
HOST = {
    "sim": "simcheck",
    "objects": "generate",
    "benchmark": "benchmark",
    "sampler": "benchmark",
    "benchmark_set": "benchmark",
    "train_store": "train",
    "target": "sample",
}


# Every test composes inside the shared Hydra context of tests/conftest.py.
pytestmark = pytest.mark.usefixtures("hydra_ctx")


def _compose(primary: str, overrides: list[str]) -> DictConfig:
    return compose(primary, overrides=overrides, return_hydra_config=True)


def _resolve_runtime(cfg: DictConfig, tmp_path: Path) -> DictConfig:
    # ${hydra:runtime.output_dir} only resolves inside a run; point it at tmp_path.
    with open_dict(cfg):
        cfg.hydra.runtime.output_dir = str(tmp_path)
        cfg.hydra.runtime.choices = cfg.hydra.runtime.get("choices", {})
    from hydra.core.hydra_config import HydraConfig

    HydraConfig.instance().set_config(cfg)
    return cfg


def test_conf_tree_has_the_groups_later_work_needs() -> None:
    needed = {"model", "data", "trainer", "logger", "sim", "benchmark", "experiment", "debug"}
    assert needed <= set(GROUPS), f"missing config groups: {needed - set(GROUPS)}"
    assert {"train", "benchmark", "generate", "simcheck"} <= set(PRIMARY)


@pytest.mark.parametrize("primary", PRIMARY)
def test_primary_configs_compose(primary: str) -> None:
    cfg = _compose(primary, [])
    assert isinstance(cfg, DictConfig)


@pytest.mark.parametrize(
    ("group", "option"),
    [(g, o) for g, opts in GROUPS.items() for o in opts if not o.endswith("_schema")],
)
def test_group_option_composes_and_instantiates(
    group: str, option: str, tmp_path: Path, tiny_store: Path, untrained_checkpoints
) -> None:
    if group in GLOBAL_GROUPS:
        host = {"preset": "generate"}.get(group, "train")
        extra = [f"data.path={tiny_store}"] if host == "train" else []
        cfg = _compose(host, [f"{group}={option}", *extra])
        assert cfg.hydra.runtime.choices[group] == option
        return
    host = HOST.get(group, "train")
    overrides = [f"{group}={option}"]
    if host == "train":
        overrides.append(f"data.path={tiny_store}")
    if group == "sampler" and option == "model":
        overrides += [
            f"sampler.checkpoint={untrained_checkpoints['vcgs']}",
            f"sampler.evaluator={untrained_checkpoints['evaluator']}",
        ]
    if group == "trainer" and option == "gpu" and not torch.cuda.is_available():
        # No GPU here: instantiate the rest of the config on the CPU.
        overrides += ["trainer.accelerator=cpu", "trainer.precision=32-true"]
    cfg = _resolve_runtime(_compose(host, overrides), tmp_path)
    node = cfg["store" if group == "train_store" else group]  # train_store: @package store
    if group in ("benchmark_set", "train_store"):
        # A store description (cgs.generate's fields): building its config validates it.
        from cgs.train import store_config

        gcfg = store_config(node)
        assert type(gcfg).__name__ == "GenerateConfig"
        assert Path(gcfg.out) == Path(node.path).expanduser()
        return
    if "_target_" in node:
        obj = instantiate(node)
        assert obj is not None
    else:
        # A schema-backed group: converting to the dataclass runs its validation.
        obj = OmegaConf.to_object(node)
        assert type(obj).__name__.endswith("Config"), type(obj)
