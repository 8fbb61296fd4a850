"""Small stores for tests and smoke runs (others' tests use :func:`build_tiny_store`)."""

from __future__ import annotations

from pathlib import Path

from cgs.data.config import (
    BuiltinObjectsConfig,
    CongConfig,
    GenerateConfig,
    GraspConfig,
    LabelConfig,
    RenderConfig,
    SplitConfig,
)

__all__ = ["build_tiny_store", "tiny_config"]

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
        grasps=GraspConfig(num_candidates=40, hard_negatives=12, collision_points=1500),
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
    areas per view, 40 candidate grasps + 12 perturbed ones per object, labelled by the shake
    test (``label="sim"``, the paper preset) or by the geometric stand-in (``"geometric"``,
    about 1 s). Reuses an existing store built with the same arguments.

    Returns:
        ``Path(path)``.
    """
    from cgs.data.pipeline import generate

    generate(tiny_config(path, label, objects, views))
    return Path(path)
