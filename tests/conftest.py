"""Shared fixtures: a tiny CONG store built once per session, and the ACRONYM sample."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from small_models import SMALL_LAYOUT

# Offline logging and headless rendering for every test, whatever the caller's shell says.
os.environ.setdefault("WANDB_MODE", "offline")
os.environ.setdefault("MUJOCO_GL", "egl")

REPO = Path(__file__).resolve().parents[1]
ACRONYM_DIR = REPO.parent / "shared" / "data" / "acronym"


@pytest.fixture(scope="session")
def tiny_store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A small CONG store (a couple of built-in objects) written by the real pipeline."""
    from cgs.data import build_tiny_store

    return build_tiny_store(tmp_path_factory.mktemp("cong") / "tiny.zarr")


@pytest.fixture
def hydra_ctx():
    """Hydra initialised on the packaged config tree (``cgs.conf``), with every schema."""
    from hydra import initialize_config_module
    from hydra.core.global_hydra import GlobalHydra

    from cgs.schemas import register_all

    register_all()
    GlobalHydra.instance().clear()
    with initialize_config_module("cgs.conf", version_base="1.3"):
        yield
    GlobalHydra.instance().clear()


@pytest.fixture(scope="session")
def acronym_dir() -> Path:
    """The one-object ACRONYM sample beside the repository; skips where it is absent."""
    if not ACRONYM_DIR.is_dir():
        pytest.skip(f"ACRONYM sample not found at {ACRONYM_DIR}")
    return ACRONYM_DIR


def save_untrained_checkpoint(path: Path, input_mode: str) -> Path:
    """Write a narrow, untrained model of ``input_mode`` as a Lightning checkpoint."""
    import lightning as L
    import torch

    from cgs.models import GraspCVAEModule, GraspEvaluatorModule

    if input_mode == "evaluator":
        model: L.LightningModule = GraspEvaluatorModule(**SMALL_LAYOUT)
    else:
        model = GraspCVAEModule(
            input_mode=input_mode, in_features=1 if input_mode == "vcgs" else 0, **SMALL_LAYOUT
        )
    ckpt = {
        "state_dict": model.state_dict(),
        "hyper_parameters": dict(model.hparams),
        "pytorch-lightning_version": L.__version__,
    }
    torch.save(ckpt, path)
    return path


@pytest.fixture(scope="session")
def untrained_checkpoints(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Narrow untrained checkpoints of every model kind (wiring tests, not quality)."""
    root = tmp_path_factory.mktemp("ckpt")
    modes = ("vcgs", "graspnet", "tai", "evaluator")
    return {m: save_untrained_checkpoint(root / f"{m}.ckpt", m) for m in modes}
