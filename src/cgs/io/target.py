"""Target areas given by a person: a sphere, an axis-aligned box, point indices or a mask file.

:func:`target_mask` turns a :class:`TargetSpec` into an ``(N,)`` bool mask over the input's
points (the whole input cloud, or the back-projected pixels of a depth image). Coordinates are
in the input's frame, metres. A target that selects nothing raises a ``ValueError`` saying
where the cloud is, so that a center in the wrong frame or units is caught at once.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cgs.io._files import input_file

__all__ = ["TARGET_KINDS", "TargetSpec", "target_mask"]

TARGET_KINDS = ("all", "sphere", "pixel", "box", "indices", "mask")
"""``all``: the whole object (unconstrained sampling); ``sphere``: ``center`` + ``radius``;
``pixel``: a sphere of ``radius`` around the point seen at pixel ``(u, v)`` (column, row) of a
depth input (the pixel a person clicked); ``box``: axis-aligned ``min`` / ``max`` corners;
``indices``: point indices (a list, or a .npy / .txt file; for a depth input, its valid pixels
in row-major order); ``mask``: a per-point (N,) .npy mask, or for a depth input an image mask
(.png / 2-d .npy) of the depth image's size."""


@dataclass(frozen=True)
class TargetSpec:
    """A target area in the input's frame.

    Attributes:
        kind: one of :data:`TARGET_KINDS`.
        center: (3,) sphere center, metres.
        radius: sphere radius, metres (``sphere`` and ``pixel``).
        pixel: (u, v) column and row of a depth input's pixel (``pixel``).
        min: (3,) box lower corner, metres.
        max: (3,) box upper corner, metres.
        indices: point indices into the input cloud.
        file: a file of indices (``indices``) or a mask (``mask``).
    """

    kind: str = "all"
    center: tuple[float, ...] | None = None
    radius: float | None = None
    pixel: tuple[int, ...] | None = None
    min: tuple[float, ...] | None = None
    max: tuple[float, ...] | None = None
    indices: tuple[int, ...] | None = None
    file: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in TARGET_KINDS:
            raise ValueError(f"target.kind: expected one of {TARGET_KINDS}, got {self.kind!r}")
        if self.kind in ("sphere", "pixel"):
            if self.kind == "sphere":
                _vec3("target.center", self.center)
            elif self.pixel is None or len(self.pixel) != 2:
                raise ValueError(
                    "target.pixel: expected [u, v] (column, row) of a depth pixel, got "
                    f"{self.pixel}"
                )
            if self.radius is None or not np.isfinite(self.radius) or self.radius <= 0:
                raise ValueError(f"target.radius: expected a radius > 0 m, got {self.radius}")
        elif self.kind == "box":
            lo, hi = _vec3("target.min", self.min), _vec3("target.max", self.max)
            if not np.all(hi > lo):
                raise ValueError(
                    f"target.min, target.max: expected min < max on every axis, got {lo.tolist()} "
                    f"and {hi.tolist()}"
                )
        elif self.kind == "indices":
            if (self.indices is None) == (self.file is None):
                raise ValueError(
                    "target: kind 'indices' needs exactly one of target.indices=[...] or "
                    f"target.file=PATH, got indices={self.indices} file={self.file}"
                )
        elif self.kind == "mask" and not self.file:
            raise ValueError("target.file: kind 'mask' needs a mask file, got none")

    def describe(self) -> str:
        """A short human-readable form for messages and picture titles."""
        if self.kind == "sphere":
            return (
                f"sphere center {[float(x) for x in self.center or ()]} m, radius {self.radius} m"
            )
        if self.kind == "pixel":
            return f"sphere of radius {self.radius} m at pixel {list(self.pixel or ())}"
        if self.kind == "box":
            lo, hi = [float(x) for x in self.min or ()], [float(x) for x in self.max or ()]
            return f"box {lo} .. {hi} m"
        if self.kind == "indices":
            return f"{len(self.indices)} point indices" if self.indices else f"indices {self.file}"
        if self.kind == "mask":
            return f"mask {self.file}"
        return "the whole object"


def _vec3(name: str, v: object) -> np.ndarray:
    a = np.asarray(v if v is not None else [], dtype=np.float64).reshape(-1)
    if a.shape != (3,) or not np.isfinite(a).all():
        raise ValueError(f"{name}: expected 3 finite numbers (metres), got {v}")
    return a


def target_mask(
    points: np.ndarray,
    spec: TargetSpec,
    pixels: np.ndarray | None = None,
    image_shape: tuple[int, int] | None = None,
) -> np.ndarray:
    """The input points that belong to the target area.

    Args:
        points: (N, 3) input points, metres.
        spec: the target.
        pixels: (N,) flat pixel index of each point when the input was a depth image.
        image_shape: (H, W) of that depth image.

    Returns:
        (N,) bool, at least one True.

    Raises:
        ValueError: the target selects no point (with the cloud's extent and the nearest point),
            indices out of range, or a mask of the wrong size.
    """
    n = len(points)
    if spec.kind == "all":
        return np.ones(n, dtype=bool)
    if spec.kind == "sphere":
        c = _vec3("target.center", spec.center)
        dist = np.linalg.norm(points - c, axis=1)
        mask = dist <= float(spec.radius or 0.0)
        if not mask.any():
            raise ValueError(
                f"target sphere (center {c.tolist()} m, radius {spec.radius} m): contains no point "
                f"of the cloud; the nearest point is {dist.min():.3g} m from the center, and the "
                f"cloud spans {_extent(points)} (the center must be in the input's frame, metres)"
            )
        return mask
    if spec.kind == "pixel":
        c = _pixel_point(points, spec, pixels, image_shape)
        mask = np.linalg.norm(points - c, axis=1) <= float(spec.radius or 0.0)
        return mask  # never empty: the pixel's own point is inside
    if spec.kind == "box":
        lo, hi = _vec3("target.min", spec.min), _vec3("target.max", spec.max)
        mask = np.all((points >= lo) & (points <= hi), axis=1)
        if not mask.any():
            raise ValueError(
                f"target box {lo.tolist()} .. {hi.tolist()} m: contains no point of the cloud, "
                "which "
                f"spans {_extent(points)} (the box must be in the input's frame, metres)"
            )
        return mask
    if spec.kind == "indices":
        idx = np.asarray(spec.indices) if spec.indices is not None else _read_indices(spec.file)
        if idx.size == 0:
            raise ValueError("target indices: expected at least one point index, got none")
        if idx.dtype.kind not in "iu" and not np.all(np.mod(idx, 1) == 0):
            raise ValueError(f"target indices: expected integers, got dtype {idx.dtype}")
        idx = idx.astype(np.int64).reshape(-1)
        bad = idx[(idx < 0) | (idx >= n)]
        if bad.size:
            raise ValueError(
                f"target indices: expected indices in [0, {n}) of the {n} input points, got "
                f"{bad.size} out of range (e.g. {int(bad[0])})"
            )
        mask = np.zeros(n, dtype=bool)
        mask[idx] = True
        return mask
    return _mask_from_file(Path(str(spec.file)), n, pixels, image_shape)


PIXEL_SEARCH = 5
"""Pixels searched around a target pixel without depth for the nearest one with depth."""


def _pixel_point(
    points: np.ndarray,
    spec: TargetSpec,
    pixels: np.ndarray | None,
    image_shape: tuple[int, int] | None,
) -> np.ndarray:
    """(3,) the point seen at ``spec.pixel`` (or at the nearest pixel with depth)."""
    if pixels is None or image_shape is None:
        raise ValueError(
            "target.pixel: a pixel target needs a depth-image input; for a point cloud use "
            "target=sphere with a center in metres"
        )
    h, w = image_shape
    u, v = (round(float(x)) for x in (spec.pixel or (0, 0)))
    if not (0 <= u < w and 0 <= v < h):
        raise ValueError(
            f"target.pixel: expected [u, v] inside the {w}x{h} image (0 <= u < {w}, "
            f"0 <= v < {h}), got {[u, v]}"
        )
    pu, pv = pixels % w, pixels // w
    d2 = (pu - u) ** 2 + (pv - v) ** 2
    j = int(np.argmin(d2))
    if d2[j] > PIXEL_SEARCH**2:
        raise ValueError(
            f"target.pixel: no valid depth within {PIXEL_SEARCH} pixels of {[u, v]} (the "
            f"nearest is {np.sqrt(d2[j]):.0f} pixels away)"
        )
    return points[j]


def _read_indices(file: str | None) -> np.ndarray:
    p, _ = input_file(str(file), "target indices file")
    try:
        if p.suffix.lower() == ".npy":
            return np.asarray(np.load(p, allow_pickle=False))
        return np.loadtxt(p, ndmin=1, delimiter=None if "," not in p.read_text() else ",")
    except Exception as err:
        raise ValueError(f"target indices file {p}: could not be read: {err}") from err


def _mask_from_file(
    p: Path, n: int, pixels: np.ndarray | None, image_shape: tuple[int, int] | None
) -> np.ndarray:
    from cgs.io.depth import read_image_mask

    input_file(p, "target mask")
    if p.suffix.lower() == ".npy":
        try:
            m = np.load(p, allow_pickle=False)
        except Exception as err:
            raise ValueError(f"target mask {p}: could not be read: {err}") from err
        if m.ndim == 1:
            if m.shape != (n,):
                raise ValueError(
                    f"target mask {p}: expected one flag per input point ({n},), got {m.shape}"
                )
            mask = m.astype(bool)
            if not mask.any():
                raise ValueError(f"target mask {p}: the mask is empty (no point set)")
            return mask
    if pixels is None or image_shape is None:
        raise ValueError(
            f"target mask {p}: an image mask needs a depth-image input; for a point cloud give "
            f"a per-point (N,) .npy mask"
        )
    image = read_image_mask(p, image_shape, "target mask")
    mask = image.reshape(-1)[pixels]
    if not mask.any():
        raise ValueError(
            f"target mask {p}: {int(image.sum())} pixels are set, but none of them has a valid "
            f"depth (or lies inside the object mask)"
        )
    return mask


def _extent(points: np.ndarray) -> str:
    lo, hi = points.min(axis=0), points.max(axis=0)
    return f"x {lo[0]:.3g}..{hi[0]:.3g}, y {lo[1]:.3g}..{hi[1]:.3g}, z {lo[2]:.3g}..{hi[2]:.3g} m"
