"""From grasps in the camera frame to poses a robot controller takes.

- :func:`read_pose`: the camera's pose ``T_base_cam`` in the robot base frame (hand-eye
  calibration result) from a .json or .npy file.
- :func:`to_base`: ``T_base_grasp = T_base_cam @ T_cam_grasp``.
- :func:`to_panda_hand`: the franka_ros ``panda_hand`` frame of a grasp: the cgs grasp frame
  turned +90 degrees about its approach axis z (its fingers slide along y instead of x), with
  the same origin (the hand's mounting flange).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from cgs.geometry import check_rigid
from cgs.io._files import input_file

__all__ = ["T_GRASP_PANDA_HAND", "read_pose", "to_base", "to_panda_hand"]

T_GRASP_PANDA_HAND = np.array(
    [[0.0, -1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
)
"""(4, 4) the ``panda_hand`` frame in the cgs grasp frame: +90 deg about z."""


def read_pose(path: str | Path, name: str = "camera.pose") -> np.ndarray:
    """Read a rigid (4, 4) pose from .npy, or from .json (a 4x4 list, or {"T_base_cam": ...}).

    Raises:
        ValueError: missing or unreadable file, not 4x4, or not a rigid transform.
    """
    p, label = input_file(path, name)
    try:
        if p.suffix.lower() == ".npy":
            T = np.load(p, allow_pickle=False)
        else:
            data = json.loads(p.read_text())
            if isinstance(data, dict):
                data = data.get("T_base_cam", data.get("pose", data.get("matrix")))
            T = np.asarray(data, dtype=np.float64)
    except Exception as err:
        raise ValueError(f"{label}: could not be read: {type(err).__name__}: {err}") from err
    T = np.asarray(T, dtype=np.float64)
    if T.shape != (4, 4):
        raise ValueError(f"{label}: expected a 4x4 matrix, got shape {T.shape}")
    check_rigid(T, label)
    return T


def to_base(T_base_cam: np.ndarray, grasps_cam: np.ndarray) -> np.ndarray:
    """(G, 4, 4) grasps in the base frame from (G, 4, 4) grasps in the camera frame."""
    return np.asarray(T_base_cam) @ np.asarray(grasps_cam)


def to_panda_hand(grasps: np.ndarray) -> np.ndarray:
    """(G, 4, 4) ``panda_hand`` poses of (G, 4, 4) cgs grasp poses (same frame)."""
    return np.asarray(grasps) @ T_GRASP_PANDA_HAND
