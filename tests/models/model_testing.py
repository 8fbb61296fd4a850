"""Small synthetic clouds, grasps and layouts shared by the model tests (no data pipeline).

Imported by the tests as ``model_testing`` (pytest puts this folder on ``sys.path``)."""

from __future__ import annotations

import math
from typing import Any

import torch

from cgs.geometry import random_rotations, rt_to_matrix
from small_models import SMALL_LAYOUT

SMALL: dict[str, Any] = SMALL_LAYOUT
"""The narrow PointNet++ of every model test."""


def make_clouds(b: int, n: int, seed: int = 0, offset: float = 0.0) -> torch.Tensor:
    """(b, n, 3) float32 points on spheres of radius 5 cm around ``offset`` (object frame)."""
    g = torch.Generator().manual_seed(seed)
    p = torch.randn(b, n, 3, generator=g)
    p = p / p.norm(dim=-1, keepdim=True) * 0.05
    return p + offset


def make_grasps(b: int, seed: int = 0, scale: float = 0.05) -> torch.Tensor:
    """(b, 4, 4) float32 random rigid grasp poses with translations of about ``scale`` m."""
    rot = torch.as_tensor(random_rotations(b, seed), dtype=torch.float32)
    t = torch.randn(b, 3, generator=torch.Generator().manual_seed(seed + 1)) * scale
    return rt_to_matrix(rot, t)  # type: ignore[return-value]


def cvae_batch(b: int = 4, n: int = 256, c: int = 1, seed: int = 0) -> dict[str, torch.Tensor]:
    """A batch in the CVAE contract: points, features (C = c), grasps, object_id."""
    pts = make_clouds(b, n, seed)
    feats = (pts[..., :1] > 0).float() if c == 1 else torch.zeros(b, n, c)
    return {
        "points": pts,
        "features": feats,
        "grasps": make_grasps(b, seed),
        "object_id": torch.arange(b),
    }


def evaluator_batch(b: int = 4, n: int = 256, seed: int = 0) -> dict[str, torch.Tensor]:
    """A batch in the evaluator contract: points, grasps, label."""
    return {
        "points": make_clouds(b, n, seed),
        "grasps": make_grasps(b, seed),
        "label": (torch.arange(b) % 2).float(),
    }


class DictDataset(torch.utils.data.Dataset):
    """Examples sliced out of one batch dict (the default collate stacks them back)."""

    def __init__(self, batch: dict[str, torch.Tensor]) -> None:
        self.batch = batch
        self.n = len(next(iter(batch.values())))

    def __len__(self) -> int:
        return self.n

    def __getitem__(self, i: int) -> dict[str, torch.Tensor]:
        return {k: v[i] for k, v in self.batch.items()}


def rot_z(angle: float) -> torch.Tensor:
    """(4, 4) rotation about z."""
    c, s = math.cos(angle), math.sin(angle)
    m = torch.eye(4)
    m[0, 0], m[0, 1], m[1, 0], m[1, 1] = c, -s, s, c
    return m
