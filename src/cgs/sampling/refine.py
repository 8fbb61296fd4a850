"""Evaluator-guided refinement that stays on the target area.

6-DOF GraspNet refines a sampled grasp by moving it up the evaluator's success score with
gradient steps on its translation and rotation (REFERENCE.md section 1). :func:`refine_grasps`
does that, with three guards the reference code lacks:

- **A step is a proposal, not a move.** Each grasp takes a normalised gradient step (at most
  ``step_m`` of translation and ``step_rad`` of rotation, so the step size does not depend on
  the logit's scale); it is accepted only when the penalised score (success probability minus
  ``collision_penalty`` when the open gripper collides) goes up, else that grasp's step sizes
  are halved. The score of a grasp never goes down, and a free grasp never becomes colliding.
- **The center stays on the area.** After each step the center grasp point is pulled back to
  within ``d`` of its nearest target point (a translation of the whole grasp), so a refined
  grasp that was on the area stays on it.
- **Rotations stay rotations.** The rotation step is ``exp([w]x) R`` (a matrix exponential),
  never an additive update that leaves SO(3).
- **Colliding grasps look for free space.** A gradient step of a few millimetres rarely leaves
  a collision, so each step also draws ``proposals`` random moves for every grasp that
  collides (backed off along its approach axis by up to ``backoff_m``, shifted sideways and
  turned a little: a Metropolis-style proposal, accepted greedily by the same rule), and keeps
  the best one that raises the penalised score.

The cloud is encoded once (the one-pass evaluator's backbone); each step costs one gradient
pass of the evaluator's grasp head, one scoring pass and one collision check.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from scipy.spatial import cKDTree

from cgs.geometry import center_points
from cgs.sampling.scene import Plane, gripper_collisions

__all__ = ["Refined", "refine_grasps"]


@dataclass(frozen=True)
class Refined:
    """Refined grasps.

    Attributes:
        poses: (G, 4, 4) float64 refined poses, the input frame.
        scores: (G,) float64 evaluator success probabilities of the refined poses.
        initial_scores: (G,) float64 the probabilities before refinement.
        accepted: (G,) int64 steps each grasp accepted.
    """

    poses: np.ndarray
    scores: np.ndarray
    initial_scores: np.ndarray
    accepted: np.ndarray


def _skew(w: torch.Tensor) -> torch.Tensor:
    """(G, 3, 3) cross-product matrices of (G, 3) vectors."""
    z = torch.zeros_like(w[:, 0])
    return torch.stack(
        [
            torch.stack([z, -w[:, 2], w[:, 1]], -1),
            torch.stack([w[:, 2], z, -w[:, 0]], -1),
            torch.stack([-w[:, 1], w[:, 0], z], -1),
        ],
        1,
    )


def _moved(poses: torch.Tensor, dt: torch.Tensor, dw: torch.Tensor) -> torch.Tensor:
    """Poses with their rotation turned by ``exp([dw]x)`` and translated by ``dt``."""
    out = poses.clone()
    out[:, :3, :3] = torch.linalg.matrix_exp(_skew(dw)) @ poses[:, :3, :3]
    out[:, :3, 3] = poses[:, :3, 3] + dt
    return out


class _Logits:
    """Success logits of grasps on one fixed cloud, differentiable in the grasps."""

    def __init__(self, evaluator: Any, points: np.ndarray) -> None:
        net = getattr(evaluator, "net", evaluator)
        self.net = net
        pts = torch.as_tensor(np.asarray(points, np.float32))[None]
        self.points = pts
        self.encoded = None
        if hasattr(net, "encode_cloud") and hasattr(net, "score_encoded"):
            with torch.no_grad():
                self.encoded = net.encode_cloud(pts)

    def __call__(self, grasps: torch.Tensor) -> torch.Tensor:
        if self.encoded is not None:
            enc, centroid = self.encoded
            return self.net.score_encoded(enc, centroid, grasps[None])[0]
        return self.net(self.points.expand(len(grasps), -1, -1), grasps)


def refine_grasps(
    evaluator: Any,
    points: np.ndarray,
    poses: np.ndarray,
    target_points: np.ndarray,
    steps: int = 10,
    d: float = 0.02,
    obstacles: np.ndarray | None = None,
    plane: Plane | None = None,
    gripper: str = "panda",
    margin: float = 0.0,
    min_points: int = 1,
    step_m: float = 0.005,
    step_rad: float = 0.05,
    collision_penalty: float = 1.0,
    proposals: int = 8,
    backoff_m: float = 0.03,
    seed: int = 0,
    viewpoint: Any = None,
    occlusion_depth: float = 0.0,
    occlusion_weight: float = 0.0,
) -> Refined:
    """Move grasps up the evaluator's score, centers held within ``d`` of the target area.

    Args:
        evaluator: a :class:`~cgs.models.GraspEvaluatorModule` (or its network).
        points: (N, 3) the cloud the evaluator scores on, same frame as ``poses``.
        poses: (G, 4, 4) grasps to refine.
        target_points: (T, 3) the target area's points; a grasp's center is kept within ``d``
            of its nearest one.
        steps: gradient steps (>= 0).
        d: on-target distance, metres.
        obstacles: (M, 3) observed points for the collision penalty, or None (no penalty).
        plane: a support plane for the penalty, or None.
        gripper: gripper name (center point, collision boxes).
        margin, min_points: collision settings (:func:`~cgs.sampling.scene.gripper_collisions`).
        step_m: largest translation of one step, metres.
        step_rad: largest rotation of one step, radians.
        collision_penalty: subtracted from the probability of a colliding grasp.
        proposals: random moves tried per step for each colliding grasp (0: gradient only).
        backoff_m: largest back-off along the approach axis of a proposal, metres.
        seed: randomness of the proposals.
        viewpoint, occlusion_depth: the camera that saw ``obstacles`` and the thickness of
            the unseen space behind them taken as occupied
            (:func:`~cgs.sampling.scene.gripper_collisions`).
        occlusion_weight: subtracted from the probability times the share of the gripper's
            volume in that space (with a viewpoint).

    Returns:
        The :class:`Refined` grasps (same order).
    """
    rng = np.random.default_rng(seed)
    if isinstance(steps, bool) or int(steps) != steps or steps < 0:
        raise ValueError(f"steps: expected an integer >= 0, got {steps!r}")
    g0 = np.asarray(poses, np.float64)
    if g0.ndim != 3 or g0.shape[1:] != (4, 4):
        raise ValueError(f"poses: expected (G, 4, 4), got {g0.shape}")
    if not len(g0):  # nothing to refine
        empty = np.zeros(0)
        return Refined(g0.copy(), empty, empty, np.zeros(0, np.int64))
    tgt = np.asarray(target_points, np.float64).reshape(-1, 3)
    if not len(tgt):
        raise ValueError("target_points: expected at least one target point, got none")
    tree = cKDTree(tgt)
    logits = _Logits(evaluator, points)
    obs = np.zeros((0, 3)) if obstacles is None else np.asarray(obstacles, np.float64)
    check_collisions = len(obs) > 0 or plane is not None

    def penalised(g: np.ndarray, prob: np.ndarray) -> np.ndarray:
        if not check_collisions or not len(g):
            return prob
        flags = gripper_collisions(
            g, obs, plane, gripper, margin, min_points, viewpoint, occlusion_depth
        )
        assert flags.occluded_share is not None
        return prob - collision_penalty * flags.any - occlusion_weight * flags.occluded_share

    def project(g: np.ndarray) -> np.ndarray:
        """Translate each grasp so its center lies within ``d`` of the target area."""
        c = np.asarray(center_points(g, gripper), np.float64)
        dist, idx = tree.query(c)
        far = dist > d
        if far.any():
            p = tgt[idx[far]]
            pulled = p + (c[far] - p) * (0.999 * d / dist[far])[:, None]
            g = g.copy()
            g[far, :3, 3] += pulled - c[far]
        return g

    def propose(base: np.ndarray, k: int) -> np.ndarray:
        """(H, k, 4, 4) random moves of (H, 4, 4) grasps: backed off along the approach axis
        (U[0, backoff_m]), shifted sideways (2 mm sd, gripper x and y) and turned (0.1 rad sd)."""
        h = len(base)
        local = np.stack(
            [
                rng.normal(0, 0.002, (h, k)),
                rng.normal(0, 0.002, (h, k)),
                -rng.uniform(0, backoff_m, (h, k)),
            ],
            -1,
        )
        w = torch.from_numpy(rng.normal(0, 0.1, (h * k, 3)))
        turn = torch.linalg.matrix_exp(_skew(w)).numpy().reshape(h, k, 3, 3)
        out = np.repeat(base[:, None], k, axis=1)
        out[..., :3, :3] = turn @ base[:, None, :3, :3]
        out[..., :3, 3] = base[:, None, :3, 3] + np.einsum("hij,hkj->hki", base[:, :3, :3], local)
        return out

    if steps:
        g0 = project(g0)  # off-area grasps start from the nearest on-area pose
    g = torch.from_numpy(g0.astype(np.float32))
    with torch.no_grad():
        prob = torch.sigmoid(logits(g)).double().numpy()
    initial = prob.copy()
    value = penalised(g0, prob)
    accepted = np.zeros(len(g0), np.int64)
    scale = np.ones(len(g0))
    for _ in range(int(steps)):
        dt = torch.zeros(len(g), 3, requires_grad=True)
        dw = torch.zeros(len(g), 3, requires_grad=True)
        with torch.enable_grad():
            logits(_moved(g, dt, dw)).sum().backward()
        assert dt.grad is not None and dw.grad is not None
        gt, gw = dt.grad.double().numpy(), dw.grad.double().numpy()
        nt = np.linalg.norm(gt, axis=1, keepdims=True)
        nw = np.linalg.norm(gw, axis=1, keepdims=True)
        st = step_m * scale[:, None] * gt / np.maximum(nt, 1e-12)
        sw = step_rad * scale[:, None] * gw / np.maximum(nw, 1e-12)
        with torch.no_grad():
            cand = _moved(g, torch.from_numpy(st).float(), torch.from_numpy(sw).float())
        cand_np = project(cand.double().numpy())
        cand = torch.from_numpy(cand_np.astype(np.float32))
        with torch.no_grad():
            cand_prob = torch.sigmoid(logits(cand)).double().numpy()
        cand_value = penalised(cand_np, cand_prob)
        better = cand_value > value
        g[torch.from_numpy(better)] = cand[torch.from_numpy(better)]
        prob = np.where(better, cand_prob, prob)
        value = np.where(better, cand_value, value)
        accepted += better
        scale = np.where(better, scale, scale * 0.5)
        if proposals and check_collisions:
            hit = np.flatnonzero(value < prob - 0.5 * collision_penalty)  # still colliding
            if len(hit):
                moved = propose(g[torch.from_numpy(hit)].double().numpy(), int(proposals))
                moved = project(moved.reshape(-1, 4, 4))
                with torch.no_grad():
                    p_moved = torch.sigmoid(logits(torch.from_numpy(moved.astype(np.float32))))
                v_moved = penalised(moved, p_moved.double().numpy()).reshape(len(hit), -1)
                best = v_moved.argmax(axis=1)
                gain = v_moved[np.arange(len(hit)), best] > value[hit]
                take, pick = hit[gain], best[gain]
                chosen = moved.reshape(len(hit), -1, 4, 4)[np.flatnonzero(gain), pick]
                g[torch.from_numpy(take)] = torch.from_numpy(chosen.astype(np.float32))
                prob[take] = p_moved.double().numpy().reshape(len(hit), -1)[gain, pick]
                value[take] = v_moved[gain, pick]
                accepted[take] += 1
    out = g.double().numpy()
    # float32 steps drift the rotation off SO(3) by ~1e-7: re-orthonormalise (polar factor).
    u, _, vt = np.linalg.svd(out[:, :3, :3])
    out[:, :3, :3] = u @ vt
    return Refined(out, prob, initial, accepted)
