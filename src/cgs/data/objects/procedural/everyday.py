"""Everyday shapes unlike the other groups': animal figures, produce, bread, power tools,
spray bottles and rolls of tape.

Added after the ``procedural650`` stores and the default benchmark set were made
(:data:`cgs.data.objects.procedural.ADDED_FAMILIES`): they are trained on through their own
store and are in no benchmark set. Every part overlaps the next, so each object is one body.
"""

from __future__ import annotations

import itertools

import manifold3d as m3
import numpy as np

from cgs.data.objects.procedural.blobs import bumpy
from cgs.data.objects.procedural.core import (
    SEGMENTS,
    Params,
    Shape,
    box,
    capsule,
    difference,
    mixed_density,
    radius_curve,
    revolve,
    rod,
    sphere,
    superellipsoid,
    tapered_tube,
    union,
)

__all__ = ["animal", "banana", "drill", "loaf", "spray_bottle", "tape_roll"]


def animal(p: Params) -> Shape:
    """A toy animal or a plush figure: a body on four legs, a head on a neck, a snout, ears and
    a tail (the third-party meshes' figurines and soft toys)."""
    length = p.uniform("body_length", 0.06, 0.22)
    width = length * p.uniform("body_width", 0.35, 0.7)
    height = length * p.uniform("body_height", 0.35, 0.7)
    body = superellipsoid(length / 2, width / 2, height / 2, p.uniform("body_round", 0.6, 1.0), 1.0)
    leg_len = height * p.uniform("leg_length", 0.3, 1.4)
    leg_r = min(width, height) * p.uniform("leg_radius", 0.12, 0.25)
    parts = [body]
    for sx, sy in itertools.product((-1, 1), (-1, 1)):
        top = (sx * 0.3 * length, sy * 0.28 * width, -0.15 * height)
        foot = (top[0], top[1] * 1.1, -height / 2 - leg_len)
        parts.append(capsule([top, foot], leg_r))
    head_r = height * p.uniform("head_size", 0.3, 0.6)
    centre = np.array(
        [
            0.5 * length + 0.4 * head_r,
            0.0,
            0.5 * height + head_r * p.uniform("neck_rise", -0.6, 1.2),
        ]
    )
    parts.append(capsule([(0.35 * length, 0.0, 0.1 * height), centre], 0.6 * head_r))
    parts.append(sphere(head_r, centre))
    snout = head_r * p.uniform("snout_length", 0.0, 1.2)
    if snout > 0.1 * head_r:
        tip = centre + np.array([head_r * 0.5 + snout, 0.0, -0.3 * head_r])
        parts.append(capsule([centre, tip], head_r * p.uniform("snout_radius", 0.35, 0.6)))
    ear = head_r * p.uniform("ear_size", 0.2, 0.5)
    for sy in (-1, 1):
        parts.append(
            sphere(ear, centre + np.array([-0.2 * head_r, sy * 0.6 * head_r, 0.75 * head_r]))
        )
    tail = length * p.uniform("tail_length", 0.0, 0.6)
    if tail > 0.05 * length:
        rise = p.uniform("tail_rise", -0.3, 1.0)
        start = (-0.45 * length, 0.0, 0.1 * height)
        mid = (-0.5 * length - 0.6 * tail, 0.0, 0.1 * height + 0.4 * rise * tail)
        end = (-0.5 * length - tail, 0.0, 0.1 * height + rise * tail)
        r = leg_r * p.uniform("tail_radius", 0.4, 1.0)
        parts.append(tapered_tube([start, mid, end], [r, 0.8 * r, 0.6 * r]))
    return Shape.of(union(*parts), p.uniform("density", 200.0, 1200.0))


def loaf(p: Params) -> Shape:
    """A loaf of bread, a cake or a large soft blob: long, wide, bumpy, flat underneath."""
    axes = (
        p.uniform("length", 0.14, 0.32) / 2,
        p.uniform("width", 0.06, 0.13) / 2,
        p.uniform("height", 0.05, 0.12) / 2,
    )
    solid = bumpy(p, 1.0, axes, p.integer("bumps", 3, 8), p.uniform("amplitude", 0.03, 0.15))
    lo, hi = np.asarray(solid.bounding_box()[:3]), np.asarray(solid.bounding_box()[3:])
    cut = lo[2] + (hi[2] - lo[2]) * p.uniform("base_cut", 0.1, 0.3)
    size = 2 * (hi - lo) + 0.1
    below = box(size, ((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, cut - size[2] / 2))
    return Shape.of(difference(solid, below), p.uniform("density", 150.0, 450.0))


def banana(p: Params) -> Shape:
    """A banana, a cucumber, a carrot or a courgette: a bent tube, thick in the middle or at
    one end, with a stalk."""
    length = p.uniform("length", 0.08, 0.26)
    bend = np.radians(p.uniform("bend_degrees", 0.0, 110.0))
    thick = p.uniform("radius", 0.012, 0.03)
    t = np.linspace(0.0, 1.0, 9)
    if bend < 1e-3:
        pts = np.c_[(t - 0.5) * length, np.zeros_like(t), np.zeros_like(t)]
    else:
        big = length / bend
        theta = (t - 0.5) * bend
        pts = np.c_[big * np.sin(theta), np.zeros_like(t), big * (1.0 - np.cos(theta))]
    shape = radius_curve(p, "profile", t, 4, 0.55 * thick, thick)
    taper = np.sin(np.pi * np.clip(t, 0.04, 0.96)) ** p.uniform("taper", 0.2, 0.8)
    radii = np.maximum(shape * taper, 0.25 * thick)
    tube = tapered_tube(pts, radii)
    stalk = thick * p.uniform("stalk_length", 0.5, 1.5)
    d = pts[-1] - pts[-2]
    tip = pts[-1] + d / np.linalg.norm(d) * (radii[-1] + stalk)
    solid = union(tube, rod(pts[-1], tip, 0.3 * thick))
    return Shape.of(solid, p.uniform("density", 850.0, 1100.0))


def drill(p: Params) -> Shape:
    """A cordless drill or a glue gun: a motor body along x, a chuck in front, a grip under it
    leaning back and a battery block at the grip's foot."""
    body_l = p.uniform("body_length", 0.12, 0.24)
    body_r = p.uniform("body_radius", 0.02, 0.035)
    motor = superellipsoid(body_l / 2, body_r, body_r * p.uniform("body_depth", 1.0, 1.5), 0.5, 1.0)
    front = body_l / 2
    chuck = rod(
        (front - 0.005, 0.0, 0.0),
        (front + p.uniform("chuck_length", 0.02, 0.05), 0, 0),
        p.uniform("chuck_radius", 0.008, 0.016),
    )
    grip_x = p.uniform("grip_position", -0.25, 0.1) * body_l
    grip_l = p.uniform("grip_length", 0.08, 0.14)
    lean = grip_l * p.uniform("grip_lean", 0.0, 0.4)
    grip_r = p.uniform("grip_radius", 0.013, 0.021)
    foot = (grip_x - lean, 0.0, -grip_l)
    grip = capsule([(grip_x, 0.0, -0.5 * body_r), foot], grip_r)
    bz = p.uniform("battery_height", 0.02, 0.05)
    battery = box(
        (p.uniform("battery_length", 0.05, 0.09), p.uniform("battery_width", 0.04, 0.07), bz),
        (foot[0], 0.0, foot[2] - bz / 2 + 0.5 * grip_r),
    )
    shell = union(motor, grip, battery)
    density = mixed_density([(shell, p.uniform("density", 700.0, 1500.0)), (chuck, 7800.0)])
    return Shape.of(union(shell, chuck), density)


def spray_bottle(p: Params) -> Shape:
    """A trigger spray bottle: a turned body with a neck, a sprayer head on it reaching forward,
    a nozzle and a trigger under the head (a cleaner, a plant mister)."""
    height = p.uniform("height", 0.12, 0.24)
    radius = p.uniform("radius", 0.025, 0.05)
    neck_r = p.uniform("neck_radius", 0.011, 0.017)
    neck_h = p.uniform("neck_height", 0.015, 0.03)
    zs = np.linspace(0.0, height, 24)
    rs = radius_curve(p, "body_r", zs, 4, 0.75 * radius, radius)
    shoulder = zs > height - 1.5 * radius
    w = np.clip((zs - (height - 1.5 * radius)) / (1.5 * radius), 0.0, 1.0)
    rs = np.where(shoulder, rs * (1 - w) + neck_r * w, rs)
    zs = np.r_[zs, height + neck_h]
    rs = np.r_[rs, neck_r]
    rs[0] *= 0.9
    body = revolve(rs, zs)
    top = height + neck_h
    head_l = p.uniform("head_length", 0.05, 0.09)
    head_h = p.uniform("head_height", 0.03, 0.05)
    head_w = p.uniform("head_width", 0.024, 0.036)
    reach = head_l * p.uniform("head_reach", 0.2, 0.45)
    head = superellipsoid(head_l / 2, head_w / 2, head_h / 2, 0.4, 0.4).translate(
        (reach, 0.0, top + head_h / 2 - 0.004)
    )
    nose = reach + head_l / 2
    nozzle = rod(
        (nose - 0.005, 0.0, top + 0.6 * head_h), (nose + 0.012, 0.0, top + 0.6 * head_h), 0.006
    )
    trig_l = p.uniform("trigger_length", 0.025, 0.045)
    trigger = capsule(
        [(nose - 0.012, 0.0, top + 0.1 * head_h), (nose - 0.018, 0.0, top - trig_l)],
        p.uniform("trigger_radius", 0.004, 0.007),
    )
    shell = union(body, head, nozzle, trigger)
    # The body holds some liquid: an effective density between a full and a near-empty bottle.
    return Shape.of(shell, p.uniform("density", 300.0, 1000.0))


def tape_roll(p: Params) -> Shape:
    """A roll of tape, a ring, a bagel or a doughnut: a rounded rectangle revolved about the
    axis at a distance, so the middle is a through hole."""
    outer = p.uniform("outer_radius", 0.025, 0.1)
    wall = min(p.uniform("wall", 0.006, 0.04), outer - 0.01)
    height = p.uniform("height", 0.01, 0.06)
    corner = min(wall, height) * p.uniform("roundness", 0.05, 0.45)
    section = m3.CrossSection.square((wall - 2 * corner, height - 2 * corner)).translate(
        (outer - wall + corner, corner)
    )
    section = section.offset(corner, m3.JoinType.Round, 2.0, 16)
    solid = section.revolve(SEGMENTS)
    return Shape.of(solid, p.uniform("density", 300.0, 1300.0))
