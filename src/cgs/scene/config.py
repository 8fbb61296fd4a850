"""Typed schema of ``python -m cgs.sample`` (``conf/sample.yaml``, ``conf/target/*.yaml``).

The scene layer's config, beside the code it configures (:mod:`cgs.scene`). Registered in Hydra's ConfigStore by :func:`register_configs` (called from
:func:`cgs.schemas.register_all`), so every value on the command line is type-checked, and
checked again here in ``__post_init__``. What needs the input (a target that selects nothing,
intrinsics that do not fit the image) is checked when the input is read.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from cgs.io.target import TARGET_KINDS, TargetSpec

__all__ = ["CameraConfig", "SampleConfig", "TargetConfig", "register_configs"]

PLANE_MODES = ("auto", "none", "ransac", "given")
"""``plane=``: ``auto`` fits the support plane when a dominant plane lies under the selected
object (else none); ``none``; ``ransac`` always fits one; ``given`` takes ``plane_coefficients``."""


@dataclass
class TargetConfig:
    """The target area (``target=all|sphere|pixel|box|indices|mask``), input frame, metres.

    Attributes:
        kind: one of ``all`` (the whole object), ``sphere``, ``pixel``, ``box``, ``indices``,
            ``mask``.
        center: sphere center [x, y, z].
        radius: sphere radius (``sphere`` and ``pixel``).
        pixel: [u, v] column and row of a depth input's pixel: the target is the sphere of
            ``radius`` around the point seen there (``pixel``).
        min: box lower corner [x, y, z].
        max: box upper corner [x, y, z].
        indices: point indices into the input cloud.
        file: indices file (.npy / .txt) for ``indices``; for ``mask``, a per-point (N,) .npy
            mask, or an image mask (.png / 2-d .npy) of a depth input's size.
    """

    kind: str = "all"
    center: list[float] | None = None
    radius: float | None = None
    pixel: list[int] | None = None
    min: list[float] | None = None
    max: list[float] | None = None
    indices: list[int] | None = None
    file: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in TARGET_KINDS:
            raise ValueError(f"target.kind: expected one of {TARGET_KINDS}, got {self.kind!r}")
        if self.radius is not None and not self.radius > 0:
            raise ValueError(f"target.radius: expected > 0 m, got {self.radius}")

    def to_spec(self) -> TargetSpec:
        """The validated :class:`cgs.io.TargetSpec` (raises if the kind's values are missing)."""
        return TargetSpec(
            kind=self.kind,
            center=None if self.center is None else tuple(self.center),
            radius=self.radius,
            pixel=None if self.pixel is None else tuple(self.pixel),
            min=None if self.min is None else tuple(self.min),
            max=None if self.max is None else tuple(self.max),
            indices=None if self.indices is None else tuple(int(i) for i in self.indices),
            file=self.file,
        )


@dataclass
class CameraConfig:
    """The camera of a depth-image input (ignored for point clouds, except ``pose``).

    Attributes:
        intrinsics: a .json / .yaml file with fx, fy, cx, cy (or a camera matrix K, and
            optionally width / height); or give ``fx``, ``fy``, ``cx``, ``cy`` here.
        fx: focal length along x, pixels.
        fy: focal length along y, pixels.
        cx: principal point column, pixels.
        cy: principal point row, pixels.
        depth_scale: metres per stored depth unit; null: 0.001 for 16-bit PNG (millimetres),
            1 for .npy / .exr (metres).
        max_depth: pixels deeper than this are dropped (the background), metres.
        pose: optional file with the camera's pose in the robot base frame, ``T_base_cam``
            (4x4, a .json list or {"T_base_cam": ...}, or a .npy); the outputs then also give
            every grasp in the base frame.
    """

    intrinsics: str | None = None
    fx: float | None = None
    fy: float | None = None
    cx: float | None = None
    cy: float | None = None
    depth_scale: float | None = None
    max_depth: float = 3.0
    pose: str | None = None

    def __post_init__(self) -> None:
        given = [getattr(self, k) is not None for k in ("fx", "fy", "cx", "cy")]
        if any(given) and not all(given):
            raise ValueError(
                "camera: give all of camera.fx, fy, cx, cy (pixels) or a camera.intrinsics file, "
                f"got fx={self.fx} fy={self.fy} cx={self.cx} cy={self.cy}"
            )
        if all(given) and self.intrinsics:
            raise ValueError(
                "camera: give either camera.intrinsics or camera.fx/fy/cx/cy, not both"
            )
        if not (math.isfinite(self.max_depth) and self.max_depth > 0):
            raise ValueError(f"camera.max_depth: expected > 0 m, got {self.max_depth}")


@dataclass
class SampleConfig:
    """``python -m cgs.sample input=PATH [target=...] [sampler=...] [n=100]``.

    Attributes:
        input: a point cloud (.ply, .pcd, .npy (N, 3), .npz) or a depth image (.png 16-bit in
            mm, .exr or .npy (H, W) in m, with ``camera`` intrinsics), metres, any frame.
        object_mask: optional mask of the object: an image mask (.png / 2-d .npy) for a depth
            input, or a per-point (N,) .npy for a cloud. Without it the object is the whole
            input, minus the support plane's points when there is a plane.
        camera: intrinsics and pose of a depth input.
        target: the target area (config group ``target``).
        sampler: the sampler (config group ``sampler``, shared with the benchmark): ``vcgs``
            (default: the shipped VCGS weights ranked by the shipped evaluator), ``graspnet``,
            ``graspnet_tai``, ``antipodal`` (geometric baseline, contacts on the target),
            ``antipodal_free`` (contacts anywhere on the object), or ``model`` with
            ``sampler.checkpoint=PATH`` (a trained CVAE) and optionally
            ``sampler.evaluator=PATH``. (``model=`` cannot be the option's name: ``model`` is
            the training config group.) Every sampler's grasps are ranked free first, then by
            score (:func:`cgs.sampling.scene.collision_aware_order`).
        gripper: a registered gripper name or a gripper YAML path; the geometric samplers use
            it; a learned sampler must be given the gripper it was trained for.
        n: grasps sampled in the first round.
        max_rounds: rounds at most: while fewer than ``top_k`` grasps are kept, another round
            twice as large as the last is sampled (``n``, ``2 n``, ``4 n``, ..., with other
            seeds), up to ``(2 ** max_rounds - 1) * n`` grasps in all.
        seed: seed of the sampler and of the point subsampling (an integer >= 0).
        num_points: the object cloud is subsampled (farthest points) to this many for the sampler.
        min_points: fewest object points accepted.
        on_target_d: a grasp is on target when its center point is within this of a target
            point, metres (paper: 0.02).
        plane: ``auto`` (default: fit the support plane when a dominant plane lies under the
            selected object, touching it and reaching beyond it, else none; the summary says
            which), ``none``, ``ransac`` (always fit the support plane to the cloud) or
            ``given`` (``plane_coefficients``).
        plane_coefficients: [a, b, c, d] of ``a x + b y + c z + d = 0``, input frame, the normal
            pointing to the objects' side.
        plane_threshold: points within this of the plane belong to it, metres.
        plane_iterations: RANSAC hypotheses.
        cloud_collisions: flag grasps whose open gripper boxes enclose observed points.
        collision_margin: clearance of the gripper boxes, metres.
        collision_min_points: observed points inside the boxes that make a collision.
        viewpoint: [x, y, z] of the camera in a cloud input's frame (null: not known). A
            learned sampler ranks grasps reaching into the unseen space behind what the camera
            saw lower (``sampler.occlusion_depth``, ``sampler.occlusion_weight``); a depth
            input's camera is always its origin.
        top_k: kept grasps wanted (sampling goes on in rounds until this many are kept, see
            ``max_rounds``); the best ``top_k`` kept ones are drawn in the pictures.
        up: the scene's up direction in the input frame for the PNG; null: the plane's normal
            when there is a plane, else -y (an OpenCV camera frame).
        png: write ``grasps.png``.
        glb: write ``grasps.glb``.
        html: write ``grasps.html``.
        out: output folder; null: the Hydra run folder.
    """

    input: str = MISSING
    object_mask: str | None = None
    camera: CameraConfig = field(default_factory=CameraConfig)
    target: TargetConfig = field(default_factory=TargetConfig)
    sampler: Any = MISSING
    gripper: str = "panda"
    n: int = 100
    max_rounds: int = 5
    seed: int = 0
    num_points: int = 1024
    min_points: int = 64
    on_target_d: float = 0.02
    plane: str = "auto"
    plane_coefficients: list[float] | None = None
    plane_threshold: float = 0.01
    plane_iterations: int = 500
    cloud_collisions: bool = True
    collision_margin: float = 0.0
    collision_min_points: int = 1
    viewpoint: list[float] | None = None
    top_k: int = 10
    up: list[float] | None = None
    png: bool = True
    glb: bool = True
    html: bool = True
    out: str | None = None

    def __post_init__(self) -> None:
        for k in (
            "n",
            "max_rounds",
            "num_points",
            "min_points",
            "plane_iterations",
            "collision_min_points",
        ):
            if getattr(self, k) < 1:
                raise ValueError(f"{k}: expected >= 1, got {getattr(self, k)}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed: expected an integer >= 0, got {self.seed!r}")
        if self.top_k < 0:
            raise ValueError(f"top_k: expected >= 0, got {self.top_k}")
        if self.viewpoint is not None and (
            len(self.viewpoint) != 3 or not all(math.isfinite(float(v)) for v in self.viewpoint)
        ):
            raise ValueError(f"viewpoint: expected [x, y, z] in metres, got {self.viewpoint}")
        for k in ("on_target_d", "collision_margin"):
            if getattr(self, k) < 0:
                raise ValueError(f"{k}: expected >= 0 m, got {getattr(self, k)}")
        if not self.plane_threshold > 0:
            raise ValueError(f"plane_threshold: expected > 0 m, got {self.plane_threshold}")
        if self.plane not in PLANE_MODES:
            raise ValueError(f"plane: expected one of {PLANE_MODES}, got {self.plane!r}")
        if (self.plane == "given") != (self.plane_coefficients is not None):
            raise ValueError(
                "plane, plane_coefficients: plane=given needs plane_coefficients=[a,b,c,d] and "
                f"only it does, got plane={self.plane} plane_coefficients={self.plane_coefficients}"
            )
        if self.plane_coefficients is not None:
            c = [float(x) for x in self.plane_coefficients]
            if len(c) != 4 or not all(math.isfinite(x) for x in c) or not any(c[:3]):
                raise ValueError(
                    "plane_coefficients: expected 4 finite numbers [a, b, c, d] with a non-zero "
                    f"normal (a, b, c), got {c}"
                )
        if self.up is not None and (len(self.up) != 3 or not any(self.up)):
            raise ValueError(f"up: expected a non-zero direction [x, y, z], got {self.up}")


def register_configs(cs: ConfigStore) -> None:
    """Store the schemas of this module in ``cs``."""
    cs.store(name="sample_schema", node=SampleConfig)
    cs.store(group="target", name="target_schema", node=TargetConfig)
