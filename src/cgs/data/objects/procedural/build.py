"""Building checked procedural objects, and the ``procedural`` object set.

Object ``i`` of a set with seed ``s`` is drawn from ``SeedSequence([s, i, attempt])``: attempt 0
first; a result that fails :func:`shape_problem` (not watertight, no volume, out of the size,
face or mass range) is logged and redrawn with the next attempt, so no broken mesh is ever
handed on, and any object can be rebuilt alone on any machine.
"""

from __future__ import annotations

import logging
from typing import Any

import numpy as np
import trimesh

from cgs.data.objects.base import ObjectAsset, ObjectLoadError, ObjectSet
from cgs.data.objects.procedural.core import Params, Shape
from cgs.data.objects.procedural.registry import FAMILIES

__all__ = [
    "EXTENT_RANGE_M",
    "MASS_RANGE_KG",
    "MAX_ATTEMPTS",
    "MAX_FACES",
    "ORDERS",
    "ProceduralObjectSet",
    "build_shape",
    "make_procedural",
    "shape_problem",
]

log = logging.getLogger(__name__)

EXTENT_RANGE_M = (0.03, 0.40)
"""Allowed largest bounding-box extent, metres (household sizes)."""

MIN_THICKNESS_M = 0.001
"""Allowed smallest bounding-box extent, metres (sheets are thin, never flat)."""

MAX_FACES = 20_000
"""Most triangles per mesh, so the simulator's convex decomposition stays fast."""

MASS_RANGE_KG = (0.002, 4.0)
"""Allowed mass: what a two-finger gripper can be asked to lift."""

MAX_ATTEMPTS = 8
"""Redraws of one object before it is given up (reported as an :class:`ObjectLoadError`)."""

ORDERS = ("cycle", "random")
"""How an object set assigns families to indices."""


def build_shape(
    family: str, rng: np.random.Generator, params: dict[str, float] | None = None
) -> tuple[Shape, dict[str, float]]:
    """Run one family once, unchecked.

    Args:
        family: a key of :data:`~cgs.data.objects.procedural.registry.FAMILIES`.
        rng: where the unpinned parameters come from.
        params: pinned parameters (name -> value), each within its family's range.

    Returns:
        The shape (its own frame, uncentred) and every parameter value it used.

    Raises:
        ValueError: an unknown family, an unknown parameter or a pinned value out of range.
    """
    if family not in FAMILIES:
        raise ValueError(f"family: unknown procedural family {family!r}; known: {list(FAMILIES)}")
    p = Params(family, rng, dict(params or {}))
    shape = FAMILIES[family](p)
    p.check_overrides()
    return shape, dict(p.values)


def shape_problem(shape: Shape) -> str | None:
    """Why a shape cannot be used, or None when it passes every check."""
    mesh = shape.mesh
    if not (mesh.is_watertight and mesh.is_volume):
        return "the mesh is not a watertight volume"
    if not mesh.volume > 0:
        return f"the mesh has no volume ({mesh.volume:.3g} m^3)"
    ext = mesh.extents
    lo, hi = EXTENT_RANGE_M
    if not lo <= float(ext.max()) <= hi:
        return f"largest extent {float(ext.max()):.3f} m outside [{lo}, {hi}] m"
    if float(ext.min()) < MIN_THICKNESS_M:
        return f"smallest extent {float(ext.min()):.4f} m below {MIN_THICKNESS_M} m"
    if len(mesh.faces) > MAX_FACES:
        return f"{len(mesh.faces)} faces, more than {MAX_FACES}"
    mass = shape.density * float(mesh.volume)
    if not MASS_RANGE_KG[0] <= mass <= MASS_RANGE_KG[1]:
        return f"mass {mass:.3g} kg outside {list(MASS_RANGE_KG)} kg"
    return None


def make_procedural(
    family: str,
    seed: int | list[int],
    name: str | None = None,
    params: dict[str, float] | None = None,
    density: float = 0.0,
    friction: float = 1.0,
) -> ObjectAsset:
    """Build one checked procedural object, centred on its bounding box.

    Args:
        family: a key of :data:`~cgs.data.objects.procedural.registry.FAMILIES`.
        seed: an int or a list of ints; attempt ``k`` draws from ``SeedSequence([*seed, k])``.
        name: object name (default ``family``).
        params: pinned parameters (see :func:`build_shape`).
        density: kg/m^3 for every object; 0 uses the family's material (drawn per object).
        friction: sliding friction for the simulator.

    Returns:
        The asset; ``mass`` is density times the mesh volume (a hollow body's walls only), and
        ``meta`` records the family, the parameters, the attempt and whether it is hollow.

    Raises:
        ValueError: bad family, parameters or density (not retried: every seed would fail).
        ObjectLoadError: no attempt of :data:`MAX_ATTEMPTS` passed :func:`shape_problem`.
    """
    if not density >= 0:
        raise ValueError(f"density: expected >= 0 (0: the family's material), got {density}")
    name = name or family
    entropy = [int(seed)] if isinstance(seed, int | np.integer) else [int(s) for s in seed]
    reasons = []
    for attempt in range(MAX_ATTEMPTS):
        rng = np.random.default_rng(np.random.SeedSequence([*entropy, attempt]))
        shape, values = build_shape(family, rng, params)
        if density:
            shape = Shape(shape.mesh, density, shape.hollow)
        problem = shape_problem(shape)
        if problem is None:
            break
        reasons.append(problem)
        log.warning("%s: attempt %d rejected (%s); drawing the next seed", name, attempt, problem)
    else:
        raise ObjectLoadError(name, f"{MAX_ATTEMPTS} attempts failed the checks: {reasons}")
    mesh: trimesh.Trimesh = shape.mesh
    mesh.apply_translation(-mesh.bounds.mean(axis=0))
    meta: dict[str, Any] = {
        "family": family,
        "hollow": shape.hollow,
        "attempt": attempt,
        "params": {k: float(v) for k, v in values.items()},
    }
    return ObjectAsset(
        name=name,
        source="procedural",
        mesh=mesh,
        density=shape.density,
        friction=friction,
        mass=shape.density * float(mesh.volume),
        meta=meta,
    )


class ProceduralObjectSet(ObjectSet):
    """``count`` procedural objects drawn from ``families``.

    Args:
        count: number of objects.
        seed: master seed; object ``i`` comes from ``SeedSequence([seed, i, attempt])``.
        families: family names (empty: all of them, in registry order).
        order: "cycle" gives object ``i`` family ``families[i % len(families)]``; "random"
            draws it from ``SeedSequence([seed, i])`` (the same on every machine).
        density: kg/m^3 for every object; 0 uses each family's material.
        friction: sliding friction.
    """

    kind = "procedural"

    def __init__(
        self,
        count: int,
        seed: int = 0,
        families: list[str] | None = None,
        order: str = "cycle",
        density: float = 0.0,
        friction: float = 1.0,
    ) -> None:
        fams = list(families) if families else list(FAMILIES)
        bad = [f for f in fams if f not in FAMILIES]
        if bad:
            raise ValueError(f"objects.families: unknown {bad}; known: {list(FAMILIES)}")
        if order not in ORDERS:
            raise ValueError(f"objects.order: expected one of {list(ORDERS)}, got {order!r}")
        if not count > 0:
            raise ValueError(f"objects.count: expected > 0, got {count}")
        if not density >= 0:
            raise ValueError(f"objects.density: expected >= 0, got {density}")
        self.count, self.seed, self.families, self.order = count, seed, fams, order
        self.density, self.friction = density, friction

    def family_of(self, index: int) -> str:
        """The family of object ``index``."""
        if self.order == "cycle":
            return self.families[index % len(self.families)]
        state = np.random.SeedSequence([self.seed, index]).generate_state(1)[0]
        return self.families[int(state) % len(self.families)]

    def names(self) -> list[str]:
        return [f"{self.family_of(i)}_{i:05d}" for i in range(self.count)]

    def load(self, index: int) -> ObjectAsset:
        if not 0 <= index < self.count:
            raise IndexError(f"index: expected 0 <= index < {self.count}, got {index}")
        return make_procedural(
            self.family_of(index),
            [self.seed, index],
            f"{self.family_of(index)}_{index:05d}",
            density=self.density,
            friction=self.friction,
        )
