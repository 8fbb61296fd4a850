"""The input of ``cgs.sample`` as points: a point cloud file, or a depth image back-projected with
its intrinsics (camera frame, OpenCV: ``+z`` forward, ``+x`` right, ``+y`` down, metres)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cgs.geometry import check_cloud
from cgs.io import (
    Intrinsics,
    depth_to_cloud,
    read_cloud,
    read_depth,
    read_image_mask,
    read_intrinsics,
)
from cgs.io.cloud import MAX_SCENE_EXTENT_M
from cgs.scene.config import SampleConfig

__all__ = ["SceneInput", "intrinsics_of", "is_depth", "load_input"]


@dataclass
class SceneInput:
    """The input's points, in its own frame.

    Attributes:
        points: (N, 3) every valid point (the whole scene), metres.
        pixels: (N,) flat pixel index of each point for a depth input, else None.
        image_shape: (H, W) of a depth input, else None.
        object_mask: (N,) bool from ``object_mask``, or None.
        kind: ``"cloud"`` or ``"depth"``.
    """

    points: np.ndarray
    pixels: np.ndarray | None
    image_shape: tuple[int, int] | None
    object_mask: np.ndarray | None
    kind: str


def is_depth(path: Path) -> bool:
    """Whether ``path`` is a depth image: a .png / .exr, or a 2-d .npy that is not (N, 3)."""
    suffix = path.suffix.lower()
    if suffix in (".png", ".exr"):
        return True
    if suffix == ".npy" and path.is_file() and path.stat().st_size > 0:
        try:
            shape = np.load(path, mmap_mode="r", allow_pickle=False).shape
        except (ValueError, OSError):
            return False  # read_cloud says what is wrong with it
        # (H, W) is a depth image; (N, 3) and (H, W, 3) are clouds.
        return len(shape) == 2 and shape[1] != 3
    return False


def intrinsics_of(cfg: SampleConfig) -> Intrinsics:
    """The depth camera's intrinsics from ``camera.intrinsics`` or ``camera.fx/fy/cx/cy``."""
    cam = cfg.camera
    if cam.intrinsics:
        return read_intrinsics(cam.intrinsics)
    if cam.fx is None or cam.fy is None or cam.cx is None or cam.cy is None:
        raise ValueError(
            f"input {cfg.input}: a depth image needs intrinsics: camera.intrinsics=FILE (.json / "
            f".yaml with fx, fy, cx, cy) or camera.fx=.. camera.fy=.. camera.cx=.. camera.cy=.."
        )
    return Intrinsics(cam.fx, cam.fy, cam.cx, cam.cy)


def load_input(cfg: SampleConfig) -> SceneInput:
    """Read ``cfg.input`` (and ``cfg.object_mask``) as points in the input's frame."""
    path = Path(cfg.input)
    if is_depth(path):
        intr = intrinsics_of(cfg)
        depth = read_depth(path, cfg.camera.depth_scale)
        intr.check_image(depth.shape, f"input {path}")
        depth = np.where(depth <= cfg.camera.max_depth, depth, 0.0)
        points, pixels = depth_to_cloud(depth, intr, name=f"input {path}")
        points = check_cloud(points, f"input {path}", max_extent=MAX_SCENE_EXTENT_M)
        shape = (int(depth.shape[0]), int(depth.shape[1]))
        mask = None
        if cfg.object_mask:
            image = read_image_mask(cfg.object_mask, shape, "object_mask")
            mask = image.reshape(-1)[pixels]
        return SceneInput(points, pixels, shape, mask, "depth")
    points = read_cloud(path)
    mask = None
    if cfg.object_mask:
        mpath = Path(cfg.object_mask)
        if not mpath.is_file():
            raise ValueError(f"object_mask {mpath}: no such file")
        m = np.load(mpath, allow_pickle=False) if mpath.suffix.lower() == ".npy" else None
        if m is None or m.shape != (len(points),):
            raise ValueError(
                f"object_mask {mpath}: for a point cloud expected a per-point (N,) .npy mask with "
                f"N = {len(points)}, got {None if m is None else m.shape}"
            )
        mask = m.astype(bool)
    return SceneInput(points, None, None, mask, "cloud")
