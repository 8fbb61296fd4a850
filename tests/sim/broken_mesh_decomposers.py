"""Stand-ins for CoACD that run in the decomposition child (``cgs.sim.decompose.run_in_child``).

Kept apart from the tests so that the child imports numpy only (0.4 s a child, not 3 s).
"""

from __future__ import annotations

import os
import signal
import time
from typing import Any

import numpy as np

WIDE_M = 0.15
"""``hull_unless_wide`` crashes on meshes wider than this (the "chair" of a folder)."""


def segfault(vertices: np.ndarray, faces: np.ndarray, **options: Any) -> list:
    """Die as CoACD does on the two ShapeNetSem meshes: SIGSEGV."""
    os.kill(os.getpid(), signal.SIGSEGV)
    return []


def hang(vertices: np.ndarray, faces: np.ndarray, **options: Any) -> list:
    """Never return, without computing (a decomposition that waits forever)."""
    while True:
        time.sleep(1.0)


def spin(vertices: np.ndarray, faces: np.ndarray, **options: Any) -> list:
    """Never return, computing all the while (a decomposition that runs away)."""
    x = 0
    while True:
        x += 1


def bounding_box(vertices: np.ndarray, faces: np.ndarray, **options: Any) -> list:
    """One part, the mesh's bounding box (a fast, well-behaved decomposer)."""
    lo, hi = vertices.min(0), vertices.max(0)
    corners = np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    tris = np.array(
        [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
         [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]
    )  # fmt: skip
    return [(corners, tris)]


def box_unless_wide(vertices: np.ndarray, faces: np.ndarray, **options: Any) -> list:
    """:func:`bounding_box`, but a SIGSEGV on meshes wider than :data:`WIDE_M`, and for the
    remeshing modes too (the fallback then reaches the part hulls)."""
    if np.ptp(vertices, axis=0).max() > WIDE_M:
        os.kill(os.getpid(), signal.SIGSEGV)
    return bounding_box(vertices, faces)


def python_error(vertices: np.ndarray, faces: np.ndarray, **options: Any) -> list:
    """Raise in the child (a failure that is not a crash)."""
    raise RuntimeError("no convex part found")
