"""One target area, several samplers: the grasps each one executed, held or not, side by side.

:func:`draw_comparison_png` draws one 3-D panel per sampler: the cloud in grey, the target area
in red, and the executed grasps as gripper markers, green where the shake test held the object
and black where it did not. :func:`pick_target` chooses the target the demo shows.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cgs.geometry import GripperSpec
from cgs.viz.markers import segments_at
from cgs.viz.picture import display_rotation

__all__ = ["Panel", "draw_comparison_png", "pick_target"]

HELD, DROPPED = "#1a9641", "#202020"


@dataclass
class Panel:
    """What one sampler executed on the target.

    Attributes:
        title: the panel's title (the sampler's name and its figures).
        grasps: (G, 4, 4) executed grasps, the cloud's frame.
        success: (G,) bool, the shake test's verdicts.
    """

    title: str
    grasps: np.ndarray
    success: np.ndarray


def pick_target(
    targets: Sequence[np.ndarray],
    shares: dict[int, float],
    success: dict[int, float] | None = None,
    min_share: float = 0.05,
    max_share: float = 0.3,
) -> int:
    """The target a comparison picture shows: a typical small area, not the hardest one.

    The rule: among the targets every sampler executed grasps on whose area covers
    ``min_share`` to ``max_share`` of the cloud (small enough that the constraint matters, big
    enough to see; all common targets above ``min_share`` when none is in the range, then all
    common targets), the one whose success (mean over the samplers of the share of executed
    grasps held) is the median, the lower median for an even count; ties by the smaller area.
    Without ``success``, the smallest area in the range.

    Args:
        targets: per sampler, the target indices it executed grasps on.
        shares: target index -> the area's share of the cloud.
        success: target index -> mean success over the samplers, or None.
        min_share, max_share: the range of area shares considered.

    Raises:
        ValueError: no target was executed by every sampler.
    """
    common = set.intersection(*(set(np.asarray(t).tolist()) for t in targets)) if targets else set()
    if not common:
        raise ValueError("targets: expected a target executed by every sampler, found none")
    pool = [i for i in common if min_share <= shares.get(i, 1.0) <= max_share]
    pool = pool or [i for i in common if shares.get(i, 1.0) >= min_share] or sorted(common)
    if success is None:
        return int(min(pool, key=lambda i: (shares.get(i, 1.0), i)))
    ranked = sorted(pool, key=lambda i: (success.get(i, 0.0), shares.get(i, 1.0), i))
    return int(ranked[(len(ranked) - 1) // 2])


def draw_comparison_png(
    path: str | Path,
    points: np.ndarray,
    target_mask: np.ndarray,
    panels: Sequence[Panel],
    gripper: str | GripperSpec = "panda",
    up: tuple[float, float, float] = (0.0, -1.0, 0.0),
    title: str = "",
) -> Path:
    """Draw one panel per sampler to a PNG.

    Args:
        path: the .png to write.
        points: (N, 3) the target's cloud.
        target_mask: (N,) bool, the target area.
        panels: what each sampler executed.
        gripper: the gripper the markers are drawn for.
        up: the scene's up direction in the cloud's frame (``-y``: an OpenCV camera).
        title: figure title.

    Returns:
        ``Path(path)``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    if not panels:
        raise ValueError("panels: expected at least one sampler's grasps, got none")
    R = display_rotation(np.asarray(up))
    pts = np.asarray(points, np.float64) @ R.T
    tgt = np.asarray(target_mask, bool)
    segs = [
        segments_at(p.grasps, gripper) @ R.T if len(p.grasps) else np.zeros((0, 4, 2, 3))
        for p in panels
    ]
    focus = np.concatenate([pts, *[s.reshape(-1, 3) for s in segs]])
    lo, hi = focus.min(axis=0), focus.max(axis=0)
    centre, half = (lo + hi) / 2, float((hi - lo).max()) / 2 * 1.05 + 1e-3
    fig = plt.figure(figsize=(4.2 * len(panels), 4.4))
    for k, (panel, seg) in enumerate(zip(panels, segs, strict=True)):
        ax = fig.add_subplot(1, len(panels), k + 1, projection="3d")
        for mask, size, color in ((~tgt, 2.0, "#8a8a8a"), (tgt, 5.0, "#e0301e")):
            p = pts[mask]
            ax.scatter(p[:, 0], p[:, 1], p[:, 2], s=size, c=color, depthshade=False, linewidths=0)
        if len(seg):
            colors = np.where(np.asarray(panel.success, bool), HELD, DROPPED)
            ax.add_collection3d(
                Line3DCollection(
                    seg.reshape(-1, 2, 3), colors=list(np.repeat(colors, 4)), linewidths=1.8
                )
            )
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
        ax.set_zlim(centre[2] - half, centre[2] + half)
        ax.set_box_aspect((1, 1, 1), zoom=1.3)
        ax.view_init(elev=25, azim=-70)
        ax.set_axis_off()
        ax.set_title(panel.title, fontsize=9)
    handles = [
        Line2D([], [], color="#e0301e", marker="o", linestyle="", label="target area"),
        Line2D([], [], color=HELD, label="executed, held"),
        Line2D([], [], color=DROPPED, label="executed, failed"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=8, frameon=False)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.06, top=0.88, wspace=0.0)
    out = Path(path)
    fig.savefig(out, dpi=100, format="png")
    plt.close(fig)
    return out
