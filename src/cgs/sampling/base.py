"""The sampler interface shared by the geometric baseline and the learned samplers."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from cgs.geometry import check_cloud
from cgs.geometry._checks import check_count

__all__ = ["SampleResult", "Sampler", "check_sample_args"]


@dataclass
class SampleResult:
    """Grasps proposed by a sampler.

    Attributes:
        grasps: (G, 4, 4) float64 grasp poses in the cloud's frame.
        scores: (G,) float64, higher is better (an evaluator's probability, or a heuristic).
        collides: (G,) bool, the open gripper collides with what the sampler observed (all
            False when the sampler does not check): :meth:`top` ranks these last.
        rerank_probability: (G,) float64, the re-ranker's probability that the grasp holds
            where it re-ordered the grasp, NaN elsewhere (all NaN without a re-ranker).
        snapped: (G,) bool, the sampler's snap moved the raw grasp to a free pose before it
            was scored (:mod:`cgs.sampling.snap`; all False without a snap).
    """

    grasps: np.ndarray
    scores: np.ndarray
    collides: np.ndarray | None = None
    rerank_probability: np.ndarray | None = None
    snapped: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.collides is None:
            self.collides = np.zeros(len(self.grasps), bool)
        self.collides = np.asarray(self.collides, bool)
        if self.rerank_probability is None:
            self.rerank_probability = np.full(len(self.grasps), np.nan)
        self.rerank_probability = np.asarray(self.rerank_probability, np.float64)
        if self.snapped is None:
            self.snapped = np.zeros(len(self.grasps), bool)
        self.snapped = np.asarray(self.snapped, bool)
        if self.snapped.shape != (len(self.grasps),):
            raise ValueError(
                f"snapped: expected ({len(self.grasps)},) bool, got {self.snapped.shape}"
            )
        if self.rerank_probability.shape != (len(self.grasps),):
            raise ValueError(
                f"rerank_probability: expected ({len(self.grasps)},), "
                f"got {self.rerank_probability.shape}"
            )
        if self.collides.shape != (len(self.grasps),):
            raise ValueError(
                f"collides: expected ({len(self.grasps)},) bool, got {self.collides.shape}"
            )
        if self.grasps.ndim != 3 or self.grasps.shape[1:] != (4, 4):
            raise ValueError(f"grasps: expected (G, 4, 4), got {self.grasps.shape}")
        if self.scores.shape != (len(self.grasps),):
            raise ValueError(f"scores: expected ({len(self.grasps)},), got {self.scores.shape}")
        if not np.isfinite(self.grasps).all():
            raise ValueError("grasps: expected finite poses, got NaN/inf (a diverged sampler?)")
        if np.isnan(self.scores).any():
            raise ValueError("scores: expected numbers, got NaN")

    def top(self, k: int) -> SampleResult:
        """The ``k`` best grasps, best first: free grasps before colliding ones, by score within
        each (:func:`cgs.sampling.scene.collision_aware_order`)."""
        from cgs.sampling.scene import collision_aware_order

        k = check_count(k, "k")
        assert self.collides is not None
        order = collision_aware_order(self.scores, self.collides)[:k]
        return self._take(order)

    def _take(self, idx: np.ndarray) -> SampleResult:
        assert self.collides is not None and self.rerank_probability is not None
        assert self.snapped is not None
        return SampleResult(
            self.grasps[idx],
            self.scores[idx],
            self.collides[idx],
            self.rerank_probability[idx],
            self.snapped[idx],
        )

    def select(self, mask: np.ndarray) -> SampleResult:
        """The grasps where ``mask`` is true, order kept."""
        mask = np.asarray(mask)
        if mask.dtype != bool or mask.shape != (len(self.grasps),):
            raise ValueError(
                f"mask: expected ({len(self.grasps)},) bool, got {mask.shape} {mask.dtype}"
            )
        return self._take(mask)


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


def check_sample_args(
    points: Any, target_mask: Any, num: Any, seed: Any, needs_target: bool
) -> tuple[np.ndarray, np.ndarray, int, int]:
    """The door check of :meth:`Sampler.sample`, shared by the samplers.

    Args:
        points: (N, 3) object cloud, metres (:func:`cgs.geometry.check_cloud`: a cloud in
            millimetres, NaN/inf or a wrong shape raise).
        target_mask: (N,) bool (or 0/1) target area.
        num: grasps to sample, a whole number >= 1.
        seed: a whole number >= 0.
        needs_target: the sampler is conditioned on the area, so an empty one is an error
            (never a silent fall-back to the whole cloud, which would change the question).

    Returns:
        (points (N, 3) float64, mask (N,) bool, num, seed).

    Raises:
        ValueError: naming the argument, the expected form and what came.
    """
    pts = check_cloud(points, "points", min_points=3)
    mask = np.asarray(target_mask)
    if mask.shape != (len(pts),):
        raise ValueError(f"target_mask: expected shape ({len(pts)},) bool, got {mask.shape}")
    if mask.dtype != bool:
        if mask.dtype.kind not in "biuf" or not np.isin(mask, (0, 1)).all():
            raise ValueError(
                f"target_mask: expected bool (or 0/1) values, got dtype {mask.dtype} with "
                f"values {np.unique(mask)[:5]}"
            )
        mask = mask.astype(bool)
    if needs_target and not mask.any():
        raise ValueError(
            f"target_mask: expected at least one True point (the target area), got none of "
            f"{len(mask)}; pass the area, or use an unconstrained sampler for the whole cloud"
        )
    return pts, mask, check_count(num, "num", 1), check_count(seed, "seed", 0)
