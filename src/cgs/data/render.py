"""Partial point clouds as a depth camera sees them: random orientations, ray casting.

The camera follows the OpenCV convention (``+z`` forward along the optical axis, ``+x`` right,
``+y`` down) and sits at the origin of the *camera frame*. For each view the object gets a
uniformly random orientation and is placed on the optical axis at a distance where its bounding
sphere fills ``1 / distance_factor`` of the vertical field of view; ``T_cam_obj`` maps object
coordinates to camera coordinates. One ray per pixel is cast (trimesh, with embree when
``embreex`` is installed), the first hits form the depth image's cloud, optional Gaussian noise
moves each point along its ray, and ``num_points`` hits are kept uniformly at random (with
repetition only if the view has fewer hits). Tabletop views (the object on a table, the camera
above it) are rendered by :mod:`cgs.data.tabletop` with the same rays.
"""

from __future__ import annotations

import numpy as np
import trimesh

from cgs.data.config import RenderConfig
from cgs.geometry import random_rotations

__all__ = ["camera_rays", "first_hits", "render_view", "render_views"]


def camera_rays(width: int, height: int, fov_deg: float) -> np.ndarray:
    """(H * W, 3) unit ray directions through the pixel centres, camera frame."""
    f = 0.5 * height / np.tan(np.deg2rad(fov_deg) / 2)
    u = np.arange(width) + 0.5 - width / 2
    v = np.arange(height) + 0.5 - height / 2
    uu, vv = np.meshgrid(u, v)
    d = np.stack([uu / f, vv / f, np.ones_like(uu)], axis=-1).reshape(-1, 3)
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def first_hits(
    mesh: trimesh.Trimesh, T_cam_obj: np.ndarray, rays_cam: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The first hit of each camera ray on the mesh placed at ``T_cam_obj`` (no noise).

    Args:
        mesh: object surface, object frame.
        T_cam_obj: (4, 4) object pose in the camera frame.
        rays_cam: (R, 3) unit ray directions, camera frame (from :func:`camera_rays`).

    Returns:
        points: (M, 3) float64 hit points, camera frame (M <= R).
        ray_idx: (M,) int index of the ray of each hit.
    """
    R, t = T_cam_obj[:3, :3], T_cam_obj[:3, 3]
    # Cast in the object frame so the mesh's ray accelerator is built once per object.
    origin_obj = -R.T @ t
    dirs_obj = rays_cam @ R
    origins = np.broadcast_to(origin_obj, dirs_obj.shape)
    loc, ray_idx, _ = mesh.ray.intersects_location(origins, dirs_obj, multiple_hits=False)
    return loc @ R.T + t, ray_idx


def render_view(
    mesh: trimesh.Trimesh,
    T_cam_obj: np.ndarray,
    rays_cam: np.ndarray,
    noise_std: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """All first hits of the camera rays on the mesh placed at ``T_cam_obj``.

    Args:
        mesh: object surface, object frame.
        T_cam_obj: (4, 4) object pose in the camera frame.
        rays_cam: (R, 3) unit ray directions, camera frame (from :func:`camera_rays`).
        noise_std: Gaussian depth noise along each ray, metres.
        rng: random generator (noise).

    Returns:
        (M, 3) float64 hit points, camera frame (M <= R).
    """
    pts, ray_idx = first_hits(mesh, T_cam_obj, rays_cam)
    if noise_std > 0 and len(pts):
        pts = pts + rays_cam[ray_idx] * rng.normal(0.0, noise_std, (len(pts), 1))
    return pts


def render_views(
    mesh: trimesh.Trimesh, cfg: RenderConfig, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Render ``cfg.views`` partial clouds of ``mesh`` at random orientations.

    Args:
        mesh: object surface, object frame.
        cfg: camera, view count, point count, noise.
        rng: random generator (orientations, distances, downsampling, noise).

    Returns:
        points: (V, N, 3) float32 clouds, camera frame of each view.
        T_cam_obj: (V, 4, 4) float32 object poses in the camera frame.
        hits: (V,) int32 ray hits each view had before downsampling.
    """
    rays = camera_rays(cfg.width, cfg.height, cfg.fov_deg)
    centre = mesh.bounds.mean(axis=0)
    radius = float(np.linalg.norm(mesh.vertices - centre, axis=1).max())
    fill = radius / np.sin(np.deg2rad(cfg.fov_deg) / 2)
    pts_out = np.zeros((cfg.views, cfg.num_points, 3), np.float32)
    poses = np.zeros((cfg.views, 4, 4), np.float32)
    hits = np.zeros(cfg.views, np.int32)
    for v in range(cfg.views):
        for _attempt in range(10):
            rot = random_rotations(1, rng)[0]
            dist = fill * rng.uniform(cfg.distance_factor[0], cfg.distance_factor[1])
            T = np.eye(4)
            T[:3, :3] = rot
            T[:3, 3] = np.array([0.0, 0.0, dist]) - rot @ centre
            p = render_view(mesh, T, rays, cfg.noise_std, rng)
            if len(p) >= cfg.min_hits:
                break
        if len(p) == 0:
            raise RuntimeError(f"render: no ray hit the object in 10 tries (radius {radius:.3g} m)")
        idx = rng.choice(len(p), cfg.num_points, replace=len(p) < cfg.num_points)
        pts_out[v], poses[v], hits[v] = p[idx], T, len(p)
    return pts_out, poses, hits
