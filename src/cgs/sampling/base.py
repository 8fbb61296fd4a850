"""The sampler interface shared by the geometric baseline and the learned samplers."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


@dataclass
class SampleResult:
    """Grasps proposed by a sampler.

    Attributes:
        grasps: (G, 4, 4) float64 grasp poses in the cloud's frame.
        scores: (G,) float64, higher is better (an evaluator's probability, or a heuristic).
    """

    grasps: np.ndarray
    scores: np.ndarray

    def __post_init__(self) -> None:
        if self.grasps.ndim != 3 or self.grasps.shape[1:] != (4, 4):
            raise ValueError(f"grasps: expected (G, 4, 4), got {self.grasps.shape}")
        if self.scores.shape != (len(self.grasps),):
            raise ValueError(f"scores: expected ({len(self.grasps)},), got {self.scores.shape}")

    def top(self, k: int) -> SampleResult:
        """The ``k`` best grasps, best first."""
        order = np.argsort(-self.scores, kind="stable")[:k]
        return SampleResult(self.grasps[order], self.scores[order])

    def select(self, mask: np.ndarray) -> SampleResult:
        """The grasps where ``mask`` is true, order kept."""
        return SampleResult(self.grasps[mask], self.scores[mask])


class Sampler(Protocol):
    """Turns a point cloud and a target area into scored grasps.

    ``uses_target`` tells whether the sampler is conditioned on the target area (VCGS, or the
    antipodal baseline restricted to it) or sees only the cloud (6-DOF GraspNet).
    """

    name: str
    uses_target: bool

    def sample(
        self, points: np.ndarray, target_mask: np.ndarray, num: int, seed: int = 0
    ) -> SampleResult:
        """Sample ``num`` grasps.

        Args:
            points: (N, 3) object cloud, metres, any frame; grasps come back in the same frame.
            target_mask: (N,) bool, True for points of the target area.
            num: number of grasps to return.
            seed: seed of the sampler's randomness.
        """
        ...
