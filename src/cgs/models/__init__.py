"""Networks (``components/``) and the LightningModules that train them (``*_module.py``).

``MODELS`` maps each input mode (the data the model is trained on, saved in every checkpoint's
hyperparameters as ``input_mode``) to its LightningModule class; :func:`load_model` uses it to
load any checkpoint of these modules without knowing its class or using Hydra.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import lightning as L
import torch

from cgs.models.cvae_module import CVAE_INPUT_MODES, GraspCVAEModule
from cgs.models.evaluator_module import EVALUATOR_INPUT_MODES, GraspEvaluatorModule

__all__ = ["MODELS", "GraspCVAEModule", "GraspEvaluatorModule", "get_model_class", "load_model"]

MODELS: dict[str, type[L.LightningModule]] = {
    **{mode: GraspCVAEModule for mode in CVAE_INPUT_MODES},
    **{mode: GraspEvaluatorModule for mode in EVALUATOR_INPUT_MODES},
}
"""Input mode (``vcgs``, ``graspnet``, ``tai``, ``evaluator``) -> LightningModule class."""


def get_model_class(name: str) -> type[L.LightningModule]:
    """The LightningModule class registered under ``name`` (an input mode).

    Raises:
        ValueError: for an unknown name, listing the valid ones.
    """
    try:
        return MODELS[name]
    except (KeyError, TypeError):
        raise ValueError(
            f"model: unknown name {name!r}; valid names are {sorted(MODELS)}"
        ) from None


def load_model(path: str | Path, map_location: Any = "cpu") -> L.LightningModule:
    """Load any checkpoint of a cgs model; the class comes from its ``input_mode`` hyperparameter.

    Args:
        path: a Lightning ``.ckpt`` file written by one of the modules in :data:`MODELS`.
        map_location: passed to ``torch.load`` (default: CPU).

    Returns:
        The module, in eval mode.
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"checkpoint: no such file {p}")
    ckpt = torch.load(p, map_location="cpu", weights_only=False)
    hp = ckpt.get("hyper_parameters") if isinstance(ckpt, dict) else None
    if not isinstance(hp, dict) or "input_mode" not in hp:
        raise ValueError(
            f"checkpoint {p}: expected hyper_parameters with an 'input_mode' key naming one of "
            f"{sorted(MODELS)}, got {None if hp is None else sorted(hp)}"
        )
    cls = get_model_class(hp["input_mode"])
    model = cls.load_from_checkpoint(p, map_location=map_location)
    model.eval()
    return model
