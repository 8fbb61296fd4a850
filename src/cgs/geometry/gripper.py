"""Grippers as data, and the points the losses and target tests are built on.

A :class:`GripperSpec` describes a parallel-jaw gripper in the grasp frame of
:mod:`cgs.geometry.conventions` with the fingers fully open: its collision boxes (one rigid
``hand`` link and two fingers, ``finger_pos`` on +x and ``finger_neg`` on -x, that slide along x),
the 6 control points of the reconstruction loss and the center grasp point. Every YAML file in
``grippers/`` is built in (``panda``, ``robotiq_2f85``); :func:`register_gripper_yaml` adds
another from a YAML file of the same form, and :func:`get_gripper` also takes the path of one
(so a gripper file named in a config reaches worker processes too).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
import yaml

from cgs.geometry._checks import (
    Array,
    check_finite,
    check_last_dims,
    check_rotation,
    like_input,
    to_torch,
)

__all__ = [
    "Box",
    "GripperSpec",
    "center_points",
    "control_points",
    "get_gripper",
    "list_grippers",
    "register_gripper",
    "register_gripper_yaml",
]

LINKS = ("hand", "finger_pos", "finger_neg")
"""Link names a box may belong to: the rigid hand and the two sliding fingers."""


@dataclass(frozen=True)
class Box:
    """An axis-aligned collision box in the grasp frame (fingers open).

    Attributes:
        name: unique name within the gripper.
        link: one of :data:`LINKS`.
        min: (3,) lower corner, metres.
        max: (3,) upper corner, metres.
    """

    name: str
    link: str
    min: tuple[float, float, float]
    max: tuple[float, float, float]

    def __post_init__(self) -> None:
        if self.link not in LINKS:
            raise ValueError(f"Box {self.name!r}: link must be one of {LINKS}, got {self.link!r}")
        lo, hi = np.asarray(self.min, float), np.asarray(self.max, float)
        if lo.shape != (3,) or hi.shape != (3,) or not np.all(hi > lo):
            raise ValueError(
                f"Box {self.name!r}: expected 3-d min < max, got {self.min}, {self.max}"
            )

    @property
    def center(self) -> np.ndarray:
        """(3,) box center, metres."""
        return (np.asarray(self.min) + np.asarray(self.max)) / 2

    @property
    def half_size(self) -> np.ndarray:
        """(3,) half extents, metres."""
        return (np.asarray(self.max) - np.asarray(self.min)) / 2


@dataclass(frozen=True)
class GripperSpec:
    """A parallel-jaw gripper, fingers open, in the grasp frame.

    Attributes:
        name: registry name.
        max_opening: distance between the inner finger faces when open, metres.
        center_point: (3,) the center grasp point used for target-area membership.
        control_points: (6, 3) points of the control-point reconstruction loss.
        boxes: collision boxes; each finger link must have exactly one box.
        hand_mass: mass of the hand link, kg.
        finger_mass: mass of each finger, kg.
    """

    name: str
    max_opening: float
    center_point: tuple[float, ...]
    control_points: tuple[tuple[float, ...], ...]
    boxes: tuple[Box, ...]
    hand_mass: float = 0.73
    finger_mass: float = 0.015
    extra: dict[str, Any] = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        if not self.max_opening > 0:
            raise ValueError(
                f"GripperSpec {self.name!r}: max_opening must be > 0, got {self.max_opening}"
            )
        if np.asarray(self.center_point).shape != (3,):
            raise ValueError(f"GripperSpec {self.name!r}: center_point must be 3 numbers")
        if np.asarray(self.control_points).shape != (6, 3):
            raise ValueError(
                f"GripperSpec {self.name!r}: control_points must be (6, 3), "
                f"got {np.asarray(self.control_points).shape}"
            )
        for link in ("finger_pos", "finger_neg"):
            n = sum(b.link == link for b in self.boxes)
            if n != 1:
                raise ValueError(f"GripperSpec {self.name!r}: expected one {link} box, got {n}")
        if not any(b.link == "hand" for b in self.boxes):
            raise ValueError(f"GripperSpec {self.name!r}: expected at least one hand box")

    def box(self, link: str) -> Box:
        """The (first) box of ``link``."""
        return next(b for b in self.boxes if b.link == link)

    @property
    def finger_z_range(self) -> tuple[float, float]:
        """(z_min, z_max) of the finger pads along the approach axis."""
        b = self.box("finger_pos")
        return float(b.min[2]), float(b.max[2])

    @property
    def palm_z(self) -> float:
        """Approach-axis height of the palm's bottom face (highest point of the hand boxes)."""
        return max(float(b.max[2]) for b in self.boxes if b.link == "hand")

    @property
    def finger_depth(self) -> float:
        """Finger pad length along the approach axis beyond the palm."""
        return self.finger_z_range[1] - self.palm_z

    def finger_inner_x(self, link: str) -> float:
        """x of a finger box's face toward the object (fingers open): ``min`` for the finger
        on the +x side, ``max`` for the one on the -x side."""
        b = self.box(link)
        return float(b.min[0] if b.center[0] > 0 else b.max[0])

    @property
    def finger_half_width(self) -> float:
        """Half width of a finger pad along y."""
        return float(self.box("finger_pos").half_size[1])

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> GripperSpec:
        """Build from a mapping of the form of ``grippers/panda.yaml``."""
        required = {"name", "max_opening", "center_point", "control_points", "boxes"}
        missing = required - set(d)
        if missing:
            raise ValueError(f"gripper description: missing keys {sorted(missing)}")
        boxes = tuple(
            Box(str(b["name"]), str(b["link"]), _vec3(b["min"], "min"), _vec3(b["max"], "max"))
            for b in d["boxes"]
        )
        known = required | {"hand_mass", "finger_mass"}
        return cls(
            name=str(d["name"]),
            max_opening=float(d["max_opening"]),
            center_point=tuple(map(float, d["center_point"])),
            control_points=tuple(tuple(map(float, p)) for p in d["control_points"]),
            boxes=boxes,
            hand_mass=float(d.get("hand_mass", 0.73)),
            finger_mass=float(d.get("finger_mass", 0.015)),
            extra={k: v for k, v in d.items() if k not in known},
        )


def _vec3(v: Any, name: str) -> tuple[float, float, float]:
    a = [float(x) for x in v]
    if len(a) != 3:
        raise ValueError(f"gripper box {name}: expected 3 numbers, got {v!r}")
    return (a[0], a[1], a[2])


_REGISTRY: dict[str, GripperSpec] = {}


def register_gripper(spec: GripperSpec, overwrite: bool = False) -> GripperSpec:
    """Add ``spec`` to the registry under ``spec.name``."""
    if spec.name in _REGISTRY and not overwrite and _REGISTRY[spec.name] != spec:
        raise ValueError(f"gripper {spec.name!r} is already registered; pass overwrite=True")
    _REGISTRY[spec.name] = spec
    return spec


def register_gripper_yaml(path: str | Path, overwrite: bool = False) -> GripperSpec:
    """Register a gripper described by a YAML file (see ``grippers/panda.yaml``)."""
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"gripper YAML: no such file {p}")
    with p.open() as f:
        data = yaml.safe_load(f)
    if not isinstance(data, dict):
        raise ValueError(f"gripper YAML {p}: expected a mapping, got {type(data).__name__}")
    return register_gripper(GripperSpec.from_dict(data), overwrite=overwrite)


def list_grippers() -> list[str]:
    """Names of the registered grippers."""
    return sorted(_REGISTRY)


def get_gripper(gripper: str | Path | GripperSpec) -> GripperSpec:
    """Look a gripper up by name (a :class:`GripperSpec` is returned as is).

    A path ending in ``.yaml``/``.yml`` is registered first (see :func:`register_gripper_yaml`).
    """
    if isinstance(gripper, GripperSpec):
        return gripper
    if str(gripper).endswith((".yaml", ".yml")):
        return register_gripper_yaml(gripper, overwrite=True)
    try:
        return _REGISTRY[str(gripper)]
    except KeyError:
        raise ValueError(
            f"gripper: unknown name {gripper!r}; registered grippers are {list_grippers()}"
        ) from None


def _transform_points(poses: Array, local: np.ndarray, name: str) -> Array:
    t = to_torch(poses, name)
    check_last_dims(t, (4, 4), name, "(..., 4, 4) grasp poses")
    check_finite(t, name)
    # A scaled or sheared rotation block would move the points silently (mm poses, say).
    check_rotation(t[..., :3, :3], name, "(..., 4, 4) rigid grasp poses with a rotation block")
    pts = torch.as_tensor(local, dtype=t.dtype, device=t.device)  # (P, 3)
    out = (t[..., :3, :3] @ pts.T).transpose(-1, -2) + t[..., None, :3, 3]
    return like_input(out, poses)


def control_points(poses: Array, gripper: str | GripperSpec = "panda") -> Array:
    """The gripper's 6 control points placed at each grasp.

    Args:
        poses: (..., 4, 4) grasp poses in some frame F.
        gripper: a registered gripper name or a :class:`GripperSpec`.

    Returns:
        (..., 6, 3) control points in frame F (same array kind and dtype as ``poses``).
    """
    spec = get_gripper(gripper)
    return _transform_points(poses, np.asarray(spec.control_points), "poses")


def center_points(poses: Array, gripper: str | GripperSpec = "panda") -> Array:
    """The center grasp point of each grasp (between the finger pads).

    Args:
        poses: (..., 4, 4) grasp poses in some frame F.
        gripper: a registered gripper name or a :class:`GripperSpec`.

    Returns:
        (..., 3) center points in frame F.
    """
    spec = get_gripper(gripper)
    out = _transform_points(poses, np.asarray(spec.center_point)[None], "poses")
    return out[..., 0, :]


for _path in sorted((Path(__file__).parent / "grippers").glob("*.yaml")):
    register_gripper_yaml(_path)
