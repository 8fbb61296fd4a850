"""Benchmark targets: the areas (constrained) or whole views (unconstrained) of a store's split.

Frames: every array of a :class:`Target` is in the view's camera frame, as the store gives it;
``T_cam_obj`` takes object-frame poses (the simulator's) to it.
"""

from __future__ import annotations

import hashlib
from collections import defaultdict
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from cgs.evaluation.config import PICKS
from cgs.geometry import center_points

__all__ = ["Target", "area_key", "load_target", "pick_keyed", "select_targets"]


@dataclass
class Target:
    """One benchmark target.

    Attributes:
        index: the store example (``store[index]``) it comes from.
        object_id: object row in the store.
        object_name: the object's name.
        view_id: view row in the store.
        points: (N, 3) float64 cloud, camera frame.
        mask: (N,) bool target area (all True in unconstrained mode).
        positives: (P, 4, 4) float64 ground-truth successful grasps on the target, camera frame.
        share: fraction of the cloud inside the area.
        radius: the area's CONG radius, metres.
        T_cam_obj: (4, 4) object pose in the camera frame.
        plane: (4,) table plane ``[a, b, c, d]`` of a tabletop view, camera frame (unit normal
            pointing up, towards the object); None for a free view.
        family: the object's family (``wine_glass`` of ``wine_glass_00003``).
        area: ``object/view/area`` (:func:`area_key`): the name of the area in any rebuild of
            the store, which its ``index`` is not.
    """

    index: int
    object_id: int
    object_name: str
    view_id: int
    points: np.ndarray
    mask: np.ndarray
    positives: np.ndarray
    share: float
    radius: float
    T_cam_obj: np.ndarray
    plane: np.ndarray | None = None
    family: str = ""
    area: str = ""

    @property
    def view_kind(self) -> str:
        """ "tabletop" (the view has a table plane) or "free"."""
        return "free" if self.plane is None else "tabletop"


def area_key(store: Any, index: int) -> str:
    """``object/view/area``: store example ``index``'s object name, its view's place among the
    object's views and its FPS area index in that view, which name the same area in any
    rebuild of the store (its place in the store's order does not)."""
    e, obj = store.global_index(int(index))
    view = int(store._scalar("examples/view", e)) - int(store.view_offsets[obj])
    return f"{store.object_names[obj]}/{view}/{int(store._scalar('examples/query', e))}"


def pick_keyed(keys: list[str], objects: list[int], num: int) -> np.ndarray:
    """Positions of ``num`` of the ``keys`` (areas of the ``objects`` rows), in their order.

    Each key is ranked by its SHA-256; every object's best-ranked area comes first (by rank,
    so that ``num`` below the number of objects still visits ``num`` of them), then the rest
    by rank. An area added or dropped changes at most the one or two picks it takes or frees.
    """
    rank = np.array([int.from_bytes(hashlib.sha256(k.encode()).digest()[:8], "big") for k in keys])
    order = np.argsort(rank, kind="stable")
    first: dict[int, int] = {}  # object row -> its best-ranked area, filled in rank order
    for i in order:
        first.setdefault(int(objects[i]), int(i))
    firsts = list(first.values())
    taken = set(firsts)
    rest = [int(i) for i in order if int(i) not in taken]
    return np.sort(np.array((firsts + rest)[:num], np.int64))


def select_targets(
    store: Any, split: str, num_areas: int, mode: str, views: str = "all", pick: str = "keyed"
) -> dict[int, list[int]]:
    """Store indices of the targets, grouped by object row, in store order.

    Args:
        store: a :class:`cgs.data.CongStore` (split "all").
        split: the object split evaluated.
        num_areas: at most this many areas, chosen by ``pick`` (either way a small number
            still visits every object).
        mode: "constrained" (every area) or "unconstrained" (one target per view: its first
            area's index stands for the whole view).
        views: "all", "free" (views without a table plane) or "tabletop" (views with one).
        pick: "keyed" or "spread" (:data:`cgs.evaluation.config.PICKS`).

    Raises:
        ValueError: the split has no target areas (the message lists the areas per split), or
            none of the kind of view asked for.
    """
    areas = store.split_indices(split)
    if views != "all" and len(areas):
        # The example's view row, read without loading the example (clouds, grasps).
        tabletop = np.array(
            [
                store.view_plane(int(store._scalar("examples/view", store.global_index(int(i))[0])))
                is not None
                for i in areas
            ],
            bool,
        )
        keep = tabletop if views == "tabletop" else ~tabletop
        if not keep.any():
            raise ValueError(
                f"benchmark.views: expected {views} views in store {store.path} ({split} "
                f"split), got none of its {len(areas)} areas"
            )
        areas = areas[keep]
    if pick not in PICKS:
        raise ValueError(f"benchmark.pick: expected one of {list(PICKS)}, got {pick!r}")
    if len(areas) > num_areas and pick == "spread":
        areas = areas[np.unique(np.linspace(0, len(areas) - 1, num_areas).round().astype(np.int64))]
    elif len(areas) > num_areas:
        keys = [area_key(store, int(i)) for i in areas]
        objects = [store.global_index(int(i))[1] for i in areas]
        areas = areas[pick_keyed(keys, objects, num_areas)]
    if len(areas) == 0:
        have = {k: len(store.split_indices(k)) for k in ("train", "val", "test")}
        raise ValueError(
            f"benchmark.split: expected a split with target areas in store {store.path}, got "
            f"{split!r}, which has none (areas per split: {have})"
        )
    out: dict[int, list[int]] = defaultdict(list)
    seen: set[int] = set()
    for i in areas:
        e, obj = store.global_index(int(i))
        if mode == "unconstrained":
            # The example's view row, read without loading the example (clouds, grasps).
            view = int(store._scalar("examples/view", e))
            if view in seen:
                continue
            seen.add(view)
        out[obj].append(int(i))
    return dict(out)


def load_target(store: Any, index: int, mode: str, d: float) -> Target:
    """The :class:`Target` of store example ``index``.

    In unconstrained mode the target is the whole view and its positives are the object's
    successful grasps whose center point lies within ``d`` of the view's cloud.
    """
    from cgs.data.objects.procedural import family_of

    ex = store[int(index)]
    points = ex["points"].astype(np.float64)
    T = ex["T_cam_obj"].astype(np.float64)
    if mode == "constrained":
        mask = ex["target_mask"].astype(bool)
        positives = ex["grasps"].astype(np.float64)
    else:
        mask = np.ones(len(points), bool)
        g = store.object_grasps(ex["object_id"])
        positives = T @ g["pose"][g["success"].astype(bool)].astype(np.float64)
        if len(positives):
            dist, _ = cKDTree(points).query(np.asarray(center_points(positives)), k=1)
            positives = positives[dist <= d]
    return Target(
        index=int(index),
        object_id=int(ex["object_id"]),
        object_name=str(ex["object_name"]),
        view_id=int(ex["view_id"]),
        points=points,
        mask=mask,
        positives=positives,
        share=float(mask.mean()),
        radius=float(ex["radius"]),
        T_cam_obj=T,
        plane=store.view_plane(int(ex["view_id"])),
        family=family_of(str(ex["object_name"])),
        area=area_key(store, int(index)),
    )
