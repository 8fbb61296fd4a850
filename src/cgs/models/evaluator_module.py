"""LightningModule training the grasp evaluator (6-DOF GraspNet).

Batches are dicts of tensors: ``points`` (B, N, 3) object points, ``grasps`` (B, G, 4, 4) grasp
poses in the frame of ``points`` ((B, 4, 4) is read as G = 1), ``label`` (B, G) (or (B,))
float32 in {0, 1} (1 = success). Only these keys are read.

Two architectures (``arch``): ``paper`` runs one PointNet++ per grasp on the object points plus
the gripper's control points (:class:`~cgs.models.components.evaluator.GraspEvaluator`);
``fast`` encodes the object once and scores each grasp from the points near its gripper
(:class:`~cgs.models.components.onepass.OnePassEvaluator`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, cast

import torch

from cgs.models._base import FORMAT_VERSION, GraspModule, per_grasp_copies, plain_hparams
from cgs.models.components.evaluator import GraspEvaluator
from cgs.models.components.onepass import OnePassEvaluator
from cgs.models.components.pointnet2 import (
    DEFAULT_FC_DIMS,
    DEFAULT_SA_MLPS,
    DEFAULT_SA_NPOINTS,
    DEFAULT_SA_NSAMPLES,
    DEFAULT_SA_RADII,
)

__all__ = ["EVALUATOR_INPUT_MODES", "GraspEvaluatorModule", "binary_metrics"]

EVALUATOR_INPUT_MODES: tuple[str, ...] = ("evaluator",)
"""Data modes an evaluator trains on."""


def binary_metrics(scores: torch.Tensor, labels: torch.Tensor) -> dict[str, float]:
    """Accuracy (at score 0.5 / logit 0), AUROC and average precision of a classifier.

    Args:
        scores: (M,) logits (or any score monotone in the probability; accuracy thresholds
            logits at 0).
        labels: (M,) targets in {0, 1}.

    Returns:
        ``acc``, ``auroc`` (rank statistic, ties averaged; NaN when one class is missing) and
        ``ap`` (mean precision at each positive, ranked by score; NaN without positives).
    """
    s = scores.detach().double().flatten()
    y = labels.detach().flatten() > 0.5
    if s.shape != y.shape:
        raise ValueError(f"labels: expected shape {tuple(s.shape)}, got {tuple(y.shape)}")
    out = {"acc": float(((s > 0) == y).double().mean()) if len(s) else float("nan")}
    npos, nneg = int(y.sum()), int((~y).sum())
    if npos == 0 or nneg == 0:
        return out | {"auroc": float("nan"), "ap": float("nan")}
    # Mann-Whitney U with average ranks for ties.
    order = torch.argsort(s)
    ranks = torch.empty_like(s)
    ranks[order] = torch.arange(1, len(s) + 1, dtype=s.dtype)
    uniq, inverse = torch.unique(s, return_inverse=True)
    sums = torch.zeros(len(uniq), dtype=s.dtype).index_add_(0, inverse, ranks)
    counts = torch.zeros(len(uniq), dtype=s.dtype).index_add_(0, inverse, torch.ones_like(s))
    ranks = (sums / counts)[inverse]
    auroc = (ranks[y].sum() - npos * (npos + 1) / 2) / (npos * nneg)
    desc = torch.argsort(s, descending=True, stable=True)
    hits = y[desc].double()
    precision = hits.cumsum(0) / torch.arange(1, len(s) + 1, dtype=torch.float64)
    ap = (precision * hits).sum() / npos
    return out | {"auroc": float(auroc), "ap": float(ap)}


class GraspEvaluatorModule(GraspModule):
    """BCE loss, accuracy / AUROC / AP logging and optimiser around the grasp evaluator.

    Every argument is a plain type and is saved by ``save_hyperparameters()``, so
    ``GraspEvaluatorModule.load_from_checkpoint(path)`` rebuilds the network without Hydra.

    Args:
        input_mode: the data mode the DataModule must serve (``"evaluator"``).
        arch: ``"fast"`` (one backbone pass per cloud) or ``"paper"`` (one per grasp).
        lr: Adam learning rate.
        betas: Adam betas.
        weight_decay: Adam weight decay.
        constant_epochs: epochs at the full learning rate before the linear decay.
        decay_epochs: epochs of linear decay to 0 after that; 0 disables the schedule.
        center_input: centre each cloud (and its grasps) on the cloud centroid.
        gripper: gripper name for the control points.
        sa_npoints, sa_radii, sa_nsamples, sa_mlps: PointNet++ SA layout.
        fc_dims: FC widths after the SA stack (``paper`` only).
        hidden: scoring MLP width (``fast`` only).
        local: score from the points near the gripper too (``fast`` only).
        local_points: points near each gripper anchor the local PointNet sees (``fast`` only).
        local_dim: local PointNet width (``fast`` only).
        local_anchors: ``"gripper"`` (center point, finger pads, palm face) or ``"center"``
            (``fast`` only; see :func:`cgs.models.components.onepass.gripper_anchors`).
        occupancy: score from a coarse occupancy grid of the cloud in the gripper frame too
            (``fast`` only; see :class:`cgs.models.components.onepass.OnePassEvaluator`).
        num_points: N, points per cloud the network was trained on.
        format_version: checkpoint format (set by the code, not by users).
    """

    def __init__(
        self,
        input_mode: str = "evaluator",
        arch: str = "fast",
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
        hidden: int = 128,
        local: bool = True,
        local_points: int = 32,
        local_dim: int = 64,
        local_anchors: str = "center",
        occupancy: bool = False,
        num_points: int = 1024,
        format_version: int = FORMAT_VERSION,
    ) -> None:
        hp = plain_hparams(locals())
        super().__init__()
        self._save_checked_hparams(hp, EVALUATOR_INPUT_MODES, "an evaluator")
        nets = {"fast": OnePassEvaluator, "paper": GraspEvaluator}
        self.net = cast(OnePassEvaluator | GraspEvaluator, self._build_net(hp, nets))
        self._val: list[tuple[torch.Tensor, torch.Tensor]] = []

    def forward(self, points: torch.Tensor, grasps: torch.Tensor) -> torch.Tensor:
        """Success logits.

        Args:
            points: (B, N, 3) object points, frame F.
            grasps: (B, G, 4, 4) grasps, frame F, or (B, 4, 4) for one per cloud.

        Returns:
            (B, G) logits ((B,) for (B, 4, 4) grasps).
        """
        if isinstance(self.net, OnePassEvaluator):
            return self.net(points, grasps)
        if grasps.ndim == 3:
            return self.net(points, grasps)
        b, gsz = grasps.shape[:2]
        pts = per_grasp_copies(points, gsz)
        return self.net(pts, grasps.reshape(b * gsz, 4, 4)).reshape(b, gsz)

    def _step(self, batch: dict[str, Any], stage: str) -> tuple[torch.Tensor, torch.Tensor]:
        for key in ("points", "grasps", "label"):
            if key not in batch:
                raise KeyError(
                    f"batch: expected keys points, grasps, label for input_mode 'evaluator', "
                    f"missing {key!r} (got {sorted(batch)})"
                )
        labels = batch["label"]
        logits = self(batch["points"], batch["grasps"])
        loss = self.net.loss(logits, labels)
        acc = ((logits > 0).to(labels.dtype) == labels).float().mean()
        b = int(labels.numel())
        on_step = stage == "train"
        kw: dict[str, Any] = {"batch_size": b, "on_step": on_step, "on_epoch": True}
        self.log(f"{stage}/loss", loss, prog_bar=True, sync_dist=True, **kw)
        self.log(f"{stage}/acc", acc, sync_dist=True, **kw)
        return loss, logits

    def training_step(self, batch: dict[str, Any], batch_idx: int) -> torch.Tensor:
        """BCE loss; logs ``train/loss`` and ``train/acc``."""
        return self._step(batch, "train")[0]

    def validation_step(self, batch: dict[str, Any], batch_idx: int) -> torch.Tensor:
        """BCE loss; logs ``val/loss``, ``val/acc``; AUROC and AP at the epoch's end."""
        loss, logits = self._step(batch, "val")
        self._val.append((logits.detach().flatten().cpu(), batch["label"].flatten().cpu()))
        return loss

    def on_validation_epoch_start(self) -> None:
        self._val = []

    def on_validation_epoch_end(self) -> None:
        """Logs ``val/auroc`` and ``val/ap`` over the whole validation split (all ranks)."""
        if not self._val:
            return
        logits = torch.cat([v[0] for v in self._val])
        labels = torch.cat([v[1] for v in self._val])
        if self.trainer.world_size > 1:
            logits = self.all_gather(logits.to(self.device)).flatten().cpu()
            labels = self.all_gather(labels.to(self.device)).flatten().cpu()
        m = binary_metrics(logits, labels)
        for name in ("auroc", "ap"):
            if m[name] == m[name]:  # not NaN
                self.log(f"val/{name}", m[name], prog_bar=name == "auroc", rank_zero_only=True)
        self._val = []

    def score(
        self, points: torch.Tensor, grasps: torch.Tensor, chunk_size: int = 100
    ) -> torch.Tensor:
        """(G,) success probabilities of grasps on one cloud; see :meth:`GraspEvaluator.score`."""
        return self.net.score(points, grasps, chunk_size)
