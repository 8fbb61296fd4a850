"""Superquadrics: rounded boxes, pillows, ellipsoids and free superellipsoids (solid)."""

from __future__ import annotations

from cgs.data.objects.procedural.core import (
    CARDBOARD,
    FOAM,
    PLASTIC,
    WOOD,
    Params,
    Shape,
    superellipsoid,
)

__all__ = ["ellipsoid", "pillow", "rounded_box", "superellipsoid_body"]


def rounded_box(p: Params) -> Shape:
    """A carton, a book or a brick with rounded edges (exponents 0.1-0.3)."""
    long = p.uniform("length", 0.06, 0.32)
    mid = p.uniform("width_ratio", 0.3, 1.0) * long
    thin = p.uniform("thickness", 0.02, 0.12)
    e = p.uniform("roundness", 0.1, 0.3)
    solid = superellipsoid(long / 2, mid / 2, min(thin, mid) / 2, e, e)
    return Shape.of(solid, p.uniform("density", *CARDBOARD))


def pillow(p: Params) -> Shape:
    """A cushion or a soft pouch: flat, with bulging faces and pinched edges."""
    a = p.uniform("length", 0.12, 0.4)
    b = p.uniform("width_ratio", 0.5, 1.0) * a
    c = p.uniform("thickness", 0.04, 0.12)
    solid = superellipsoid(
        a / 2, b / 2, c / 2, p.uniform("puff", 0.9, 1.6), p.uniform("corner", 0.2, 0.5)
    )
    return Shape.of(solid, p.uniform("density", *FOAM))


def ellipsoid(p: Params) -> Shape:
    """An egg, a melon or a ball: three random half axes."""
    a = p.uniform("a", 0.02, 0.12)
    solid = superellipsoid(
        a, p.uniform("b_ratio", 0.5, 1.0) * a, p.uniform("c_ratio", 0.5, 1.5) * a, 1.0, 1.0
    )
    return Shape.of(solid, p.uniform("density", 200.0, 1000.0))


def superellipsoid_body(p: Params) -> Shape:
    """A free superellipsoid: exponents anywhere from boxy (0.2) to pinched (1.8)."""
    a = p.uniform("a", 0.03, 0.14)
    b = p.uniform("b_ratio", 0.4, 1.0) * a
    c = p.uniform("c_ratio", 0.4, 1.4) * a
    solid = superellipsoid(a, b, c, p.uniform("e1", 0.2, 1.8), p.uniform("e2", 0.2, 1.8))
    return Shape.of(solid, p.uniform("density", WOOD[0], PLASTIC[1]))
