"""Tools: a long handle and a head (hammers, spatulas, screwdrivers, ladles, wrenches, brushes).

Handles run along +z from the origin; a tool's mass is its parts' volumes times their materials.
"""

from __future__ import annotations

import manifold3d as m3
import numpy as np

from cgs.data.objects.procedural.core import (
    PLASTIC,
    STEEL,
    WOOD,
    Params,
    Shape,
    Solid,
    box,
    capsule,
    extrude,
    mixed_density,
    radius_curve,
    revolve,
    rod,
    rotated,
    superellipsoid,
    union,
    vessel,
)

__all__ = ["brush", "hammer", "ladle", "screwdriver", "spatula", "wrench"]


def _grip(p: Params, length: float, radius: float) -> Solid:
    """A turned handle along +z: a spline radius curve, rounded at the butt."""
    zs = np.linspace(0, length, 20)
    rs = radius_curve(p, "grip_r", zs, 4, 0.75 * radius, radius)
    rs[0] *= 0.6
    return revolve(rs, zs)


def hammer(p: Params) -> Shape:
    """A claw or ball-peen hammer: a wooden handle through a steel head."""
    length = p.uniform("handle_length", 0.18, 0.34)
    grip = _grip(p, length, p.uniform("handle_radius", 0.011, 0.017))
    head_l = p.uniform("head_length", 0.06, 0.14)
    head_w = p.uniform("head_width", 0.018, 0.032)
    head = superellipsoid(head_l / 2, head_w / 2, head_w / 2, 0.2, 0.3).translate(
        (0.0, 0.0, length)
    )
    density = mixed_density([(grip, p.uniform("density_handle", *WOOD)), (head, STEEL[0])])
    return Shape.of(union(grip, head), density)


def spatula(p: Params) -> Shape:
    """A kitchen turner: a handle, a neck and a thin slotted blade."""
    length = p.uniform("handle_length", 0.12, 0.22)
    grip = _grip(p, length, p.uniform("handle_radius", 0.008, 0.014))
    bw = p.uniform("blade_width", 0.05, 0.1)
    bl = p.uniform("blade_length", 0.06, 0.12)
    t = p.uniform("blade_thickness", 0.0015, 0.004)
    blade = m3.CrossSection.square((bw, bl), center=True).offset(0.005, m3.JoinType.Round, 2.0, 16)
    slots = [
        m3.CrossSection.square((0.004, bl * 0.6), center=True).translate((x, 0.0))
        for x in np.linspace(-bw / 4, bw / 4, p.integer("slots", 0, 4))
    ]
    if slots:
        blade = blade - m3.CrossSection.batch_boolean(slots, m3.OpType.Add)
    neck = rod((0.0, 0.0, length - 0.01), (0.0, 0.0, length + 0.03), 0.004)
    head = rotated(extrude(blade, t, -t / 2), (90.0, 0.0, 0.0)).translate(
        (0.0, 0.0, length + 0.03 + bl / 2)
    )
    density = mixed_density(
        [(grip, PLASTIC[0]), (head, p.uniform("density_blade", PLASTIC[1], STEEL[0]))]
    )
    return Shape.of(union(grip, neck, head), density)


def screwdriver(p: Params) -> Shape:
    """A screwdriver: a fluted plastic grip, a steel shaft and a flat tip."""
    length = p.uniform("handle_length", 0.07, 0.13)
    r = p.uniform("handle_radius", 0.011, 0.018)
    grip = _grip(p, length, r)
    flutes = [
        rod(
            (r * np.cos(a), r * np.sin(a), 0.01),
            (r * np.cos(a), r * np.sin(a), length * 0.9),
            r * 0.18,
        )
        for a in np.linspace(0, 2 * np.pi, 6, endpoint=False)
    ]
    grip = m3.Manifold.batch_boolean([grip, *flutes], m3.OpType.Subtract)
    shaft_l = p.uniform("shaft_length", 0.05, 0.2)
    sr = p.uniform("shaft_radius", 0.002, 0.004)
    shaft = rod((0.0, 0.0, length - 0.005), (0.0, 0.0, length + shaft_l), sr)
    tip = box((sr * 3.0, sr * 0.8, 0.012), (0.0, 0.0, length + shaft_l + 0.004))
    density = mixed_density(
        [(grip, p.uniform("density_handle", *PLASTIC)), (union(shaft, tip), STEEL[0])]
    )
    return Shape.of(union(grip, shaft, tip), density)


def ladle(p: Params) -> Shape:
    """A soup ladle: a hemispherical bowl at the end of a long, bent handle (the bowl is hollow)."""
    br = p.uniform("bowl_radius", 0.03, 0.05)
    wall = p.uniform("wall", 0.0015, 0.003)
    zs = np.linspace(0, br, 12)
    rs = np.maximum(br * np.sin(np.arccos(1 - zs / br)), wall * 4)
    cup = vessel(rs, zs, wall, wall)
    hl = p.uniform("handle_length", 0.18, 0.3)
    tube = p.uniform("handle_radius", 0.003, 0.006)
    bend = p.uniform("bend", 0.1, 0.4)
    pts = [
        (br - tube, 0.0, br * 0.9),
        (br + hl * 0.15, 0.0, br + hl * 0.3),
        (br + hl * (0.15 + bend * 0.3), 0.0, br + hl * 0.95),
    ]
    handle = capsule(pts, tube)
    density = p.uniform("density", PLASTIC[0], STEEL[1])
    return Shape.of(union(cup, handle), density, hollow=True)


def wrench(p: Params) -> Shape:
    """An open-end spanner: an extruded bar with a jawed head at each end."""
    length = p.uniform("length", 0.1, 0.3)
    w = p.uniform("bar_width", 0.012, 0.025)
    t = p.uniform("thickness", 0.004, 0.009)
    bar = m3.CrossSection.square((length, w), center=True)
    heads = []
    for k, sign in enumerate((-1.0, 1.0)):
        hr = p.uniform(f"head{k}_radius", 1.1, 1.6) * w
        jaw = p.uniform(f"jaw{k}", 0.45, 0.8) * hr * 2
        ang = p.uniform(f"jaw{k}_angle", -30.0, 30.0)
        disc = m3.CrossSection.circle(hr, 40).translate((sign * length / 2, 0.0))
        slot = m3.CrossSection.square((2 * hr, jaw), center=True).translate((sign * hr, 0.0))
        slot = slot.rotate(ang).translate((sign * length / 2, 0.0))
        heads.append(disc - slot)
    outline = m3.CrossSection.batch_boolean([bar, *heads], m3.OpType.Add)
    return Shape.of(extrude(outline, t), STEEL[0])


def brush(p: Params) -> Shape:
    """A scrubbing or paint brush: a handle, a wooden stock and a block of bristles."""
    length = p.uniform("handle_length", 0.1, 0.22)
    grip = _grip(p, length, p.uniform("handle_radius", 0.007, 0.013))
    sw = p.uniform("stock_width", 0.03, 0.09)
    st = p.uniform("stock_thickness", 0.012, 0.025)
    sl = p.uniform("stock_length", 0.02, 0.05)
    stock = superellipsoid(sw / 2, st / 2, sl / 2, 0.3, 0.3).translate(
        (0.0, 0.0, length + sl / 2 - 0.005)
    )
    bl = p.uniform("bristle_length", 0.02, 0.06)
    bristles = box((sw * 0.9, st * 0.8, bl), (0.0, 0.0, length + sl + bl / 2 - 0.008))
    density = mixed_density(
        [(union(grip, stock), p.uniform("density_wood", *WOOD)), (bristles, 300.0)]
    )
    return Shape.of(union(grip, stock, bristles), density)
