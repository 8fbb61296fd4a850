"""Depth images and pinhole intrinsics -> a point cloud in the camera frame.

The camera frame is OpenCV's, the one :mod:`cgs.data.render` uses: origin at the optical center,
``+z`` forward along the optical axis, ``+x`` right, ``+y`` down, metres. Pixel ``(u, v)`` (column,
row) with depth ``z`` is the point ``((u - cx) z / fx, (v - cy) z / fy, z)``.

Depth files: a 16-bit PNG in millimetres (the usual RealSense / Kinect / ROS export; any
``depth_scale`` can be given), a float ``.npy`` or ``.exr`` (channel ``Z``, ``R`` or ``Y``) in
metres. Zero, negative or non-finite depth means "no return" and yields no point.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from cgs.io._files import input_file

__all__ = [
    "DEPTH_SUFFIXES",
    "Intrinsics",
    "depth_to_cloud",
    "read_depth",
    "read_image_mask",
    "read_intrinsics",
]

DEPTH_SUFFIXES = (".png", ".exr", ".npy")
"""Depth image endings (.npy is a depth image when it is 2-d, a cloud when it is (N, 3))."""

MAX_DEPTH_M = 20.0
"""Deepest depth accepted, metres: deeper values are most likely millimetres."""

MIN_DEPTH_M = 0.05
"""Shallowest median depth accepted, metres: no depth camera sees under 5 cm from its lens;
shallower values are most likely metres stored as integers (every pixel 0 or 1 "mm")."""

MIN_DEPTH_SPAN_M = 0.003
"""Smallest depth range of the valid pixels accepted, metres (when there are at least
:data:`MIN_SPAN_PIXELS`): no camera scene lies within 3 mm of one depth."""

MIN_SPAN_PIXELS = 100
"""Valid pixels from which :data:`MIN_DEPTH_SPAN_M` is checked."""


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics of a depth camera, in pixels.

    Attributes:
        fx: focal length along x (image columns), pixels.
        fy: focal length along y (image rows), pixels.
        cx: principal point column, pixels.
        cy: principal point row, pixels.
        width: image width the intrinsics were calibrated for, pixels (None: unknown).
        height: image height, pixels (None: unknown).
    """

    fx: float
    fy: float
    cx: float
    cy: float
    width: int | None = None
    height: int | None = None

    def __post_init__(self) -> None:
        for k in ("fx", "fy"):
            v = getattr(self, k)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(
                    f"intrinsics {k}: expected a focal length > 0 pixels, got {float(v):g}"
                )
        for k in ("cx", "cy"):
            if not math.isfinite(getattr(self, k)):
                raise ValueError(
                    f"intrinsics {k}: expected a finite number, got {float(getattr(self, k)):g}"
                )
        for k in ("width", "height"):
            v = getattr(self, k)
            if v is not None and v < 1:
                raise ValueError(f"intrinsics {k}: expected >= 1 pixel, got {v}")

    def check_image(self, shape: tuple[int, int], name: str) -> None:
        """Raise ``ValueError`` unless these intrinsics fit an image of ``shape`` (H, W).

        The calibrated size must equal the image's when it is known, and the principal point
        must lie inside the image (intrinsics of a 1280x720 stream used on a 640x480 image
        put it outside).
        """
        h, w = int(shape[0]), int(shape[1])
        if (self.width is not None and self.width != w) or (
            self.height is not None and self.height != h
        ):
            size = f"{self.width or '?'}x{self.height or '?'}"
            raise ValueError(
                f"{name}: the intrinsics are for a {size} image, got a {w}x{h} image "
                "(width x height)"
            )
        # Pixel centres are at integers: the image spans [-0.5, w - 0.5] x [-0.5, h - 0.5].
        # Intrinsics of a twice larger image put the principal point on the far corner.
        if not (-0.5 < self.cx < w - 0.5 and -0.5 < self.cy < h - 0.5):
            raise ValueError(
                f"{name}: the intrinsics do not match the image: principal point "
                f"(cx, cy) = ({self.cx:g}, {self.cy:g}) lies outside the {w}x{h} image "
                "(intrinsics of another resolution?)"
            )

    @property
    def matrix(self) -> np.ndarray:
        """(3, 3) camera matrix K."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])


def read_intrinsics(path: str | Path) -> Intrinsics:
    """Read intrinsics from a .json or .yaml file.

    Accepted forms: ``{fx, fy, cx, cy}``; or a camera matrix under ``K``, ``k``,
    ``camera_matrix`` or ``intrinsic_matrix`` (9 numbers row-major, a 3x3 list, or
    ``{data: [9 numbers]}`` as ROS camera_info YAML writes it). Optional image size:
    ``width``/``height`` or ``image_width``/``image_height``.

    Raises:
        ValueError: missing or unreadable file, or none of the forms above.
    """
    p, name = input_file(path, "intrinsics")
    try:
        text = p.read_text()
        data = json.loads(text) if p.suffix.lower() == ".json" else yaml.safe_load(text)
    except (OSError, ValueError, yaml.YAMLError) as err:
        raise ValueError(f"{name}: could not be parsed: {err}") from err
    if not isinstance(data, dict):
        raise ValueError(
            f"{name}: expected a mapping with fx, fy, cx, cy or K, got {type(data).__name__}"
        )
    return intrinsics_from_dict(data, name)


def intrinsics_from_dict(data: dict[str, Any], name: str = "intrinsics") -> Intrinsics:
    """:class:`Intrinsics` from a mapping (see :func:`read_intrinsics` for the forms)."""
    width = data.get("width", data.get("image_width"))
    height = data.get("height", data.get("image_height"))
    try:
        if all(k in data for k in ("fx", "fy", "cx", "cy")):
            fx, fy, cx, cy = (float(data[k]) for k in ("fx", "fy", "cx", "cy"))
        else:
            key = next(
                (k for k in ("K", "k", "camera_matrix", "intrinsic_matrix") if k in data), None
            )
            if key is None:
                raise ValueError(
                    f"{name}: expected keys fx, fy, cx, cy or a camera matrix K, got {sorted(data)}"
                )
            km = data[key]
            if isinstance(km, dict):
                km = km.get("data")
            k = np.asarray(km, dtype=np.float64).reshape(-1)
            if k.shape != (9,):
                raise ValueError(
                    f"{name}: expected a 3x3 camera matrix {key}, got {k.size} numbers"
                )
            fx, fy, cx, cy = float(k[0]), float(k[4]), float(k[2]), float(k[5])
        return Intrinsics(
            fx,
            fy,
            cx,
            cy,
            None if width is None else int(width),
            None if height is None else int(height),
        )
    except (TypeError, ValueError) as err:
        if str(err).startswith(name):
            raise
        raise ValueError(f"{name}: {err}") from err


def read_depth(path: str | Path, depth_scale: float | None = None) -> np.ndarray:
    """Read a depth image as metres.

    Args:
        path: a 16-bit .png (millimetres unless ``depth_scale`` says otherwise), or a float
            .npy / .exr (metres unless ``depth_scale`` says otherwise).
        depth_scale: metres per stored unit; None: 0.001 for .png, 1 for .npy/.exr.

    Returns:
        (H, W) float64 depth in metres; 0 where there is no return.

    Raises:
        ValueError: missing, empty or unreadable file, an 8-bit or colour PNG, a depth that is
            not 2-d, no valid pixel, or depths no camera gives: far beyond a camera's range
            (millimetres read as metres), under :data:`MIN_DEPTH_M` from the lens or all within
            :data:`MIN_DEPTH_SPAN_M` of one depth (metres stored as integers, read as mm).
    """
    p, name = input_file(path, "depth image", nonempty=True)
    suffix = p.suffix.lower()
    if suffix not in DEPTH_SUFFIXES:
        raise ValueError(
            f"{name}: expected a depth image ending in {DEPTH_SUFFIXES}, got {p.suffix!r}"
        )
    if depth_scale is not None and not (math.isfinite(depth_scale) and depth_scale > 0):
        raise ValueError(f"depth_scale: expected metres per unit > 0, got {depth_scale}")
    try:
        if suffix == ".png":
            raw = _read_png16(p, name)
            scale = 0.001 if depth_scale is None else depth_scale
        elif suffix == ".exr":
            raw, scale = _read_exr(p, name), (1.0 if depth_scale is None else depth_scale)
        else:
            raw, scale = (
                np.load(p, allow_pickle=False),
                (1.0 if depth_scale is None else depth_scale),
            )
    except Exception as err:
        if isinstance(err, ValueError) and str(err).startswith(name):
            raise  # ours, already naming the file
        # A library's own error (pydantic's, PIL's, ...): say which file and why.
        raise ValueError(f"{name}: could not be read: {type(err).__name__}: {err}") from err
    raw = np.asarray(raw)
    if raw.ndim == 3 and raw.shape[2] == 1:
        raw = raw[..., 0]
    if raw.ndim != 2 or raw.dtype.kind not in "fiu":
        raise ValueError(
            f"{name}: expected a 2-d numeric depth image, got shape {raw.shape} {raw.dtype}"
        )
    depth = raw.astype(np.float64) * scale
    valid = np.isfinite(depth) & (depth > 0)
    if not valid.any():
        raise ValueError(f"{name}: no pixel has a valid depth (all zero, negative or NaN)")
    far = float(np.median(depth[valid]))
    if far > MAX_DEPTH_M:
        raise ValueError(
            f"{name}: expected depth in metres (at most {MAX_DEPTH_M:g} m), got a median depth of "
            f"{far:.4g} m: millimetres? Set depth_scale=0.001"
        )
    hint = (
        "depth in metres stored as integers? Save millimetres in a 16-bit PNG or float metres "
        "in a .npy / .exr, or set camera.depth_scale to the metres per stored unit"
    )
    if far < MIN_DEPTH_M:
        raise ValueError(
            f"{name}: expected depth in metres (no camera sees under {100 * MIN_DEPTH_M:g} cm), "
            f"got a median depth of {1000 * far:.3g} mm with {scale:g} m per stored unit: {hint}"
        )
    span = float(depth[valid].max() - depth[valid].min())
    if int(valid.sum()) >= MIN_SPAN_PIXELS and span < MIN_DEPTH_SPAN_M:
        raise ValueError(
            f"{name}: expected the depths of a scene, got {int(valid.sum())} valid pixels all "
            f"within {1000 * span:.3g} mm of each other (a flat sheet no camera gives): {hint}"
        )
    return np.where(valid, depth, 0.0)


def _read_png16(p: Path, name: str) -> np.ndarray:
    from PIL import Image

    with Image.open(p) as im:
        if im.mode not in ("I;16", "I;16B", "I;16L", "I"):
            raise ValueError(
                f"{name}: expected a single-channel 16-bit PNG of depth in millimetres, got mode "
                f"{im.mode!r} (an 8-bit or colour image is not a depth image)"
            )
        return np.asarray(im)


def _read_exr(p: Path, name: str) -> np.ndarray:
    import OpenEXR

    with OpenEXR.File(str(p)) as f:
        channels = f.channels()
        key = next((k for k in ("Z", "R", "Y", "depth", "Depth") if k in channels), None)
        if key is None:
            if len(channels) != 1:
                raise ValueError(f"{name}: expected a Z, R or Y channel, got {sorted(channels)}")
            key = next(iter(channels))
        return np.array(channels[key].pixels)


def read_image_mask(path: str | Path, shape: tuple[int, int], name: str) -> np.ndarray:
    """Read a per-pixel mask (PNG, any non-zero pixel is in; or a 2-d .npy) of a given size.

    Args:
        path: the mask file.
        shape: (H, W) the depth image's size; the mask must match it.
        name: what the mask is, for the error messages (e.g. "object_mask").

    Returns:
        (H, W) bool.
    """
    p, label = input_file(path, name)
    try:
        if p.suffix.lower() == ".npy":
            m = np.load(p, allow_pickle=False)
        else:
            from PIL import Image

            with Image.open(p) as im:
                m = np.asarray(im)
    except Exception as err:
        raise ValueError(f"{label}: could not be read: {type(err).__name__}: {err}") from err
    m = np.asarray(m)
    if m.ndim == 3:  # an RGB(A) mask: any channel set
        m = m[..., :3].any(axis=-1)
    if m.shape != tuple(shape):
        raise ValueError(
            f"{label}: expected an image mask of the depth image's size {tuple(shape)} (H, W), "
            f"got {m.shape}"
        )
    mask = m.astype(bool)
    if not mask.any():
        raise ValueError(f"{label}: the mask is empty (no pixel set)")
    return mask


def depth_to_cloud(
    depth: np.ndarray, intr: Intrinsics, mask: np.ndarray | None = None, name: str = "depth image"
) -> tuple[np.ndarray, np.ndarray]:
    """Back-project a depth image to points in the camera frame.

    Args:
        depth: (H, W) depth in metres, 0 where there is no return.
        intr: the camera's intrinsics (checked against the image size).
        mask: optional (H, W) bool; only pixels inside it become points.
        name: the depth input, for error messages.

    Returns:
        points: (M, 3) float64, camera frame (OpenCV), metres.
        pixels: (M,) int64 flat pixel index ``v * W + u`` of each point.
    """
    d = np.asarray(depth, dtype=np.float64)
    if d.ndim != 2:
        raise ValueError(f"{name}: expected an (H, W) depth image, got shape {d.shape}")
    intr.check_image(d.shape, name)
    valid = np.isfinite(d) & (d > 0)
    if mask is not None:
        valid &= np.asarray(mask, bool)
    v, u = np.nonzero(valid)
    z = d[v, u]
    pts = np.stack([(u - intr.cx) * z / intr.fx, (v - intr.cy) * z / intr.fy, z], axis=-1)
    return pts, (v * d.shape[1] + u).astype(np.int64)
