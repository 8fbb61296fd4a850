"""Primitive parts (MuJoCo size semantics) and the watertight mesh of their union.

A :class:`Part` is a :class:`cgs.sim.Primitive` with meshing helpers, so builtin objects give the
simulator exact primitives (no convex decomposition) and the renderer the same shape as a mesh.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import trimesh

from cgs.geometry import matrix_to_quaternion, quaternion_to_matrix
from cgs.sim.objects import PRIMITIVE_KINDS, Primitive

__all__ = ["KINDS", "Part", "parts_to_mesh", "parts_to_primitives", "quat_from_z"]

KINDS = tuple(PRIMITIVE_KINDS)
"""Part kinds, with MuJoCo's size semantics."""


@dataclass(frozen=True)
class Part(Primitive):
    """A :class:`cgs.sim.Primitive` (same fields and validation) that can also mesh itself.

    Attributes:
        kind: one of :data:`KINDS`.
        size: box (3,) half extents; cylinder/capsule (radius, half_length) along local z;
            sphere (radius,). Metres.
        pos: (3,) centre, metres.
        quat: (4,) orientation, wxyz.
    """

    def transform(self) -> np.ndarray:
        """(4, 4) pose of the part in the object frame."""
        t = np.eye(4)
        t[:3, :3] = np.asarray(quaternion_to_matrix(np.asarray(self.quat, float)))
        t[:3, 3] = self.pos
        return t

    def mesh(self, sections: int = 32) -> trimesh.Trimesh:
        """The part's closed surface in the object frame."""
        s = self.size
        if self.kind == "box":
            m = trimesh.creation.box(extents=2 * np.asarray(s))
        elif self.kind == "cylinder":
            m = trimesh.creation.cylinder(radius=s[0], height=2 * s[1], sections=sections)
        elif self.kind == "sphere":
            m = trimesh.creation.icosphere(subdivisions=3, radius=s[0])
        else:
            m = trimesh.creation.capsule(
                height=2 * s[1], radius=s[0], count=[sections, sections // 2]
            )
        m.apply_transform(self.transform())
        return m

    def shifted(self, offset: np.ndarray) -> Part:
        """The same part moved by ``offset`` (3,)."""
        p = np.asarray(self.pos) + offset
        return Part(self.kind, self.size, (float(p[0]), float(p[1]), float(p[2])), self.quat)


def quat_from_z(direction: np.ndarray, roll: float = 0.0) -> tuple[float, float, float, float]:
    """A wxyz quaternion turning the local +z axis onto ``direction`` (3,), then rolled about it."""
    z = np.asarray(direction, float)
    z = z / np.linalg.norm(z)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    c, s = np.cos(roll), np.sin(roll)
    x, y = c * x + s * y, -s * x + c * y
    q = np.asarray(matrix_to_quaternion(np.stack([x, y, z], axis=1)))
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def parts_to_mesh(parts: list[Part]) -> trimesh.Trimesh:
    """The watertight surface of the union of ``parts`` (manifold3d boolean union)."""
    if not parts:
        raise ValueError("parts: expected at least one part, got none")
    meshes = [p.mesh() for p in parts]
    if len(meshes) == 1:
        return meshes[0]
    out = trimesh.boolean.union(meshes, engine="manifold")
    if not isinstance(out, trimesh.Trimesh) or len(out.faces) == 0:
        raise ValueError(f"parts: the union of {len(parts)} parts is empty")
    return out


def parts_to_primitives(parts: list[Part]) -> list[Any]:
    """The same parts as :class:`cgs.sim.Primitive` (imports the simulator)."""
    from cgs.sim import Primitive

    return [Primitive(kind=p.kind, size=tuple(p.size), pos=p.pos, quat=p.quat) for p in parts]
