"""Checkpoints describe themselves: save, load without Hydra, identical outputs."""

from __future__ import annotations

from pathlib import Path

import lightning as L
import pytest
import torch
from model_testing import SMALL, DictDataset, cvae_batch, evaluator_batch
from omegaconf import OmegaConf

from cgs.models import GraspCVAEModule, GraspEvaluatorModule, load_model
from cgs.models._base import LinearDecay

# Lightning 2.6 on torch 2.13 warns about its own pytree use; not ours to fix.
pytestmark = pytest.mark.filterwarnings("ignore:`isinstance\\(treespec, LeafSpec\\)`")

CASES = {
    "vcgs": (GraspCVAEModule, {"input_mode": "vcgs", "in_features": 1}),
    "graspnet": (GraspCVAEModule, {"input_mode": "graspnet", "in_features": 0}),
    "tai_pose7": (
        GraspCVAEModule,
        {"input_mode": "tai", "in_features": 0, "grasp_encoding": "pose7"},
    ),
    "evaluator": (GraspEvaluatorModule, {"input_mode": "evaluator"}),
}


def _batch(kwargs: dict) -> dict[str, torch.Tensor]:
    if kwargs["input_mode"] == "evaluator":
        return evaluator_batch(8, 128)
    return cvae_batch(8, 128, kwargs["in_features"])


def _fit_one_step(model: L.LightningModule, batch: dict, tmp_path: Path) -> L.Trainer:
    loader = torch.utils.data.DataLoader(DictDataset(batch), batch_size=4)
    trainer = L.Trainer(
        accelerator="cpu",
        devices=1,
        fast_dev_run=1,
        logger=False,
        enable_checkpointing=False,
        enable_progress_bar=False,
        enable_model_summary=False,
        default_root_dir=tmp_path,
    )
    trainer.fit(model, train_dataloaders=loader, val_dataloaders=loader)
    return trainer


def _outputs(model: L.LightningModule, batch: dict) -> list[torch.Tensor]:
    model.eval()
    with torch.no_grad():
        if isinstance(model, GraspEvaluatorModule):
            scores = model.score(batch["points"][0], batch["grasps"], chunk_size=3)
            assert scores.shape == (len(batch["grasps"]),)
            return [model(batch["points"], batch["grasps"]), scores]
        out = model(batch["points"], batch["features"], batch["grasps"])
        gen = torch.Generator().manual_seed(0)
        sampled = model.sample(batch["points"][0], batch["features"][0], 5, generator=gen)
        return [out["grasps"], out["mu"], out["logvar"], sampled]


@pytest.mark.parametrize("case", sorted(CASES))
def test_checkpoint_round_trip(case: str, tmp_path: Path) -> None:
    cls, kwargs = CASES[case]
    # Lists arrive as OmegaConf ListConfigs from Hydra; the checkpoint must still be plain.
    layout = OmegaConf.create(SMALL)
    model = cls(**kwargs, **{k: layout[k] for k in SMALL})
    batch = _batch(kwargs)
    trainer = _fit_one_step(model, batch, tmp_path)
    path = tmp_path / "model.ckpt"
    trainer.save_checkpoint(path)

    raw = torch.load(path, map_location="cpu", weights_only=True)
    assert raw["hyper_parameters"]["input_mode"] == kwargs["input_mode"]
    assert raw["hyper_parameters"]["sa_mlps"] == SMALL["sa_mlps"]
    assert type(raw["hyper_parameters"]["sa_mlps"]) is list

    expected = _outputs(model, batch)
    assert not load_model(path).training
    for loaded in (cls.load_from_checkpoint(path), load_model(path)):
        assert type(loaded) is cls
        for a, b in zip(_outputs(loaded, batch), expected, strict=True):
            assert torch.equal(a, b)


def test_load_model_errors(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="no such file"):
        load_model(tmp_path / "missing.ckpt")
    bad = tmp_path / "bad.ckpt"
    torch.save({"hyper_parameters": {"input_mode": "diffusion"}}, bad)
    with pytest.raises(ValueError, match="valid names are"):
        load_model(bad)
    torch.save({"state_dict": {}}, bad)
    with pytest.raises(ValueError, match="'input_mode' key"):
        load_model(bad)


def test_linear_decay_schedule() -> None:
    f = LinearDecay(constant_epochs=3, decay_epochs=4)
    assert [round(f(e), 6) for e in range(9)] == [1, 1, 1, 0.8, 0.6, 0.4, 0.2, 0, 0]
    model = GraspCVAEModule(decay_epochs=4, constant_epochs=3, **SMALL)
    conf = model.configure_optimizers()
    assert conf["optimizer"].defaults["lr"] == 2e-4
    assert conf["optimizer"].defaults["betas"] == (0.9, 0.999)
    assert isinstance(GraspCVAEModule(**SMALL).configure_optimizers(), torch.optim.Adam)
