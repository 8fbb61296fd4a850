"""What every procedural family is built from: named parameter draws and a solid-modelling kit.

Units are metres and kg/m^3. Solids are :class:`manifold3d.Manifold` until a family hands back
its :class:`Shape`, so every boolean, revolve and extrusion is watertight by construction; the
builder in :mod:`cgs.data.objects.procedural.build` still checks the final mesh.

A family is a function ``(p: Params) -> Shape``. It takes every random number from ``p`` under
a name and a range (``p.uniform("height", 0.1, 0.3)``), so a caller can pin any parameter
(``params={"height": 0.2}``), a pinned value outside its range raises a ``ValueError`` that
names it, and the drawn values are recorded with the object.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TypeAlias

import manifold3d as m3
import numpy as np
import trimesh
from scipy.interpolate import PchipInterpolator

__all__ = [
    "ALUMINIUM",
    "CARDBOARD",
    "CERAMIC",
    "FOAM",
    "GLASS",
    "PLASTIC",
    "RUBBER",
    "STEEL",
    "STONE",
    "WOOD",
    "Params",
    "Shape",
    "Solid",
    "box",
    "capsule",
    "cylinder",
    "difference",
    "extrude",
    "loop_handle",
    "mixed_density",
    "outline",
    "radius_curve",
    "revolve",
    "rod",
    "rotated",
    "sphere",
    "superellipsoid",
    "tapered_tube",
    "thick_polyline",
    "to_trimesh",
    "torus_arc",
    "union",
    "vessel",
]

Solid: TypeAlias = m3.Manifold
"""A watertight manifold solid (manifold3d)."""

Vec: TypeAlias = Sequence[float] | np.ndarray
"""A point or a direction, (3,) or (2,), metres."""

# Material densities, kg/m^3, as (low, high) ranges a family draws from.
CERAMIC = (1800.0, 2400.0)
GLASS = (2400.0, 2600.0)
PLASTIC = (900.0, 1250.0)
RUBBER = (1100.0, 1300.0)
WOOD = (450.0, 800.0)
ALUMINIUM = (2650.0, 2750.0)
STEEL = (7750.0, 7950.0)
STONE = (2200.0, 2700.0)
FOAM = (25.0, 80.0)
CARDBOARD = (80.0, 250.0)
"""A closed box of something (cereal, tissues): the effective density of a filled carton."""

SEGMENTS = 48
"""Facets around a revolved profile or a round part (keeps meshes well under 20k faces)."""


@dataclass
class Shape:
    """A family's result: the solid, its material and whether it is a walled (hollow) body.

    Attributes:
        mesh: the watertight surface, metres, in the family's own (uncentred) frame.
        density: kg/m^3 of the material; the mass is ``density * mesh.volume``, which for a
            hollow body (a cup, a pot) is the volume of its walls only.
        hollow: the solid is a shell around an empty inside (recorded, and used by pictures).
    """

    mesh: trimesh.Trimesh
    density: float
    hollow: bool = False

    @staticmethod
    def of(solid: Solid, density: float, hollow: bool = False) -> Shape:
        """The shape of a manifold solid."""
        return Shape(to_trimesh(solid), float(density), hollow)


@dataclass
class Params:
    """Named random parameters of one family, drawn from ``rng`` or pinned by ``overrides``.

    Every draw consumes the generator whether or not the value is pinned, so pinning one
    parameter leaves all the others as they were for the same seed.

    Args:
        family: family name, used in error messages.
        rng: the generator the values come from.
        overrides: name -> pinned value; each must lie in the range its draw declares.
        prefix: prepended to names (a part built by another family, e.g. ``"a."``).
    """

    family: str
    rng: np.random.Generator
    overrides: dict[str, float] = field(default_factory=dict)
    prefix: str = ""
    values: dict[str, float] = field(default_factory=dict)
    _used: set[str] = field(default_factory=set)

    def _pin(self, name: str, drawn: float, lo: float, hi: float) -> float:
        key = self.prefix + name
        if key in self.values:
            raise ValueError(f"{self.family}: parameter {key!r} is drawn twice (a family bug)")
        value = drawn
        if key in self.overrides:
            value = float(self.overrides[key])
            self._used.add(key)
            if not (np.isfinite(value) and lo <= value <= hi):
                raise ValueError(
                    f"{self.family}.{key}: expected a value in [{lo:g}, {hi:g}], got {value:g}"
                )
        self.values[key] = value
        return value

    def uniform(self, name: str, lo: float, hi: float) -> float:
        """A float drawn uniformly from ``[lo, hi]``."""
        return self._pin(name, float(self.rng.uniform(lo, hi)), lo, hi)

    def integer(self, name: str, lo: int, hi: int) -> int:
        """An integer drawn uniformly from ``lo..hi`` (both included)."""
        v = self._pin(name, float(self.rng.integers(lo, hi + 1)), lo, hi)
        if v != int(v):
            raise ValueError(f"{self.family}.{self.prefix}{name}: expected an integer, got {v:g}")
        return int(v)

    def sub(self, prefix: str, family: str | None = None) -> Params:
        """Parameters of a part built by another family, recorded under ``prefix``."""
        child = Params(family or self.family, self.rng, self.overrides, self.prefix + prefix)
        child.values, child._used = self.values, self._used
        return child

    def check_overrides(self) -> None:
        """Raise if an override names no parameter this family drew."""
        unknown = sorted(set(self.overrides) - self._used)
        if unknown:
            raise ValueError(
                f"{self.family}: unknown parameters {unknown}; this family draws {sorted(self.values)}"
            )


# --------------------------------------------------------------------------- solids


def mixed_density(parts: Sequence[tuple[Solid, float]]) -> float:
    """The mean density of solids (``(solid, kg/m^3)`` pairs) made of different materials.

    Overlaps count in every part; the parts of a tool or a chair barely overlap.
    """
    vols = np.array([s.volume() for s, _ in parts])
    dens = np.array([d for _, d in parts])
    return float((vols * dens).sum() / vols.sum())


def to_trimesh(solid: Solid) -> trimesh.Trimesh:
    """The surface of a manifold solid as a trimesh (vertices merged, metres)."""
    if solid.is_empty():
        raise ValueError("solid: expected a non-empty manifold, got an empty one")
    mesh = solid.to_mesh()
    return trimesh.Trimesh(
        np.asarray(mesh.vert_properties, float)[:, :3], np.asarray(mesh.tri_verts), process=True
    )


def union(*solids: Solid) -> Solid:
    """The boolean union of ``solids``."""
    return Solid.batch_boolean(list(solids), m3.OpType.Add)


def difference(body: Solid, *tools: Solid) -> Solid:
    """``body`` minus every one of ``tools``."""
    return Solid.batch_boolean([body, *tools], m3.OpType.Subtract)


def _frame(direction: np.ndarray) -> np.ndarray:
    """(3, 3) rotation whose third column is the unit ``direction`` (3,)."""
    z = np.asarray(direction, float)
    z = z / np.linalg.norm(z)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


def _placed(solid: Solid, rot: np.ndarray, pos: Vec) -> Solid:
    m = np.concatenate([rot, np.asarray(pos, float).reshape(3, 1)], axis=1)
    return solid.transform(m)


def box(size: Vec, centre: Vec = (0.0, 0.0, 0.0)) -> Solid:
    """An axis-aligned box of full ``size`` (3,) around ``centre`` (3,)."""
    return Solid.cube(tuple(float(s) for s in size), center=True).translate(tuple(centre))


def cylinder(radius: float, height: float, z0: float = 0.0, top_radius: float = -1.0) -> Solid:
    """A cylinder (a cone frustum with ``top_radius``) on the z axis from ``z0`` up."""
    return Solid.cylinder(height, radius, top_radius, SEGMENTS).translate((0.0, 0.0, z0))


def sphere(radius: float, centre: Vec = (0.0, 0.0, 0.0)) -> Solid:
    """A geodesic sphere."""
    return Solid.sphere(radius, SEGMENTS).translate(tuple(centre))


def rod(a: Vec, b: Vec, radius: float) -> Solid:
    """A cylinder of ``radius`` from point ``a`` (3,) to point ``b`` (3,)."""
    a_, b_ = np.asarray(a, float), np.asarray(b, float)
    length = float(np.linalg.norm(b_ - a_))
    return _placed(Solid.cylinder(length, radius, -1.0, 24), _frame(b_ - a_), a_)


def capsule(points: Sequence[Vec], radius: float) -> Solid:
    """Capsules of ``radius`` joining consecutive ``points`` (K, 3): a rounded bent tube."""
    return tapered_tube(points, [radius] * len(points))


def tapered_tube(points: Sequence[Vec], radii: Sequence[float]) -> Solid:
    """Balls of ``radii`` (K,) at ``points`` (K, 3), each joined to the next by their hull: a
    bent tube whose thickness changes along it (a banana, a carrot, a tail)."""
    balls = [sphere(float(r), p) for p, r in zip(points, radii, strict=True)]
    if len(balls) == 1:
        return balls[0]
    return union(*(Solid.batch_hull([u, v]) for u, v in itertools.pairwise(balls)))


def torus_arc(big: float, tube: float, degrees: float = 360.0) -> Solid:
    """A torus about z through the origin, or an arc of it ``degrees`` long from +x towards +y."""
    return m3.CrossSection.circle(tube, 24).translate((big, 0.0)).revolve(SEGMENTS, degrees)


def loop_handle(span: float, tube: float) -> Solid:
    """A half ring of diameter ``span`` bulging towards +x, its two ends on the z axis."""
    return torus_arc(span / 2, tube, 180.0).rotate((90.0, 90.0, 0.0))


def revolve(radii: np.ndarray, heights: np.ndarray) -> Solid:
    """The solid of revolution of the radius curve ``radii`` (K,) at ``heights`` (K,), about z.

    Both ends are closed by discs on the axis.
    """
    r, z = np.asarray(radii, float), np.asarray(heights, float)
    if r.shape != z.shape or r.ndim != 1 or len(r) < 2 or (r <= 0).any():
        raise ValueError(f"radii: expected (K >= 2,) positive radii matching heights, got {r}")
    pts = np.concatenate([[[0.0, z[0]]], np.c_[r, z], [[0.0, z[-1]]]])
    return m3.CrossSection([pts]).revolve(SEGMENTS)


def vessel(radii: np.ndarray, heights: np.ndarray, wall: float, base: float) -> Solid:
    """A walled body open at the top: the revolved radius curve with its inside removed.

    The inside is the outer profile inset by ``wall`` along the normal (so a flaring bowl's
    wall is as thick as an upright cup's), floored ``base`` above the bottom.

    Args:
        radii: (K,) outer radii, metres, at ``heights`` (K,) increasing from 0.
        wall: wall thickness, metres.
        base: bottom thickness, metres (at least ``wall``).
    """
    r, z = np.asarray(radii, float), np.asarray(heights, float)
    if r.shape != z.shape or r.ndim != 1 or len(r) < 2 or (r <= wall).any():
        raise ValueError(f"radii: expected (K,) radii above the wall {wall}, got {r}")
    # Mirrored about the axis, so the inset does not also pull away from the axis.
    outer = np.concatenate([np.c_[r, z], np.c_[-r, z][::-1]])
    top = z[-1] + 10 * (z[-1] - z[0])
    ext = np.concatenate([np.c_[r, z], [[r[-1], top], [-r[-1], top]], np.c_[-r, z][::-1]])
    inside = m3.CrossSection([ext]).offset(-wall, m3.JoinType.Round, 2.0, 32)
    above = m3.CrossSection.square((4 * r.max(), 2 * top)).translate((-2 * r.max(), base))
    return (m3.CrossSection([outer]) - (inside ^ above)).revolve(SEGMENTS)


def radius_curve(
    p: Params, name: str, heights: np.ndarray, knots: int, lo: float, hi: float
) -> np.ndarray:
    """A random smooth radius curve: ``knots`` radii drawn in ``[lo, hi]``, PCHIP-interpolated.

    PCHIP never overshoots its knots, so the curve stays within ``[lo, hi]``.

    Returns:
        (K,) radii at ``heights`` (K,), which span the knots' height range.
    """
    zk = np.linspace(heights[0], heights[-1], knots)
    rk = [p.uniform(f"{name}{k}", lo, hi) for k in range(knots)]
    return np.asarray(PchipInterpolator(zk, rk)(heights), float)


def superellipsoid(a: float, b: float, c: float, e1: float, e2: float) -> Solid:
    """A superellipsoid of half axes ``a, b, c`` and exponents ``e1`` (vertical), ``e2``.

    Built by mapping each vertex of a geodesic sphere through the parametric form (a
    homeomorphism of the sphere, so the result never folds over itself); exponents near 0
    give boxes, 1 ellipsoids, 2 octahedra.
    """

    def warp(v: np.ndarray) -> np.ndarray:
        u = v / np.linalg.norm(v, axis=1, keepdims=True)
        ce = np.sqrt(u[:, 0] ** 2 + u[:, 1] ** 2)
        se = u[:, 2]
        safe = np.where(ce > 1e-12, ce, 1.0)
        cw, sw = np.where(ce > 1e-12, u[:, 0] / safe, 1.0), np.where(ce > 1e-12, u[:, 1] / safe, 0)

        def s(t: np.ndarray, e: float) -> np.ndarray:
            return np.sign(t) * np.abs(t) ** e

        h = s(ce, e1)
        return np.stack([a * h * s(cw, e2), b * h * s(sw, e2), c * s(se, e1)], axis=1)

    return Solid.sphere(1.0, 96).warp_batch(warp)


def outline(p: Params, name: str, radius: float, lobes: int, roughness: float) -> np.ndarray:
    """A random star-shaped closed outline: a circle with ``lobes`` random Fourier wobbles.

    Args:
        radius: mean radius, metres.
        lobes: highest harmonic.
        roughness: amplitude of the wobbles relative to ``radius`` (below 0.5 keeps it simple).

    Returns:
        (N, 2) counter-clockwise outline points.
    """
    t = np.linspace(0, 2 * np.pi, 96, endpoint=False)
    rr = np.ones_like(t)
    for k in range(1, lobes + 1):
        amp = p.uniform(f"{name}_amp{k}", 0.0, roughness / k)
        phase = p.uniform(f"{name}_phase{k}", 0.0, 2 * np.pi)
        rr += amp * np.cos(k * t + phase)
    rr = np.maximum(rr, 0.3) * radius
    return np.c_[rr * np.cos(t), rr * np.sin(t)]


def extrude(polygons: m3.CrossSection | np.ndarray, height: float, z0: float = 0.0) -> Solid:
    """A cross-section (or one (N, 2) outline) extruded along z from ``z0`` by ``height``."""
    cs = polygons if isinstance(polygons, m3.CrossSection) else m3.CrossSection([polygons])
    return cs.extrude(height).translate((0.0, 0.0, z0))


def thick_polyline(points: np.ndarray, thickness: float) -> m3.CrossSection:
    """A 2-D strip of ``thickness`` around the open polyline ``points`` (N, 2): a bent sheet."""
    pts = np.asarray(points, float)
    strips = []
    for a, b in itertools.pairwise(pts):
        d = (b - a) / np.linalg.norm(b - a)
        n = np.array([-d[1], d[0]]) * thickness / 2
        strips.append(m3.CrossSection([np.array([a - n, b - n, b + n, a + n])]))
    joints = [m3.CrossSection.circle(thickness / 2, 16).translate(tuple(q)) for q in pts[1:-1]]
    return m3.CrossSection.batch_boolean(strips + joints, m3.OpType.Add)


def rotated(solid: Solid, degrees: Vec) -> Solid:
    """``solid`` rotated by x, y, z Euler angles in degrees (about the origin)."""
    return solid.rotate(tuple(float(d) for d in degrees))
