"""Random boolean unions and differences of other families' solids (manifold3d booleans)."""

from __future__ import annotations

import manifold3d as m3
import numpy as np

from cgs.data.objects.procedural.blobs import blob
from cgs.data.objects.procedural.core import (
    Params,
    Shape,
    Solid,
    difference,
    rotated,
    sphere,
    union,
)
from cgs.data.objects.procedural.extrude import prism
from cgs.data.objects.procedural.superquadric import ellipsoid, rounded_box, superellipsoid_body

__all__ = ["boolean_difference", "boolean_union"]

_BASES = (rounded_box, ellipsoid, superellipsoid_body, prism, blob)
"""Solid families the booleans combine (chosen by the ``*_family`` parameters, in this order)."""


def _solid_of(p: Params, prefix: str) -> tuple[Solid, float]:
    k = p.integer(f"{prefix}family", 0, len(_BASES) - 1)
    shape = _BASES[k](p.sub(prefix))
    mesh = shape.mesh
    solid = Solid(
        m3.Mesh(
            vert_properties=np.asarray(mesh.vertices, np.float32),
            tri_verts=np.asarray(mesh.faces, np.uint32),
        )
    )
    return solid.translate(tuple(-mesh.bounds.mean(axis=0))), shape.density


def boolean_union(p: Params) -> Shape:
    """Two random solids, turned and fused with the second pushed partly out of the first."""
    a, da = _solid_of(p, "a.")
    b, db = _solid_of(p, "b.")
    b = rotated(b, [p.uniform(f"turn_{c}", 0.0, 360.0) for c in "xyz"])
    lo, hi = np.asarray(a.bounding_box()[:3]), np.asarray(a.bounding_box()[3:])
    d = np.array([p.uniform(f"offset_{c}", -1.0, 1.0) for c in "xyz"])
    shift = d / (np.abs(d).max() + 1e-9) * (hi - lo) / 2 * p.uniform("push", 0.2, 0.7)
    both = union(a, b.translate(tuple(shift)))
    return Shape.of(both, float(np.sqrt(da * db)))


def boolean_difference(p: Params) -> Shape:
    """A random solid with holes drilled through it and spherical scoops cut out of it."""
    body, density = _solid_of(p, "body.")
    lo, hi = np.asarray(body.bounding_box()[:3]), np.asarray(body.bounding_box()[3:])
    size = hi - lo
    tools = []
    for k in range(p.integer("drills", 0, 3)):
        r = p.uniform(f"drill{k}_radius", 0.05, 0.18) * float(size.min())
        hole = m3.Manifold.cylinder(float(size.max()) * 3, r, -1.0, 32, True)
        hole = rotated(hole, [p.uniform(f"drill{k}_turn_{c}", 0.0, 180.0) for c in "xy"] + [0.0])
        off = [
            p.uniform(f"drill{k}_{c}", -0.25, 0.25) * float(s)
            for c, s in zip("xyz", size, strict=True)
        ]
        tools.append(hole.translate(tuple(off)))
    for k in range(p.integer("scoops", 1, 3)):
        r = p.uniform(f"scoop{k}_radius", 0.15, 0.4) * float(size.min())
        d = np.array([p.uniform(f"scoop{k}_{c}", -1.0, 1.0) for c in "xyz"]) + 1e-9
        tools.append(sphere(r, tuple(d / np.abs(d).max() * size / 2)))
    return Shape.of(difference(body, *tools), density)
