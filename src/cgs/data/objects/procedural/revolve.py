"""Revolved profiles from random spline radius curves: bottles, vases, cups, glasses, bowls."""

from __future__ import annotations

import manifold3d as m3
import numpy as np

from cgs.data.objects.procedural.core import (
    CERAMIC,
    GLASS,
    PLASTIC,
    Params,
    Shape,
    cylinder,
    radius_curve,
    union,
    vessel,
)

__all__ = ["bottle", "bowl", "cup", "plate", "vase", "wine_glass"]


def bottle(p: Params) -> Shape:
    """A capped plastic or glass bottle: spline body, shoulder, neck and a screw cap (hollow)."""
    height = p.uniform("height", 0.12, 0.34)
    radius = p.uniform("radius", 0.025, 0.05)
    neck_r = p.uniform("neck_radius", 0.01, 0.018)
    neck = p.uniform("neck_length", 0.02, 0.06)
    wall = p.uniform("wall", 0.0012, 0.003)
    body_top = height - neck
    z_body = np.linspace(0, body_top * 0.75, 24)
    r_body = radius_curve(p, "body_r", z_body, 4, 0.85 * radius, radius)
    shoulder_z = np.linspace(body_top * 0.75, body_top, 10)[1:]
    t = (shoulder_z - shoulder_z[0]) / (shoulder_z[-1] - shoulder_z[0])
    shoulder_r = r_body[-1] + (neck_r - r_body[-1]) * (1 - np.cos(np.pi * t)) / 2
    zs = np.concatenate([z_body, shoulder_z, [height]])
    rs = np.concatenate([r_body, shoulder_r, [neck_r]])
    body = vessel(rs, zs, wall, 2 * wall)
    cap_h = p.uniform("cap_height", 0.01, 0.025)
    cap = cylinder(neck_r + 0.002, cap_h, height - cap_h * 0.6)
    density = p.uniform("density", PLASTIC[0], GLASS[1])
    return Shape.of(union(body, cap), density, hollow=True)


def vase(p: Params) -> Shape:
    """A ceramic vase: a freely curving spline profile with a flared lip (hollow)."""
    height = p.uniform("height", 0.12, 0.38)
    r_max = p.uniform("max_radius", 0.04, 0.11)
    wall = p.uniform("wall", 0.003, 0.007)
    zs = np.linspace(0, height, 32)
    rs = radius_curve(p, "r", zs, 6, 0.3 * r_max, r_max)
    rs = np.maximum(rs, 0.015)
    return Shape.of(vessel(rs, zs, wall, 2 * wall), p.uniform("density", *CERAMIC), hollow=True)


def cup(p: Params) -> Shape:
    """A tumbler or beaker: a mildly tapered spline wall and a thick base (hollow)."""
    height = p.uniform("height", 0.06, 0.16)
    r_bottom = p.uniform("bottom_radius", 0.022, 0.042)
    r_top = p.uniform("top_radius", r_bottom, r_bottom * 1.45)
    wall = p.uniform("wall", 0.0015, 0.005)
    zs = np.linspace(0, height, 16)
    bulge = radius_curve(p, "bulge", zs, 3, -0.004, 0.004)
    rs = r_bottom + (r_top - r_bottom) * zs / height + bulge
    base = p.uniform("base", 2 * wall, 0.012)
    density = p.uniform("density", PLASTIC[0], GLASS[1])
    return Shape.of(vessel(rs, zs, wall, base), density, hollow=True)


def wine_glass(p: Params) -> Shape:
    """A stemmed glass: a foot disc, a thin stem and a spline bowl (the bowl is hollow)."""
    foot_r = p.uniform("foot_radius", 0.03, 0.045)
    stem_r = p.uniform("stem_radius", 0.0035, 0.006)
    stem = p.uniform("stem_height", 0.04, 0.1)
    bowl_h = p.uniform("bowl_height", 0.06, 0.12)
    bowl_r = p.uniform("bowl_radius", 0.03, 0.05)
    wall = p.uniform("wall", 0.0015, 0.003)
    foot = cylinder(foot_r, 0.004)
    stem_solid = cylinder(stem_r, stem + 0.004, 0.002)
    zs = np.linspace(0, bowl_h, 20)
    # A rounded bottom into a spline flank: sin-shaped start, spline above.
    flank = radius_curve(p, "bowl_r", zs, 4, 0.75 * bowl_r, bowl_r)
    rs = np.maximum(stem_r + 0.004, flank * np.sin(np.clip(zs / (0.4 * bowl_h), 0, 1) * np.pi / 2))
    bowl_solid = vessel(rs, zs, wall, 3 * wall).translate((0.0, 0.0, stem + 0.004))
    return Shape.of(union(foot, stem_solid, bowl_solid), p.uniform("density", *GLASS), True)


def bowl(p: Params) -> Shape:
    """A salad or cereal bowl: a foot ring radius into a flaring spline flank (hollow)."""
    radius = p.uniform("radius", 0.06, 0.16)
    height = p.uniform("height", 0.04, 0.1)
    foot = p.uniform("foot_ratio", 0.35, 0.6) * radius
    wall = p.uniform("wall", 0.003, 0.006)
    zs = np.linspace(0, height, 20)
    s = np.sin(zs / height * np.pi / 2) ** p.uniform("roundness", 0.6, 1.5)
    rs = foot + (radius - foot) * s
    density = p.uniform("density", PLASTIC[0], CERAMIC[1])
    return Shape.of(vessel(rs, zs, wall, 1.5 * wall), density, hollow=True)


def plate(p: Params) -> Shape:
    """A dinner plate or saucer: a low, wide revolved profile with a raised rim (solid)."""
    radius = p.uniform("radius", 0.08, 0.15)
    depth = p.uniform("depth", 0.008, 0.025)
    thick = p.uniform("thickness", 0.003, 0.006)
    well = p.uniform("well_ratio", 0.5, 0.75) * radius
    r = np.linspace(0, radius, 24)
    floor = np.where(r < well, 0.0, depth * (np.clip(r - well, 0, None) / (radius - well)) ** 1.5)
    # Profile: the underside, then the top surface back to the axis, a constant thickness up.
    pts = np.concatenate([np.c_[r, floor], np.c_[r, floor + thick][::-1]])
    pts[0, 0] = pts[-1, 0] = 0.0
    solid = m3.CrossSection([pts]).revolve(64)
    return Shape.of(solid, p.uniform("density", *CERAMIC))
