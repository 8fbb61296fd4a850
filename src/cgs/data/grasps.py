"""Candidate grasps for objects without labels, and their labels.

Stage 1, :func:`sample_antipodal_grasps`: surface point ``p1`` with outward normal ``n1``; the
closing axis ``x`` is drawn inside the friction cone around ``-n1``; a ray from ``p1`` along
``x`` finds the opposite contact ``p2``, which must face away along ``x`` within the same cone
and be narrower than the open gripper. The approach axis ``z`` is a random direction
perpendicular to ``x`` (all around the object), the contact line sits at a random height in
``depth_range`` of the grasp frame, and candidates whose open gripper boxes intersect the object
are dropped (:func:`gripper_collides`).

Stage 2, :func:`label_grasps`: the MuJoCo shake test (:func:`cgs.sim.evaluate_grasps`) or, for
smoke tests only, a geometric stand-in (:func:`geometric_labels`). Positives and negatives are
both kept. :func:`perturb_grasps` makes 6-DOF GraspNet's hard negatives from positives.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from cgs.data.config import GraspConfig, LabelConfig
from cgs.data.objects.base import ObjectAsset
from cgs.data.objects.parts import parts_to_primitives
from cgs.geometry import GripperSpec, check_cloud, check_rigid, euler_to_matrix, get_gripper
from cgs.geometry._checks import check_count

__all__ = [
    "OUTCOME_COLLISION",
    "OUTCOME_SUCCESS",
    "SOURCE_CANDIDATE",
    "SOURCE_IMPORTED",
    "SOURCE_PERTURBED",
    "LabelledGrasps",
    "geometric_labels",
    "gripper_collides",
    "label_grasps",
    "perturb_grasps",
    "sample_antipodal_grasps",
]

log = logging.getLogger(__name__)

SOURCE_CANDIDATE, SOURCE_PERTURBED, SOURCE_IMPORTED = 0, 1, 2
"""Where a grasp came from: antipodal candidate, perturbed positive, imported (ACRONYM)."""

OUTCOME_SUCCESS, OUTCOME_COLLISION = 0, 2
"""Outcome codes shared with :class:`cgs.sim.Outcome` (SUCCESS=0, INITIAL_COLLISION=2);
-1 means "imported label, no outcome"."""


@dataclass
class LabelledGrasps:
    """An object's grasps, positives and negatives together, object frame.

    Attributes:
        poses: (G, 4, 4) float32 grasp poses.
        success: (G,) bool.
        outcome: (G,) int8 :class:`cgs.sim.Outcome` codes (-1 for imported labels).
        source: (G,) int8 ``SOURCE_*`` codes.
    """

    poses: np.ndarray
    success: np.ndarray
    outcome: np.ndarray
    source: np.ndarray

    def __len__(self) -> int:
        return len(self.poses)

    @staticmethod
    def concat(parts: list[LabelledGrasps]) -> LabelledGrasps:
        """Concatenate in order."""
        return LabelledGrasps(
            np.concatenate([p.poses for p in parts]).astype(np.float32),
            np.concatenate([p.success for p in parts]).astype(bool),
            np.concatenate([p.outcome for p in parts]).astype(np.int8),
            np.concatenate([p.source for p in parts]).astype(np.int8),
        )


def _frames(x: np.ndarray, z_seed: np.ndarray) -> np.ndarray:
    """(M, 3, 3) rotations with columns (x, y, z): ``z`` is ``z_seed`` made perpendicular to ``x``."""
    z = z_seed - (z_seed * x).sum(-1, keepdims=True) * x
    z /= np.linalg.norm(z, axis=-1, keepdims=True)
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=-1)


def _in_cone(axis: np.ndarray, mu: float, rng: np.random.Generator) -> np.ndarray:
    """Unit vectors uniformly within the cone of half-angle atan(mu) around each ``axis`` (M, 3)."""
    m = len(axis)
    cos_max = 1.0 / np.sqrt(1.0 + mu * mu)
    cos_t = rng.uniform(cos_max, 1.0, m)
    sin_t = np.sqrt(1 - cos_t**2)
    phi = rng.uniform(0, 2 * np.pi, m)
    helper = np.where(np.abs(axis[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    v = np.cross(axis, u)
    return cos_t[:, None] * axis + sin_t[:, None] * (
        np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v
    )


def gripper_collides(
    poses: np.ndarray,
    surface: np.ndarray,
    gripper: str | GripperSpec = "panda",
    margin: float = 0.0,
    chunk: int = 256,
) -> np.ndarray:
    """Whether the open gripper's boxes contain any object surface sample.

    Args:
        poses: (G, 4, 4) grasp poses, object frame.
        surface: (S, 3) points sampled densely on the object surface, object frame.
        gripper: gripper name or spec (its ``boxes``).
        margin: grow every box by this much, metres.
        chunk: grasps per vectorised batch.

    Returns:
        (G,) bool, True where some box contains a sample.
    """
    spec = get_gripper(gripper)
    check_rigid(poses, "poses", atol=1e-3)
    check_cloud(surface, "surface")
    centre = np.array([b.center for b in spec.boxes], np.float32)  # (B, 3)
    half = np.array([b.half_size for b in spec.boxes], np.float32) + margin
    pts_t = np.ascontiguousarray(np.asarray(surface, np.float32).T)[None]  # (1, 3, S)
    out = np.zeros(len(poses), bool)
    for s in range(0, len(poses), chunk):
        t = np.asarray(poses[s : s + chunk], np.float32)
        rt = t[:, :3, :3].transpose(0, 2, 1)
        # Points in each grasp frame, R^T (p - o), laid out (g, 3, S) so that every coordinate
        # plane is contiguous: the per-axis box tests below then run at memory speed.
        local = np.matmul(rt, pts_t) - np.matmul(rt, t[:, :3, 3:4])
        inside = np.zeros((len(t), pts_t.shape[2]), bool)
        for b in range(len(centre)):
            m = np.abs(local[:, 0] - centre[b, 0]) <= half[b, 0]
            m &= np.abs(local[:, 1] - centre[b, 1]) <= half[b, 1]
            m &= np.abs(local[:, 2] - centre[b, 2]) <= half[b, 2]
            inside |= m
        out[s : s + chunk] = inside.any(axis=1)
    return out


def sample_antipodal_grasps(
    mesh: trimesh.Trimesh,
    cfg: GraspConfig,
    rng: np.random.Generator,
    gripper: str | GripperSpec = "panda",
    surface: np.ndarray | None = None,
) -> np.ndarray:
    """Collision-free antipodal candidate grasps around the whole object.

    Args:
        mesh: the object surface, object frame (outward normals).
        cfg: sampling parameters (``num_candidates``, ``friction_coef``, ``depth_range``, ...).
        rng: random generator (the result is a function of its state).
        gripper: gripper name or spec.
        surface: (S, 3) surface samples for the collision test (drawn from ``mesh`` if None).

    Returns:
        (M, 4, 4) float64 grasp poses in the object frame, ``M <= num_candidates`` (fewer, with a
        warning, when ``max_rounds`` rounds did not find enough).
    """
    spec = get_gripper(gripper)
    if surface is None:
        surface = trimesh.sample.sample_surface(
            mesh, cfg.collision_points, seed=int(rng.integers(2**31))
        )[0]
    max_width = spec.max_opening - cfg.width_margin
    cos_mu = 1.0 / np.sqrt(1.0 + cfg.friction_coef**2)
    found: list[np.ndarray] = []
    n_found = 0
    for _ in range(cfg.max_rounds):
        m = 2 * cfg.num_candidates
        p1, fi = trimesh.sample.sample_surface(mesh, m, seed=int(rng.integers(2**31)))
        n1 = mesh.face_normals[fi]
        x = _in_cone(-n1, cfg.friction_coef, rng)
        origins = p1 + x * 1e-5
        # Every exit point along the ray is a possible opposite contact (a mug's body as well as
        # its wall); one valid exit per ray is drawn at random.
        loc, ray_idx, tri = mesh.ray.intersects_location(origins, x, multiple_hits=True)
        if len(ray_idx) == 0:
            continue
        width = np.linalg.norm(loc - p1[ray_idx], axis=-1)
        n2 = mesh.face_normals[tri]
        ok = (width <= max_width) & (width >= 1e-3) & ((n2 * x[ray_idx]).sum(-1) >= cos_mu)
        if not ok.any():
            continue
        order = rng.permutation(int(ok.sum()))
        cand = np.flatnonzero(ok)[order]
        _, first = np.unique(ray_idx[cand], return_index=True)
        pick = cand[first]
        loc, p1h, xh = loc[pick], p1[ray_idx[pick]], x[ray_idx[pick]]
        ok = np.ones(len(pick), bool)
        # Several approach directions per contact pair: hollow and long objects collide with most
        # of them, and the ray casts are the costly part worth reusing.
        c = np.repeat((loc[ok] + p1h[ok]) / 2, cfg.approaches_per_contact, axis=0)
        xk = np.repeat(xh[ok], cfg.approaches_per_contact, axis=0)
        rot = _frames(xk, rng.standard_normal((len(xk), 3)))
        depth = rng.uniform(cfg.depth_range[0], cfg.depth_range[1], len(xk))
        poses = np.tile(np.eye(4), (len(xk), 1, 1))
        poses[:, :3, :3] = rot
        poses[:, :3, 3] = c - rot[:, :, 2] * depth[:, None]
        free = ~gripper_collides(poses, surface, spec, cfg.collision_margin)
        found.append(poses[free])
        n_found += int(free.sum())
        if n_found >= cfg.num_candidates:
            break
    out = np.concatenate(found) if found else np.zeros((0, 4, 4))
    out = out[rng.permutation(len(out))]  # mix the approaches of one contact pair apart
    if len(out) < cfg.num_candidates:
        log.warning(
            "found %d of %d collision-free antipodal candidates after %d rounds",
            len(out),
            cfg.num_candidates,
            cfg.max_rounds,
        )
    return out[: cfg.num_candidates]


def perturb_grasps(
    poses: np.ndarray, n: int, cfg: GraspConfig, rng: np.random.Generator
) -> np.ndarray:
    """6-DOF GraspNet's hard-negative candidates: perturbed copies of ``poses``.

    Each draws a source pose uniformly, then right-multiplies it by a transform with translation
    ``U(-t, t)`` per axis and x-y-z Euler angles ``U(-e_i, e_i)`` (``cfg.perturb_*``), i.e. the
    perturbation is expressed in the grasp's own frame.

    Args:
        poses: (G, 4, 4) grasp poses (positives), G >= 1.
        n: number of perturbed grasps.
        cfg: perturbation bounds.
        rng: random generator.

    Returns:
        (n, 4, 4) float64 poses.
    """
    n = check_count(n, "n")
    if len(poses) == 0 or n == 0:
        return np.zeros((0, 4, 4))
    check_rigid(poses, "poses", atol=1e-3)
    src = np.asarray(poses, np.float64)[rng.integers(len(poses), size=n)]
    delta = np.tile(np.eye(4), (n, 1, 1))
    bounds = np.asarray(cfg.perturb_euler, float)
    delta[:, :3, :3] = np.asarray(euler_to_matrix(rng.uniform(-bounds, bounds, (n, 3))))
    delta[:, :3, 3] = rng.uniform(-cfg.perturb_translation, cfg.perturb_translation, (n, 3))
    return src @ delta


def geometric_labels(
    mesh: trimesh.Trimesh,
    poses: np.ndarray,
    cfg: LabelConfig,
    gripper: str | GripperSpec = "panda",
) -> np.ndarray:
    """A cheap, non-physical grasp test for smoke tests (``label.method=geometric``).

    Rays from each open finger's pad centre towards the other find the two contacts; the grasp
    "holds" when both exist within the opening, both contact normals lie in the friction cone of
    ``cfg.geometric_friction`` around the closing axis, and the closing line passes within
    ``cfg.geometric_max_com_dist`` of the mesh's centre of mass.

    Args:
        mesh: object surface, object frame.
        poses: (G, 4, 4) grasp poses, object frame.
        cfg: the thresholds.
        gripper: gripper name or spec.

    Returns:
        (G,) bool.
    """
    spec = get_gripper(gripper)
    g = len(poses)
    if g == 0:
        return np.zeros(0, bool)
    poses = np.asarray(poses, np.float64)
    centre = poses[:, :3, 3] + poses[:, :3, 2] * spec.center_point[2]
    x = poses[:, :3, 0]
    half = spec.max_opening / 2
    cos_mu = 1.0 / np.sqrt(1.0 + cfg.geometric_friction**2)
    ok = np.ones(g, bool)
    for sign in (1.0, -1.0):
        origins = centre + sign * half * x
        dirs = -sign * x
        loc, ray_idx, tri = mesh.ray.intersects_location(origins, dirs, multiple_hits=False)
        hit = np.zeros(g, bool)
        good = np.zeros(g, bool)
        dist = np.linalg.norm(loc - origins[ray_idx], axis=-1)
        normal_ok = (mesh.face_normals[tri] * -dirs[ray_idx]).sum(-1) >= cos_mu
        inside = dist <= spec.max_opening
        hit[ray_idx] = inside
        good[ray_idx] = inside & normal_ok
        ok &= hit & good
    com = np.asarray(mesh.center_mass if mesh.is_watertight else mesh.centroid)
    rel = com - centre
    off_axis = np.linalg.norm(rel - (rel * x).sum(-1, keepdims=True) * x, axis=-1)
    return ok & (off_axis <= cfg.geometric_max_com_dist)


def _sim_object(asset: ObjectAsset, cache_dir: Path | None, **decomposition: Any) -> Any:
    """The shake test's object for ``asset``: its primitives, else its mesh split into hulls
    (``decomposition``: CoACD options for :meth:`cgs.sim.SimObject.from_mesh`)."""
    from cgs.sim import SimObject

    if asset.parts is not None:
        return SimObject.from_primitives(
            parts_to_primitives(asset.parts),
            asset.name,
            mass=asset.mass,
            density=asset.density,
            friction=asset.friction,
        )
    return SimObject.from_mesh(
        asset.mesh,
        asset.name,
        mass=asset.mass,
        density=asset.density,
        friction=asset.friction,
        com=asset.meta.get("com"),  # ACRONYM's object/com and object/inertia, where given
        inertia=asset.meta.get("inertia"),
        cache_dir=cache_dir,
        **decomposition,
    )


def label_grasps(
    asset: ObjectAsset,
    poses: np.ndarray,
    cfg: LabelConfig,
    sim_cfg: Any,
    seed: int,
    gripper: str = "panda",
    cache_dir: Path | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Label collision-free grasps.

    Args:
        asset: the object.
        poses: (G, 4, 4) grasp poses, object frame.
        cfg: labelling method and parameters.
        sim_cfg: a :class:`cgs.sim.SimConfig` (``method="sim"`` only).
        seed: simulator seed.
        gripper: gripper name.
        cache_dir: where the simulator may cache convex decompositions of meshes.

    Returns:
        success (G,) bool and outcome (G,) int8 (``cgs.sim.Outcome`` codes; the geometric test
        reports SUCCESS=0 or DROPPED=1).
    """
    if len(poses) == 0:
        return np.zeros(0, bool), np.zeros(0, np.int8)
    if cfg.method == "geometric":
        ok = geometric_labels(asset.mesh, poses, cfg, gripper)
        return ok, np.where(ok, 0, 1).astype(np.int8)
    from cgs.sim import evaluate_grasps

    obj = _sim_object(asset, cache_dir)
    res = evaluate_grasps(
        obj,
        np.asarray(poses, np.float64),
        sim_cfg,
        seed=seed,
        workers=cfg.workers,
        progress=False,
        gripper=gripper,
    )
    return np.asarray(res.success, bool), np.asarray(res.outcome, np.int8)
