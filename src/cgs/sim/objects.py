"""Objects for the shake test: primitives or convex decompositions of meshes, with mass properties.

All geometry is in the object frame, metres. A mesh is split into convex hulls by CoACD once;
the hulls are cached on disk under a key made of the mesh's bytes and the decomposition options,
so the same mesh is never decomposed twice. CoACD runs in a child process with a time limit
(:mod:`cgs.sim.decompose`): a crash or a time-out falls back to the next method, and a mesh that
cannot be simulated is refused with a :class:`MeshRefusedError` that names it and says why.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cgs.sim import decompose as _native

__all__ = [
    "COACD_DEFAULTS",
    "MESH_DECOMPOSITION",
    "PRIMITIVE_KINDS",
    "Decomposition",
    "MeshRefusedError",
    "Primitive",
    "SimObject",
    "convex_decomposition",
    "decompose_mesh",
    "default_cache_dir",
    "primitive_mesh",
]

log = logging.getLogger(__name__)

PRIMITIVE_KINDS = {"box": 3, "cylinder": 2, "sphere": 1, "capsule": 2}
"""Primitive kinds and the length of their MuJoCo ``size``."""

MAX_EXTENT_M = 2.0
"""Objects larger than this along any axis are rejected (likely a unit error: mm instead of m)."""

MIN_EXTENT_M = 0.005
"""Mesh objects smaller than this along every axis are refused: the pads sink up to 5 mm into an
object at the grip force (``SimConfig.pad_penetration``), so such an object can be squeezed
through; and at the default 150 kg/m^3 a 5 mm cube weighs 0.02 g, under :data:`MASS_RANGE_KG`."""

MIN_PART_SIZE_M = 2.5e-4
"""Smallest primitive half size (0.5 mm parts): thinner ones are a unit error or degenerate."""

MASS_RANGE_KG = (1e-4, 20.0)
"""Masses a Panda shake test makes sense for (0.1 g to 20 kg; the Panda's payload is 3 kg)."""

FRICTION_RANGE = (1e-3, 3.0)
"""Sliding friction coefficients accepted (rubber on rubber is about 1-2)."""

CACHE_VERSION = 1

MESH_DECOMPOSITION = "coacd; remeshing only where the unremeshed hulls do not fit"
"""How mesh objects become hulls; part of the hash of a store whose meshes the simulator labels
(``cgs.data.pipeline.config_hash``), so stores labelled on an earlier decomposition are not
taken for current ones."""

COACD_DEFAULTS: dict[str, Any] = {
    "threshold": 0.05,
    "max_convex_hull": 24,
    "preprocess_resolution": 40,
    "resolution": 1000,
    "decimate": True,
    "max_ch_vertex": 48,
    "seed": 0,
}
"""CoACD options of :func:`decompose_mesh` (the mug: 24 hulls of <= 48 vertices in about 1 min)."""


class MeshRefusedError(ValueError):
    """A mesh the shake test cannot simulate (empty, flat, degenerate, NaN, absurdly sized, or
    no decomposition method gave hulls). ``name``, ``source`` (its file, or "") and ``reason``
    are kept for reports; the message holds all three."""

    def __init__(self, name: str, reason: str, source: str | Path | None = None) -> None:
        where = f"{name!r} ({source})" if source else repr(name)
        super().__init__(f"SimObject.from_mesh({where}): {reason}")
        self.name = name
        self.source = str(source) if source else ""
        self.reason = reason


def default_cache_dir() -> Path:
    """``~/.cache/cgs/coacd``: where decompositions are kept unless told otherwise."""
    return Path.home() / ".cache" / "cgs" / "coacd"


@dataclass(frozen=True)
class Primitive:
    """A MuJoCo primitive in the object frame.

    Attributes:
        kind: ``box``, ``cylinder``, ``sphere`` or ``capsule``.
        size: MuJoCo size: box (3,) half extents; cylinder/capsule (radius, half_length) with the
            axis along local z; sphere (radius,). Metres.
        pos: (3,) center, metres.
        quat: (4,) orientation, wxyz.
    """

    kind: str
    size: tuple[float, ...]
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if self.kind not in PRIMITIVE_KINDS:
            raise ValueError(
                f"Primitive.kind: expected one of {sorted(PRIMITIVE_KINDS)}, got {self.kind!r}"
            )
        size = np.asarray(self.size, float).reshape(-1)
        n = PRIMITIVE_KINDS[self.kind]
        if size.shape != (n,) or not np.all(np.isfinite(size)) or not np.all(size > 0):
            raise ValueError(
                f"Primitive({self.kind}).size: expected {n} positive numbers, got {self.size!r}"
            )
        if size.min() < MIN_PART_SIZE_M:
            raise ValueError(
                f"Primitive({self.kind}).size: {self.size!r} has a half size under "
                f"{MIN_PART_SIZE_M} m (metres expected)"
            )
        if size.max() * 2 > MAX_EXTENT_M:
            raise ValueError(
                f"Primitive({self.kind}).size: {self.size!r} is larger than {MAX_EXTENT_M} m"
            )
        pos = np.asarray(self.pos, float)
        quat = np.asarray(self.quat, float)
        if pos.shape != (3,) or not np.all(np.isfinite(pos)):
            raise ValueError(f"Primitive.pos: expected 3 finite numbers, got {self.pos!r}")
        if quat.shape != (4,) or not np.all(np.isfinite(quat)) or np.linalg.norm(quat) < 1e-8:
            raise ValueError(
                f"Primitive.quat: expected a non-zero wxyz quaternion, got {self.quat!r}"
            )
        object.__setattr__(self, "size", tuple(map(float, size)))
        object.__setattr__(self, "pos", tuple(map(float, pos)))
        object.__setattr__(self, "quat", tuple(map(float, quat / np.linalg.norm(quat))))


@dataclass
class SimObject:
    """A rigid object for :func:`cgs.sim.evaluate_grasps`.

    The object frame is the caller's (a mesh file's origin may lie metres from the object, as
    raw ShapeNetSem coordinates do); the simulator puts the free body's frame at :attr:`center`
    (the center of mass) and returns every result in terms the caller's frame does not change.

    Attributes:
        name: label for reports.
        parts: collision geometry: :class:`Primitive` s, or (V, 3) float arrays of convex hull
            vertices in the object frame.
        mass: kg, within :data:`MASS_RANGE_KG`.
        friction: sliding friction coefficient with the fingers, within :data:`FRICTION_RANGE`.
        com: (3,) center of mass, object frame; None: the parts' volume-weighted centroid.
        inertia: (3, 3) inertia about the com in object axes, kg m^2; None: from the geometry
            at uniform density, scaled to ``mass``.
        extent: (2, 3) axis-aligned bounds of the geometry, metres.
        mesh_hash: hash of the source mesh (None for primitives).
        decomposition_method: how a mesh became hulls, one of
            :data:`cgs.sim.decompose.METHODS` (None for primitives).
    """

    name: str
    parts: list[Any]
    mass: float
    friction: float = 1.0
    com: np.ndarray | None = None
    inertia: np.ndarray | None = None
    extent: np.ndarray = field(default_factory=lambda: np.zeros((2, 3)))
    mesh_hash: str | None = None
    decomposition_method: str | None = None

    def __post_init__(self) -> None:
        if not self.parts:
            raise ValueError(
                f"SimObject {self.name!r}: parts is empty; expected primitives or hulls"
            )
        lo, hi = MASS_RANGE_KG
        if not (np.isfinite(self.mass) and lo <= self.mass <= hi):
            raise ValueError(
                f"SimObject {self.name!r}: mass must be a finite number in [{lo}, {hi}] kg, "
                f"got {self.mass}"
            )
        lo, hi = FRICTION_RANGE
        if not (np.isfinite(self.friction) and lo <= self.friction <= hi):
            raise ValueError(
                f"SimObject {self.name!r}: friction must be in [{lo}, {hi}], got {self.friction}"
            )
        pts = []
        for i, p in enumerate(self.parts):
            if isinstance(p, Primitive):
                r = float(np.max(p.size)) + (p.size[1] if p.kind == "capsule" else 0.0)
                pts.append(np.asarray(p.pos) + np.array([[-r] * 3, [r] * 3]))
            else:
                v = np.asarray(p, dtype=float)
                if v.ndim != 2 or v.shape[1] != 3 or len(v) < 4 or not np.all(np.isfinite(v)):
                    raise ValueError(
                        f"SimObject {self.name!r}: part {i} must be a Primitive or (V>=4, 3) finite "
                        f"hull vertices, got shape {v.shape}"
                    )
                self.parts[i] = v
                pts.append(v)
        allp = np.concatenate(pts)
        self.extent = np.stack([allp.min(0), allp.max(0)])
        size = self.extent[1] - self.extent[0]
        if size.max() > MAX_EXTENT_M:
            raise ValueError(
                f"SimObject {self.name!r}: extent {size.round(3).tolist()} m exceeds {MAX_EXTENT_M} m "
                "(is the mesh in millimetres? pass it scaled to metres)"
            )
        if self.com is not None:
            self.com = np.asarray(self.com, float).reshape(3)
            if not np.all(np.isfinite(self.com)):
                raise ValueError(f"SimObject {self.name!r}: com must be finite, got {self.com}")
        if self.inertia is not None:
            inertia = np.asarray(self.inertia, float).reshape(3, 3)
            ev = np.linalg.eigvalsh((inertia + inertia.T) / 2)
            if not np.all(np.isfinite(inertia)) or ev.min() <= 0:
                raise ValueError(
                    f"SimObject {self.name!r}: inertia must be symmetric positive definite"
                )
            self.inertia = (inertia + inertia.T) / 2

    @property
    def is_mesh(self) -> bool:
        return not all(isinstance(p, Primitive) for p in self.parts)

    @property
    def center(self) -> np.ndarray:
        """(3,) center of mass, object frame: :attr:`com`, else the parts' volume-weighted
        centroid (what MuJoCo derives from the same geometry at uniform density)."""
        if self.com is not None:
            return np.asarray(self.com, float)
        vols, cens = [], []
        for p in self.parts:
            if isinstance(p, Primitive):
                vols.append(_primitive_volume(p))
                cens.append(np.asarray(p.pos, float))
            else:
                v, c = _hull_volume_centroid(np.asarray(p, float))
                vols.append(v)
                cens.append(c)
        w = np.asarray(vols, float)
        return (np.asarray(cens) * w[:, None]).sum(0) / max(float(w.sum()), 1e-18)

    @classmethod
    def from_primitives(
        cls,
        parts: list[Primitive],
        name: str = "primitive",
        mass: float | None = None,
        density: float = 150.0,
        friction: float = 1.0,
    ) -> SimObject:
        """An object made of primitives (they stay primitives in MuJoCo).

        Args:
            parts: primitives in the object frame.
            name: label.
            mass: kg; None: ``density`` times the summed part volumes (overlaps count twice).
            density: kg/m^3, used when ``mass`` is None and for the inertia's shape.
            friction: sliding friction with the fingers.
        """
        if not parts:
            raise ValueError(f"SimObject.from_primitives({name!r}): parts is empty")
        for p in parts:
            if not isinstance(p, Primitive):
                raise ValueError(
                    f"SimObject.from_primitives({name!r}): expected Primitive parts, got {type(p).__name__}"
                )
        if not (np.isfinite(density) and density > 0):
            raise ValueError(
                f"SimObject.from_primitives({name!r}): density must be > 0, got {density}"
            )
        vol = sum(_primitive_volume(p) for p in parts)
        if mass is None:
            mass = density * vol
        return cls(name=name, parts=list(parts), mass=float(mass), friction=float(friction))

    @classmethod
    def from_mesh(
        cls,
        mesh: Any,
        name: str = "mesh",
        mass: float | None = None,
        density: float = 150.0,
        friction: float = 1.0,
        com: np.ndarray | None = None,
        inertia: np.ndarray | None = None,
        cache_dir: str | Path | None = None,
        require_watertight: bool = False,
        source: str | Path | None = None,
        timeout_s: float | None = None,
        **decomposition: Any,
    ) -> SimObject:
        """An object from a triangle mesh, split into convex hulls by CoACD (cached on disk).

        CoACD runs in a child process (:func:`convex_decomposition`): a crash or a time-out
        falls back to CoACD's remeshing, a coarser decomposition, then the hulls of the mesh's
        connected parts, with one log line saying which and why; :attr:`decomposition_method`
        records the method used.

        Mass properties come from, in order: the arguments (ACRONYM's HDF5 gives ``mass``,
        ``com`` and ``inertia``); the mesh when it is watertight; the mesh after filling its
        holes; else the union of its CoACD hulls (the solid the simulator collides with). Which
        one was used is logged. Raw ShapeNetSem meshes are rarely watertight, so this is the
        default path, not an error.

        Args:
            mesh: ``trimesh.Trimesh`` already scaled to metres, in the object frame.
            name: label.
            mass: kg; None: ``density`` times the solid's volume.
            density: kg/m^3.
            friction: sliding friction with the fingers.
            com: (3,) center of mass, object frame (e.g. ACRONYM's ``object/com``).
            inertia: (3, 3) inertia about ``com``, object axes, kg m^2 (ACRONYM's
                ``object/inertia``); None: the solid's at uniform density, scaled to ``mass``.
            cache_dir: folder of the decomposition cache; None: :func:`default_cache_dir`.
            require_watertight: raise on a mesh that is not watertight (not even after filling
                holes) instead of using its hulls' mass properties.
            source: the mesh's file, named in refusals.
            timeout_s: time limit of each decomposition method, seconds; None:
                :func:`cgs.sim.decompose.decomposition_timeout_s` of the mesh's face count.
            **decomposition: ``coacd.run_coacd`` options overriding :data:`COACD_DEFAULTS`
                (``threshold``, ``max_convex_hull``, ``resolution``, ``seed``, ...).

        Raises:
            MeshRefusedError: (a ``ValueError``) a mesh that cannot be simulated, with the
                reason: empty, NaN/inf vertices, every face of zero area, flat, smaller than
                :data:`MIN_EXTENT_M` or larger than :data:`MAX_EXTENT_M`, no volume, a mass
                outside :data:`MASS_RANGE_KG`, not watertight with ``require_watertight``, or no
                decomposition method gave hulls.
        """
        import trimesh

        if not isinstance(mesh, trimesh.Trimesh):
            raise ValueError(
                f"SimObject.from_mesh({name!r}): expected a trimesh.Trimesh, got {type(mesh).__name__}"
            )
        _check_simulable(mesh, name, source)
        props, how = _watertight_solid(mesh)
        if props is None and require_watertight:
            raise MeshRefusedError(
                name,
                "the mesh is not watertight (not even after filling holes), so its volume and "
                "inertia are undefined; repair it or pass require_watertight=False to use its "
                "convex hulls",
                source,
            )
        try:
            hulls, key, method = _split(mesh, props, name, cache_dir, decomposition, timeout_s)
        except _native.ChildFailed as e:  # the last method failed too
            raise MeshRefusedError(
                name, f"no decomposition method gave hulls: {e}", source
            ) from None
        log.info(
            "%s: %d convex hulls (%s on %s)",
            name,
            len(hulls),
            method,
            how if props is not None else "the raw mesh",
        )
        if props is None:
            props = trimesh.util.concatenate([trimesh.Trimesh(h).convex_hull for h in hulls])
            how = f"the union of its {len(hulls)} {method} hulls (the mesh is not watertight)"
        vol = float(abs(props.volume))
        if not vol > 0:
            raise MeshRefusedError(name, "the mesh has zero volume", source)
        mass_given = mass is not None
        if mass is None:
            mass = density * vol
            lo, hi = MASS_RANGE_KG
            if not lo <= mass <= hi:
                raise MeshRefusedError(
                    name,
                    f"its mass at {density:g} kg/m^3 is {mass:.3g} kg, outside [{lo}, {hi}] kg "
                    f"(volume {vol:.3g} m^3; is the scale right?)",
                    source,
                )
        p = props.copy()
        if p.volume < 0:
            p.invert()
        centroid = np.asarray(p.center_mass, float)
        c = np.asarray(com, float).reshape(3) if com is not None else centroid
        if inertia is not None:
            inr = np.asarray(inertia, float).reshape(3, 3)
            source = "given"
        else:
            # The solid at uniform density scaled to the mass, shifted to the given com.
            inr = np.asarray(p.moment_inertia, float) / max(p.volume, 1e-12) * float(mass)
            d = c - centroid
            shifted = inr + float(mass) * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
            # A com outside the solid's spread can only come from a different solid: keep
            # the unshifted tensor rather than a non-physical one.
            if np.linalg.eigvalsh(shifted).min() > 0:
                inr = shifted
            source = "from " + how
        log.info(
            "%s: mass %.4g kg (%s), com %s (%s), inertia %s",
            name,
            mass,
            "given" if mass_given else "density times the volume of " + how,
            np.round(c, 4).tolist(),
            "given" if com is not None else how,
            source,
        )
        return cls(
            name=name,
            parts=hulls,
            mass=float(mass),
            friction=float(friction),
            com=c,
            inertia=inr,
            mesh_hash=key,
            decomposition_method=method,
        )


def _check_simulable(mesh: Any, name: str, source: str | Path | None) -> None:
    """Refuse (:class:`MeshRefusedError`) a mesh no decomposition can make an object of."""
    if len(mesh.faces) == 0 or len(mesh.vertices) < 4:
        raise MeshRefusedError(
            name,
            f"the mesh is empty ({len(mesh.vertices)} vertices, {len(mesh.faces)} faces)",
            source,
        )
    if not np.all(np.isfinite(mesh.vertices)):
        raise MeshRefusedError(name, "mesh vertices hold NaN or inf", source)
    if not np.any(mesh.area_faces > 0):
        raise MeshRefusedError(
            name, f"every one of its {len(mesh.faces)} faces has zero area", source
        )
    used = np.asarray(mesh.vertices)[np.unique(mesh.faces)]
    size = used.max(0) - used.min(0)
    if size.max() > MAX_EXTENT_M:
        raise MeshRefusedError(
            name,
            f"extent {np.round(size, 3).tolist()} m exceeds {MAX_EXTENT_M} m: too large for a "
            "Panda grasp (80 mm opening, 3 kg payload), or a unit error (apply the dataset's "
            "scale first)",
            source,
        )
    if size.max() < MIN_EXTENT_M:
        raise MeshRefusedError(
            name,
            f"extent {np.round(size * 1e3, 3).tolist()} mm is under {MIN_EXTENT_M * 1e3:g} mm "
            "along every axis: the finger pads sink up to 5 mm at the grip force (or a unit "
            "error: metres expected)",
            source,
        )
    if size.min() <= 0:
        raise MeshRefusedError(
            name, f"the mesh is flat (extent {size.tolist()} m), it has no volume", source
        )


PREPROCESS_VOXEL_M = 0.0025
"""Target voxel of CoACD's manifold preprocessing: a part thinner than about a voxel can vanish
or thicken, so a large object (a 1 m table with 6-20 mm parts) gets a finer grid than a mug."""


def preprocess_resolution_for(mesh: Any) -> int:
    """CoACD ``preprocess_resolution`` for ``mesh``: its largest extent over
    :data:`PREPROCESS_VOXEL_M`, within [40, 120] (40 is the mug's; 120 caps the time)."""
    return int(np.clip(round(float(np.max(mesh.extents)) / PREPROCESS_VOXEL_M), 40, 120))


FIT_TOLERANCE_M = 0.002
"""A mesh that is not watertight is split without remeshing when its hulls fit it this well:
95 % of the hulls' surface within this distance of the mesh and 95 % of the mesh's surface
within it of the hulls (the simulator's contacts must lie within 2 mm of the true surface)."""


def surface_fit(mesh: Any, hulls: list[np.ndarray], samples: int = 2000) -> tuple[float, float]:
    """(m, m): 95th percentiles of the distance from the hulls' surface to ``mesh`` and from
    ``mesh``'s surface to the hulls (surplus and missing volume, e.g. a filled opening or a lost
    thin part), over ``samples`` surface samples each way (seeded)."""
    import trimesh

    union = trimesh.util.concatenate([trimesh.Trimesh(h).convex_hull for h in hulls])
    _, out, _ = trimesh.proximity.closest_point(mesh, union.sample(samples, seed=0))
    _, miss, _ = trimesh.proximity.closest_point(union, mesh.sample(samples, seed=1))
    return float(np.percentile(out, 95)), float(np.percentile(miss, 95))


def _split(
    mesh: Any,
    solid: Any,
    name: str,
    cache_dir: str | Path | None,
    options: dict[str, Any],
    timeout_s: float | None = None,
) -> tuple[list[np.ndarray], str, str]:
    """(hulls, cache key, method of :data:`cgs.sim.decompose.METHODS`) of
    :meth:`SimObject.from_mesh`.

    CoACD's manifold preprocessing rebuilds the surface on a voxel grid and thickens thin parts
    by about a voxel (a 6 mm top of a 1 m table to 10.6 mm, a mug's walls by 1-2 mm:
    experiments/sim_calibration/thin_parts.py), and it is slow (minutes on a holed mug). So a
    watertight ``solid`` is split as it is; a mesh that is not watertight is split as it is too
    when its hulls pass :func:`surface_fit` within :data:`FIT_TOLERANCE_M` (the check is cached
    beside the hulls), and is remeshed only otherwise. A ``preprocess_mode`` in ``options``
    is obeyed as given. Where CoACD fell back to another method, its hulls are kept as they are.
    """
    kw: dict[str, Any] = {"cache_dir": cache_dir, "name": name, "timeout_s": timeout_s}
    if "preprocess_mode" in options:
        opts = dict(options)
        if opts["preprocess_mode"] != "off":
            opts.setdefault("preprocess_resolution", preprocess_resolution_for(mesh))
        d = convex_decomposition(mesh, **kw, **opts)
        return d.hulls, d.key, d.method
    if solid is not None:
        d = convex_decomposition(solid, **kw, **options, preprocess_mode="off")
        return d.hulls, d.key, d.method
    d = convex_decomposition(mesh, **kw, **options, preprocess_mode="off")
    if d.method != "coacd":  # CoACD failed on it: the fallback already went past remeshing
        return d.hulls, d.key, d.method
    folder = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    check = folder / f"{d.key}.fit.json"
    try:
        out, miss = json.loads(check.read_text())["p95_m"]
    except (OSError, ValueError, KeyError):
        out, miss = surface_fit(mesh, d.hulls)
        check.write_text(json.dumps({"p95_m": [out, miss]}))
    if max(out, miss) <= FIT_TOLERANCE_M:
        log.info(
            "%s: not watertight; its hulls fit it without remeshing (95th percentiles %.2f mm "
            "outside, %.2f mm missing)",
            name,
            out * 1e3,
            miss * 1e3,
        )
        return d.hulls, d.key, d.method
    log.info(
        "%s: not watertight and its unremeshed hulls do not fit it (95th percentiles %.2f mm "
        "outside, %.2f mm missing > %.1f mm): remeshing (CoACD preprocessing)",
        name,
        out * 1e3,
        miss * 1e3,
        FIT_TOLERANCE_M * 1e3,
    )
    opts = {**options, "preprocess_mode": "on"}
    opts.setdefault("preprocess_resolution", preprocess_resolution_for(mesh))
    d = convex_decomposition(mesh, **kw, **opts)
    return d.hulls, d.key, d.method


def _watertight_solid(mesh: Any) -> tuple[Any, str]:
    """(solid, how): the mesh itself, or repaired (holes filled, faces oriented) when that makes
    it a watertight solid with a positive definite inertia, else (None, reason)."""
    import trimesh

    if mesh.is_watertight and mesh.is_winding_consistent and _is_solid(mesh):
        return mesh, "the watertight mesh"
    m = mesh.copy()
    m.merge_vertices()
    trimesh.repair.fill_holes(m)
    trimesh.repair.fix_normals(m)
    if m.is_watertight and m.is_winding_consistent and _is_solid(m):
        if mesh.is_watertight:  # closed, but faces wound both ways (flipped faces)
            return m, "the watertight mesh with its faces oriented"
        return m, "the mesh with its holes filled"
    return None, "the mesh is not watertight"


def _is_solid(mesh: Any) -> bool:
    """A closed surface that encloses a volume with a positive definite inertia (faces wound
    both ways or a self-crossing surface give none)."""
    with np.errstate(divide="ignore", invalid="ignore"):  # trimesh divides by a zero volume
        vol = float(mesh.volume)
        if not (np.isfinite(vol) and abs(vol) > 0):
            return False
        inr = np.asarray(mesh.moment_inertia, float) * np.sign(vol)
    return bool(np.all(np.isfinite(inr)) and np.linalg.eigvalsh((inr + inr.T) / 2).min() > 0)


def _hull_volume_centroid(vertices: np.ndarray) -> tuple[float, np.ndarray]:
    """Volume (m^3) and (3,) centroid of the convex hull of (V, 3) vertices."""
    import trimesh

    h = trimesh.Trimesh(vertices).convex_hull
    vol = float(abs(h.volume))
    return vol, np.asarray(h.center_mass if vol > 0 else vertices.mean(0), float)


def primitive_mesh(p: Primitive, sections: int = 24) -> Any:
    """``p`` as a closed ``trimesh.Trimesh`` in the object frame (cylinders and capsules with
    ``sections`` facets around, along their local z as in MuJoCo)."""
    import trimesh

    if p.kind == "box":
        m = trimesh.creation.box(extents=2 * np.asarray(p.size))
    elif p.kind == "cylinder":
        m = trimesh.creation.cylinder(radius=p.size[0], height=2 * p.size[1], sections=sections)
    elif p.kind == "capsule":
        m = trimesh.creation.capsule(
            height=2 * p.size[1], radius=p.size[0], count=[sections, sections]
        )
    else:
        m = trimesh.creation.icosphere(subdivisions=3, radius=p.size[0])
    from cgs.geometry.rotations import quaternion_to_matrix

    T = np.eye(4)
    T[:3, :3] = quaternion_to_matrix(np.asarray(p.quat, float))  # wxyz, as Primitive.quat
    T[:3, 3] = p.pos
    m.apply_transform(T)
    return m


def _primitive_volume(p: Primitive) -> float:
    s = p.size
    if p.kind == "box":
        return 8.0 * s[0] * s[1] * s[2]
    if p.kind == "sphere":
        return 4.0 / 3.0 * np.pi * s[0] ** 3
    if p.kind == "cylinder":
        return np.pi * s[0] ** 2 * 2 * s[1]
    return np.pi * s[0] ** 2 * 2 * s[1] + 4.0 / 3.0 * np.pi * s[0] ** 3


def _mesh_key(mesh: Any, options: dict[str, Any]) -> str:
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(mesh.vertices, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    h.update(json.dumps({**options, "v": CACHE_VERSION}, sort_keys=True).encode())
    return h.hexdigest()[:32]


KNOWN_OPTIONS = frozenset(COACD_DEFAULTS) | {
    "mcts_nodes",
    "mcts_iterations",
    "mcts_max_depth",
    "pca",
    "merge",
    "extrude",
    "extrude_margin",
    "apx_mode",
    "preprocess_mode",
    "real_metric",
}
"""``coacd.run_coacd`` options :func:`decompose_mesh` accepts."""


@dataclass(frozen=True)
class Decomposition:
    """What :func:`convex_decomposition` made of a mesh.

    Attributes:
        hulls: (V_i, 3) hull vertices, object frame, metres.
        key: the cache key (mesh bytes and the requested options).
        method: the method that gave the hulls, one of :data:`cgs.sim.decompose.METHODS`.
        note: why earlier methods were passed over ("" when the first one gave the hulls).
    """

    hulls: list[np.ndarray]
    key: str
    method: str
    note: str = ""


def decompose_mesh(
    mesh: Any,
    cache_dir: str | Path | None = None,
    **options: Any,
) -> tuple[list[np.ndarray], str]:
    """Convex hulls of ``mesh`` by CoACD, read from / written to the disk cache.

    Args:
        mesh: ``trimesh.Trimesh`` in metres.
        cache_dir: cache folder; None: :func:`default_cache_dir`.
        **options: CoACD options (threshold, max_convex_hull, preprocess_resolution, resolution,
            seed); they are part of the cache key.

    Returns:
        (hulls, key): a list of (V, 3) hull vertex arrays, and the cache key. The method and its
        fallbacks: :func:`convex_decomposition`.
    """
    d = convex_decomposition(mesh, cache_dir=cache_dir, **options)
    return d.hulls, d.key


def convex_decomposition(
    mesh: Any,
    cache_dir: str | Path | None = None,
    name: str = "mesh",
    timeout_s: float | None = None,
    **options: Any,
) -> Decomposition:
    """Convex hulls of ``mesh``, CoACD in a child process with fallbacks, cached on disk.

    The methods of :data:`cgs.sim.decompose.METHODS` are tried in order, each in a child process
    given ``timeout_s``: CoACD with ``options`` (the same hulls as CoACD run in this process),
    CoACD's remeshing, a coarser remeshing (:data:`cgs.sim.decompose.COARSE_OPTIONS`), the hulls
    of the connected parts. Each failure logs one warning, e.g. ``decomposition of chair: coacd
    crashed (signal 11); using coacd-remesh``. The result, fallback or not, is cached under the
    key of the requested options with its method, so a mesh that crashes CoACD crashes it once;
    delete ``<key>.npz`` to try again.

    Args:
        mesh: ``trimesh.Trimesh`` in metres.
        cache_dir: cache folder; None: :func:`default_cache_dir`.
        name: the mesh's label in the log.
        timeout_s: seconds per method; None:
            :func:`cgs.sim.decompose.decomposition_timeout_s` of the face count.
        **options: CoACD options (threshold, max_convex_hull, preprocess_resolution, resolution,
            seed); they are part of the cache key, the time limit is not.

    Raises:
        cgs.sim.decompose.ChildFailed: every method failed (the reasons, in order).
    """
    unknown = set(options) - KNOWN_OPTIONS
    if unknown:
        raise ValueError(
            f"decompose_mesh: unknown CoACD options {sorted(unknown)}; known: {sorted(COACD_DEFAULTS)}"
        )
    if timeout_s is None:
        timeout_s = _native.decomposition_timeout_s(len(mesh.faces))
    elif not (np.isfinite(timeout_s) and timeout_s > 0):
        raise ValueError(f"decompose_mesh: timeout_s must be seconds > 0, got {timeout_s!r}")
    requested = {**COACD_DEFAULTS, **options}
    key = _mesh_key(mesh, requested)
    folder = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    path = folder / f"{key}.npz"
    if path.is_file():
        try:
            with np.load(path) as z:
                n = int(z["n"])
                hulls = [np.asarray(z[f"h{i}"], float) for i in range(n)]
                # entries from before the fallbacks were all made by CoACD
                method = str(z["method"]) if "method" in z else "coacd"
                note = str(z["note"]) if "note" in z else ""
            if hulls:
                if method != "coacd":
                    log.warning("decomposition of %s: cached %s hulls (%s)", name, method, note)
                return Decomposition(hulls, key, method, note)
        except Exception as e:  # a truncated file from an interrupted write: recompute
            log.warning("decomposition cache %s unreadable (%s); recomputing", path, e)
    v = np.asarray(mesh.vertices, np.float64)
    f = np.asarray(mesh.faces, np.int64)
    notes: list[str] = []
    steps = _methods(mesh, options, requested)
    for i, (method, target, kwargs) in enumerate(steps):
        try:
            parts = _run_method(target, v, f, kwargs, timeout_s)
        except _native.ChildFailed as e:
            notes.append(f"{method} {e.reason}")
            if i + 1 == len(steps):
                raise _native.ChildFailed(name, "; ".join(notes)) from None
            log.warning(
                "decomposition of %s: %s %s; using %s", name, method, e.reason, steps[i + 1][0]
            )
            continue
        hulls = _solid_hulls(parts)
        if not hulls and i == 0:  # as before the fallbacks, so that stores stay as they are
            hulls = [np.asarray(mesh.convex_hull.vertices, float)]
            notes.append(f"{method} gave no solid part: the mesh's convex hull")
        if hulls:
            break
        notes.append(f"{method} gave no solid hull")
        if i + 1 == len(steps):
            raise _native.ChildFailed(name, "; ".join(notes))
        log.warning(
            "decomposition of %s: %s gave no solid hull; using %s", name, method, steps[i + 1][0]
        )
    note = "; ".join(notes)
    folder.mkdir(parents=True, exist_ok=True)
    tmp = folder / f".{key}.{os.getpid()}.tmp.npz"
    arrays: dict[str, Any] = {f"h{i}": h for i, h in enumerate(hulls)}
    np.savez(tmp, n=np.array(len(hulls)), method=np.array(method), note=np.array(note), **arrays)
    tmp.replace(path)
    return Decomposition(hulls, key, method, note)


def _methods(
    mesh: Any, options: dict[str, Any], requested: dict[str, Any]
) -> list[tuple[str, str, dict[str, Any]]]:
    """(method, child target, keyword arguments) of each method tried, in order."""
    remesh = requested.get("preprocess_mode") == "on"
    steps = [("coacd-remesh" if remesh else "coacd", _native.COACD_TARGET, requested)]
    if not remesh:
        opts = {**requested, "preprocess_mode": "on"}
        if "preprocess_resolution" not in options:
            opts["preprocess_resolution"] = preprocess_resolution_for(mesh)
        steps.append(("coacd-remesh", _native.COACD_TARGET, opts))
    steps.append(("coacd-coarse", _native.COACD_TARGET, {**requested, **_native.COARSE_OPTIONS}))
    most = int(requested["max_convex_hull"])
    hull_opts = {
        "max_hulls": most if most > 0 else 64,
        "max_vertices": int(requested["max_ch_vertex"]),
    }
    steps.append(("part-hulls", _native.PART_HULLS_TARGET, hull_opts))
    return steps


def _run_method(
    target: str, vertices: np.ndarray, faces: np.ndarray, kwargs: dict[str, Any], timeout_s: float
) -> list[tuple[np.ndarray, np.ndarray]]:
    """``target``'s parts, from a child process (in this one for a stand-in of CoACD)."""
    if target == _native.COACD_TARGET:
        import coacd

        if getattr(coacd.run_coacd, "__module__", "coacd") != "coacd":
            # coacd.run_coacd was replaced in this process (a test's stand-in): a child would
            # import the real one, so the replacement, which is Python, runs here.
            coacd.set_log_level("error")
            return list(coacd.run_coacd(coacd.Mesh(vertices, faces), **kwargs))
    return _native.run_in_child(target, vertices, faces, kwargs, timeout_s)


def _solid_hulls(parts: list[tuple[np.ndarray, np.ndarray]]) -> list[np.ndarray]:
    """Vertices of the convex hull of each part that has a volume."""
    import trimesh

    hulls = []
    for v, f in parts:
        v = np.asarray(v, float)
        if len(v) >= 4:
            hull = trimesh.Trimesh(v, np.asarray(f)).convex_hull
            if hull.volume > 1e-12:
                hulls.append(np.asarray(hull.vertices, float))
    return hulls
