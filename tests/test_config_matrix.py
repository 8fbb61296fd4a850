"""Every model composes and instantiates under every ``debug`` and ``experiment`` overlay.

An overlay (``# @package _global_``) may set ``model.*`` fields; one that sets a field only some
models take (``debug=fast`` once set ``model.val_samples``, which the evaluator has no use for)
breaks ``python -m cgs.train model=evaluator debug=fast`` at start-up. This test composes the
``train`` config as the command line would and builds what ``cgs.train.run`` builds (the
model, the DataModule and the Trainer), so such a field fails here first.

An experiment that picks its own model (``defaults: [override /model: ...]``, as the
``*_paper`` ones do) is composed as it is meant to be run, alone and under each ``debug``
overlay; one that does not is crossed with every model.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
import yaml
from hydra import compose
from hydra.core.hydra_config import HydraConfig
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf, open_dict

import cgs.conf

CONF = Path(cgs.conf.__file__).parent
MODELS = sorted(p.stem for p in (CONF / "model").glob("*.yaml"))
DEBUGS = sorted(p.stem for p in (CONF / "debug").glob("*.yaml"))
EXPERIMENTS = sorted(p.stem for p in (CONF / "experiment").glob("*.yaml"))

# Built at full width every network takes a few seconds on a shared CPU; a narrow layout
# builds the same classes with the same arguments.
SMALL = [
    "model.sa_npoints=[32,8]",
    "model.sa_nsamples=[16,16]",
    "model.sa_mlps=[[16,16],[16,32],[32,32]]",
    "model.fc_dims=[64,64]",
]

pytestmark = pytest.mark.usefixtures("hydra_ctx")


def experiment_model(name: str) -> str | None:
    """The model an experiment selects in its defaults list (``override /model: X``), if any."""
    doc = yaml.safe_load((CONF / "experiment" / f"{name}.yaml").read_text()) or {}
    for entry in doc.get("defaults", []):
        if isinstance(entry, dict):
            for key, value in entry.items():
                if key.replace("override", "").strip().strip("/") == "model":
                    return str(value)
    return None


def _cases() -> list[tuple[str | None, str | None, str | None]]:
    """(model, experiment, debug) triples; None leaves that choice to the config."""
    cases: list[tuple[str | None, str | None, str | None]] = [
        (m, None, d) for m in MODELS for d in DEBUGS
    ]
    for exp in EXPERIMENTS:
        own = experiment_model(exp)
        for debug in [None, *DEBUGS]:
            if own is not None:
                cases.append((None, exp, debug))
            else:
                cases += [(m, exp, debug) for m in MODELS]
    return cases


def _id(case: tuple[str | None, str | None, str | None]) -> str:
    return "-".join(
        f"{k}={v}" for k, v in zip(("model", "experiment", "debug"), case, strict=True) if v
    )


def test_every_experiment_and_debug_is_covered() -> None:
    cases = _cases()
    assert {d for _, _, d in cases} >= set(DEBUGS)
    assert {e for _, e, _ in cases} >= set(EXPERIMENTS)
    assert {m for m, _, _ in cases if m} | {
        experiment_model(e) for _, e, _ in cases if e and experiment_model(e)
    } == set(MODELS)


def test_experiment_model_reads_the_defaults_list() -> None:
    assert experiment_model("vcgs_paper") == "vcgs"
    assert experiment_model("evaluator_paper") == "evaluator"


@pytest.mark.parametrize(
    ("model", "experiment", "debug"), [pytest.param(*c, id=_id(c)) for c in _cases()]
)
def test_train_config_builds(
    model: str | None,
    experiment: str | None,
    debug: str | None,
    tmp_path: Path,
) -> None:
    # Building the DataModule does not open the store (setup() does): any path will do.
    overrides = [f"data.path={tmp_path / 'store.zarr'}", *SMALL]
    if model:
        overrides.append(f"model={model}")
    if experiment:
        overrides.append(f"experiment={experiment}")
    if debug:
        overrides.append(f"debug={debug}")
    cfg = compose("train", overrides=overrides, return_hydra_config=True)
    choices = cfg.hydra.runtime.choices
    assert choices["model"] == (model or experiment_model(str(experiment)))
    if not torch.cuda.is_available() and cfg.trainer.get("accelerator") == "gpu":
        # The *_paper experiments are sized for a GPU: build the rest on the CPU.
        with open_dict(cfg):
            cfg.trainer.accelerator = "cpu"
            cfg.trainer.precision = "32-true"
    _set_output_dir(cfg, tmp_path)

    net = instantiate(cfg.model)
    assert type(net).__name__ == cfg.model._target_.rsplit(".", 1)[-1]
    assert net.hparams["input_mode"] == cfg.model.input_mode
    # Every model.* field the overlays set reached the module.
    for key, value in cfg.model.items():
        if key != "_target_":
            assert net.hparams[key] == _plain(value), key
    datamodule = instantiate(cfg.data)
    assert datamodule.hparams["mode"] == cfg.model.input_mode
    trainer = instantiate(cfg.trainer, logger=False)
    if debug == "fast":
        assert trainer.fast_dev_run == 1


def _set_output_dir(cfg: DictConfig, out: Path) -> None:
    # ${hydra:runtime.output_dir} only resolves inside a run; point it at out.
    with open_dict(cfg):
        cfg.hydra.runtime.output_dir = str(out)
    HydraConfig.instance().set_config(cfg)


def _plain(value: object) -> object:
    if isinstance(value, DictConfig) or OmegaConf.is_list(value):
        return OmegaConf.to_container(value, resolve=True)  # type: ignore[arg-type]
    return value


def test_debug_fast_store_is_the_same_under_every_training_store(hydra_ctx) -> None:
    """debug=fast replaces the training store with the tiny one; nothing of the default store
    (its tabletop views, its families) may leak into it and change its hash."""
    from hydra import compose

    from cgs.data.pipeline import config_hash
    from cgs.train import store_config

    stores = {
        name: store_config(compose("train", overrides=["debug=fast", f"train_store={name}"]).store)
        for name in ("procedural100", "procedural250", "procedural650", "builtin48")
    }
    hashes = {name: config_hash(s) for name, s in stores.items()}
    assert len(set(hashes.values())) == 1, hashes
    # Nor its label cache, which belongs to another recipe and would be refused.
    assert {name: s.label.cache for name, s in stores.items()} == dict.fromkeys(stores)
