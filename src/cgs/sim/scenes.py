"""Ready-made objects and grasps for tests, benchmarks and pictures (object frame, metres)."""

from __future__ import annotations

import numpy as np

from cgs.geometry import get_gripper
from cgs.sim.objects import Primitive, SimObject

__all__ = ["box_object", "box_side_grasps", "grasp_at"]

BOX_HALF = (0.02, 0.03, 0.05)
"""Half extents of :func:`box_object`: 4 x 6 x 10 cm."""


def box_object(mass: float = 0.1, friction: float = 1.0) -> SimObject:
    """A 4 x 6 x 10 cm box centred at the origin."""
    return SimObject.from_primitives(
        [Primitive("box", BOX_HALF)], "box", mass=mass, friction=friction
    )


def grasp_at(
    center_obj: np.ndarray, approach: np.ndarray, closing: np.ndarray, gripper: str = "panda"
) -> np.ndarray:
    """The (4, 4) grasp pose whose center grasp point is ``center_obj``.

    Args:
        center_obj: (3,) where the center grasp point goes, object frame.
        approach: (3,) approach direction (grasp +z).
        closing: (3,) closing direction (grasp x), orthogonalised against ``approach``.
    """
    z = np.asarray(approach, float)
    z = z / np.linalg.norm(z)
    x = np.asarray(closing, float)
    x = x - np.dot(x, z) * z
    x = x / np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, :3] = np.stack([x, y, z], axis=1)
    T[:3, 3] = np.asarray(center_obj, float) - T[:3, :3] @ np.asarray(
        get_gripper(gripper).center_point
    )
    return T


def box_side_grasps(n: int, seed: int = 0) -> np.ndarray:
    """(n, 4, 4) antipodal grasps on :func:`box_object`: side approaches, squeezing the 4 or 6 cm
    sides, at random heights, depths and small tilts about the approach axis."""
    rng = np.random.default_rng(seed)
    a, b, c = BOX_HALF
    out = np.empty((n, 4, 4))
    for i in range(n):
        side = rng.integers(4)
        normal = [
            np.array([1.0, 0, 0]),
            np.array([-1.0, 0, 0]),
            np.array([0, 1.0, 0]),
            np.array([0, -1.0, 0]),
        ][side]
        closing = np.array([0, 1.0, 0]) if side < 2 else np.array([1.0, 0, 0])
        half_depth = a if side < 2 else b
        tilt = rng.uniform(-0.3, 0.3)
        closing = np.cos(tilt) * closing + np.sin(tilt) * np.array([0, 0, 1.0])
        depth = rng.uniform(0.005, 0.02)
        center = normal * (half_depth - depth) + np.array([0, 0, rng.uniform(-0.6, 0.6) * c])
        out[i] = grasp_at(center, -normal, closing)
    return out
