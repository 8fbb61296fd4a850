"""Any folder of meshes (.obj/.stl/.ply/.glb) with a scale; grasps come from the simulator."""

from __future__ import annotations

from pathlib import Path

from cgs.data.objects.base import (
    ObjectAsset,
    ObjectSet,
    load_mesh_file,
)

__all__ = ["MeshDirObjectSet"]


class MeshDirObjectSet(ObjectSet):
    """Meshes found recursively under ``path``, named by their path relative to it.

    Args:
        path: the folder.
        scale: factor to metres.
        extensions: suffixes to load (case-insensitive).
        max_objects: first this many files only (0: all).
        density: kg/m^3.
        friction: sliding friction.
    """

    kind = "mesh_dir"

    def __init__(
        self,
        path: str | Path,
        scale: float = 1.0,
        extensions: list[str] | None = None,
        max_objects: int = 0,
        density: float = 150.0,
        friction: float = 1.0,
    ) -> None:
        self.path = Path(path)
        if not self.path.is_dir():
            raise FileNotFoundError(
                f"objects.path: expected a folder of meshes, got {self.path} (no such folder)"
            )
        exts = {
            e.lower() if e.startswith(".") else "." + e.lower()
            for e in (extensions or [".obj", ".stl", ".ply", ".glb"])
        }
        files = sorted(p for p in self.path.rglob("*") if p.is_file() and p.suffix.lower() in exts)
        if max_objects:
            files = files[:max_objects]
        if not files:
            raise FileNotFoundError(f"objects: no {sorted(exts)} files under {self.path}")
        self.files, self.scale, self.density, self.friction = files, scale, density, friction

    def names(self) -> list[str]:
        return [
            str(f.relative_to(self.path).with_suffix("")).replace("/", "__") for f in self.files
        ]

    def load(self, index: int) -> ObjectAsset:
        path, name = self.files[index], self.names()[index]
        mesh = load_mesh_file(path, name, self.scale)
        mesh.apply_translation(-mesh.bounds.mean(axis=0))
        return ObjectAsset(
            name=name,
            source="mesh_dir",
            mesh=mesh,
            density=self.density,
            friction=self.friction,
            meta={"file": str(path), "scale": self.scale},
        )
