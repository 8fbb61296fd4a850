"""Shared LightningModule plumbing: plain hyperparameters, their checks, the network picked by
``arch``, the paper networks' per-grasp cloud copies, Adam and the linear LR decay."""

from __future__ import annotations

import inspect
from collections.abc import Mapping, Sequence
from typing import Any

import lightning as L
import torch
from omegaconf import DictConfig, ListConfig, OmegaConf
from torch import nn

__all__ = [
    "ARCHS",
    "FORMAT_VERSION",
    "GraspModule",
    "LinearDecay",
    "OptimMixin",
    "check_arch",
    "check_optim_args",
    "per_grasp_copies",
    "plain_hparams",
    "to_plain",
]


ARCHS: tuple[str, ...] = ("fast", "paper")
"""Network architectures: ``fast`` (one backbone pass per cloud serves all its grasps) and
``paper`` (one PointNet++ pass per grasp, the faithful reference)."""

FORMAT_VERSION = 2
"""Checkpoint format this code writes and reads: 2 added ``arch`` (checkpoints without
``format_version`` are version 1, all ``paper``)."""


def check_arch(arch: str, format_version: int) -> None:
    """Raise ``ValueError`` for an unknown architecture or a checkpoint format this code cannot read."""
    if arch not in ARCHS:
        raise ValueError(f"arch: expected one of {list(ARCHS)}, got {arch!r}")
    if not isinstance(format_version, int) or not 1 <= format_version <= FORMAT_VERSION:
        raise ValueError(
            f"format_version: expected a checkpoint format 1..{FORMAT_VERSION} (this cgs), got "
            f"{format_version!r}: the checkpoint was written by a newer cgs; upgrade cgs"
        )


def to_plain(value: Any) -> Any:
    """``value`` with OmegaConf containers, tuples and numpy scalars turned into plain types.

    Checkpoints then hold only ints, floats, strs, bools, lists and dicts, so they load with
    ``torch.load(weights_only=True)`` and without Hydra or OmegaConf.
    """
    if isinstance(value, DictConfig | ListConfig):
        value = OmegaConf.to_container(value, resolve=True)
    if isinstance(value, Mapping):
        return {str(k): to_plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_plain(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, str | bytes):
        return value.item()  # numpy / torch scalars
    return value


def plain_hparams(frame_locals: Mapping[str, Any]) -> dict[str, Any]:
    """The constructor arguments in ``locals()`` (minus ``self``) as plain types."""
    return {k: to_plain(v) for k, v in frame_locals.items() if k not in ("self", "__class__")}


class LinearDecay:
    """LR factor: 1 for ``constant_epochs`` epochs, then linear decay to 0 over ``decay_epochs``.

    As in the 6-DOF GraspNet / VCGS training scripts: epoch ``e`` (0-based) gets
    ``1 - max(0, e + 1 - constant_epochs) / (decay_epochs + 1)``, clamped at 0.
    A class rather than a lambda so the scheduler state can be saved.
    """

    def __init__(self, constant_epochs: int, decay_epochs: int) -> None:
        self.constant_epochs = int(constant_epochs)
        self.decay_epochs = int(decay_epochs)

    def __call__(self, epoch: int) -> float:
        over = max(0, epoch + 1 - self.constant_epochs)
        return max(0.0, 1.0 - over / float(self.decay_epochs + 1))


class OptimMixin(L.LightningModule):
    """Adam with an optional linear decay; reads ``lr``, ``betas``, ``weight_decay``,
    ``constant_epochs`` and ``decay_epochs`` from ``self.hparams``."""

    def configure_optimizers(self) -> Any:
        """Adam(lr, betas, weight_decay), plus a per-epoch LambdaLR when ``decay_epochs > 0``."""
        hp = self.hparams
        opt = torch.optim.Adam(
            self.parameters(),
            lr=float(hp["lr"]),
            betas=(float(hp["betas"][0]), float(hp["betas"][1])),
            weight_decay=float(hp["weight_decay"]),
        )
        if int(hp["decay_epochs"]) <= 0:
            return opt
        sched = torch.optim.lr_scheduler.LambdaLR(
            opt, LinearDecay(int(hp["constant_epochs"]), int(hp["decay_epochs"]))
        )
        return {"optimizer": opt, "lr_scheduler": {"scheduler": sched, "interval": "epoch"}}


def check_optim_args(lr: float, betas: Any, constant_epochs: int, decay_epochs: int) -> None:
    """Raise ``ValueError`` on bad optimiser arguments."""
    if not lr > 0:
        raise ValueError(f"lr: expected > 0, got {lr}")
    if len(betas) != 2 or not all(0 <= float(b) < 1 for b in betas):
        raise ValueError(f"betas: expected two values in [0, 1), got {betas}")
    if constant_epochs < 0 or decay_epochs < 0:
        raise ValueError(
            f"constant_epochs, decay_epochs: expected >= 0, got {constant_epochs}, {decay_epochs}"
        )


def per_grasp_copies(x: torch.Tensor, grasps: int) -> torch.Tensor:
    """One copy of each example per grasp, for the paper networks (one grasp per cloud).

    Args:
        x: (B, ...) per-example tensor (points (B, N, 3), features (B, N, C)).
        grasps: G, grasps per example.

    Returns:
        (B * G, ...): example b's copies at rows b * G ... b * G + G - 1.
    """
    b, rest = x.shape[0], x.shape[1:]
    return x[:, None].expand(b, grasps, *rest).reshape(b * grasps, *rest)


class GraspModule(OptimMixin):
    """What the sampler and the evaluator LightningModules share: hyperparameters naming the
    data mode (``input_mode``) and the architecture (``arch``), the checks every module runs
    on them, and the network of ``arch`` built from them."""

    def _save_checked_hparams(self, hp: dict[str, Any], modes: Sequence[str], kind: str) -> None:
        """Check ``input_mode``, ``arch`` and the optimiser arguments, then save ``hp``.

        Args:
            hp: the constructor's arguments as plain types (:func:`plain_hparams`).
            modes: the input modes this module trains on.
            kind: what the module is, for the error (``"a CVAE"``).
        """
        if hp["input_mode"] not in modes:
            raise ValueError(
                f"input_mode: expected one of {list(modes)} for {kind}, got {hp['input_mode']!r}"
            )
        check_arch(hp["arch"], hp["format_version"])
        check_optim_args(hp["lr"], hp["betas"], hp["constant_epochs"], hp["decay_epochs"])
        self.save_hyperparameters(hp)

    @staticmethod
    def _build_net(hp: dict[str, Any], nets: Mapping[str, type[nn.Module]]) -> nn.Module:
        """The network class of ``hp["arch"]``, given the hyperparameters its constructor names."""
        cls = nets[hp["arch"]]
        names = tuple(inspect.signature(cls.__init__).parameters)[1:]
        return cls(**{k: hp[k] for k in names})

    @property
    def input_mode(self) -> str:
        """The data mode this model needs (``vcgs``, ``graspnet``, ``tai`` or ``evaluator``)."""
        return str(self.hparams["input_mode"])

    @property
    def arch(self) -> str:
        """``fast`` or ``paper``."""
        return str(self.hparams["arch"])
