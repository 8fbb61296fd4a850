"""Tabletop views: the object resting on a table, seen from above, the table removed.

Beside the free views of :mod:`cgs.data.render` (the object floating at a random orientation),
a tabletop view is what a robot's camera sees of an object on a table:

1. The object rests in a stable pose on the plane ``z = 0`` of a *table frame* (``+z`` up):
   the poses and their probabilities come from ``trimesh.poses.compute_stable_poses`` on the
   object's convex hull, once per object, and each view draws one by probability. The solver's
   input is rounded and sorted, tied poses are sorted and each pose's turn about the table's
   normal is fixed by its resting face (``render.stable_poses: canonical``), so a store
   rebuilt on another machine gets the same views (:func:`stable_poses`). When the solver
   finds none (or fails), the object rests on the face of its convex hull that puts its centre
   of mass lowest (the lowest-energy resting face), and a warning names the object.
2. The object's bounding box is centred on the table's ``z`` axis; the camera looks at the box
   centre from a distance ``U[tabletop_distance]`` and an elevation ``U[tabletop_elevation_deg]``
   above the plane, at a uniform azimuth (OpenCV camera frame: ``+z`` forward, ``+x`` right,
   ``+y`` down, the image's "up" pointing away from the table).
3. The same rays as the free views are cast at the object and at a square table patch
   (``table_size``) under it; depth noise moves every hit along its ray. The table's points are
   then removed as a user's pipeline does with a known plane: every point less than
   ``table_removal`` above the plane (or below it) is dropped, which also drops the object's
   points that close to the table. With depth noise, table points whose noise lifts them above
   ``table_removal`` stay, as they would in a real scene.

Each view stores its table plane in the camera frame, ``[a, b, c, d]`` with ``a x + b y + c z
+ d = 0``, a unit normal pointing up (to the camera's side) and ``d`` the camera's height above
the table. A grasp crosses the plane when a corner of one of its open gripper's collision boxes
lies below it (:func:`crosses_plane`, :func:`cgs.sampling.scene.gripper_collisions` with no
obstacles); such a grasp is not a positive of that view.
"""

from __future__ import annotations

import logging

import numpy as np
import trimesh

from cgs.data.config import STABLE_POSE_METHODS, RenderConfig
from cgs.data.render import camera_rays, first_hits
from cgs.geometry import GripperSpec

__all__ = [
    "TabletopViewError",
    "crosses_plane",
    "lowest_pose",
    "render_tabletop_views",
    "resting_rotation",
    "stable_poses",
    "table_camera",
]

log = logging.getLogger(__name__)

POSE_GRID = 1e-9
"""Metres: the grid the hull's vertices and the centre of mass are rounded to before the
canonical pose solve, far below any shape's detail and far above floating-point noise."""


class TabletopViewError(RuntimeError):
    """No tabletop view keeps a point of the object once the table is removed (an object
    flatter than ``render.table_removal`` in every stable pose: a sheet lying flat). The
    pipeline skips such an object with this reason, as a user's camera would lose it."""


def _rest_on_table(mesh: trimesh.Trimesh, T: np.ndarray) -> np.ndarray:
    """``T`` (4, 4) moved so the posed mesh touches ``z = 0`` from above, its bounding box
    centred on the ``z`` axis."""
    v = mesh.vertices @ T[:3, :3].T + T[:3, 3]
    lo, hi = v.min(axis=0), v.max(axis=0)
    out = np.array(T, np.float64)
    out[:3, 3] -= [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2]]
    return out


def resting_rotation(down: np.ndarray) -> np.ndarray:
    """(4, 4) the smallest rotation turning the object-frame direction ``down`` to ``-z``.

    A pose rests on a face whatever its turn about the table's normal; fixing that turn by
    ``down`` alone makes a pose a smooth function of the mesh, so a mesh whose last bits differ
    (another machine's arithmetic, another face order) gets the same pose, not one turned by
    an arbitrary angle.
    """
    d = np.asarray(down, np.float64)
    d = d / np.linalg.norm(d)
    t = np.array([0.0, 0.0, -1.0])
    v, c = np.cross(d, t), float(d @ t)
    s2 = float(v @ v)
    R = np.eye(4)
    if s2 < 1e-18:  # already down, or straight up: a half turn about x
        if c < 0:
            R[:3, :3] = np.diag([1.0, -1.0, -1.0])
        return R
    K = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    R[:3, :3] = np.eye(3) + K + K @ K * ((1.0 - c) / s2)
    return R


def _canonical_solve(mesh: trimesh.Trimesh) -> tuple[np.ndarray, np.ndarray]:
    """trimesh's pose solve on input that does not depend on the mesh's last bits or order.

    The solver sees only the convex hull and the centre of mass, so it gets the hull of the
    vertices rounded to :data:`POSE_GRID` and sorted (duplicates merged), and the centre of mass
    rounded the same way: two meshes that differ by floating-point noise or by their vertex
    and face order give the solver the same numbers. (On a mirror-symmetric object the centre
    of mass lies on the edge between mirror faces, and which of them is stable is decided by
    the last bit.)
    """
    com = np.asarray(mesh.center_mass if mesh.is_volume else mesh.centroid, np.float64)
    grid = np.unique(np.round(np.asarray(mesh.vertices, np.float64) / POSE_GRID), axis=0)
    hull = trimesh.convex.convex_hull(grid * POSE_GRID)
    return trimesh.poses.compute_stable_poses(
        hull, center_mass=np.round(com / POSE_GRID) * POSE_GRID
    )


def _canonical_order(poses: np.ndarray, probs: np.ndarray) -> np.ndarray:
    """Indices of ``poses`` most likely first, ties in the order of their resting direction.

    trimesh orders poses of equal probability (a symmetric object's) by floating-point noise,
    and a view draws a pose by its index. Ties are probabilities within 1e-7 of the next one
    down (noise moves them by about 1e-9), directions compared to 1e-4.
    """
    by_prob = np.argsort(-probs, kind="stable")
    tie_group = np.concatenate([[0], np.cumsum(-np.diff(probs[by_prob]) > 1e-7)])
    down = -poses[by_prob, 2, :3]  # the resting face's outward normal, object frame
    return by_prob[np.lexsort((*np.round(down, 4).T[::-1], tie_group))]


def lowest_pose(mesh: trimesh.Trimesh, method: str = "canonical") -> np.ndarray:
    """(4, 4) ``T_table_obj`` resting the mesh on the convex-hull face nearest its centre of
    mass (the lowest centre of mass of any face: the lowest-energy resting face), turned by
    :func:`resting_rotation` (``method="trimesh"``: by ``trimesh.geometry.align_vectors``, as
    stores made before 2026-12-25 were)."""
    com = np.asarray(mesh.center_mass if mesh.is_volume else mesh.centroid, np.float64)
    try:
        hull = mesh.convex_hull
        normals = np.asarray(hull.face_normals, np.float64)
        heights = np.einsum("fj,fj->f", normals, hull.triangles[:, 0] - com)
        n = normals[int(np.argmin(heights))]
        if method == "trimesh":
            R = trimesh.geometry.align_vectors(n, [0.0, 0.0, -1.0])
        else:
            R = resting_rotation(n)
    except Exception:  # a flat or degenerate mesh has no hull: rest it as it is
        R = np.eye(4)
    return _rest_on_table(mesh, np.asarray(R, np.float64))


def stable_poses(
    mesh: trimesh.Trimesh, name: str = "object", method: str = "canonical"
) -> tuple[np.ndarray, np.ndarray]:
    """The object's stable resting poses on the table and their probabilities.

    Args:
        mesh: object surface, object frame.
        name: the object's name, for the warning of the fallback.
        method: ``"canonical"`` (the default): poses that do not depend on the mesh's last
            bits or its vertex and face order, so a store rebuilt on another machine gets the
            same tabletop views (:func:`_canonical_solve`, ties sorted by resting direction,
            each pose the smallest rotation of its resting face to the table,
            :func:`resting_rotation`); ``"trimesh"``: trimesh's poses as it returns them (the
            stores made before 2026-12-25; last-bit noise changes them on 41 of the default
            set's 49 meshes: ``experiments/data/pose_noise.py``).

    Returns:
        poses: (K, 4, 4) float64 ``T_table_obj``, each resting on ``z = 0`` with its bounding
            box centred on the ``z`` axis.
        probs: (K,) float64 probabilities, summing to 1 (canonical: most likely first). When
            the solver finds no pose (or fails), K = 1: :func:`lowest_pose`, with a logged
            warning.
    """
    if method not in STABLE_POSE_METHODS:
        raise ValueError(
            f"render.stable_poses: expected one of {list(STABLE_POSE_METHODS)}, got {method!r}"
        )
    try:
        if method == "canonical":
            poses, probs = _canonical_solve(mesh)
        else:
            poses, probs = trimesh.poses.compute_stable_poses(mesh)
        poses, probs = np.asarray(poses, np.float64), np.asarray(probs, np.float64)
        reason = "it found none"
    except Exception as e:  # qhull and the solver raise several kinds on degenerate meshes
        poses, probs = np.zeros((0, 4, 4)), np.zeros(0)
        reason = f"{type(e).__name__}: {e}"
    ok = np.isfinite(probs) & (probs >= 0) if len(probs) == len(poses) else np.zeros(0, bool)
    if len(poses) == 0 or not ok.any() or probs[ok].sum() <= 0:
        log.warning(
            "tabletop views of %s: no stable pose from trimesh.poses.compute_stable_poses (%s); "
            "resting it on its lowest-energy face instead",
            name,
            reason,
        )
        return lowest_pose(mesh, method)[None], np.ones(1)
    poses, probs = poses[ok], probs[ok] / probs[ok].sum()
    if method == "trimesh":
        return np.stack([_rest_on_table(mesh, T) for T in poses]), probs
    order = _canonical_order(poses, probs)
    rested = [_rest_on_table(mesh, resting_rotation(-poses[i, 2, :3])) for i in order]
    return np.stack(rested), probs[order]


def table_camera(
    target: np.ndarray, distance: float, elevation_deg: float, azimuth: float
) -> np.ndarray:
    """(4, 4) ``T_table_cam``: an OpenCV camera looking at ``target`` from above the table.

    Args:
        target: (3,) point looked at, table frame (``+z`` up).
        distance: camera distance from ``target``, metres.
        elevation_deg: angle of the line of sight above the table plane, degrees (0 < e < 90).
        azimuth: direction of the camera around the ``z`` axis, radians.
    """
    el = np.deg2rad(elevation_deg)
    back = np.array([np.cos(el) * np.cos(azimuth), np.cos(el) * np.sin(azimuth), np.sin(el)])
    forward = -back
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    T = np.eye(4)
    T[:3, :3] = np.stack([right, down, forward], axis=1)
    T[:3, 3] = np.asarray(target, np.float64) + distance * back
    return T


def _table_hits(
    rays_cam: np.ndarray, T_cam_table: np.ndarray, size: float
) -> tuple[np.ndarray, np.ndarray]:
    """(depth along each ray (R,), inf where it misses; hit points (R, 3), camera frame) of the
    square table patch of side ``size`` centred on the table origin."""
    n = T_cam_table[:3, 2]
    d = -float(n @ T_cam_table[:3, 3])
    cos = rays_cam @ n
    with np.errstate(divide="ignore", invalid="ignore"):
        depth = np.where(cos < 0, -d / cos, np.inf)
    pts = rays_cam * np.where(np.isfinite(depth), depth, 0.0)[:, None]
    local = (pts - T_cam_table[:3, 3]) @ T_cam_table[:3, :3]
    inside = (np.abs(local[:, :2]) <= size / 2).all(axis=1)
    return np.where(inside, depth, np.inf), pts


def render_tabletop_views(
    mesh: trimesh.Trimesh,
    cfg: RenderConfig,
    rng: np.random.Generator,
    name: str = "object",
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Render ``cfg.tabletop_views`` tabletop clouds of ``mesh`` (see the module docstring).

    Args:
        mesh: object surface, object frame.
        cfg: camera, tabletop ranges, point count, noise, table patch and removal threshold.
        rng: random generator (poses, cameras, downsampling, noise).
        name: the object's name, for the warning of the stable-pose fallback.

    Returns:
        points: (V, N, 3) float32 clouds without the table, camera frame of each view.
        T_cam_obj: (V, 4, 4) float32 object poses in the camera frame.
        hits: (V,) int32 points each view kept after the table's removal, before downsampling.
        planes: (V, 4) float32 table planes ``[a, b, c, d]``, camera frame, unit normal up.

    Raises:
        TabletopViewError: no view of 10 tries kept a point of the object (an object flatter
            than ``cfg.table_removal`` in every stable pose).
    """
    rays = camera_rays(cfg.width, cfg.height, cfg.fov_deg)
    poses, probs = stable_poses(mesh, name, cfg.stable_poses)
    V = cfg.tabletop_views
    pts_out = np.zeros((V, cfg.num_points, 3), np.float32)
    T_out = np.zeros((V, 4, 4), np.float32)
    hits = np.zeros(V, np.int32)
    planes = np.zeros((V, 4), np.float32)
    for v in range(V):
        best: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        for _attempt in range(10):
            T_table_obj = poses[rng.choice(len(poses), p=probs)]
            top = float((mesh.vertices @ T_table_obj[2, :3] + T_table_obj[2, 3]).max())
            T_table_cam = table_camera(
                np.array([0.0, 0.0, top / 2]),
                rng.uniform(cfg.tabletop_distance[0], cfg.tabletop_distance[1]),
                rng.uniform(cfg.tabletop_elevation_deg[0], cfg.tabletop_elevation_deg[1]),
                rng.uniform(0.0, 2 * np.pi),
            )
            T_cam_table = np.linalg.inv(T_table_cam)
            T_cam_obj = T_cam_table @ T_table_obj
            obj_pts, obj_ray = first_hits(mesh, T_cam_obj, rays)
            depth, table_pts = _table_hits(rays, T_cam_table, cfg.table_size)
            obj_depth = np.full(len(rays), np.inf)
            obj_depth[obj_ray] = np.linalg.norm(obj_pts, axis=1)
            pts_all = table_pts.copy()
            pts_all[obj_ray] = obj_pts
            seen = np.flatnonzero(np.minimum(obj_depth, depth) < np.inf)
            p = pts_all[seen]
            if cfg.noise_std > 0 and len(p):
                p = p + rays[seen] * rng.normal(0.0, cfg.noise_std, (len(p), 1))
            n, d = T_cam_table[:3, 2], -float(T_cam_table[:3, 2] @ T_cam_table[:3, 3])
            p = p[p @ n + d >= cfg.table_removal]  # the user's table removal, known plane
            plane = np.array([*n, d])
            if best is None or len(p) > len(best[0]):
                best = (p, T_cam_obj, plane)
            if len(p) >= cfg.min_hits:
                break
        assert best is not None
        p, T_cam_obj, plane = best
        if len(p) == 0:
            raise TabletopViewError(
                f"render: no point of {name} is left on a tabletop view after removing the "
                f"table (render.table_removal = {cfg.table_removal} m) in 10 tries"
            )
        idx = rng.choice(len(p), cfg.num_points, replace=len(p) < cfg.num_points)
        pts_out[v], T_out[v], hits[v], planes[v] = p[idx], T_cam_obj, len(p), plane
    return pts_out, T_out, hits, planes


def crosses_plane(
    grasps_cam: np.ndarray, plane: np.ndarray, gripper: str | GripperSpec = "panda"
) -> np.ndarray:
    """(G,) bool: the open gripper of each grasp reaches below the table plane.

    Args:
        grasps_cam: (G, 4, 4) grasp poses, camera frame of the view.
        plane: (4,) ``[a, b, c, d]`` table plane of the view, camera frame, normal up.
        gripper: gripper name or spec (its collision boxes).
    """
    from cgs.sampling.scene import Plane, gripper_collisions

    g = np.asarray(grasps_cam, np.float64).reshape(-1, 4, 4)
    flags = gripper_collisions(g, np.zeros((0, 3)), Plane.from_coefficients(plane), gripper)
    return np.asarray(flags.plane, bool)
