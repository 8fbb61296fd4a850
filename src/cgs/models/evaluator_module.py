"""LightningModule training the grasp evaluator (6-DOF GraspNet).

Batches are dicts of tensors: ``points`` (B, N, 3) object points, ``grasps`` (B, 4, 4) grasp
poses in the frame of ``points``, ``label`` (B,) float32 in {0, 1} (1 = success). Only these keys
are read.
"""

from __future__ import annotations

import inspect
from collections.abc import Sequence
from typing import Any

import torch

from cgs.models._base import OptimMixin, check_optim_args, plain_hparams
from cgs.models.components.evaluator import GraspEvaluator
from cgs.models.components.pointnet2 import (
    DEFAULT_FC_DIMS,
    DEFAULT_SA_MLPS,
    DEFAULT_SA_NPOINTS,
    DEFAULT_SA_NSAMPLES,
    DEFAULT_SA_RADII,
)

__all__ = ["EVALUATOR_INPUT_MODES", "GraspEvaluatorModule"]

EVALUATOR_INPUT_MODES: tuple[str, ...] = ("evaluator",)
"""Data modes an evaluator trains on."""

_NET_ARGS = tuple(inspect.signature(GraspEvaluator.__init__).parameters)[1:]
"""The module's arguments that are passed on to the network."""


class GraspEvaluatorModule(OptimMixin):
    """BCE loss, accuracy logging and optimiser around :class:`GraspEvaluator`.

    Every argument is a plain type and is saved by ``save_hyperparameters()``, so
    ``GraspEvaluatorModule.load_from_checkpoint(path)`` rebuilds the network without Hydra.

    Args:
        input_mode: the data mode the DataModule must serve (``"evaluator"``).
        lr: Adam learning rate.
        betas: Adam betas.
        weight_decay: Adam weight decay.
        constant_epochs: epochs at the full learning rate before the linear decay.
        decay_epochs: epochs of linear decay to 0 after that; 0 disables the schedule.
        center_input: centre each cloud (and its grasp) on the cloud centroid.
        gripper: gripper name for the control points.
        sa_npoints, sa_radii, sa_nsamples, sa_mlps, fc_dims: PointNet++ layout.
    """

    def __init__(
        self,
        input_mode: str = "evaluator",
        lr: float = 2e-4,
        betas: Sequence[float] = (0.9, 0.999),
        weight_decay: float = 0.0,
        constant_epochs: int = 100,
        decay_epochs: int = 0,
        center_input: bool = True,
        gripper: str = "panda",
        sa_npoints: Sequence[int] = DEFAULT_SA_NPOINTS,
        sa_radii: Sequence[float] = DEFAULT_SA_RADII,
        sa_nsamples: Sequence[int] = DEFAULT_SA_NSAMPLES,
        sa_mlps: Sequence[Sequence[int]] = DEFAULT_SA_MLPS,
        fc_dims: Sequence[int] = DEFAULT_FC_DIMS,
    ) -> None:
        hp = plain_hparams(locals())
        super().__init__()
        if input_mode not in EVALUATOR_INPUT_MODES:
            raise ValueError(
                f"input_mode: expected one of {list(EVALUATOR_INPUT_MODES)} for an evaluator, "
                f"got {input_mode!r}"
            )
        check_optim_args(lr, betas, constant_epochs, decay_epochs)
        self.save_hyperparameters(hp)
        self.net = GraspEvaluator(**{k: hp[k] for k in _NET_ARGS})

    @property
    def input_mode(self) -> str:
        """The data mode this model needs (``evaluator``)."""
        return str(self.hparams["input_mode"])

    def forward(self, points: torch.Tensor, grasps: torch.Tensor) -> torch.Tensor:
        """(B,) success logits; see :meth:`GraspEvaluator.forward`."""
        return self.net(points, grasps)

    def _step(self, batch: dict[str, Any], stage: str) -> torch.Tensor:
        for key in ("points", "grasps", "label"):
            if key not in batch:
                raise KeyError(
                    f"batch: expected keys points, grasps, label for input_mode 'evaluator', "
                    f"missing {key!r} (got {sorted(batch)})"
                )
        labels = batch["label"]
        logits = self.net(batch["points"], batch["grasps"])
        loss = self.net.loss(logits, labels)
        acc = ((logits > 0).to(labels.dtype) == labels).float().mean()
        b = int(labels.shape[0])
        on_step = stage == "train"
        self.log(f"{stage}/loss", loss, batch_size=b, on_step=on_step, on_epoch=True, prog_bar=True)
        self.log(f"{stage}/acc", acc, batch_size=b, on_step=on_step, on_epoch=True)
        return loss

    def training_step(self, batch: dict[str, Any], batch_idx: int) -> torch.Tensor:
        """BCE loss; logs ``train/loss`` and ``train/acc``."""
        return self._step(batch, "train")

    def validation_step(self, batch: dict[str, Any], batch_idx: int) -> torch.Tensor:
        """BCE loss; logs ``val/loss`` and ``val/acc``."""
        return self._step(batch, "val")

    def score(
        self, points: torch.Tensor, grasps: torch.Tensor, chunk_size: int = 100
    ) -> torch.Tensor:
        """(G,) success probabilities of grasps on one cloud; see :meth:`GraspEvaluator.score`."""
        return self.net.score(points, grasps, chunk_size)
