"""LightningModule training the grasp CVAE (VCGS, GraspNet, GraspNet-TaI).

Batches are dicts of tensors from the DataModule: ``points`` (B, N, 3), ``features`` (B, N, C)
(C = 1 target flag for ``vcgs``, C = 0 for ``graspnet`` and ``tai``), ``grasps`` (B, 4, 4) one
positive grasp per example in the frame of ``points``. Only these keys are read.
"""

from __future__ import annotations

import inspect
from collections.abc import Sequence
from typing import Any

import torch

from cgs.models._base import OptimMixin, check_optim_args, plain_hparams
from cgs.models.components.cvae import GraspCVAE
from cgs.models.components.pointnet2 import (
    DEFAULT_FC_DIMS,
    DEFAULT_SA_MLPS,
    DEFAULT_SA_NPOINTS,
    DEFAULT_SA_NSAMPLES,
    DEFAULT_SA_RADII,
)

__all__ = ["CVAE_INPUT_MODES", "GraspCVAEModule"]

CVAE_INPUT_MODES: tuple[str, ...] = ("vcgs", "graspnet", "tai")
"""Data modes a CVAE trains on: the flagged cloud, the whole cloud, the target points only."""

_NET_ARGS = tuple(inspect.signature(GraspCVAE.__init__).parameters)[1:]
"""The module's arguments that are passed on to the network."""


class GraspCVAEModule(OptimMixin):
    """Loss, logging and optimiser around :class:`GraspCVAE`.

    Every argument is a plain type and is saved by ``save_hyperparameters()``, so
    ``GraspCVAEModule.load_from_checkpoint(path)`` rebuilds the network without Hydra.

    Args:
        input_mode: which data the DataModule must serve: ``"vcgs"``, ``"graspnet"``, ``"tai"``.
        in_features: per-point feature width C (1 for vcgs, 0 for graspnet / tai).
        latent_size: L.
        grasp_encoding: ``"mat16"`` (released code, default) or ``"pose7"`` (paper).
        latent_prior: ``"normal"`` (default) or ``"uniform"`` (U[-2, 2]^L) for sampling.
        kl_weight: alpha, the KL weight (0.01 as in the released code).
        lr: Adam learning rate.
        betas: Adam betas.
        weight_decay: Adam weight decay.
        constant_epochs: epochs at the full learning rate before the linear decay.
        decay_epochs: epochs of linear decay to 0 after that; 0 disables the schedule.
        center_input: centre each cloud on its centroid inside the network.
        gripper: gripper name for the control points.
        sa_npoints, sa_radii, sa_nsamples, sa_mlps, fc_dims: PointNet++ layout.
    """

    def __init__(
        self,
        input_mode: str = "vcgs",
        in_features: int = 1,
        latent_size: int = 2,
        grasp_encoding: str = "mat16",
        latent_prior: str = "normal",
        kl_weight: float = 0.01,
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
        if input_mode not in CVAE_INPUT_MODES:
            raise ValueError(
                f"input_mode: expected one of {list(CVAE_INPUT_MODES)} for a CVAE, got "
                f"{input_mode!r}"
            )
        if kl_weight < 0:
            raise ValueError(f"kl_weight: expected >= 0, got {kl_weight}")
        check_optim_args(lr, betas, constant_epochs, decay_epochs)
        self.save_hyperparameters(hp)
        self.net = GraspCVAE(**{k: hp[k] for k in _NET_ARGS})

    @property
    def input_mode(self) -> str:
        """The data mode this model needs (``vcgs``, ``graspnet`` or ``tai``)."""
        return str(self.hparams["input_mode"])

    def forward(
        self, points: torch.Tensor, features: torch.Tensor | None, grasps: torch.Tensor
    ) -> dict[str, torch.Tensor]:
        """See :meth:`GraspCVAE.forward`."""
        return self.net(points, features, grasps)

    def _step(self, batch: dict[str, Any], stage: str) -> torch.Tensor:
        for key in ("points", "features", "grasps"):
            if key not in batch:
                raise KeyError(
                    f"batch: expected keys points, features, grasps for input_mode "
                    f"{self.input_mode!r}, missing {key!r} (got {sorted(batch)})"
                )
        grasps = batch["grasps"]
        out = self.net(batch["points"], batch["features"], grasps)
        terms = self.net.loss(out, grasps, float(self.hparams["kl_weight"]))
        b = int(grasps.shape[0])
        on_step = stage == "train"
        for name, value in terms.items():
            self.log(
                f"{stage}/{name}",
                value,
                batch_size=b,
                on_step=on_step,
                on_epoch=True,
                prog_bar=name == "loss",
            )
        return terms["loss"]

    def training_step(self, batch: dict[str, Any], batch_idx: int) -> torch.Tensor:
        """One optimisation step's loss; logs ``train/loss``, ``train/recon``, ``train/kl``."""
        return self._step(batch, "train")

    def validation_step(self, batch: dict[str, Any], batch_idx: int) -> torch.Tensor:
        """Validation loss (z = mu); logs ``val/loss``, ``val/recon``, ``val/kl``."""
        return self._step(batch, "val")

    def sample(
        self,
        points: torch.Tensor,
        features: torch.Tensor | None = None,
        num_samples: int = 100,
        generator: torch.Generator | None = None,
        chunk_size: int = 100,
    ) -> torch.Tensor:
        """Sample grasps on one cloud; see :meth:`GraspCVAE.sample`.

        Args:
            points: (N, 3) or (1, N, 3) points, frame F.
            features: (N, C) or (1, N, C) features; None when C = 0.
            num_samples: S.
            generator: optional RNG for the latents.
            chunk_size: copies decoded per pass.

        Returns:
            (S, 4, 4) grasp poses, frame F.
        """
        return self.net.sample(points, features, num_samples, generator, chunk_size)
