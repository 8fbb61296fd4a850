"""Scene awareness: the support plane under the object, and grasps whose open gripper collides.

A :class:`Plane` is ``n . p + d = 0`` with a unit normal ``n`` pointing to the side the objects
stand on (the free side). It is given, or fitted to the cloud by RANSAC (:func:`fit_plane`). A
grasp collides with the plane when a corner of one of its open gripper's collision boxes lies
less than ``margin`` above it (below it, for ``margin = 0``), and with the observed points when
at least ``min_points`` of them fall inside one of its boxes (:func:`gripper_collisions`). Both
use the boxes of :func:`cgs.geometry.get_gripper`; frames are the cloud's.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from cgs.geometry import GripperSpec, get_gripper

DENSE_BUDGET = 1_000_000
"""Grasp-point pairs tested per vectorised chunk in :func:`gripper_collisions` (memory bound)."""

__all__ = [
    "CollisionFlags",
    "Plane",
    "SeenSurface",
    "as_plane",
    "check_margin",
    "collision_aware_order",
    "fit_plane",
    "gripper_box_corners",
    "gripper_collisions",
    "gripper_volume_points",
    "occluded_points",
]


@dataclass(frozen=True)
class Plane:
    """A plane ``normal . p + offset = 0``; ``normal`` is unit and points to the free side.

    Attributes:
        normal: (3,) unit normal, the cloud's frame.
        offset: metres.
        inliers: (N,) bool, the cloud points within the fit threshold (None for a given plane).
    """

    normal: np.ndarray
    offset: float
    inliers: np.ndarray | None = None

    @classmethod
    def from_coefficients(cls, coefficients: object, name: str = "plane") -> Plane:
        """A plane from ``[a, b, c, d]`` (``a x + b y + c z + d = 0``), normalised.

        The normal ``(a, b, c)`` must point to the side the objects are on.
        """
        c = np.asarray(coefficients, dtype=np.float64).reshape(-1)
        if c.shape != (4,) or not np.isfinite(c).all():
            raise ValueError(f"{name}: expected 4 finite numbers [a, b, c, d], got {coefficients}")
        norm = float(np.linalg.norm(c[:3]))
        if norm < 1e-9:
            raise ValueError(f"{name}: the normal (a, b, c) is zero: {list(c)}")
        return cls(c[:3] / norm, float(c[3] / norm))

    def distance(self, points: np.ndarray) -> np.ndarray:
        """(...,) signed distance of (..., 3) points, metres (positive on the free side)."""
        return np.asarray(points) @ self.normal + self.offset

    @property
    def coefficients(self) -> list[float]:
        """``[a, b, c, d]`` with a unit normal."""
        return [*map(float, self.normal), float(self.offset)]


def fit_plane(
    points: np.ndarray,
    threshold: float = 0.01,
    iterations: int = 500,
    seed: int = 0,
    min_inlier_fraction: float = 0.1,
    max_fit_points: int = 20000,
) -> Plane:
    """The dominant plane of a scene cloud by RANSAC, refined by least squares on its inliers.

    The normal is oriented towards the points that are off the plane (the objects on a table).

    Args:
        points: (N, 3) scene cloud, metres.
        threshold: inlier distance, metres.
        iterations: random 3-point hypotheses.
        seed: randomness of the hypotheses.
        min_inlier_fraction: the plane must hold at least this share of the points.
        max_fit_points: hypotheses are scored on at most this many points (a random subset).

    Returns:
        The plane, with ``inliers`` over all ``N`` points.

    Raises:
        ValueError: too few points, or no plane holds ``min_inlier_fraction`` of them.
    """
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 3:
        raise ValueError(f"plane fit: expected an (N, 3) cloud with N >= 3, got {pts.shape}")
    if threshold <= 0 or iterations < 1:
        raise ValueError(
            f"plane fit: expected threshold > 0 and iterations >= 1, got {threshold}, {iterations}"
        )
    rng = np.random.default_rng(seed)
    sub = pts if len(pts) <= max_fit_points else pts[rng.choice(len(pts), max_fit_points, False)]
    best_n, best_d, best_count = None, 0.0, -1
    for s in range(0, iterations, 100):  # 100 hypotheses scored at once
        k = min(100, iterations - s)
        tri = sub[rng.integers(0, len(sub), (k, 3))]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        norm = np.linalg.norm(n, axis=1)
        ok = norm > 1e-12
        if not ok.any():
            continue
        n = n[ok] / norm[ok, None]
        d = -np.einsum("ki,ki->k", n, tri[ok, 0])
        counts = (np.abs(sub @ n.T + d) <= threshold).sum(axis=0)
        j = int(counts.argmax())
        if counts[j] > best_count:
            best_n, best_d, best_count = n[j], float(d[j]), int(counts[j])
    if best_n is None:
        raise ValueError("plane fit: every hypothesis was degenerate (all points collinear?)")
    inliers = np.abs(pts @ best_n + best_d) <= threshold
    # Least-squares refinement: the normal is the direction of least spread of the inliers.
    centroid = pts[inliers].mean(axis=0)
    _, _, vt = np.linalg.svd(pts[inliers] - centroid, full_matrices=False)
    normal = vt[2]
    offset = -float(normal @ centroid)
    inliers = np.abs(pts @ normal + offset) <= threshold
    share = float(inliers.mean())
    if share < min_inlier_fraction:
        raise ValueError(
            f"plane fit: no support plane found: the best plane holds {100 * share:.1f} % of the "
            f"{len(pts)} points, fewer than {100 * min_inlier_fraction:g} % (threshold "
            f"{threshold} m); give the plane as plane.coefficients=[a,b,c,d] or set plane=none"
        )
    off = pts[~inliers]
    if len(off) and float(np.median(off @ normal + offset)) < 0:
        normal, offset = -normal, -offset
    return Plane(normal, offset, inliers)


def box_bounds(spec: GripperSpec, margin: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(B, 3) lower and upper corners of the open gripper's collision boxes, grasp frame, each
    grown by ``margin``."""
    lo = np.array([b.min for b in spec.boxes], float) - margin
    hi = np.array([b.max for b in spec.boxes], float) + margin
    return lo, hi


def closing_region(spec: GripperSpec) -> tuple[float, float, float, float]:
    """The space the open fingers sweep as they close, grasp frame: ``(inner, half_y, z0,
    z1)``, a point being in it when ``|x| < inner`` (the open finger's inner face),
    ``|y| < half_y`` (the finger's half width + 5 mm) and ``z0 < z < z1`` (the finger's
    length)."""
    fp = spec.box("finger_pos")
    return float(fp.min[0]), float(fp.max[1]) + 0.005, float(fp.min[2]), float(fp.max[2])


def gripper_box_corners(gripper: str | GripperSpec = "panda") -> np.ndarray:
    """(B, 8, 3) corners of the open gripper's collision boxes, grasp frame."""
    spec = get_gripper(gripper)
    signs = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    out = []
    for b in spec.boxes:
        lo, hi = np.asarray(b.min, float), np.asarray(b.max, float)
        out.append(lo + signs * (hi - lo))
    return np.stack(out)


@dataclass(frozen=True)
class CollisionFlags:
    """Which grasps collide with the scene.

    Attributes:
        plane: (G,) bool, the open gripper reaches below the support plane (all False without
            a plane).
        cloud: (G,) bool, observed points fall inside the open gripper's boxes.
        cloud_points: (G,) int64, how many observed points fall inside.
        occluded_share: (G,) float64, the share of the open gripper's volume points in the
            unseen space just behind the observed surface, as seen from the viewpoint (all 0
            without a viewpoint): a soft cost, not a collision (:func:`occluded_points`).
    """

    plane: np.ndarray
    cloud: np.ndarray
    cloud_points: np.ndarray
    occluded_share: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.occluded_share is None:
            object.__setattr__(self, "occluded_share", np.zeros(len(self.cloud)))

    @property
    def any(self) -> np.ndarray:
        """(G,) bool, colliding with the plane or the points."""
        return self.plane | self.cloud


def gripper_volume_points(
    gripper: str | GripperSpec = "panda", spacing: float = 0.012, palm_depth: float = 0.03
) -> np.ndarray:
    """(P, 3) points filling the open gripper's collision boxes, grasp frame.

    Each finger box is filled whole on a grid of about ``spacing``; a hand box only in its
    lowest ``palm_depth`` along the approach axis (the part that meets the object first: the
    rest of the hand is above it), on a grid twice as coarse.
    """
    spec = get_gripper(gripper)
    out = []
    for b in spec.boxes:
        lo, hi = np.asarray(b.min, float), np.asarray(b.max, float)
        step = spacing
        if b.link == "hand":
            lo = lo.copy()
            lo[2] = max(lo[2], hi[2] - palm_depth)
            step = 2 * spacing
        axes = [
            np.linspace(lo[k], hi[k], max(2, round((hi[k] - lo[k]) / step) + 1)) for k in range(3)
        ]
        out.append(np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3))
    return np.concatenate(out)


class SeenSurface:
    """What a depth camera at ``viewpoint`` saw of ``observed``: each point's ray direction (a
    KD-tree over unit vectors) and range. Built once per cloud, it answers
    :meth:`occluded_points` for any number of grasp sets (refinement asks every step).

    ``mirror_depth`` is, for each observed point, how far the object goes on behind it if it is
    as deep as it is seen to be wide: the cloud reflected through the plane square to the line
    of sight (camera to the cloud's centroid) at the depth of its farthest point, the
    symmetry completion of a single view. On a cylinder or a sphere seen from the side that is
    the hidden back exactly; on a face seen square-on it is 0 (the constant ``depth`` of
    :meth:`occluded_counts` is the floor).

    Args:
        observed: (M, 3) the points the camera saw, the cloud's frame.
        viewpoint: (3,) the camera's position, same frame (the origin of a camera-frame cloud).
    """

    def __init__(self, observed: np.ndarray, viewpoint: np.ndarray) -> None:
        obs = np.asarray(observed, dtype=np.float64).reshape(-1, 3)
        self.eye = np.asarray(viewpoint, dtype=np.float64).reshape(3)
        ray = obs - self.eye
        rng = np.linalg.norm(ray, axis=1)
        keep = rng > 1e-9
        self.range = rng[keep]
        self.mirror_depth = np.zeros(int(keep.sum()))
        if keep.any():
            axis = ray[keep].mean(axis=0)
            norm = float(np.linalg.norm(axis))
            if norm > 1e-9:
                along = ray[keep] @ (axis / norm)
                self.mirror_depth = 2.0 * (along.max() - along)
        self.tree: cKDTree | None = None
        self.radius = 0.0
        if keep.sum() >= 2:
            unit = ray[keep] / self.range[:, None]
            self.tree = cKDTree(unit)
            # The median angular spacing of the cloud, from at most 2000 of its points.
            probe = unit[:: max(1, len(unit) // 2000)]
            spacing, _ = self.tree.query(probe, k=2)
            self.radius = max(2.0 * float(np.median(spacing[:, 1])), 1e-5)

    def occluded_points(
        self,
        grasps: np.ndarray,
        gripper: str | GripperSpec = "panda",
        depth: float = 0.02,
        tolerance: float = 0.003,
        mirror: bool = False,
    ) -> np.ndarray:
        """(G,) int64: how many of each open gripper's volume points lie between ``tolerance``
        and ``depth`` behind the observed surface (see :func:`occluded_points`); with
        ``mirror``, between ``tolerance`` and the larger of ``depth`` and the ray's
        :attr:`mirror_depth`."""
        return self.occluded_counts(grasps, gripper, (depth,), tolerance, mirror)[:, 0]

    def occluded_counts(
        self,
        grasps: np.ndarray,
        gripper: str | GripperSpec = "panda",
        depths: tuple[float, ...] = (0.02,),
        tolerance: float = 0.003,
        mirror: bool = False,
    ) -> np.ndarray:
        """(G, len(depths)) int64: :meth:`occluded_points` at several depths, in one pass over
        the rays (the ray matching is what costs)."""
        g = np.asarray(grasps, dtype=np.float64)
        counts = np.zeros((len(g), len(depths)), np.int64)
        if self.tree is None or not len(g):
            return counts
        local = gripper_volume_points(gripper)
        step = max(1, DENSE_BUDGET // len(local))
        for s in range(0, len(g), step):
            t = g[s : s + step]
            q = np.einsum("gij,pj->gpi", t[:, :3, :3], local) + t[:, None, :3, 3] - self.eye
            r = np.linalg.norm(q, axis=-1)
            dist, idx = self.tree.query(
                (q / np.maximum(r, 1e-12)[..., None]).reshape(-1, 3),
                distance_upper_bound=self.radius,
            )
            hit = np.isfinite(dist)
            behind = np.zeros(len(dist))
            behind[hit] = r.reshape(-1)[hit] - self.range[idx[hit]]
            near = hit & (behind > tolerance)
            far = None  # each ray's mirrored depth; without mirror the band is `depth` alone
            if mirror:
                far = np.zeros(len(dist))
                far[hit] = self.mirror_depth[idx[hit]]
            for k, depth in enumerate(depths):
                occ = near & (behind < (depth if far is None else np.maximum(depth, far)))
                counts[s : s + step, k] = occ.reshape(len(t), -1).sum(axis=1)
        return counts


def occluded_points(
    grasps: np.ndarray,
    observed: np.ndarray,
    viewpoint: np.ndarray,
    gripper: str | GripperSpec = "panda",
    depth: float = 0.02,
    tolerance: float = 0.003,
) -> np.ndarray:
    """How many of each open gripper's volume points lie just behind the observed surface.

    A depth camera at ``viewpoint`` saw ``observed``: the space between the camera and those
    points is free, and a ray that hit nothing passed through free space; what lies behind the
    surface is unseen. An object goes on behind what the camera saw, so a gripper point on the
    ray of an observed point, between ``tolerance`` and ``depth`` behind it, is most likely
    inside the object (the unseen side a grasp collides with); a point farther behind is
    unknown and counted free. The ray of a gripper point is matched to the observed point of
    nearest direction within twice the cloud's median angular spacing. (Asking many times
    about one cloud: build a :class:`SeenSurface` once.)

    Args:
        grasps: (G, 4, 4) poses, the cloud's frame.
        observed: (M, 3) the points the camera saw, same frame.
        viewpoint: (3,) the camera's position, same frame (the origin of a camera-frame cloud).
        gripper: gripper name or spec (its collision boxes: :func:`gripper_volume_points`).
        depth: thickness behind the observed surface taken as occupied, metres.
        tolerance: depth behind the surface still counted as the surface itself (noise), metres.

    Returns:
        (G,) int64 counts.
    """
    return SeenSurface(observed, viewpoint).occluded_points(grasps, gripper, depth, tolerance)


def grasp_frame_chunks(
    grasps: np.ndarray, points: np.ndarray, lo: np.ndarray, hi: np.ndarray, reach: float = 0.0
) -> Iterator[tuple[int, np.ndarray, np.ndarray, np.ndarray]]:
    """The points near each grasp in its frame, a chunk of grasps at a time.

    Only points within the bounding sphere of the boxes ``lo``-``hi`` (grasp frame, (B, 3)
    each), grown by ``reach``, of some grasp can matter: a KD-tree finds them, so a 300k-point
    scene costs about what the object's points do. Yields ``(first grasp, x, y, z)``, each
    coordinate (g, n) for the chunk's g grasps and those n points.
    """
    centre = (lo.min(axis=0) + hi.max(axis=0)) / 2
    radius = float(np.linalg.norm(hi.max(axis=0) - lo.min(axis=0)) / 2) + reach
    dist, _ = cKDTree(grasps[:, :3, :3] @ centre + grasps[:, :3, 3]).query(
        points, distance_upper_bound=radius * (1 + 1e-9)
    )
    cand = points[np.isfinite(dist)]
    if not len(cand):
        return
    step = max(1, DENSE_BUDGET // len(cand))
    for s in range(0, len(grasps), step):
        t = grasps[s : s + step]
        # R^T (p - o) for every grasp and point, laid out (g, 3, n) so each coordinate plane is
        # contiguous for the box tests (a batched matmul, not an einsum: 10x faster).
        local = t[:, :3, :3].transpose(0, 2, 1) @ (cand.T[None] - t[:, :3, 3:4])
        yield s, local[:, 0], local[:, 1], local[:, 2]


def inside_boxes(
    x: np.ndarray, y: np.ndarray, z: np.ndarray, lo: np.ndarray, hi: np.ndarray
) -> np.ndarray:
    """Bool, same shape as ``x``: the point (grasp frame) lies in one of the boxes ``lo``-``hi``."""
    inside = np.zeros(x.shape, dtype=bool)
    for k in range(len(lo)):
        inside |= (
            (x >= lo[k, 0])
            & (x <= hi[k, 0])
            & (y >= lo[k, 1])
            & (y <= hi[k, 1])
            & ((z >= lo[k, 2]) & (z <= hi[k, 2]))
        )
    return inside


def gripper_collisions(
    grasps: np.ndarray,
    obstacles: np.ndarray,
    plane: Plane | None = None,
    gripper: str | GripperSpec = "panda",
    margin: float = 0.0,
    min_points: int = 1,
    viewpoint: np.ndarray | SeenSurface | None = None,
    occlusion_depth: float = 0.0,
) -> CollisionFlags:
    """Collision flags of each grasp's open gripper against a plane and observed points.

    Args:
        grasps: (G, 4, 4) grasp poses, the cloud's frame.
        obstacles: (M, 3) observed points the gripper must not enclose in its boxes (the scene
            cloud without the plane's inliers), the cloud's frame; M may be 0.
        plane: the support plane, or None.
        gripper: gripper name or spec (its collision boxes).
        margin: clearance, metres: boxes are grown by ``margin`` for the points, and must stay
            ``margin`` above the plane.
        min_points: observed points inside the boxes that make a collision (more than 1
            tolerates depth noise).
        viewpoint: (3,) where the camera that saw ``obstacles`` was, the cloud's frame; with
            ``occlusion_depth > 0`` the share of each gripper's volume in the unseen space just
            behind the observed surface is measured too (:func:`occluded_points`); a
            :class:`SeenSurface` of ``obstacles`` built once may stand for it. None: not.
        occlusion_depth: thickness behind the observed surface taken as occupied, metres.
    Returns:
        The flags.
    """
    g = np.asarray(grasps, dtype=np.float64)
    if g.ndim != 3 or g.shape[1:] != (4, 4):
        raise ValueError(f"grasps: expected (G, 4, 4) poses, got {g.shape}")
    obs = np.asarray(obstacles, dtype=np.float64).reshape(-1, 3)
    if min_points < 1:
        raise ValueError(f"min_points: expected >= 1, got {min_points}")
    spec = get_gripper(gripper)
    n = len(g)
    on_plane: np.ndarray = np.zeros(n, dtype=bool)
    if plane is not None and n:
        corners = gripper_box_corners(spec).reshape(-1, 3)  # (B * 8, 3)
        world = np.einsum("gij,cj->gci", g[:, :3, :3], corners) + g[:, None, :3, 3]
        on_plane = np.asarray((plane.distance(world) < margin).any(axis=1))
    counts = np.zeros(n, dtype=np.int64)
    if len(obs) and n:
        lo, hi = box_bounds(spec, margin)  # (B, 3)
        for s, x, y, z in grasp_frame_chunks(g, obs, lo, hi):
            counts[s : s + len(x)] = inside_boxes(x, y, z, lo, hi).sum(axis=1)
    share = np.zeros(n)
    if viewpoint is not None and occlusion_depth > 0 and len(obs) and n:
        seen = viewpoint if isinstance(viewpoint, SeenSurface) else SeenSurface(obs, viewpoint)
        occluded = seen.occluded_points(g, spec, occlusion_depth)
        share = occluded / len(gripper_volume_points(spec))
    return CollisionFlags(on_plane, counts >= min_points, counts, share)


def check_margin(
    margin: object, name: str = "collision_margin", what: str = "a clearance >= 0 in metres"
) -> float:
    """A finite number >= 0 (by default a clearance in metres), else a ``ValueError`` naming
    ``name`` and saying ``what`` was expected."""
    if isinstance(margin, bool) or not isinstance(margin, int | float | np.floating | np.integer):
        raise ValueError(f"{name}: expected {what}, got {margin!r}")
    m = float(margin)
    if not np.isfinite(m) or m < 0:
        raise ValueError(f"{name}: expected {what}, got {m}")
    return m


def as_plane(plane: object, name: str = "plane") -> Plane | None:
    """``None``, a :class:`Plane`, or ``[a, b, c, d]`` coefficients as a plane.

    A given :class:`Plane` must have a finite unit normal and a finite offset (a ``ValueError``
    naming ``name`` otherwise); coefficients are normalised (:meth:`Plane.from_coefficients`).
    """
    if plane is None:
        return None
    if isinstance(plane, Plane):
        n = np.asarray(plane.normal, np.float64)
        if n.shape != (3,) or not np.isfinite(n).all() or not np.isfinite(plane.offset):
            raise ValueError(f"{name}: expected a finite normal and offset, got {plane}")
        if abs(float(np.linalg.norm(n)) - 1.0) > 1e-6:
            raise ValueError(
                f"{name}: expected a unit normal, got length {float(np.linalg.norm(n)):.6g}; "
                "build it with Plane.from_coefficients([a, b, c, d]) to normalise it"
            )
        return plane
    return Plane.from_coefficients(plane, name)


def collision_aware_order(scores: np.ndarray, collides: np.ndarray) -> np.ndarray:
    """Indices best first: every free grasp before every colliding one, by score within each.

    The one ranking of :class:`cgs.GraspSampler`, ``python -m cgs.sample`` and the benchmark
    (ties keep sampling order).

    Args:
        scores: (G,) higher is better.
        collides: (G,) bool collision flags (:attr:`CollisionFlags.any`).
    """
    s = np.asarray(scores, np.float64)
    c = np.asarray(collides, bool)
    if s.shape != c.shape or s.ndim != 1:
        raise ValueError(f"collides: expected shape {s.shape} like scores, got {c.shape}")
    return np.lexsort((-s, c))
