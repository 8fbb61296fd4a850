"""Extrusions of random outlines (with holes), thin sheets and bent plates."""

from __future__ import annotations

import manifold3d as m3
import numpy as np

from cgs.data.objects.procedural.core import (
    ALUMINIUM,
    PLASTIC,
    STEEL,
    WOOD,
    Params,
    Shape,
    difference,
    extrude,
    outline,
    rotated,
    thick_polyline,
)

__all__ = ["bent_plate", "curved_sheet", "frame", "holed_plate", "prism", "sheet", "tray"]


def prism(p: Params) -> Shape:
    """A random smooth outline extruded: a cookie cutter, a puck, a thick coaster (solid)."""
    r = p.uniform("radius", 0.025, 0.15)
    shape = outline(p, "outline", r, p.integer("lobes", 2, 6), p.uniform("roughness", 0.05, 0.45))
    height = p.uniform("height", 0.015, 0.12)
    return Shape.of(extrude(shape, height), p.uniform("density", WOOD[0], PLASTIC[1]))


def holed_plate(p: Params) -> Shape:
    """A random outline extruded with round holes through it (a trivet, a bracket)."""
    r = p.uniform("radius", 0.05, 0.16)
    base = m3.CrossSection(
        [outline(p, "outline", r, p.integer("lobes", 2, 5), p.uniform("roughness", 0.05, 0.3))]
    )
    holes = []
    for k in range(p.integer("holes", 1, 5)):
        rad = p.uniform(f"hole{k}_radius", 0.06, 0.2) * r
        ang = p.uniform(f"hole{k}_angle", 0.0, 2 * np.pi)
        dist = p.uniform(f"hole{k}_offset", 0.0, 0.5) * r
        holes.append(
            m3.CrossSection.circle(rad, 32).translate((dist * np.cos(ang), dist * np.sin(ang)))
        )
    # Holes that would cut the outline apart are kept inside it: the plate stays one piece.
    inner = base.offset(-0.08 * r, m3.JoinType.Round, 2.0, 32)
    cut = base - (m3.CrossSection.batch_boolean(holes, m3.OpType.Add) ^ inner)
    thick = p.uniform("thickness", 0.006, 0.03)
    return Shape.of(extrude(cut, thick), p.uniform("density", WOOD[0], ALUMINIUM[1]))


def frame(p: Params) -> Shape:
    """A ring-like outline with one large hole: a picture frame, a tape roll, a handle ring."""
    r = p.uniform("radius", 0.04, 0.16)
    lobes = p.integer("lobes", 0, 4)
    shape = outline(p, "outline", r, max(lobes, 1), p.uniform("roughness", 0.0, 0.25) * (lobes > 0))
    rim = p.uniform("rim", 0.12, 0.35) * r
    ring = m3.CrossSection([shape]) - m3.CrossSection([shape]).offset(
        -rim, m3.JoinType.Round, 2.0, 32
    )
    height = p.uniform("height", 0.01, 0.08)
    return Shape.of(extrude(ring, height), p.uniform("density", WOOD[0], PLASTIC[1]))


def sheet(p: Params) -> Shape:
    """A flat thin sheet with rounded corners: a tablet, a cutting board, a lid (solid)."""
    a = p.uniform("length", 0.1, 0.38)
    b = p.uniform("width_ratio", 0.4, 1.0) * a
    corner = p.uniform("corner", 0.002, 0.2) * b
    rect = m3.CrossSection.square((a - 2 * corner, b - 2 * corner), center=True)
    rounded = rect.offset(corner, m3.JoinType.Round, 2.0, 32)
    thick = p.uniform("thickness", 0.003, 0.015)
    return Shape.of(extrude(rounded, thick), p.uniform("density", WOOD[0], PLASTIC[1]))


def bent_plate(p: Params) -> Shape:
    """A sheet-metal bracket: a strip bent once or twice (L, V, Z or U shape), extruded."""
    t = p.uniform("thickness", 0.0015, 0.005)
    legs = [p.uniform("leg0", 0.04, 0.2)]
    bends = p.integer("bends", 1, 2)
    pts = [np.zeros(2), np.array([legs[0], 0.0])]
    heading = 0.0
    for k in range(bends):
        heading += (
            p.uniform(f"bend{k}", 0.35, 0.75)
            * np.pi
            * (1 if k == 0 or p.integer(f"flip{k}", 0, 1) else -1)
        )
        leg = p.uniform(f"leg{k + 1}", 0.03, 0.16)
        pts.append(pts[-1] + leg * np.array([np.cos(heading), np.sin(heading)]))
    strip = thick_polyline(np.array(pts), t)
    width = p.uniform("width", 0.03, 0.2)
    solid = rotated(extrude(strip, width), (90.0, 0.0, 0.0))
    return Shape.of(solid, p.uniform("density", ALUMINIUM[0], STEEL[1]))


def curved_sheet(p: Params) -> Shape:
    """A thin curved shell: a cylinder segment (a roof tile, a gutter, a shin guard)."""
    radius = p.uniform("radius", 0.04, 0.2)
    span = p.uniform("span_degrees", 60.0, 240.0)
    t = p.uniform("thickness", 0.002, 0.008)
    arc = np.radians(np.linspace(-span / 2, span / 2, 40))
    strip = thick_polyline(radius * np.c_[np.cos(arc), np.sin(arc)], t)
    length = p.uniform("length", 0.05, 0.35)
    return Shape.of(extrude(strip, length), p.uniform("density", PLASTIC[0], ALUMINIUM[1]))


def tray(p: Params) -> Shape:
    """A serving tray: a rounded rectangle with a raised rim and a hollowed floor."""
    a = p.uniform("length", 0.15, 0.4)
    b = p.uniform("width_ratio", 0.5, 0.9) * a
    h = p.uniform("height", 0.015, 0.05)
    wall = p.uniform("wall", 0.003, 0.008)
    corner = p.uniform("corner", 0.05, 0.2) * b
    out = m3.CrossSection.square((a - 2 * corner, b - 2 * corner), center=True).offset(
        corner, m3.JoinType.Round, 2.0, 32
    )
    body = extrude(out, h)
    pocket = extrude(out.offset(-wall, m3.JoinType.Round, 2.0, 32), h, wall)
    return Shape.of(
        difference(body, pocket), p.uniform("density", WOOD[0], PLASTIC[1]), hollow=True
    )
