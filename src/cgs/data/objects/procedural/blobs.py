"""Organic blobs: noise-displaced spheres, metaballs and pebbles (solid)."""

from __future__ import annotations

import numpy as np

from cgs.data.objects.procedural.core import STONE, Params, Shape, Solid

__all__ = ["blob", "bumpy", "metaballs", "pebble"]


def bumpy(
    p: Params, radius: float, axes: tuple[float, float, float], bumps: int, amp: float
) -> Solid:
    """A sphere pushed in and out along its radii by ``bumps`` smooth random bumps.

    Each vertex moves along its own direction only and stays at a positive radius, so the
    surface cannot fold over itself: the result is as watertight as the sphere it came from.
    """
    dirs, amps, widths = [], [], []
    for k in range(bumps):
        d = np.array([p.uniform(f"bump{k}_{c}", -1.0, 1.0) for c in "xyz"]) + 1e-9
        dirs.append(d / np.linalg.norm(d))
        amps.append(p.uniform(f"bump{k}_height", -amp, amp))
        widths.append(p.uniform(f"bump{k}_sharpness", 2.0, 8.0))
    dirs_a, amps_a, widths_a = np.array(dirs), np.array(amps), np.array(widths)

    def warp(v: np.ndarray) -> np.ndarray:
        u = v / np.linalg.norm(v, axis=1, keepdims=True)
        field = np.exp(widths_a[None] * (u @ dirs_a.T - 1.0)) @ amps_a
        r = radius * np.maximum(1.0 + field, 0.35)
        return u * r[:, None] * np.asarray(axes)[None]

    return Solid.sphere(1.0, 72).warp_batch(warp)


def blob(p: Params) -> Shape:
    """A potato, a gourd or a sponge: a noise-displaced sphere."""
    r = p.uniform("radius", 0.025, 0.12)
    axes = (1.0, p.uniform("y_ratio", 0.6, 1.0), p.uniform("z_ratio", 0.6, 1.3))
    solid = bumpy(p, r, axes, p.integer("bumps", 3, 10), p.uniform("amplitude", 0.1, 0.45))
    return Shape.of(solid, p.uniform("density", 300.0, 1000.0))


def pebble(p: Params) -> Shape:
    """A river stone: a flattened ellipsoid with shallow bumps, of rock."""
    r = p.uniform("radius", 0.02, 0.07)
    axes = (1.0, p.uniform("y_ratio", 0.55, 0.95), p.uniform("z_ratio", 0.3, 0.6))
    solid = bumpy(p, r, axes, p.integer("bumps", 2, 6), p.uniform("amplitude", 0.03, 0.15))
    return Shape.of(solid, p.uniform("density", *STONE))


def metaballs(p: Params) -> Shape:
    """Soft balls melted together (a snowman, a bone, a cloud): an implicit surface.

    Each ball is placed touching one drawn before it, so the blend is one body; the surface is
    the level set of the summed Wyvill falloffs, meshed by manifold3d's marching tetrahedra.
    """
    n = p.integer("balls", 2, 5)
    centres = [np.zeros(3)]
    radii = [p.uniform("ball0_radius", 0.02, 0.07)]
    for k in range(1, n):
        rk = p.uniform(f"ball{k}_radius", 0.015, 0.06)
        parent = p.integer(f"ball{k}_parent", 0, k - 1)
        d = np.array([p.uniform(f"ball{k}_{c}", -1.0, 1.0) for c in "xyz"]) + 1e-9
        dist = p.uniform(f"ball{k}_distance", 0.5, 0.95) * (radii[parent] + rk)
        centres.append(centres[parent] + d / np.linalg.norm(d) * dist)
        radii.append(rk)
    c, r = np.array(centres), np.array(radii) * 1.6  # falloff support; the 0.3 level sits inside
    lo, hi = (c - r[:, None]).min(0), (c + r[:, None]).max(0)
    cx, cy, cz = (
        (float(v) for v in c[:, 0]),
        (float(v) for v in c[:, 1]),
        (float(v) for v in c[:, 2]),
    )
    balls = list(zip(list(cx), list(cy), list(cz), [float(x) ** 2 for x in r], strict=True))

    def field(x: float, y: float, z: float) -> float:
        total = 0.0
        for bx, by, bz, r2 in balls:
            q = ((x - bx) ** 2 + (y - by) ** 2 + (z - bz) ** 2) / r2
            if q < 1.0:
                total += (1.0 - q) ** 3
        return total - 0.3

    edge = float((hi - lo).max()) / 28
    solid = Solid.level_set(field, [*lo.tolist(), *hi.tolist()], edge)
    return Shape.of(solid, p.uniform("density", 200.0, 900.0))
