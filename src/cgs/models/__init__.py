"""Networks (``components/``) and the LightningModules that train them (``*_module.py``).

``MODELS`` maps each input mode (the data the model is trained on, saved in every checkpoint's
hyperparameters as ``input_mode``) to its LightningModule class; :func:`load_model` uses it to
load any checkpoint of these modules without knowing its class or using Hydra.
"""

from __future__ import annotations

import inspect
import pickle
import zipfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import lightning as L
import torch

from cgs.models._base import ARCHS, FORMAT_VERSION
from cgs.models.cvae_module import CVAE_INPUT_MODES, GraspCVAEModule
from cgs.models.evaluator_module import EVALUATOR_INPUT_MODES, GraspEvaluatorModule

__all__ = [
    "ARCHS",
    "FORMAT_VERSION",
    "MODELS",
    "CheckpointError",
    "GraspCVAEModule",
    "GraspEvaluatorModule",
    "export_checkpoint",
    "get_model_class",
    "load_model",
    "read_checkpoint",
]

MODELS: dict[str, type[L.LightningModule]] = {
    **{mode: GraspCVAEModule for mode in CVAE_INPUT_MODES},
    **{mode: GraspEvaluatorModule for mode in EVALUATOR_INPUT_MODES},
}
"""Input mode (``vcgs``, ``graspnet``, ``tai``, ``evaluator``) -> LightningModule class."""


class CheckpointError(ValueError):
    """A file that is not a cgs checkpoint, or not the kind that was asked for."""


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


def read_checkpoint(path: str | Path, expected: Iterable[str] | None = None) -> dict[str, Any]:
    """Read a cgs checkpoint file and check what it holds, without building the model.

    Args:
        path: a ``.ckpt`` written by ``python -m cgs.train`` or :func:`export_checkpoint`.
        expected: input modes the caller accepts (e.g. ``("vcgs", "graspnet", "tai")``);
            None accepts any.

    Returns:
        The checkpoint dict; its ``hyper_parameters`` always hold ``input_mode``, ``arch`` and
        ``format_version`` (filled in for version-1 checkpoints, which are all ``paper``).

    Raises:
        FileNotFoundError: no such file.
        CheckpointError: not a PyTorch checkpoint, not a cgs model, a format this code cannot
            read, or another kind than ``expected``; the message says what the file is and what
            was expected.
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"checkpoint: no such file {p}")
    try:
        ckpt = torch.load(p, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as err:
        if "omegaconf" not in str(err):
            raise CheckpointError(
                f"checkpoint {p}: expected a cgs model checkpoint (a PyTorch file), got a file "
                f"that does not unpickle ({str(err).splitlines()[0][:200]})"
            ) from None
        # Written before hyperparameters were plain types (OmegaConf lists inside).
        ckpt = torch.load(p, map_location="cpu", weights_only=False)
    # A text file reaches the legacy unpickler, which fails with whatever its bytes trip.
    except (
        RuntimeError,
        EOFError,
        zipfile.BadZipFile,
        OSError,
        ValueError,
        IndexError,
        KeyError,
        TypeError,
    ) as err:
        raise CheckpointError(
            f"checkpoint {p}: expected a cgs model checkpoint (a PyTorch file), got "
            f"{p.stat().st_size} bytes that torch.load cannot read ({type(err).__name__}: "
            f"{str(err).splitlines()[0][:200] if str(err) else ''})"
        ) from None
    hp = ckpt.get("hyper_parameters") if isinstance(ckpt, dict) else None
    if not isinstance(hp, dict) or "input_mode" not in hp:
        raise CheckpointError(
            f"checkpoint {p}: expected hyper_parameters with an 'input_mode' key naming one of "
            f"{sorted(MODELS)}, got {None if hp is None else sorted(hp)}"
        )
    mode = hp["input_mode"]
    if mode not in MODELS:
        raise CheckpointError(
            f"checkpoint {p}: input_mode {mode!r} is not a cgs model; valid names are "
            f"{sorted(MODELS)}"
        )
    if not isinstance(ckpt.get("state_dict"), dict):
        raise CheckpointError(f"checkpoint {p}: expected a 'state_dict', got none")
    version = hp.get("format_version", 1)
    if not isinstance(version, int) or not 1 <= version <= FORMAT_VERSION:
        raise CheckpointError(
            f"checkpoint {p}: format_version {version!r} is incompatible: this cgs reads "
            f"checkpoint formats 1..{FORMAT_VERSION}; the file was written by another cgs"
        )
    hp = dict(hp)
    hp.setdefault("arch", "paper")
    hp["format_version"] = version
    ckpt["hyper_parameters"] = hp
    if expected is not None:
        allowed = list(expected)
        if mode not in allowed:
            what = "an evaluator" if mode == "evaluator" else f"a {mode} sampler (CVAE)"
            raise CheckpointError(
                f"checkpoint {p}: expected a model of kind {allowed}, got {what} "
                f"(input_mode {mode!r}, arch {hp['arch']!r})"
            )
    return ckpt


def load_model(
    path: str | Path, map_location: Any = "cpu", expected: Iterable[str] | None = None
) -> L.LightningModule:
    """Load any checkpoint of a cgs model; the class comes from its ``input_mode`` hyperparameter.

    Args:
        path: a Lightning ``.ckpt`` file written by one of the modules in :data:`MODELS`.
        map_location: device for the weights (default: CPU).
        expected: input modes the caller accepts; None accepts any (see :func:`read_checkpoint`).

    Returns:
        The module, in eval mode.

    Raises:
        FileNotFoundError, CheckpointError: see :func:`read_checkpoint`.
    """
    ckpt = read_checkpoint(path, expected)
    hp = ckpt["hyper_parameters"]
    cls = get_model_class(hp["input_mode"])
    known = set(inspect.signature(cls.__init__).parameters) - {"self"}
    model = cls(**{k: v for k, v in hp.items() if k in known})
    try:
        model.load_state_dict(ckpt["state_dict"])
    except RuntimeError as err:
        raise CheckpointError(
            f"checkpoint {path}: its weights do not fit a {cls.__name__} "
            f"(input_mode {hp['input_mode']!r}, arch {hp['arch']!r}): "
            f"{str(err).splitlines()[0][:300]}"
        ) from None
    model.to(map_location)
    model.eval()
    return model


def export_checkpoint(model: L.LightningModule, path: str | Path) -> Path:
    """Write the weights and hyperparameters of ``model`` only (no optimiser state).

    The file loads with :func:`load_model` and with ``Module.load_from_checkpoint``; it is what
    ships in ``cgs/pretrained/``.
    """
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    torch.save(
        {
            "state_dict": {k: v.detach().cpu().clone() for k, v in model.state_dict().items()},
            "hyper_parameters": dict(model.hparams),
            "pytorch-lightning_version": L.__version__,
        },
        p,
    )
    return p
