"""Every ``conf/model`` option builds with its defaults and trains one step; the registry."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_module
from hydra.core.global_hydra import GlobalHydra
from hydra.utils import instantiate
from model_testing import cvae_batch, evaluator_batch
from omegaconf import OmegaConf

import cgs.conf
from cgs.models import MODELS, GraspCVAEModule, GraspEvaluatorModule, get_model_class

MODEL_CONF = Path(cgs.conf.__file__).parent / "model"
OPTIONS = sorted(p.stem for p in MODEL_CONF.glob("*.yaml"))
EXPECTED = {
    "vcgs": (GraspCVAEModule, "vcgs", 1),
    "graspnet": (GraspCVAEModule, "graspnet", 0),
    "graspnet_tai": (GraspCVAEModule, "tai", 0),
    "evaluator": (GraspEvaluatorModule, "evaluator", None),
}


def _compose_model(option: str):
    GlobalHydra.instance().clear()
    try:
        with initialize_config_module("cgs.conf", version_base="1.3"):
            return compose(overrides=[f"+model={option}"]).model
    finally:
        GlobalHydra.instance().clear()


def test_every_option_is_known() -> None:
    assert set(OPTIONS) == set(EXPECTED)


@pytest.mark.filterwarnings("ignore:You are trying to `self.log\\(\\)`")
@pytest.mark.parametrize("option", OPTIONS)
def test_option_builds_from_defaults_and_trains_a_step(option: str) -> None:
    cfg = _compose_model(option)
    assert cfg == OmegaConf.load(MODEL_CONF / f"{option}.yaml")
    model = instantiate(cfg)
    cls, mode, c = EXPECTED[option]
    assert type(model) is cls and model.input_mode == mode
    assert MODELS[cfg.input_mode] is cls
    # Hyperparameters are plain Python types, whatever Hydra passed in.
    for value in model.hparams.values():
        assert type(value) in (int, float, str, bool, list), (type(value), value)
    assert model.hparams["sa_mlps"] == [[64, 64, 128], [128, 128, 256], [256, 256, 512]]
    batch = cvae_batch(2, 256, c) if c is not None else evaluator_batch(2, 256)
    model.train()
    loss = model.training_step(batch, 0)
    assert torch.isfinite(loss)
    loss.backward()
    grads = [p.grad for p in model.parameters()]
    assert all(g is not None and torch.isfinite(g).all() for g in grads)


def test_unknown_model_name_lists_the_valid_ones() -> None:
    with pytest.raises(
        ValueError, match=r"valid names are \['evaluator', 'graspnet', 'tai', 'vcgs'\]"
    ):
        get_model_class("diffusion")
    with pytest.raises(ValueError, match="input_mode: expected one of"):
        GraspCVAEModule(input_mode="evaluator")
    with pytest.raises(ValueError, match="input_mode: expected one of"):
        GraspEvaluatorModule(input_mode="vcgs")
