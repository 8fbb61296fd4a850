"""Grasps sampled on the object cloud in rounds, flagged against the scene, ranked.

Each grasp is on target when its center point lies within ``on_target_d`` of a target point
of the input (all of them, not only the sampler's subsample), and collides when its open
gripper reaches below the support plane or encloses observed points (the scene minus the
plane's inliers). A grasp is *kept* when it is on target and free. Grasps are ranked free
first, then by score (:func:`cgs.sampling.scene.collision_aware_order`, through
:meth:`cgs.Grasps.top`), whatever the sampler. While fewer than ``top_k`` are kept, another
round is sampled with another seed, twice as large as the last (``n``, ``2 n``, ``4 n``, ...;
a learned sampler's cost is mostly its one pass over the cloud, so a larger round costs little
more), ``max_rounds`` rounds at most.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from cgs.evaluation.samplers import LearnedSampler, as_result
from cgs.geometry import center_points, get_gripper, on_target
from cgs.sampling.api import Grasps
from cgs.sampling.scene import gripper_collisions
from cgs.scene.config import SampleConfig
from cgs.scene.select import Prepared

__all__ = ["Sampled", "concat", "flag_grasps", "round_seed", "round_size", "sample_rounds"]


@dataclass
class Sampled:
    """Every grasp of every round, ranked best first.

    Attributes:
        grasps: the ranked grasps with their flags, the input's frame.
        rounds: rounds of ``n`` sampled.
    """

    grasps: Grasps
    rounds: int

    @property
    def kept(self) -> np.ndarray:
        """(G,) bool, on target and colliding with nothing."""
        return self.grasps.on_target & ~self.grasps.collides

    def dropped(self) -> dict[str, int]:
        """Why grasps were not kept, each counted once: off the target; on it but reaching
        below the plane; on it, above the plane, but enclosing observed points."""
        g = self.grasps
        on = g.on_target
        assert g.collides_plane is not None and g.collides_points is not None
        return {
            "off_target": int((~on).sum()),
            "plane": int((on & g.collides_plane).sum()),
            "points": int((on & ~g.collides_plane & g.collides_points).sum()),
        }


def viewpoint(cfg: SampleConfig, prep: Prepared) -> np.ndarray | None:
    """The camera in the input frame: a depth input's origin, else ``cfg.viewpoint`` (None
    when not known)."""
    if prep.scene.kind == "depth":
        return np.zeros(3)
    return None if cfg.viewpoint is None else np.asarray(cfg.viewpoint, np.float64)


def flag_grasps(
    cfg: SampleConfig,
    prep: Prepared,
    poses: np.ndarray,
    scores: np.ndarray,
    rerank_probability: np.ndarray | None = None,
    snapped: np.ndarray | None = None,
) -> Grasps:
    """On-target and collision flags of each grasp (sampling order); ``rerank_probability``
    (the sampler's, NaN where it did not re-rank) and ``snapped`` (the sampler's snap moved
    it) are kept with them."""
    gripper = get_gripper(cfg.gripper)
    scene = prep.scene
    on = np.asarray(on_target(poses, scene.points[prep.target_mask], cfg.on_target_d, gripper))
    flags = gripper_collisions(
        poses,
        prep.obstacles if cfg.cloud_collisions else np.zeros((0, 3)),
        prep.plane,
        gripper,
        cfg.collision_margin,
        cfg.collision_min_points,
    )
    centers = np.asarray(center_points(poses, gripper), np.float64).reshape(-1, 3)
    return Grasps(
        poses,
        scores,
        centers,
        on.astype(bool),
        flags.cloud,
        flags.plane,
        flags.cloud_points,
        rerank_probability=rerank_probability,
        snapped=snapped,
    )


def concat(parts: list[Grasps]) -> Grasps:
    """The grasps of several rounds as one, in order."""
    fields = (
        "poses",
        "scores",
        "centers",
        "on_target",
        "collides_points",
        "collides_plane",
        "points_in_gripper",
        "rerank_probability",
        "snapped",
    )
    arrays = {f: np.concatenate([getattr(p, f) for p in parts]) for f in fields}
    return Grasps(**arrays)


def round_seed(seed: int, r: int) -> int:
    """The sampler's seed in round ``r``: ``seed`` itself first, then one drawn from both."""
    if r == 0:
        return int(seed)
    return int(np.random.SeedSequence([seed, r]).generate_state(1)[0] >> 1)


def round_size(n: int, r: int) -> int:
    """Grasps sampled in round ``r`` (from 0): ``n * 2 ** r``."""
    return int(n) * 2**r


def sample_rounds(cfg: SampleConfig, prep: Prepared, sampler: Any) -> Sampled:
    """Sample rounds of :func:`round_size` grasps until ``cfg.top_k`` are kept
    (``cfg.max_rounds`` at most), flag them and rank them."""
    parts: list[Grasps] = []
    kept = 0
    # A learned sampler ranks and refines against the scene itself: the plane and the points.
    scene: dict[str, Any] = {}
    if isinstance(sampler, LearnedSampler):
        obstacles = prep.obstacles if cfg.cloud_collisions else np.zeros((0, 3))
        # The camera too: grasps reaching into the unseen space behind what it saw rank lower
        # (the sampler's occlusion cost: its scores come back with it subtracted).
        scene = {"plane": prep.plane, "obstacles": obstacles, "viewpoint": viewpoint(cfg, prep)}
    for r in range(cfg.max_rounds):
        res = as_result(
            sampler.sample(
                prep.points,
                prep.points_target,
                round_size(cfg.n, r),
                seed=round_seed(cfg.seed, r),
                **scene,
            )
        )
        g = flag_grasps(
            cfg,
            prep,
            np.asarray(res.grasps, np.float64),
            np.asarray(res.scores, np.float64),
            res.rerank_probability,
            res.snapped,
        )
        parts.append(g)
        kept += int((g.on_target & ~g.collides).sum())
        if kept >= cfg.top_k:
            break
    grasps = concat(parts)
    return Sampled(grasps.top(len(grasps)), len(parts))
