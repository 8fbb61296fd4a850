"""Furniture-like assemblies at tabletop scale (doll's-house and desk-organiser sizes), of wood."""

from __future__ import annotations

import numpy as np

from cgs.data.objects.procedural.core import (
    WOOD,
    Params,
    Shape,
    box,
    cylinder,
    rod,
    superellipsoid,
    union,
)

__all__ = ["chair", "shelf", "stool", "table"]


def _legs(p: Params, a: float, b: float, height: float, r: float, splay: float) -> list:
    """Four legs under the corners of an ``a`` x ``b`` top, spread outwards by ``splay``."""
    out = []
    for sx in (-1.0, 1.0):
        for sy in (-1.0, 1.0):
            top = (sx * (a / 2 - 2 * r), sy * (b / 2 - 2 * r), height)
            foot = (sx * (a / 2 - 2 * r + splay), sy * (b / 2 - 2 * r + splay), 0.0)
            out.append(rod(foot, top, r))
    return out


def table(p: Params) -> Shape:
    """A table: a rounded top on four (splayed) legs, sometimes with a lower shelf."""
    a = p.uniform("length", 0.12, 0.38)
    b = p.uniform("width_ratio", 0.5, 1.0) * a
    h = p.uniform("height", 0.08, 0.3)
    t = p.uniform("top_thickness", 0.008, 0.025)
    r = p.uniform("leg_radius", 0.005, 0.015)
    top = superellipsoid(a / 2, b / 2, t / 2, 0.1, p.uniform("corner", 0.1, 0.8)).translate(
        (0.0, 0.0, h)
    )
    parts = [top, *_legs(p, a, b, h, r, p.uniform("splay", 0.0, 0.02))]
    if p.integer("lower_shelf", 0, 1):
        parts.append(box((a - 4 * r, b - 4 * r, t * 0.7), (0.0, 0.0, h * 0.3)))
    return Shape.of(union(*parts), p.uniform("density", *WOOD))


def stool(p: Params) -> Shape:
    """A round stool: a disc seat on three or four splayed legs joined by a ring of rungs."""
    r = p.uniform("seat_radius", 0.05, 0.15)
    h = p.uniform("height", 0.08, 0.3)
    t = p.uniform("seat_thickness", 0.01, 0.03)
    n = p.integer("legs", 3, 4)
    lr = p.uniform("leg_radius", 0.005, 0.012)
    splay = p.uniform("splay", 0.0, 0.3) * r
    seat = cylinder(r, t, h - t / 2)
    legs, feet = [], []
    for k in range(n):
        ang = 2 * np.pi * k / n
        d = np.array([np.cos(ang), np.sin(ang), 0.0])
        topp = d * (r - 2 * lr) + (0.0, 0.0, h)
        foot = d * (r - 2 * lr + splay)
        legs.append(rod(foot, topp, lr))
        feet.append(foot + (topp - foot) * 0.35)
    rungs = [rod(feet[k], feet[(k + 1) % n], lr * 0.7) for k in range(n)]
    return Shape.of(union(seat, *legs, *rungs), p.uniform("density", *WOOD))


def chair(p: Params) -> Shape:
    """A chair: a seat on four legs with a slatted back rising from the rear legs."""
    a = p.uniform("seat_width", 0.08, 0.22)
    h = p.uniform("seat_height", 0.08, 0.2)
    back = p.uniform("back_height", 0.6, 1.2) * h
    t = p.uniform("seat_thickness", 0.006, 0.02)
    r = p.uniform("leg_radius", 0.004, 0.01)
    seat = box((a, a, t), (0.0, 0.0, h))
    legs = _legs(p, a, a, h, r, 0.0)
    posts = [
        rod(
            (s * (a / 2 - 2 * r), a / 2 - 2 * r, h),
            (s * (a / 2 - 2 * r), a / 2 - 2 * r, h + back),
            r,
        )
        for s in (-1.0, 1.0)
    ]
    slats = [
        box((a - 4 * r, 2 * r, back * 0.12), (0.0, a / 2 - 2 * r, h + back * f))
        for f in np.linspace(0.35, 0.95, p.integer("slats", 1, 4))
    ]
    return Shape.of(union(seat, *legs, *posts, *slats), p.uniform("density", *WOOD))


def shelf(p: Params) -> Shape:
    """A bookcase or spice rack: two side boards, a back and two to five shelves."""
    w = p.uniform("width", 0.1, 0.35)
    h = p.uniform("height", 0.1, 0.38)
    d = p.uniform("depth", 0.05, 0.15)
    t = p.uniform("board", 0.005, 0.015)
    sides = [box((t, d, h), (s * (w / 2 - t / 2), 0.0, h / 2)) for s in (-1.0, 1.0)]
    backboard = box((w, t, h), (0.0, d / 2 - t / 2, h / 2))
    n = p.integer("shelves", 2, 5)
    boards = [box((w, d, t), (0.0, 0.0, t / 2 + (h - t) * k / (n - 1))) for k in range(n)]
    return Shape.of(union(*sides, backboard, *boards), p.uniform("density", *WOOD))
