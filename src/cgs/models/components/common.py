"""What every grasp network here does the same way: check a cloud batch, move it into the
network frame, take one cloud for sampling or scoring, and run in eval mode for inference.

The paper networks (:mod:`~.cvae`, :mod:`~.evaluator`) and the one-pass networks
(:mod:`~.onepass`) differ in how they read grasps out of a cloud, not in these steps, so the
steps live here once. Frames: points and grasps come in one caller frame F; the network frame
is F minus the cloud's centroid when ``center_input`` is true, F itself otherwise.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import torch
from torch import nn

__all__ = [
    "center_cloud",
    "center_grasps",
    "check_cloud_batch",
    "eval_mode",
    "one_cloud",
    "one_cloud_and_grasps",
    "prepare_cloud",
]


def check_cloud_batch(
    points: torch.Tensor, features: torch.Tensor | None, in_features: int
) -> torch.Tensor:
    """Validate a batch of clouds and return the features as a (B, N, C) tensor.

    Args:
        points: (B, N, 3) points.
        features: (B, N, C) per-point features, or None when ``in_features == 0``.
        in_features: the width C the network was built for.

    Returns:
        (B, N, C) features (an empty (B, N, 0) tensor when C = 0 and None was given).
    """
    if points.ndim != 3 or points.shape[-1] != 3:
        raise ValueError(f"points: expected shape (B, N, 3), got {tuple(points.shape)}")
    b, n, _ = points.shape
    if features is None:
        if in_features != 0:
            raise ValueError(f"features: expected a (B, N, {in_features}) tensor, got None")
        return points.new_zeros(b, n, 0)
    if features.shape != (b, n, in_features):
        raise ValueError(
            f"features: expected shape ({b}, {n}, {in_features}) to match points "
            f"{tuple(points.shape)}, got {tuple(features.shape)}"
        )
    return features.to(points.dtype)


def center_cloud(points: torch.Tensor, enabled: bool = True) -> tuple[torch.Tensor, torch.Tensor]:
    """Subtract each cloud's centroid (or nothing, when ``enabled`` is false).

    Args:
        points: (B, N, 3) points, frame F.
        enabled: false leaves the points as they are and returns zero centroids.

    Returns:
        centred: (B, N, 3) points minus their centroid, the network frame.
        centroid: (B, 1, 3) centroids in F (zeros when not ``enabled``).
    """
    if not enabled:
        return points, points.new_zeros(points.shape[0], 1, 3)
    centroid = points.mean(dim=1, keepdim=True)
    return points - centroid, centroid


def center_grasps(grasps: torch.Tensor, centroid: torch.Tensor) -> torch.Tensor:
    """Grasps moved into the network frame: their translations minus their cloud's centroid.

    Args:
        grasps: (B, 4, 4) or (B, G, 4, 4) grasp poses, frame F.
        centroid: (B, 1, 3) centroids from :func:`center_cloud` (zeros leave the grasps as
            they are).

    Returns:
        A new tensor shaped like ``grasps``, in ``centroid``'s dtype, network frame.
    """
    g = grasps.to(centroid.dtype).clone()
    g[..., :3, 3] = g[..., :3, 3] - (centroid if g.ndim == 4 else centroid[:, 0])
    return g


def prepare_cloud(
    points: torch.Tensor,
    features: torch.Tensor | None,
    in_features: int,
    center_input: bool,
    dtype: torch.dtype,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """A checked cloud batch in the network frame, in the weights' dtype.

    Args:
        points: (B, N, 3) points, frame F (float64 clouds from numpy are cast to ``dtype``).
        features: (B, N, C) per-point features, or None when C = 0.
        in_features: C.
        center_input: subtract each cloud's centroid.
        dtype: the dtype of the network's weights.

    Returns:
        points: (B, N, 3), network frame; features: (B, N, C); centroid: (B, 1, 3) in F.
    """
    points = points.to(dtype)
    feats = check_cloud_batch(points, features, in_features)
    pc, centroid = center_cloud(points, center_input)
    return pc, feats, centroid


def one_cloud(
    points: torch.Tensor, features: torch.Tensor | None
) -> tuple[torch.Tensor, torch.Tensor | None]:
    """A single cloud given as (N, 3) or (1, N, 3), as a batch of one.

    Args:
        points: (N, 3) or (1, N, 3) points.
        features: (N, C) or (1, N, C) per-point features, or None.

    Returns:
        (1, N, 3) points and (1, N, C) features (or None).
    """
    if points.ndim == 2:
        points = points[None]
        features = None if features is None else features[None]
    if points.ndim != 3 or points.shape[0] != 1 or points.shape[-1] != 3:
        raise ValueError(
            f"points: expected one cloud, (N, 3) or (1, N, 3), got {tuple(points.shape)}"
        )
    return points, features


def one_cloud_and_grasps(points: torch.Tensor, grasps: torch.Tensor) -> torch.Tensor:
    """The cloud an evaluator scores ``grasps`` on, as a batch of one.

    Args:
        points: (N, 3) or (1, N, 3) object points.
        grasps: (G, 4, 4) grasp poses (checked only).

    Returns:
        (1, N, 3) points.
    """
    points, _ = one_cloud(points, None)
    if grasps.ndim != 3 or grasps.shape[-2:] != (4, 4):
        raise ValueError(f"grasps: expected shape (G, 4, 4), got {tuple(grasps.shape)}")
    return points


@contextmanager
def eval_mode(module: nn.Module) -> Iterator[None]:
    """Run the block with ``module`` in eval mode (BatchNorm running statistics, z = mu) and
    restore its training flag afterwards, whatever happens in the block."""
    was_training = module.training
    module.eval()
    try:
        yield
    finally:
        module.train(was_training)
