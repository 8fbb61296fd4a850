"""Learned samplers: a trained CVAE checkpoint (VCGS, GraspNet or GraspNet-TaI), optionally
ranked by a trained evaluator checkpoint.

Which inputs the CVAE sees follows its ``input_mode``: ``vcgs`` gets the whole cloud with the
target flag, ``graspnet`` the whole cloud, ``tai`` only the target points resampled to N.
Without an evaluator the grasps keep their sampling order (score 0): rank with one for Table II.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from cgs.sampling.base import SampleResult


def resample_target(
    points: np.ndarray, mask: np.ndarray, n: int, rng: np.random.Generator
) -> np.ndarray:
    """The target points resampled to ``n`` (with replacement only when there are fewer).

    Args:
        points: (N, 3) cloud.
        mask: (N,) bool target flags; at least one must be set.
        n: number of points to return.
        rng: randomness for the draw.

    Returns:
        (n, 3) points of the target area.
    """
    idx = np.flatnonzero(mask)
    if len(idx) == 0:
        raise ValueError("target_mask: expected at least one target point, got none")
    pick = rng.choice(idx, size=n, replace=len(idx) < n)
    return points[pick]


class ModelSampler:
    """Grasps from a trained CVAE, scored by an optional trained evaluator.

    Args:
        checkpoint: path of a ``GraspCVAEModule`` checkpoint.
        evaluator: path of a ``GraspEvaluatorModule`` checkpoint, or None.
        chunk_size: cloud copies decoded (and grasps scored) per forward pass.
        threads: torch CPU threads (0 keeps torch's default).
        collision_check: flag grasps whose open gripper (the checkpoint's gripper) encloses
            points of the cloud, so that :meth:`SampleResult.top` ranks them last.
    """

    def __init__(
        self,
        checkpoint: str,
        evaluator: str | None = None,
        chunk_size: int = 100,
        threads: int = 0,
        collision_check: bool = True,
    ) -> None:
        from cgs.models import GraspCVAEModule, GraspEvaluatorModule, load_model

        self.model = load_model(checkpoint)
        if not isinstance(self.model, GraspCVAEModule):
            raise ValueError(
                f"checkpoint {checkpoint}: expected a grasp CVAE (vcgs, graspnet or tai), "
                f"got a {type(self.model).__name__} ({self.model.input_mode})"
            )
        self.evaluator = load_model(evaluator) if evaluator else None
        if self.evaluator is not None and not isinstance(self.evaluator, GraspEvaluatorModule):
            raise ValueError(f"evaluator {evaluator}: expected an evaluator checkpoint")
        self.mode = str(self.model.input_mode)
        self.uses_target = self.mode in ("vcgs", "tai")
        self.name = f"{self.mode}:{Path(checkpoint).stem}"
        self.chunk_size = int(chunk_size)
        self.collision_check = bool(collision_check)
        self.gripper = str(self.model.hparams.get("gripper", "panda"))
        if threads > 0:
            torch.set_num_threads(int(threads))

    @torch.inference_mode()
    def sample(
        self, points: np.ndarray, target_mask: np.ndarray, num: int, seed: int = 0
    ) -> SampleResult:
        """Sample ``num`` grasps; see :meth:`cgs.sampling.base.Sampler.sample`."""
        pts = np.asarray(points, dtype=np.float32)
        mask = np.asarray(target_mask, dtype=bool)
        if pts.ndim != 2 or pts.shape[1] != 3:
            raise ValueError(f"points: expected (N, 3), got {pts.shape}")
        if mask.shape != (len(pts),):
            raise ValueError(f"target_mask: expected ({len(pts)},) bool, got {mask.shape}")
        rng = np.random.default_rng(seed)
        features: torch.Tensor | None = None
        net_pts = pts
        if self.mode == "vcgs":
            features = torch.from_numpy(mask.astype(np.float32))[:, None]
        elif self.mode == "tai":
            net_pts = resample_target(pts, mask, len(pts), rng)
        gen = torch.Generator().manual_seed(int(seed))
        grasps = self.model.sample(
            torch.from_numpy(net_pts), features, int(num), generator=gen, chunk_size=self.chunk_size
        )
        if self.evaluator is not None:
            scores = self.evaluator.score(torch.from_numpy(pts), grasps, chunk_size=self.chunk_size)
            score_np = scores.double().numpy()
        else:
            score_np = np.zeros(len(grasps))
        poses = grasps.double().numpy()
        collides = None
        if self.collision_check:
            from cgs.sampling.scene import gripper_collisions

            collides = gripper_collisions(poses, pts, None, self.gripper).any
        return SampleResult(poses, score_np, collides)
