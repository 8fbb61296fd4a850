"""Bodies with handles, knobs and lids: mugs, pots, jars, teapots, buckets, lidded boxes."""

from __future__ import annotations

import numpy as np

from cgs.data.objects.procedural.core import (
    CARDBOARD,
    CERAMIC,
    PLASTIC,
    STEEL,
    WOOD,
    Params,
    Shape,
    Solid,
    box,
    capsule,
    cylinder,
    loop_handle,
    radius_curve,
    rotated,
    sphere,
    superellipsoid,
    torus_arc,
    union,
    vessel,
)

__all__ = ["bucket", "jar", "lidded_box", "mug", "pot", "teapot"]


def _knob(p: Params, z: float, scale: float) -> Solid:
    r = p.uniform("knob_radius", 0.006, 0.014) * scale
    return union(cylinder(r * 0.6, r * 1.2, z - 0.001), sphere(r, (0.0, 0.0, z + r * 1.2)))


def _side_handle(radius: float, z: float, span: float, tube: float, angle: float) -> Solid:
    """A loop handle on a wall at ``radius``, centred at height ``z``, facing azimuth ``angle``."""
    ring = loop_handle(span, tube).translate((radius - tube, 0.0, z))
    return rotated(ring, (0.0, 0.0, np.degrees(angle)))


def mug(p: Params) -> Shape:
    """A mug: a spline-walled cup with a looped handle on one side (hollow)."""
    h = p.uniform("height", 0.07, 0.13)
    r = p.uniform("radius", 0.03, 0.05)
    wall = p.uniform("wall", 0.003, 0.006)
    zs = np.linspace(0, h, 16)
    rs = radius_curve(p, "r", zs, 3, 0.88 * r, r)
    body = vessel(rs, zs, wall, 2 * wall)
    span = p.uniform("handle_span", 0.45, 0.75) * h
    tube = p.uniform("handle_tube", 0.004, 0.008)
    handle = _side_handle(float(rs[8]) - wall / 2, h / 2, span, tube, 0.0)
    return Shape.of(union(body, handle), p.uniform("density", *CERAMIC), hollow=True)


def pot(p: Params) -> Shape:
    """A cooking pot: a steel cylinder with two side handles and a lid with a knob (hollow)."""
    r = p.uniform("radius", 0.06, 0.12)
    h = p.uniform("height", 0.06, 0.15)
    wall = p.uniform("wall", 0.0008, 0.002)
    zs = np.array([0.0, h])
    body = vessel(np.array([r, r]), zs, wall, 2 * wall)
    lid = cylinder(r + 0.004, 2 * wall, h, r * 0.9)
    knob = _knob(p, h + 2 * wall, 1.5)
    tube = p.uniform("handle_tube", 0.004, 0.008)
    span = p.uniform("handle_span", 0.03, 0.06)
    z = h * p.uniform("handle_height", 0.7, 0.9)
    handles = [_side_handle(r - wall, z, span, tube, a) for a in (0.0, np.pi)]
    return Shape.of(union(body, lid, knob, *handles), p.uniform("density", *STEEL), hollow=True)


def jar(p: Params) -> Shape:
    """A storage jar: a spline body closed by a screw lid with a knob (hollow, closed)."""
    h = p.uniform("height", 0.08, 0.25)
    r = p.uniform("radius", 0.035, 0.09)
    wall = p.uniform("wall", 0.002, 0.005)
    zs = np.linspace(0, h, 20)
    rs = radius_curve(p, "r", zs, 4, 0.75 * r, r)
    rs[-4:] = np.minimum(rs[-4:], rs[-5])  # a straight neck under the lid
    body = vessel(rs, zs, wall, 2 * wall)
    lid_h = p.uniform("lid_height", 0.01, 0.03)
    lid = cylinder(float(rs[-1]) + 0.003, lid_h, h - 0.002)
    parts = [body, lid]
    if p.integer("has_knob", 0, 1):
        parts.append(_knob(p, h - 0.002 + lid_h, 1.0))
    return Shape.of(union(*parts), p.uniform("density", PLASTIC[0], CERAMIC[1]), hollow=True)


def teapot(p: Params) -> Shape:
    """A teapot: a round spline body, a curved spout, a looped handle and a lid knob (hollow)."""
    r = p.uniform("radius", 0.05, 0.1)
    h = p.uniform("height_ratio", 0.8, 1.3) * r
    wall = p.uniform("wall", 0.003, 0.006)
    zs = np.linspace(0, h, 20)
    round_ = np.sin(np.linspace(0.25, 0.85, 20) * np.pi)
    rs = np.maximum(r * round_, 0.6 * r)
    body = vessel(rs, zs, wall, 2 * wall)
    lid = cylinder(float(rs[-1]) + 0.002, 0.005, h - 0.001)
    knob = _knob(p, h + 0.004, 1.2)
    sr = p.uniform("spout_radius", 0.006, 0.012)
    sl = p.uniform("spout_length", 0.5, 0.9) * r
    rise = p.uniform("spout_rise", 0.3, 0.8) * h
    pts = [
        (r * 0.7, 0.0, h * 0.3),
        (r + sl * 0.5, 0.0, h * 0.3 + rise * 0.4),
        (r + sl, 0.0, h * 0.3 + rise),
    ]
    spout = capsule(pts, sr)
    handle = _side_handle(
        r * 0.85,
        h * 0.5,
        p.uniform("handle_span", 0.5, 0.8) * h,
        p.uniform("handle_tube", 0.005, 0.009),
        np.pi,
    )
    return Shape.of(
        union(body, lid, knob, spout, handle), p.uniform("density", *CERAMIC), hollow=True
    )


def bucket(p: Params) -> Shape:
    """A pail: a tapered open body with a wire bail handle hinged on two lugs (hollow)."""
    r0 = p.uniform("bottom_radius", 0.05, 0.11)
    r1 = r0 * p.uniform("flare", 1.05, 1.3)
    h = p.uniform("height", 0.08, 0.22)
    wall = p.uniform("wall", 0.0015, 0.004)
    body = vessel(np.array([r0, r1]), np.array([0.0, h]), wall, 2 * wall)
    wire = p.uniform("wire_radius", 0.002, 0.004)
    bail_h = p.uniform("bail_height", 0.3, 0.8) * r1
    # A half ring from -x over the top to +x, flattened to the bail's height.
    bail = torus_arc(r1, wire, 180.0).rotate((90.0, 0.0, 0.0))
    bail = bail.scale((1.0, 1.0, bail_h / r1)).translate((0.0, 0.0, h * 0.92))
    lugs = [sphere(3 * wire, (s * r1, 0.0, h * 0.92)) for s in (-1.0, 1.0)]
    return Shape.of(
        union(body, bail, *lugs), p.uniform("density", PLASTIC[0], STEEL[1] / 3), hollow=True
    )


def lidded_box(p: Params) -> Shape:
    """A box with an overlapping lid and a knob or a pull on top (solid carton or wood box)."""
    a = p.uniform("length", 0.06, 0.3)
    b = p.uniform("width_ratio", 0.4, 1.0) * a
    h = p.uniform("height", 0.04, 0.2)
    lid_h = p.uniform("lid_height", 0.008, 0.03)
    lip = p.uniform("lip", 0.002, 0.008)
    body = superellipsoid(a / 2, b / 2, h / 2, 0.1, p.uniform("corner", 0.1, 0.3)).translate(
        (0.0, 0.0, h / 2)
    )
    lid = box((a + 2 * lip, b + 2 * lip, lid_h), (0.0, 0.0, h - lid_h / 2 + 0.001))
    if p.integer("pull", 0, 1):
        top = box((min(a, b) * 0.5, 0.012, 0.012), (0.0, 0.0, h + 0.006))
    else:
        top = _knob(p, h, 1.0)
    density = p.uniform("density", CARDBOARD[0], WOOD[1])
    return Shape.of(union(body, lid, top), density)
