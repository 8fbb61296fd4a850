"""Point-cloud files: .ply (trimesh), .pcd (pypcd4), .npy and .npz (numpy).

Every reader returns an ``(N, 3)`` float64 array in metres, in the file's own frame (a camera's
or a robot base's), checked at the door by :func:`cgs.geometry.check_cloud`: a file that cannot
be read, holds no point, or is in millimetres raises a ``ValueError`` naming the file.
Organised clouds (``(H, W, 3)`` arrays, .pcd files with ``HEIGHT > 1``) mark pixels without a
return by NaN; those points are dropped. In an unorganised cloud a NaN is an error.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cgs.geometry import check_cloud
from cgs.io._files import input_file

__all__ = ["CLOUD_SUFFIXES", "MAX_SCENE_EXTENT_M", "read_cloud"]

CLOUD_SUFFIXES = (".ply", ".pcd", ".npy", ".npz")
"""File endings :func:`read_cloud` understands."""

MAX_SCENE_EXTENT_M = 10.0
"""Largest bounding-box diagonal of a whole camera scene (table, objects, background), metres;
the object cloud cut out of it must stay under :data:`cgs.geometry.MAX_OBJECT_EXTENT_M`."""

MM_EXTENT_M = 100.0
"""A cloud more than this across is millimetres (a 10 cm to 10 m scene); one between
:data:`MAX_SCENE_EXTENT_M` and this is a too large scene in metres."""

NPZ_KEYS = ("points", "xyz", "cloud", "pc")
"""Array names looked for in an .npz file, in order (a file with one array needs none)."""


def read_cloud(
    path: str | Path, min_points: int = 1, max_extent: float = MAX_SCENE_EXTENT_M
) -> np.ndarray:
    """Read a point cloud file.

    Args:
        path: a .ply, .pcd, .npy or .npz file; coordinates in metres.
        min_points: fewest points accepted.
        max_extent: largest bounding-box diagonal accepted, metres.

    Returns:
        (N, 3) float64 points in the file's frame.

    Raises:
        ValueError: missing, unreadable or empty file, an unknown ending, a wrong array shape,
            NaN in an unorganised cloud, too few points, or a scale far off metres.
    """
    p, name = input_file(path, "input", nonempty=True)
    suffix = p.suffix.lower()
    if suffix not in CLOUD_SUFFIXES:
        raise ValueError(
            f"{name}: expected a point cloud ending in {', '.join(CLOUD_SUFFIXES)} (or a depth "
            f"image with intrinsics), got {p.suffix or 'no ending'!r}"
        )
    try:
        if suffix == ".ply":
            pts, organised = _read_ply(p), False
        elif suffix == ".pcd":
            pts, organised = _read_pcd(p)
        else:
            pts, organised = _read_numpy(p, name)
    except Exception as err:
        if isinstance(err, ValueError) and str(err).startswith(name):
            raise  # ours, already naming the file
        # A library's own error (pydantic's, PIL's, ...): say which file and why.
        raise ValueError(
            f"{name}: could not be read as {suffix}: {type(err).__name__}: {err}"
        ) from err
    if organised:
        pts = pts[np.isfinite(pts).all(axis=1)]
    _check_scene_size(pts, name, max_extent)
    return check_cloud(pts, name, min_points=min_points, max_extent=max_extent)


def _check_scene_size(pts: np.ndarray, name: str, max_extent: float) -> None:
    """A cloud too large for a camera's scene but not for metres (a room, a lidar sweep) is
    told to be cropped; a much larger one is millimetres (:func:`check_cloud` says so)."""
    finite = pts[np.isfinite(pts).all(axis=1)] if len(pts) else pts
    if len(finite) < 2:
        return
    extent = float(np.linalg.norm(finite.max(axis=0) - finite.min(axis=0)))
    if max_extent < extent <= MM_EXTENT_M:
        raise ValueError(
            f"{name}: expected a camera's scene under {max_extent:g} m across, got a cloud "
            f"{extent:.3g} m across (metres, by its size: a room or a lidar sweep?); crop it to "
            f"the workspace around the object (if it is in millimetres, scale it by 0.001)"
        )


def _read_ply(p: Path) -> np.ndarray:
    import trimesh

    loaded = trimesh.load(p, process=False)
    geom = (
        (loaded.to_geometry() if loaded.geometry else None)
        if isinstance(loaded, trimesh.Scene)
        else loaded
    )
    vertices = getattr(geom, "vertices", None)
    if vertices is None:
        raise ValueError(f"input {p}: no vertices in the .ply file")
    return np.asarray(vertices, dtype=np.float64).reshape(-1, 3)


def _read_pcd(p: Path) -> tuple[np.ndarray, bool]:
    from pypcd4 import PointCloud

    pc = PointCloud.from_path(p)
    missing = {"x", "y", "z"} - set(pc.fields)
    if missing:
        raise ValueError(f"input {p}: expected fields x, y, z in the .pcd file, got {pc.fields}")
    pts = np.asarray(pc.numpy(("x", "y", "z")), dtype=np.float64).reshape(-1, 3)
    return pts, int(pc.metadata.height) > 1


def _read_numpy(p: Path, name: str) -> tuple[np.ndarray, bool]:
    if p.suffix.lower() == ".npy":
        arr = np.load(p, allow_pickle=False)
    else:
        with np.load(p, allow_pickle=False) as z:
            keys = list(z.keys())
            key = next((k for k in NPZ_KEYS if k in keys), keys[0] if len(keys) == 1 else None)
            if key is None:
                raise ValueError(
                    f"{name}: expected an array named one of {list(NPZ_KEYS)} (or a single "
                    f"array), got {keys}"
                )
            arr = z[key]
    arr = np.asarray(arr)
    if arr.dtype.kind not in "fiu":
        raise ValueError(f"{name}: expected a numeric array, got dtype {arr.dtype}")
    if arr.ndim == 3 and arr.shape[2] == 3:
        return arr.reshape(-1, 3).astype(np.float64), True
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(
            f"{name}: expected an (N, 3) or organised (H, W, 3) array, got {arr.shape}"
        )
    return arr.astype(np.float64), False
