"""The procedural families by name, and the groups they belong to (for pictures and docs)."""

from __future__ import annotations

from collections.abc import Callable

from cgs.data.objects.procedural import (
    blobs,
    boolean,
    everyday,
    extrude,
    furniture,
    handles,
    revolve,
    superquadric,
    tools,
)
from cgs.data.objects.procedural.core import Params, Shape

__all__ = [
    "ADDED_FAMILIES",
    "FAMILIES",
    "GROUPS",
    "HELDOUT_FAMILIES",
    "Family",
    "family_of",
    "list_families",
]

Family = Callable[[Params], Shape]
"""A family: named parameter draws in, a watertight shape with its material out."""

GROUPS: dict[str, dict[str, Family]] = {
    "revolved": {
        "bottle": revolve.bottle,
        "vase": revolve.vase,
        "cup": revolve.cup,
        "wine_glass": revolve.wine_glass,
        "bowl": revolve.bowl,
        "plate": revolve.plate,
    },
    "superquadric": {
        "rounded_box": superquadric.rounded_box,
        "pillow": superquadric.pillow,
        "ellipsoid": superquadric.ellipsoid,
        "superellipsoid": superquadric.superellipsoid_body,
    },
    "extruded": {
        "prism": extrude.prism,
        "holed_plate": extrude.holed_plate,
        "frame": extrude.frame,
        "sheet": extrude.sheet,
        "bent_plate": extrude.bent_plate,
        "curved_sheet": extrude.curved_sheet,
        "tray": extrude.tray,
    },
    "handled": {
        "mug": handles.mug,
        "pot": handles.pot,
        "jar": handles.jar,
        "teapot": handles.teapot,
        "bucket": handles.bucket,
        "lidded_box": handles.lidded_box,
    },
    "tool": {
        "hammer": tools.hammer,
        "spatula": tools.spatula,
        "screwdriver": tools.screwdriver,
        "ladle": tools.ladle,
        "wrench": tools.wrench,
        "brush": tools.brush,
    },
    "organic": {
        "blob": blobs.blob,
        "pebble": blobs.pebble,
        "metaballs": blobs.metaballs,
    },
    "furniture": {
        "table": furniture.table,
        "stool": furniture.stool,
        "chair": furniture.chair,
        "shelf": furniture.shelf,
    },
    "boolean": {
        "boolean_union": boolean.boolean_union,
        "boolean_difference": boolean.boolean_difference,
    },
    "everyday": {
        "animal": everyday.animal,
        "loaf": everyday.loaf,
        "banana": everyday.banana,
        "drill": everyday.drill,
        "spray_bottle": everyday.spray_bottle,
        "tape_roll": everyday.tape_roll,
    },
}
"""Group -> family name -> family, in the order the object set cycles through them."""

FAMILIES: dict[str, Family] = {name: f for group in GROUPS.values() for name, f in group.items()}
"""Family name -> family (every group's, in :data:`GROUPS` order)."""


HELDOUT_FAMILIES: tuple[str, ...] = (
    "wine_glass",
    "pillow",
    "frame",
    "bucket",
    "ladle",
    "pebble",
    "stool",
)
"""Families no object of the default training store comes from (one per group but the
booleans, which are made of the others): the default benchmark set reports them apart, so a
reader sees how the shipped models meet shapes of kinds they never saw. ``conf/train.yaml``
lists the other 31 (``tests/data/test_procedural.py`` checks that the two agree)."""


ADDED_FAMILIES: tuple[str, ...] = tuple(GROUPS["everyday"])
"""Families added after the ``procedural650`` stores and the default benchmark set were made:
in neither (their family lists are written out, so adding families changes no object of theirs),
and not held out: ``train_store=everyday120`` holds them, and the shipped recipe trains on it
beside ``procedural650``. The default benchmark set covers every other family."""


def family_of(name: str) -> str:
    """The family of an object named ``<family>_<index>`` (the set's names), e.g.
    ``wine_glass_00003`` -> ``wine_glass``; a name without a numeric suffix is its own family."""
    head, _, tail = name.rpartition("_")
    return head if head and tail.isdigit() else name


def list_families() -> list[str]:
    """Family names, in :data:`FAMILIES` order."""
    return list(FAMILIES)
