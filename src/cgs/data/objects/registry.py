"""The object-set registry behind ``conf/objects``: a kind name -> an :class:`ObjectSet`."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from cgs.data.config import (
    AcronymObjectsConfig,
    BuiltinObjectsConfig,
    MeshDirObjectsConfig,
    ProceduralObjectsConfig,
    objects_config_from,
)
from cgs.data.objects.acronym import AcronymObjectSet
from cgs.data.objects.base import ObjectSet
from cgs.data.objects.builtin import BuiltinObjectSet
from cgs.data.objects.mesh_dir import MeshDirObjectSet
from cgs.data.objects.procedural import ProceduralObjectSet

__all__ = ["OBJECT_SETS", "list_object_sets", "make_object_set"]


def _builtin(c: Any) -> ObjectSet:
    assert isinstance(c, BuiltinObjectsConfig)
    return BuiltinObjectSet(c.count, c.seed, list(c.families), c.density, c.friction)


def _acronym(c: Any) -> ObjectSet:
    assert isinstance(c, AcronymObjectsConfig)
    return AcronymObjectSet(c.root, c.grasps_glob, c.max_objects, c.mesh_root)


def _mesh_dir(c: Any) -> ObjectSet:
    assert isinstance(c, MeshDirObjectsConfig)
    return MeshDirObjectSet(
        c.path, c.scale, list(c.extensions), c.max_objects, c.density, c.friction
    )


def _procedural(c: Any) -> ObjectSet:
    assert isinstance(c, ProceduralObjectsConfig)
    return ProceduralObjectSet(c.count, c.seed, list(c.families), c.order, c.density, c.friction)


OBJECT_SETS: dict[str, Callable[[Any], ObjectSet]] = {
    "builtin": _builtin,
    "acronym": _acronym,
    "mesh_dir": _mesh_dir,
    "procedural": _procedural,
}
"""Kind -> factory taking the kind's typed config."""


def list_object_sets() -> list[str]:
    """Registered object-set kinds."""
    return sorted(OBJECT_SETS)


def make_object_set(cfg: Any) -> ObjectSet:
    """Build the object set a config (Hydra node, mapping or schema) describes."""
    typed = objects_config_from(cfg)
    kind = typed.kind
    if kind not in OBJECT_SETS:
        raise ValueError(
            f"objects.kind: unknown object set {kind!r}; registered: {list_object_sets()}"
        )
    return OBJECT_SETS[kind](typed)
