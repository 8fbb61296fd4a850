"""Object sets: builtin primitive shapes, procedural families, ACRONYM, any folder of meshes."""

from cgs.data.objects.acronym import AcronymObjectSet, read_acronym_h5, write_acronym_h5
from cgs.data.objects.base import ObjectAsset, ObjectLoadError, ObjectSet, check_mesh
from cgs.data.objects.builtin import FAMILIES, BuiltinObjectSet, make_builtin
from cgs.data.objects.mesh_dir import MeshDirObjectSet
from cgs.data.objects.parts import Part, parts_to_mesh, parts_to_primitives
from cgs.data.objects.procedural import FAMILIES as PROCEDURAL_FAMILIES
from cgs.data.objects.procedural import ProceduralObjectSet, make_procedural
from cgs.data.objects.registry import OBJECT_SETS, list_object_sets, make_object_set

__all__ = [
    "FAMILIES",
    "OBJECT_SETS",
    "PROCEDURAL_FAMILIES",
    "AcronymObjectSet",
    "BuiltinObjectSet",
    "MeshDirObjectSet",
    "ObjectAsset",
    "ObjectLoadError",
    "ObjectSet",
    "Part",
    "ProceduralObjectSet",
    "check_mesh",
    "list_object_sets",
    "make_builtin",
    "make_object_set",
    "make_procedural",
    "parts_to_mesh",
    "parts_to_primitives",
    "read_acronym_h5",
    "write_acronym_h5",
]
