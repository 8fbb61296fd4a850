"""The grasp evaluator M(S | O, G) of 6-DOF GraspNet.

PointNet++ on the union of the N object points and the gripper's 6 control points placed at the
grasp, with one per-point binary feature (0 = object point, 1 = gripper point); a linear head
gives the logit of grasp success. Points and grasps share one caller frame F; with
``center_input=True`` both are shifted by the object cloud's centroid first. The score is
differentiable with respect to the grasp pose (for refinement); FPS and ball-query indices are
not.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
import torch.nn.functional as F
from torch import nn

from cgs.geometry import control_points
from cgs.models.components.common import (
    center_cloud,
    center_grasps,
    eval_mode,
    one_cloud_and_grasps,
)
from cgs.models.components.pointnet2 import (
    DEFAULT_FC_DIMS,
    DEFAULT_SA_MLPS,
    DEFAULT_SA_NPOINTS,
    DEFAULT_SA_NSAMPLES,
    DEFAULT_SA_RADII,
    PointNet2,
)

__all__ = ["EvaluatorBase", "GraspEvaluator", "evaluator_input", "success_bce"]


def evaluator_input(
    points: torch.Tensor, grasps: torch.Tensor, gripper: str = "panda"
) -> tuple[torch.Tensor, torch.Tensor]:
    """The evaluator's point set: object points plus the grasp's control points, flagged.

    Args:
        points: (B, N, 3) object points, frame F.
        grasps: (B, 4, 4) grasp poses, frame F.
        gripper: gripper name giving the control points.

    Returns:
        xyz: (B, N + 6, 3) object points then control points, frame F.
        flags: (B, N + 6, 1) 0 for object points, 1 for gripper points.
    """
    if points.ndim != 3 or points.shape[-1] != 3:
        raise ValueError(f"points: expected shape (B, N, 3), got {tuple(points.shape)}")
    b, n, _ = points.shape
    if grasps.shape != (b, 4, 4):
        raise ValueError(f"grasps: expected shape ({b}, 4, 4), got {tuple(grasps.shape)}")
    cps = control_points(grasps.to(points.dtype), gripper)  # (B, 6, 3)
    xyz = torch.cat([points, cps], dim=1)  # type: ignore[list-item]
    flags = torch.cat([points.new_zeros(b, n, 1), points.new_ones(b, cps.shape[1], 1)], dim=1)
    return xyz, flags


def success_bce(logits: torch.Tensor, labels: torch.Tensor) -> torch.Tensor:
    """Mean binary cross-entropy of success logits against 0/1 labels, in float32.

    Args:
        logits: logits of any shape.
        labels: targets in {0, 1}, the same shape.

    Returns:
        Scalar loss.
    """
    if labels.shape != logits.shape:
        raise ValueError(f"labels: expected shape {tuple(logits.shape)}, got {tuple(labels.shape)}")
    return F.binary_cross_entropy_with_logits(logits.float(), labels.float())


class EvaluatorBase(nn.Module):
    """What the paper evaluator and the one-pass evaluator share: their settings and the loss.

    Args:
        center_input: work on the cloud (and its grasps) minus the cloud's centroid.
        gripper: gripper name giving the control points.
    """

    def __init__(self, center_input: bool, gripper: str) -> None:
        super().__init__()
        self.center_input = bool(center_input)
        self.gripper = gripper

    def loss(self, logits: torch.Tensor, labels: torch.Tensor) -> torch.Tensor:
        """Mean binary cross-entropy over every grasp.

        Args:
            logits: (B,) or (B, G) logits from ``forward``.
            labels: targets in {0, 1}, the same shape.

        Returns:
            Scalar loss.
        """
        return success_bce(logits, labels)


class GraspEvaluator(EvaluatorBase):
    """Success classifier for (cloud, grasp) pairs.

    Args:
        center_input: shift object and gripper points by the object centroid first.
        gripper: gripper name giving the control points.
        sa_npoints, sa_radii, sa_nsamples, sa_mlps, fc_dims: PointNet++ layout (see
            :class:`PointNet2`).
    """

    def __init__(
        self,
        center_input: bool = True,
        gripper: str = "panda",
        sa_npoints: Sequence[int] = DEFAULT_SA_NPOINTS,
        sa_radii: Sequence[float] = DEFAULT_SA_RADII,
        sa_nsamples: Sequence[int] = DEFAULT_SA_NSAMPLES,
        sa_mlps: Sequence[Sequence[int]] = DEFAULT_SA_MLPS,
        fc_dims: Sequence[int] = DEFAULT_FC_DIMS,
    ) -> None:
        super().__init__(center_input, gripper)
        self.backbone = PointNet2(
            1,
            sa_npoints=sa_npoints,
            sa_radii=sa_radii,
            sa_nsamples=sa_nsamples,
            sa_mlps=sa_mlps,
            fc_dims=fc_dims,
        )
        self.head = nn.Linear(self.backbone.out_features, 1)

    def forward(self, points: torch.Tensor, grasps: torch.Tensor) -> torch.Tensor:
        """Success logits.

        Args:
            points: (B, N, 3) object points, frame F.
            grasps: (B, 4, 4) grasp poses, frame F.

        Returns:
            (B,) logits of success (apply a sigmoid for probabilities).
        """
        if points.ndim != 3 or points.shape[-1] != 3:
            raise ValueError(f"points: expected shape (B, N, 3), got {tuple(points.shape)}")
        points = points.to(self.head.weight.dtype)
        points, centroid = center_cloud(points, self.center_input)
        grasps = center_grasps(grasps, centroid)
        xyz, flags = evaluator_input(points, grasps, self.gripper)
        return self.head(self.backbone(xyz, flags))[:, 0].to(points.dtype)

    @torch.no_grad()
    def score(
        self, points: torch.Tensor, grasps: torch.Tensor, chunk_size: int = 100
    ) -> torch.Tensor:
        """Success probabilities of many grasps on one cloud (eval mode, no gradients).

        Args:
            points: (N, 3) or (1, N, 3) object points, frame F.
            grasps: (G, 4, 4) grasp poses, frame F.
            chunk_size: grasps scored per pass.

        Returns:
            (G,) probabilities in [0, 1].
        """
        points = one_cloud_and_grasps(points, grasps)
        if chunk_size < 1:
            raise ValueError(f"chunk_size: expected >= 1, got {chunk_size}")
        with eval_mode(self):
            out = [
                torch.sigmoid(self(points.expand(g.shape[0], -1, -1), g))
                for g in grasps.to(points.dtype).split(chunk_size)
            ]
        return torch.cat(out) if out else points.new_zeros(0)
