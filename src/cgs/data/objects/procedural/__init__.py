"""Procedural object families at household scale (``objects=procedural``).

44 seeded families in nine groups (:data:`GROUPS`): revolved spline profiles (bottles, vases,
cups, glasses, bowls, plates), superquadrics, extrusions of random outlines with holes and bent
sheets, bodies with handles, knobs and lids, tools, organic blobs, tabletop furniture, random
boolean unions and differences, and everyday shapes (animal figures, produce, bread, drills,
spray bottles, rolls of tape). Every object is a watertight manifold (manifold3d), 3-40 cm,
with the mass of its material (hollow bodies: of their walls), checked before it is handed on.
"""

from cgs.data.objects.procedural.build import (
    EXTENT_RANGE_M,
    MASS_RANGE_KG,
    MAX_FACES,
    ProceduralObjectSet,
    build_shape,
    make_procedural,
    shape_problem,
)
from cgs.data.objects.procedural.core import Params, Shape
from cgs.data.objects.procedural.registry import (
    ADDED_FAMILIES,
    FAMILIES,
    GROUPS,
    HELDOUT_FAMILIES,
    Family,
    family_of,
    list_families,
)

__all__ = [
    "ADDED_FAMILIES",
    "EXTENT_RANGE_M",
    "FAMILIES",
    "GROUPS",
    "HELDOUT_FAMILIES",
    "MASS_RANGE_KG",
    "MAX_FACES",
    "Family",
    "Params",
    "ProceduralObjectSet",
    "Shape",
    "build_shape",
    "family_of",
    "list_families",
    "make_procedural",
    "shape_problem",
]
