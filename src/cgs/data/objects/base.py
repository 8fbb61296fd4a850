"""What every object set hands the pipeline: an :class:`ObjectAsset` per object.

An asset is in its *object frame* (metres). It always has a trimesh for rendering and collision
tests; builtin objects also carry the exact primitives the simulator builds them from; ACRONYM
objects carry imported grasps and labels instead of being simulated.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import trimesh

from cgs.data.objects.parts import Part

__all__ = ["ObjectAsset", "ObjectLoadError", "ObjectSet", "check_mesh", "load_mesh_file"]


class ObjectLoadError(RuntimeError):
    """An object could not be used; ``reason`` says why (it is logged and counted)."""

    def __init__(self, name: str, reason: str) -> None:
        super().__init__(f"object {name!r}: {reason}")
        self.name = name
        self.reason = reason


@dataclass
class ObjectAsset:
    """One object, ready for grasp sampling and rendering.

    Attributes:
        name: unique name within its set.
        source: the object set kind ("builtin", "acronym", "mesh_dir").
        mesh: the surface in the object frame, metres.
        parts: exact simulator primitives (builtin objects), else None.
        grasps: (G, 4, 4) imported grasp poses in the object frame, else None.
        labels: (G,) bool imported success labels (aligned with ``grasps``), else None.
        density: kg/m^3 for the simulator.
        friction: sliding friction for the simulator.
        mass: kg, or None to derive it from density.
        meta: anything else worth recording (file, scale, family, parameters).
    """

    name: str
    source: str
    mesh: trimesh.Trimesh
    parts: list[Part] | None = None
    grasps: np.ndarray | None = None
    labels: np.ndarray | None = None
    density: float = 150.0
    friction: float = 1.0
    mass: float | None = None
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def bbox_diagonal(self) -> float:
        """Length of the diagonal of the mesh's axis-aligned bounding box, metres."""
        return float(np.linalg.norm(self.mesh.extents))


class ObjectSet(ABC):
    """A sequence of objects that can be loaded one at a time, in any process.

    Subclasses must be picklable and cheap to construct: listing names must not load meshes.
    """

    kind: str = ""

    @abstractmethod
    def names(self) -> list[str]:
        """Unique object names, in a fixed order (index ``i`` of :meth:`load`)."""

    @abstractmethod
    def load(self, index: int) -> ObjectAsset:
        """Load object ``index``; raises :class:`ObjectLoadError` with a reason if unusable."""

    def __len__(self) -> int:
        return len(self.names())


def check_mesh(
    mesh: Any, name: str, min_extent: float = 1e-3, max_extent: float = 2.0
) -> trimesh.Trimesh:
    """Reject meshes the pipeline cannot use, with the reason.

    Args:
        mesh: what a loader returned (a Trimesh, a Scene, or anything else).
        name: object name for the error.
        min_extent: smallest allowed bounding-box extent along its largest axis, metres.
        max_extent: largest allowed bounding-box extent, metres (catches unit mistakes).

    Returns:
        A single Trimesh with merged vertices and no degenerate faces.
    """
    if isinstance(mesh, trimesh.Scene):
        geoms = [g for g in mesh.dump() if isinstance(g, trimesh.Trimesh)] if mesh.geometry else []
        if not geoms:
            raise ObjectLoadError(name, "the file holds a scene with no triangle mesh")
        mesh = trimesh.util.concatenate(geoms)
    if not isinstance(mesh, trimesh.Trimesh):
        raise ObjectLoadError(name, f"expected a triangle mesh, got {type(mesh).__name__}")
    if len(mesh.faces) == 0 or len(mesh.vertices) < 4:
        raise ObjectLoadError(
            name, f"degenerate mesh: {len(mesh.vertices)} vertices, {len(mesh.faces)} faces"
        )
    if not np.all(np.isfinite(mesh.vertices)):
        raise ObjectLoadError(name, "mesh has NaN/inf vertices")
    mesh = mesh.copy()
    mesh.update_faces(mesh.nondegenerate_faces())
    mesh.remove_unreferenced_vertices()
    if len(mesh.faces) == 0:
        raise ObjectLoadError(name, "degenerate mesh: every face has zero area")
    ext = float(mesh.extents.max())
    if not min_extent <= ext <= max_extent:
        raise ObjectLoadError(
            name, f"mesh size {ext:.4g} m is outside [{min_extent}, {max_extent}] m (wrong scale?)"
        )
    if float(mesh.area) <= 0:
        raise ObjectLoadError(name, "degenerate mesh: zero surface area")
    return mesh


def load_mesh_file(path: Any, name: str, scale: float) -> trimesh.Trimesh:
    """Load a mesh file, check it, scale it to metres and check it again at its real size.

    Args:
        path: mesh file (.obj/.stl/.ply/.glb...).
        name: object name for the error.
        scale: factor to metres.

    Raises:
        ObjectLoadError: the file cannot be loaded, or the mesh is degenerate or absurdly sized.
    """
    try:
        raw = trimesh.load(path, force="mesh", process=True)
    except Exception as e:  # trimesh raises many kinds on broken files
        raise ObjectLoadError(name, f"cannot load mesh {path}: {type(e).__name__}: {e}") from None
    raw = check_mesh(raw, name, min_extent=0.0, max_extent=float("inf"))
    raw.apply_scale(scale)
    return check_mesh(raw, name)
