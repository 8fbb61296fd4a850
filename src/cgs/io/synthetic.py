"""Depth images of an object on a table, rendered by ray casting: inputs to try cgs.sample on.

Made here, never downloaded: a built-in object (:mod:`cgs.data.objects.builtin`) stands on a
table top (the plane ``z = 0`` of the *world* frame, which plays the robot base), and a pinhole
camera looks at it from above and in front. Rays are cast with trimesh (embree when installed),
one per pixel through the pixel centre ``(u, v)`` in the convention of :mod:`cgs.io.depth`, so
back-projecting the depth image gives the surface points back.

``python -m cgs.io.synthetic OUT_DIR [--family mug] [--seed 0]`` writes ``depth.png`` (16-bit,
millimetres), ``object_mask.png``, ``intrinsics.json`` and ``T_base_cam.json`` (the camera's pose
in the world/base frame, row-major 4x4) to ``OUT_DIR``.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from cgs.io.depth import Intrinsics

__all__ = ["DEFAULT_INTRINSICS", "TabletopView", "look_at", "render_depth", "render_tabletop"]

DEFAULT_INTRINSICS = Intrinsics(fx=320.0, fy=320.0, cx=160.0, cy=120.0, width=320, height=240)
"""A 320x240 camera with a 53 deg horizontal field of view."""


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray | None = None) -> np.ndarray:
    """The (4, 4) pose ``T_world_cam`` of an OpenCV camera at ``eye`` looking at ``target``.

    The camera's ``+z`` points at the target, ``+x`` to the right and ``+y`` down in the image,
    with the world's ``up`` (default ``+z``) appearing up.
    """
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    up = np.array([0.0, 0.0, 1.0]) if up is None else np.asarray(up, float)
    f = target - eye
    f /= np.linalg.norm(f)
    r = np.cross(f, up)
    if np.linalg.norm(r) < 1e-9:
        raise ValueError("look_at: the viewing direction is parallel to up; move the eye")
    r /= np.linalg.norm(r)
    d = np.cross(f, r)
    T = np.eye(4)
    T[:3, :3] = np.stack([r, d, f], axis=1)
    T[:3, 3] = eye
    return T


def render_depth(
    meshes: list[trimesh.Trimesh], T_world_cam: np.ndarray, intr: Intrinsics
) -> tuple[np.ndarray, np.ndarray]:
    """Ray-cast a depth image of ``meshes`` (world frame).

    Args:
        meshes: surfaces in the world frame.
        T_world_cam: (4, 4) camera pose.
        intr: intrinsics; ``width`` and ``height`` must be set.

    Returns:
        depth: (H, W) float64 metres along the optical axis, 0 where nothing is hit.
        labels: (H, W) int64 index of the mesh hit, -1 where nothing is hit.
    """
    if intr.width is None or intr.height is None:
        raise ValueError("render_depth: the intrinsics need width and height")
    h, w = intr.height, intr.width
    v, u = np.mgrid[0:h, 0:w]
    d_cam = np.stack([(u - intr.cx) / intr.fx, (v - intr.cy) / intr.fy, np.ones_like(u, float)], -1)
    d_cam = d_cam.reshape(-1, 3)
    R, t = T_world_cam[:3, :3], T_world_cam[:3, 3]
    scene = trimesh.util.concatenate(meshes)
    assert isinstance(scene, trimesh.Trimesh)
    owner = np.concatenate([np.full(len(m.faces), k) for k, m in enumerate(meshes)])
    dirs = d_cam @ R.T
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    loc, ray, tri = scene.ray.intersects_location(
        np.broadcast_to(t, dirs.shape), dirs, multiple_hits=False
    )
    depth = np.zeros(h * w)
    labels = np.full(h * w, -1, dtype=np.int64)
    depth[ray] = (loc - t) @ R[:, 2]  # z in the camera frame
    labels[ray] = owner[tri]
    return depth.reshape(h, w), labels.reshape(h, w)


@dataclass
class TabletopView:
    """One rendered view of an object on a table.

    Attributes:
        depth: (H, W) metres, 0 where there is no return.
        object_mask: (H, W) bool, pixels that see the object.
        intrinsics: the camera's.
        T_world_cam: (4, 4) camera pose in the world (table, "robot base") frame.
        T_world_obj: (4, 4) object pose in the world frame.
        mesh_obj: the object's surface, object frame.
    """

    depth: np.ndarray
    object_mask: np.ndarray
    intrinsics: Intrinsics
    T_world_cam: np.ndarray
    T_world_obj: np.ndarray
    mesh_obj: trimesh.Trimesh


def render_tabletop(
    mesh_obj: trimesh.Trimesh,
    intr: Intrinsics = DEFAULT_INTRINSICS,
    eye: tuple[float, float, float] = (0.0, -0.38, 0.42),
    yaw: float = 0.0,
    table_half_size: float = 0.3,
) -> TabletopView:
    """Render ``mesh_obj`` standing on a table top at the world origin.

    Args:
        mesh_obj: the object, object frame (it is set down with its lowest point on the table).
        intr: the camera.
        eye: camera position in the world frame, metres (it looks at the object's centre).
        yaw: rotation of the object about the world's z axis, radians.
        table_half_size: half the side of the square table top, metres.
    """
    T_world_obj = np.eye(4)
    c, s = np.cos(yaw), np.sin(yaw)
    T_world_obj[:3, :3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
    placed = mesh_obj.copy()
    placed.apply_transform(T_world_obj)
    T_world_obj[2, 3] = -placed.bounds[0, 2]
    placed.apply_translation([0.0, 0.0, T_world_obj[2, 3]])
    table = trimesh.creation.box([2 * table_half_size, 2 * table_half_size, 0.02])
    table.apply_translation([0.0, 0.0, -0.01])
    T_world_cam = look_at(np.asarray(eye), placed.bounds.mean(axis=0))
    depth, labels = render_depth([placed, table], T_world_cam, intr)
    return TabletopView(depth, labels == 0, intr, T_world_cam, T_world_obj, mesh_obj)


def _inner_mask(mask: np.ndarray, margin: int) -> np.ndarray:
    """``mask`` less the pixels within ``margin`` of its edge (neither the object's silhouette
    nor a pixel beside one, where a target sphere would reach the table)."""
    inner = mask.copy()
    for _ in range(margin):
        grown = inner.copy()
        grown[1:] &= inner[:-1]
        grown[:-1] &= inner[1:]
        grown[:, 1:] &= inner[:, :-1]
        grown[:, :-1] &= inner[:, 1:]
        inner = grown
    return inner if inner.any() else mask


def side_pixel(view: TabletopView, margin: int = 2) -> tuple[int, int]:
    """(u, v) pixel that sees the object's visible surface farthest along its own +x (a builtin
    mug's handle), at least ``margin`` pixels inside the object's silhouette, so that the pixel
    hits the object and not the table behind its edge."""
    rows, cols = np.nonzero(_inner_mask(view.object_mask, margin))
    k = view.intrinsics
    z = view.depth[rows, cols]
    p_cam = np.stack([(cols - k.cx) * z / k.fx, (rows - k.cy) * z / k.fy, z], axis=1)
    T_obj_cam = np.linalg.inv(view.T_world_obj) @ view.T_world_cam
    x_obj = p_cam @ T_obj_cam[0, :3] + T_obj_cam[0, 3]
    i = int(np.argmax(x_obj))
    return int(cols[i]), int(rows[i])


def top_pixel(view: TabletopView, inset: int = 3) -> tuple[int, int]:
    """(u, v) pixel ``inset`` rows below the object's topmost row in the image, mid-column."""
    rows, cols = np.nonzero(view.object_mask)
    v = int(rows.min())
    u = int(np.median(cols[rows == v]))
    return u, v + inset


def save_view(view: TabletopView, out: Path) -> list[Path]:
    """Write a view as the files a depth camera driver would give (see the module docstring)."""
    from PIL import Image

    out.mkdir(parents=True, exist_ok=True)
    mm = np.round(view.depth * 1000.0).astype(np.uint16)
    paths = [
        out / "depth.png",
        out / "object_mask.png",
        out / "intrinsics.json",
        out / "T_base_cam.json",
    ]
    Image.fromarray(mm).save(paths[0])
    Image.fromarray(view.object_mask.astype(np.uint8) * 255).save(paths[1])
    k = view.intrinsics
    paths[2].write_text(
        json.dumps(
            {"fx": k.fx, "fy": k.fy, "cx": k.cx, "cy": k.cy, "width": k.width, "height": k.height},
            indent=2,
        )
        + "\n"
    )
    paths[3].write_text(json.dumps({"T_base_cam": view.T_world_cam.tolist()}, indent=2) + "\n")
    return paths


def main(argv: list[str] | None = None) -> None:
    """Command line: render a built-in object on a table and save the camera's files."""
    from cgs.data.objects.builtin import FAMILIES, make_builtin

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", type=Path, help="folder for depth.png, object_mask.png, intrinsics.json")
    ap.add_argument("--family", default="mug", choices=sorted(FAMILIES))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--yaw", type=float, default=-0.5, help="object yaw about the table normal, rad"
    )
    args = ap.parse_args(argv)
    view = render_tabletop(make_builtin(args.family, args.seed).mesh, yaw=args.yaw)
    for p in save_view(view, args.out):
        print(p)
    u, v = side_pixel(view)
    print(f"the object's +x side (a mug's handle) is seen at pixel u={u}, v={v}")
    u, v = top_pixel(view)
    print(f"the object's top edge in the image (a mug's far rim) is at pixel u={u}, v={v}")


if __name__ == "__main__":
    main()
