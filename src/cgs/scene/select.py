"""The support plane and the object cut out of the scene, subsampled for the sampler.

``plane=auto`` (the default) fits the dominant plane by RANSAC and keeps it only when it lies
under the selected object (:func:`supports`): the object's cluster above it touches it (its
lowest points within :data:`CONTACT_M`) and most of its inliers lie outside the object's
footprint (a table reaches beyond what stands on it; a face of the object does not). When the
first plane fails, the second dominant plane is tried (a wall, then the table); else there is no
plane, and the summary says why.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from cgs.geometry import check_cloud, farthest_point_sampling
from cgs.io import TargetSpec, target_mask
from cgs.sampling.scene import Plane, fit_plane
from cgs.scene.config import SampleConfig
from cgs.scene.inputs import SceneInput, load_input

__all__ = [
    "Prepared",
    "SupportPlane",
    "find_plane",
    "object_cloud",
    "prepare",
    "select_object",
    "supports",
]

log = logging.getLogger("cgs.sample")

FPS_POOL = 4
"""The object cloud is thinned at random to this many times ``num_points`` before FPS."""

CLUSTER_RADIUS_M = 0.015
"""Points closer than this are one object when the object is cut out above the plane."""

CLUSTER_VOXEL_M = 0.004
"""The points above the plane are clustered one per voxel of this side (a 640x480 image holds
~100 object points per cm^2: linking them all would cost seconds)."""

CONTACT_M = 0.02
"""``plane=auto``: the object's lowest points lie within ``plane_threshold`` plus this of a
plane it stands on."""

FOOTPRINT_M = 0.02
"""``plane=auto``: inliers farther than this (in the plane) from the object's footprint are
the plane's own; a support plane has most of its inliers there."""

AUTO_PLANES = 2
"""``plane=auto``: dominant planes tried in turn (each fitted to the points off the last)."""


@dataclass
class SupportPlane:
    """The plane chosen for a scene.

    Attributes:
        plane: the support plane (with its inliers over every input point), or None.
        mode: the ``plane=`` setting it came from.
        note: what was found, for the summary (``plane=auto`` says why it took a plane or none).
    """

    plane: Plane | None
    mode: str
    note: str


def select_object(
    scene: SceneInput, plane: Plane | None, target: np.ndarray, threshold: float, warn: bool = True
) -> np.ndarray:
    """(N,) bool, the object's points.

    The object mask when given; without one and with a plane, the connected cluster of points
    above the plane (:data:`CLUSTER_RADIUS_M` neighbourhoods between :data:`CLUSTER_VOXEL_M`
    voxels) that holds most target points (the largest cluster for ``target=all``); with
    neither, the whole input.
    """
    obj = scene.object_mask.copy() if scene.object_mask is not None else np.ones(len(target), bool)
    if plane is None:
        if warn and scene.object_mask is None and scene.kind == "depth":
            log.warning(
                "the object is the whole depth image (table and background too): give "
                "object_mask=MASK.png or plane=ransac to cut the object out"
            )
        return obj
    obj &= plane.distance(scene.points) > threshold
    if scene.object_mask is None and obj.any():
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components

        idx = np.flatnonzero(obj)
        cells = np.floor(scene.points[idx] / CLUSTER_VOXEL_M).astype(np.int64)
        _, first, voxel = np.unique(cells, axis=0, return_index=True, return_inverse=True)
        voxel = voxel.reshape(-1)
        rep = scene.points[idx[first]]  # one point per voxel
        pairs = cKDTree(rep).query_pairs(CLUSTER_RADIUS_M, output_type="ndarray")
        graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), (len(rep), len(rep)))
        _, vlabel = connected_components(graph, directed=False)
        label = vlabel[voxel]
        votes = np.bincount(label, weights=target[idx].astype(float), minlength=label.max() + 1)
        if target[idx].all():  # target=all: the largest cluster
            votes = np.bincount(label)
        keep = np.zeros(len(target), bool)
        keep[idx[label == int(votes.argmax())]] = True
        obj = keep
    return obj


def supports(
    scene: SceneInput, plane: Plane, target: np.ndarray, threshold: float
) -> tuple[bool, str]:
    """Whether ``plane`` lies under the object that holds the target, and why (or why not)."""
    assert plane.inliers is not None
    obj = select_object(scene, plane, target, threshold, warn=False)
    if not (obj & target).any():
        return False, "the target lies on or below it"
    pts = scene.points
    lowest = float(plane.distance(pts[obj]).min())
    if lowest > threshold + CONTACT_M:
        return False, f"the object does not touch it (its lowest point {lowest:.3f} m above)"
    # In-plane coordinates: the object's footprint against the plane's inliers.
    basis = np.linalg.svd(plane.normal[None])[2][1:]  # (2, 3) orthonormal, in the plane
    rng = np.random.default_rng(0)
    inl = np.flatnonzero(plane.inliers)
    inl = inl if len(inl) <= 20000 else rng.choice(inl, 20000, replace=False)
    foot = pts[obj] if obj.sum() <= 20000 else pts[rng.choice(np.flatnonzero(obj), 20000, False)]
    dist, _ = cKDTree(foot @ basis.T).query(pts[inl] @ basis.T, k=1)
    beyond = float((dist > FOOTPRINT_M).mean())
    if beyond < 0.5:
        return False, (
            f"it is part of the object ({100 * (1 - beyond):.0f} % of its points lie within "
            f"{FOOTPRINT_M} m of the object's footprint)"
        )
    return True, "under the object"


def _orient(plane: Plane, scene: SceneInput, target: np.ndarray) -> Plane:
    """Turn the normal to the free side: the camera's side for a depth image (it sees the
    table's top), else the side of most target points (fit_plane's guess for ``target=all``)."""
    if scene.kind == "depth":
        flip = plane.offset < 0  # the camera, at the origin, is below it
    elif not target.all():
        flip = float(np.median(plane.distance(scene.points[target]))) < 0
    else:
        flip = False
    return Plane(-plane.normal, -plane.offset, plane.inliers) if flip else plane


def find_plane(cfg: SampleConfig, scene: SceneInput, target: np.ndarray) -> SupportPlane:
    """The support plane: none, fitted by RANSAC, given (with its inliers), or ``auto``."""
    points = scene.points
    if cfg.plane == "none":
        return SupportPlane(None, "none", "none (plane=none)")
    if cfg.plane == "given":
        plane = Plane.from_coefficients(cfg.plane_coefficients, "plane_coefficients")
        inliers = np.abs(plane.distance(points)) <= cfg.plane_threshold
        return SupportPlane(Plane(plane.normal, plane.offset, inliers), "given", "given")
    if cfg.plane == "ransac":
        plane = fit_plane(points, cfg.plane_threshold, cfg.plane_iterations, cfg.seed)
        return SupportPlane(plane, "ransac", _share(plane, len(points)))
    rest = np.ones(len(points), bool)
    why: list[str] = []
    for k in range(AUTO_PLANES):
        try:
            fit = fit_plane(points[rest], cfg.plane_threshold, cfg.plane_iterations, cfg.seed + k)
        except ValueError:
            why.append("no plane holds 10 % of the points" if k == 0 else "no other plane")
            break
        inliers = np.abs(fit.distance(points)) <= cfg.plane_threshold
        plane = _orient(Plane(fit.normal, fit.offset, inliers), scene, target)
        ok, reason = supports(scene, plane, target, cfg.plane_threshold)
        if ok:
            return SupportPlane(plane, "auto", f"{_share(plane, len(points))}, {reason}")
        why.append(f"the {'first' if k == 0 else 'second'} dominant plane: {reason}")
        rest &= ~inliers
        if rest.sum() < 3:
            break
    return SupportPlane(None, "auto", f"none: no support plane under the object ({'; '.join(why)})")


def _share(plane: Plane, n: int) -> str:
    assert plane.inliers is not None
    k = int(plane.inliers.sum())
    return f"fitted: {k} points ({100 * k / max(n, 1):.0f} %)"


def object_cloud(
    points: np.ndarray, mask: np.ndarray, num_points: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Subsample ``points`` (with their target ``mask``) to ``num_points``: farthest points when
    there are more, repeats drawn at random when there are fewer (as the training clouds are)."""
    if len(points) > num_points:
        # FPS costs N per pick: thin a dense depth cloud at random first (to FPS_POOL x picks).
        pool = np.arange(len(points))
        if len(points) > FPS_POOL * num_points:
            pool = np.sort(rng.choice(len(points), FPS_POOL * num_points, replace=False))
        pick = farthest_point_sampling(
            points[pool], num_points, start_idx=int(rng.integers(len(pool)))
        )
        idx = pool[np.asarray(pick)]
        if not mask[idx].any():  # keep the target visible when FPS missed a tiny area
            idx[-1] = int(rng.choice(np.flatnonzero(mask)))
    else:
        extra = rng.choice(len(points), num_points - len(points), replace=True)
        idx = np.concatenate([np.arange(len(points)), extra])
    return points[idx], mask[idx]


@dataclass
class Prepared:
    """The input cut down to what the sampler sees.

    Attributes:
        scene: every input point.
        support: the support plane chosen (:attr:`plane` is its plane, or None).
        object_mask: (N,) bool, the object's input points.
        target_mask: (N,) bool, the target area's input points on the object.
        points: (num_points, 3) the object cloud given to the sampler.
        points_target: (num_points,) bool, its target flags.
    """

    scene: SceneInput
    support: SupportPlane
    object_mask: np.ndarray
    target_mask: np.ndarray
    points: np.ndarray
    points_target: np.ndarray

    @property
    def plane(self) -> Plane | None:
        """The support plane, or None."""
        return self.support.plane

    @property
    def obstacles(self) -> np.ndarray:
        """(M, 3) the observed points a gripper must not enclose: the scene minus the plane's."""
        plane = self.plane
        if plane is not None and plane.inliers is not None:
            return self.scene.points[~plane.inliers]
        return self.scene.points


def prepare(cfg: SampleConfig, spec: TargetSpec) -> Prepared:
    """Read the input, select the target, find the plane, cut the object out, subsample it."""
    scene = load_input(cfg)
    target = target_mask(scene.points, spec, scene.pixels, scene.image_shape)
    support = find_plane(cfg, scene, target)
    plane = support.plane
    obj = select_object(scene, plane, target, cfg.plane_threshold)
    on_obj = target & obj
    if not on_obj.any():
        where = [
            *(["on or below the support plane"] if plane is not None else []),
            *(["outside object_mask"] if scene.object_mask is not None else []),
        ]
        raise ValueError(
            f"target ({spec.describe()}): its {int(target.sum())} points are all off the object "
            f"({' or '.join(where) or 'outside the object'}); aim the target at the object"
        )
    obj_pts = check_cloud(
        scene.points[obj], f"object cloud of input {cfg.input}", min_points=cfg.min_points
    )
    pts, mask = object_cloud(obj_pts, on_obj[obj], cfg.num_points, np.random.default_rng(cfg.seed))
    return Prepared(scene, support, obj, on_obj, pts, mask)
