"""Small stores for tests and smoke runs (others' tests use :func:`build_tiny_store`)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from cgs.data.config import (
    BuiltinObjectsConfig,
    CongConfig,
    GenerateConfig,
    GraspConfig,
    LabelConfig,
    RenderConfig,
    SplitConfig,
)

if TYPE_CHECKING:
    import numpy as np

    from cgs.data.record import ObjectRecord

__all__ = ["build_tiny_store", "synthetic_record", "tiny_config"]

TINY_FAMILIES = ["box", "cylinder", "mug"]


def tiny_config(
    path: str | Path, label: str = "sim", objects: int = 3, views: int = 2
) -> GenerateConfig:
    """The config of :func:`build_tiny_store`."""
    return GenerateConfig(
        out=str(path),
        objects=BuiltinObjectsConfig(count=objects, seed=0, families=TINY_FAMILIES),
        sim=None,
        workers=1,
        progress=False,
        stats=False,
        grasps=GraspConfig(num_candidates=64, hard_negatives=12, collision_points=1500),
        label=LabelConfig(method=label),
        render=RenderConfig(views=views, width=160, height=120),
        cong=CongConfig(num_queries=16),
        split=SplitConfig(val_fraction=0.34, test_fraction=0.34),
    )


def build_tiny_store(
    path: str | Path, label: str = "sim", objects: int = 3, views: int = 2
) -> Path:
    """Build a tiny but real CONG store at ``path`` with the real pipeline (about 5-10 s).

    Three builtin objects (a box, a cylinder, a mug: one per split), two views each, 16 target
    areas per view, 64 candidate grasps + 12 perturbed ones per object, labelled by the shake
    test (``label="sim"``, the paper preset) or by the geometric stand-in (``"geometric"``,
    about 1 s). Reuses an existing store built with the same arguments.

    Returns:
        ``Path(path)``.
    """
    from cgs.data.pipeline import generate

    generate(tiny_config(path, label, objects, views))
    return Path(path)


def synthetic_record(
    index: int,
    rng: np.random.Generator,
    views: int = 4,
    areas_per_view: int = 50,
    grasps: int = 2000,
    positives_per_area: int = 250,
    num_points: int = 1024,
) -> ObjectRecord:
    """A random but internally consistent :class:`~cgs.data.record.ObjectRecord`.

    Real format, fake content: for store round trips and for scale benchmarks (writing 10^5
    examples through the real writer without simulating). Clouds are random points on a sphere,
    grasps random rigid poses, area masks and grasp lists random subsets.
    """
    import numpy as np

    from cgs.data.record import ObjectRecord
    from cgs.geometry import random_rotations

    pose = np.tile(np.eye(4, dtype=np.float32), (grasps, 1, 1))
    pose[:, :3, :3] = random_rotations(grasps, rng)
    pose[:, :3, 3] = rng.normal(0, 0.05, (grasps, 3))
    success = rng.random(grasps) < 0.5
    success[0] = True
    pos = np.flatnonzero(success)
    pts = rng.normal(size=(views, num_points, 3))
    pts = (0.05 * pts / np.linalg.norm(pts, axis=-1, keepdims=True) + [0, 0, 0.5]).astype(
        np.float32
    )
    T = np.tile(np.eye(4, dtype=np.float32), (views, 1, 1))
    T[:, :3, :3] = random_rotations(views, rng)
    T[:, 2, 3] = 0.5
    e = views * areas_per_view
    counts = rng.integers(1, 2 * positives_per_area, e).clip(1, len(pos))
    lists = [np.sort(rng.choice(pos, int(c), replace=False)) for c in counts]
    return ObjectRecord(
        index=index,
        name=f"synthetic_{index:06d}",
        source="synthetic",
        bbox_diagonal=0.17,
        grasp_pose=pose,
        grasp_success=success,
        grasp_outcome=np.where(success, 0, 1).astype(np.int8),
        grasp_source=np.zeros(grasps, np.int8),
        view_points=pts,
        view_T_cam_obj=T,
        view_hits=np.full(views, 5000, np.int32),
        ex_view=np.repeat(np.arange(views), areas_per_view).astype(np.int32),
        ex_query=rng.integers(0, num_points, e).astype(np.int32),
        ex_radius=rng.uniform(0, 0.17, e).astype(np.float32),
        ex_mask=rng.integers(0, 256, (e, num_points // 8)).astype(np.uint8),
        ex_grasp_offsets=np.concatenate([[0], np.cumsum(counts)]).astype(np.int64),
        ex_grasps=np.concatenate(lists).astype(np.int32),
    )
