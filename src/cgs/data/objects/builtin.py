"""Procedural household-like objects made of primitives: the project's own, seeded object set.

Every family draws its parameters from a numpy Generator and returns a list of
:class:`~cgs.data.objects.parts.Part`; the mesh is the watertight union of the parts, so the
renderer and the simulator see the same solid. Sizes are chosen so the Panda (80 mm opening,
54 mm fingers) can grasp every object somewhere: each has a part, rim, handle or side at most
about 70 mm across.

Object ``i`` of a set with seed ``s`` is family ``families[i % len(families)]`` drawn from
``SeedSequence([s, i])``, so it can be rebuilt alone, on any machine.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np

from cgs.data.objects.base import ObjectAsset, ObjectLoadError, ObjectSet
from cgs.data.objects.parts import Part, parts_to_mesh, quat_from_z
from cgs.geometry import matrix_to_quaternion

__all__ = ["FAMILIES", "BuiltinObjectSet", "make_builtin"]

Family = Callable[[np.random.Generator], list[Part]]


def _u(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(rng.uniform(lo, hi))


def _vec3(v: np.ndarray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def _z_quat(angle: float) -> tuple[float, float, float, float]:
    return (float(np.cos(angle / 2)), 0.0, 0.0, float(np.sin(angle / 2)))


def _box(rng: np.random.Generator) -> list[Part]:
    # One side narrow enough for the gripper, the others free (a cereal box, a brick, a book).
    narrow = _u(rng, 0.015, 0.07)
    a, b = _u(rng, 0.03, 0.16), _u(rng, 0.03, 0.2)
    return [Part("box", (narrow / 2, a / 2, b / 2))]


def _cylinder(rng: np.random.Generator) -> list[Part]:
    return [Part("cylinder", (_u(rng, 0.012, 0.037), _u(rng, 0.025, 0.1)))]


def _sphere(rng: np.random.Generator) -> list[Part]:
    return [Part("sphere", (_u(rng, 0.02, 0.037),))]


def _capsule(rng: np.random.Generator) -> list[Part]:
    return [Part("capsule", (_u(rng, 0.012, 0.035), _u(rng, 0.02, 0.08)))]


def _cone(rng: np.random.Generator) -> list[Part]:
    # A stepped cone (frustum stack): convex enough, exact in primitives.
    steps = int(rng.integers(5, 9))
    r0, r1 = _u(rng, 0.028, 0.045), _u(rng, 0.006, 0.015)
    h = _u(rng, 0.06, 0.16)
    dz = h / steps
    return [
        Part(
            "cylinder",
            (r0 + (r1 - r0) * k / (steps - 1), dz / 2 + 1e-4),
            (0.0, 0.0, dz * (k + 0.5)),
        )
        for k in range(steps)
    ]


def _bottle(rng: np.random.Generator) -> list[Part]:
    r = _u(rng, 0.022, 0.037)
    body = _u(rng, 0.07, 0.16)
    neck_r = _u(rng, 0.009, 0.015)
    neck = _u(rng, 0.02, 0.05)
    cap_r = neck_r + _u(rng, 0.002, 0.005)
    cap = _u(rng, 0.01, 0.02)
    parts = [Part("cylinder", (r, body / 2), (0.0, 0.0, body / 2))]
    z = body
    shoulder = 3
    for k in range(shoulder):  # shoulder: shrinking discs from the body to the neck
        rk = r + (neck_r - r) * (k + 1) / (shoulder + 1)
        parts.append(Part("cylinder", (rk, 0.006), (0.0, 0.0, z + 0.006)))
        z += 0.01
    parts.append(Part("cylinder", (neck_r, neck / 2 + 0.002), (0.0, 0.0, z + neck / 2)))
    z += neck
    parts.append(Part("cylinder", (cap_r, cap / 2), (0.0, 0.0, z + cap / 2)))
    return parts


def _ring_of_boxes(
    radius: float, thickness: float, height: float, z0: float, n: int, tilt: float = 0.0
) -> list[Part]:
    """A wall of ``n`` boxes around z (tilted outward by ``tilt`` rad: a bowl's flank)."""
    parts = []
    # Sized for the widest (top) circle, with overlap, so the union is closed all the way up.
    seg = 2 * np.pi * (radius + np.sin(tilt) * height + thickness) / n * 1.15
    for k in range(n):
        a = 2 * np.pi * k / n
        radial = np.array([np.cos(a), np.sin(a), 0.0])
        up = np.array([0.0, 0.0, 1.0])
        axis_z = np.cos(tilt) * up + np.sin(tilt) * radial  # the box's local z, up the wall
        centre = radial * (radius + np.sin(tilt) * height / 2) + up * (
            z0 + np.cos(tilt) * height / 2
        )
        # Local frame: x radial-ish (thickness), y tangential (segment), z up the wall.
        x = np.cross(np.cross(axis_z, radial), axis_z)
        x /= np.linalg.norm(x)
        y = np.cross(axis_z, x)
        rot = np.stack([x, y, axis_z], axis=1)
        q = np.asarray(matrix_to_quaternion(rot))
        parts.append(
            Part(
                "box",
                (thickness / 2, seg / 2, height / 2),
                (float(centre[0]), float(centre[1]), float(centre[2])),
                (float(q[0]), float(q[1]), float(q[2]), float(q[3])),
            )
        )
    return parts


def _capsule_chain(points: list[np.ndarray], radius: float) -> list[Part]:
    """Capsules of ``radius`` joining consecutive ``points`` (3,) into a bent tube."""
    return [
        Part(
            "capsule",
            (radius, float(np.linalg.norm(b - a)) / 2),
            _vec3((a + b) / 2),
            quat_from_z(b - a),
        )
        for a, b in itertools.pairwise(points)
    ]


def _mug(rng: np.random.Generator) -> list[Part]:
    r = _u(rng, 0.03, 0.042)
    h = _u(rng, 0.07, 0.11)
    wall = _u(rng, 0.004, 0.007)
    parts = [Part("cylinder", (r, 0.004), (0.0, 0.0, 0.004))]
    parts += _ring_of_boxes(r - wall / 2, wall, h, 0.0, n=16)
    # Handle: a half ring of capsules on +x.
    hr = _u(rng, 0.018, 0.03)
    tr = _u(rng, 0.004, 0.007)
    zc = h / 2
    n = 5
    pts = [
        np.array([r - 0.002 + hr * np.sin(np.pi * k / n), 0.0, zc + hr * np.cos(np.pi * k / n)])
        for k in range(n + 1)
    ]
    return parts + _capsule_chain(pts, tr)


def _bowl(rng: np.random.Generator) -> list[Part]:
    r = _u(rng, 0.035, 0.07)
    h = _u(rng, 0.03, 0.06)
    wall = _u(rng, 0.004, 0.008)
    base = r * _u(rng, 0.5, 0.7)
    parts = [Part("cylinder", (base, 0.004), (0.0, 0.0, 0.004))]
    tilt = float(np.arctan2(r - base, h))
    parts += _ring_of_boxes(base - wall / 2, wall, h / np.cos(tilt), 0.0, n=20, tilt=tilt)
    return parts


def _torus(rng: np.random.Generator) -> list[Part]:
    big = _u(rng, 0.03, 0.06)
    tube = _u(rng, 0.006, 0.015)
    n = 12
    ring = [big * np.array([np.cos(a), np.sin(a), 0.0]) for a in 2 * np.pi * np.arange(n + 1) / n]
    return _capsule_chain(ring, tube)


def _l_shape(rng: np.random.Generator) -> list[Part]:
    t = _u(rng, 0.015, 0.04)
    w = _u(rng, 0.02, 0.06)
    a, b = _u(rng, 0.06, 0.15), _u(rng, 0.05, 0.12)
    return [
        Part("box", (a / 2, w / 2, t / 2), (a / 2, 0.0, t / 2)),
        Part("box", (t / 2, w / 2, b / 2), (t / 2, 0.0, b / 2)),
    ]


def _t_shape(rng: np.random.Generator) -> list[Part]:
    t = _u(rng, 0.015, 0.04)
    w = _u(rng, 0.02, 0.06)
    a, b = _u(rng, 0.06, 0.15), _u(rng, 0.05, 0.12)
    return [
        Part("box", (a / 2, w / 2, t / 2), (0.0, 0.0, b + t / 2)),
        Part("box", (t / 2, w / 2, b / 2 + t / 4), (0.0, 0.0, b / 2 + t / 4)),
    ]


def _hammer(rng: np.random.Generator) -> list[Part]:
    # A composite: cylindrical handle with a box head across its end (a hammer, a mallet).
    hr = _u(rng, 0.01, 0.018)
    hl = _u(rng, 0.08, 0.16)
    head = (_u(rng, 0.04, 0.1), _u(rng, 0.02, 0.04), _u(rng, 0.02, 0.04))
    return [
        Part("cylinder", (hr, hl / 2), (0.0, 0.0, hl / 2)),
        Part("box", (head[0] / 2, head[1] / 2, head[2] / 2), (0.0, 0.0, hl + head[2] / 2 - 0.003)),
    ]


def _dumbbell(rng: np.random.Generator) -> list[Part]:
    rb = _u(rng, 0.02, 0.035)
    bar_r = _u(rng, 0.008, 0.015)
    bar = _u(rng, 0.05, 0.1)
    return [
        Part("cylinder", (bar_r, bar / 2 + rb / 2)),
        Part("sphere", (rb,), (0.0, 0.0, bar / 2 + rb * 0.8)),
        Part("sphere", (rb,), (0.0, 0.0, -bar / 2 - rb * 0.8)),
    ]


def _spray_can(rng: np.random.Generator) -> list[Part]:
    # A can with a rounded top and a nozzle: cylinder + hemisphere-ish sphere + small box.
    r = _u(rng, 0.02, 0.033)
    h = _u(rng, 0.08, 0.16)
    return [
        Part("cylinder", (r, h / 2), (0.0, 0.0, h / 2)),
        Part("sphere", (r * 0.95,), (0.0, 0.0, h - r * 0.3)),
        Part("box", (0.006, 0.008, 0.006), (r * 0.3, 0.0, h + r * 0.6)),
    ]


FAMILIES: dict[str, Family] = {
    "box": _box,
    "cylinder": _cylinder,
    "sphere": _sphere,
    "capsule": _capsule,
    "cone": _cone,
    "bottle": _bottle,
    "mug": _mug,
    "bowl": _bowl,
    "torus": _torus,
    "l_shape": _l_shape,
    "t_shape": _t_shape,
    "hammer": _hammer,
    "dumbbell": _dumbbell,
    "spray_can": _spray_can,
}
"""Family name -> parameter sampler returning primitives (in their own, uncentred frame)."""


def make_builtin(
    family: str, seed: int | np.random.SeedSequence, name: str | None = None
) -> ObjectAsset:
    """Build one builtin object.

    Args:
        family: a key of :data:`FAMILIES`.
        seed: seed or SeedSequence of its parameters.
        name: object name (default ``"{family}"``).

    Returns:
        The asset, centred so that its bounding-box centre is the object-frame origin.
    """
    if family not in FAMILIES:
        raise ValueError(f"family: unknown builtin family {family!r}; known: {sorted(FAMILIES)}")
    rng = np.random.default_rng(seed)
    parts = FAMILIES[family](rng)
    mesh = parts_to_mesh(parts)
    centre = mesh.bounds.mean(axis=0)
    parts = [p.shifted(-centre) for p in parts]
    mesh.apply_translation(-centre)
    name = name or family
    if not mesh.is_watertight:
        raise ObjectLoadError(name, "the union of the primitives is not watertight")
    return ObjectAsset(name=name, source="builtin", mesh=mesh, parts=parts, meta={"family": family})


class BuiltinObjectSet(ObjectSet):
    """``count`` builtin objects cycling through ``families``.

    Args:
        count: number of objects.
        seed: master seed.
        families: family names (empty: all of :data:`FAMILIES`, in their order).
        density: kg/m^3.
        friction: sliding friction.
    """

    kind = "builtin"

    def __init__(
        self,
        count: int,
        seed: int = 0,
        families: list[str] | None = None,
        density: float = 150.0,
        friction: float = 1.0,
    ) -> None:
        fams = list(families) if families else list(FAMILIES)
        bad = [f for f in fams if f not in FAMILIES]
        if bad:
            raise ValueError(f"objects.families: unknown {bad}; known: {sorted(FAMILIES)}")
        self.count, self.seed, self.families = count, seed, fams
        self.density, self.friction = density, friction

    def names(self) -> list[str]:
        return [f"{self.families[i % len(self.families)]}_{i:05d}" for i in range(self.count)]

    def load(self, index: int) -> ObjectAsset:
        if not 0 <= index < self.count:
            raise IndexError(f"index: expected 0 <= index < {self.count}, got {index}")
        family = self.families[index % len(self.families)]
        asset = make_builtin(
            family, np.random.SeedSequence([self.seed, index]), self.names()[index]
        )
        asset.density, asset.friction = self.density, self.friction
        return asset
