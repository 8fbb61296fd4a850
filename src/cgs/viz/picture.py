"""A PNG of sampled grasps, drawn offscreen (matplotlib's Agg backend: no display needed).

Two 3-D views of the region around the object: the scene points in grey, the object in a darker
grey, the target area in red, and the best grasps as gripper markers coloured by score (bright
is better). The first view looks from the camera's side (``up`` is the scene's up direction in
the input frame: ``-y`` for an OpenCV camera frame, ``+z`` for a robot base), the second from
90 degrees to its right.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cgs.geometry import GripperSpec
from cgs.viz.markers import score_colors, segments_at

__all__ = ["display_rotation", "draw_grasps_png"]


def display_rotation(up: np.ndarray) -> np.ndarray:
    """(3, 3) rotation taking input coordinates to display ones whose ``+z`` is ``up``.

    For the OpenCV camera frame (``up = -y``) display ``x`` stays the image's right, and display
    ``y`` points away from the camera, so matplotlib's ``azim=-90`` looks as the camera does.
    """
    z = np.asarray(up, dtype=np.float64)
    z = z / np.linalg.norm(z)
    ref = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    x = ref - (ref @ z) * z
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return np.stack([x, y, z])


def draw_grasps_png(
    path: str | Path,
    points: np.ndarray,
    object_mask: np.ndarray,
    target_mask: np.ndarray,
    grasps: np.ndarray,
    scores: np.ndarray,
    gripper: str | GripperSpec = "panda",
    up: tuple[float, float, float] = (0.0, -1.0, 0.0),
    title: str = "",
    max_points: int = 6000,
    seed: int = 0,
    score_label: str = "grasp score",
) -> Path:
    """Draw the scene and the grasps to a PNG.

    Args:
        path: the .png to write.
        points: (N, 3) input points (whole scene), metres, input frame.
        object_mask: (N,) bool, the object's points.
        target_mask: (N,) bool, the target area's points.
        grasps: (G, 4, 4) grasps to draw (the best ones), input frame.
        scores: (G,) their scores (colours).
        gripper: the gripper the markers are drawn for.
        up: the scene's up direction, input frame.
        title: figure title.
        max_points: points drawn at most per class (a random subset beyond).
        seed: randomness of that subset.
        score_label: what the colour bar says ``scores`` are.

    Returns:
        ``Path(path)``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    R = display_rotation(np.asarray(up))
    pts = np.asarray(points, dtype=np.float64) @ R.T
    obj, tgt = np.asarray(object_mask, bool), np.asarray(target_mask, bool)
    seg = segments_at(grasps, gripper) @ R.T if len(grasps) else np.zeros((0, 4, 2, 3))
    colors = score_colors(scores)

    # The region shown: the object and the markers, plus a margin.
    focus = np.concatenate([pts[obj], seg.reshape(-1, 3)]) if obj.any() else pts
    lo, hi = focus.min(axis=0), focus.max(axis=0)
    centre, half = (lo + hi) / 2, float((hi - lo).max()) / 2 * 1.1 + 1e-3
    near = np.all(np.abs(pts - centre) <= half, axis=1)

    rng = np.random.default_rng(seed)

    def subset(mask: np.ndarray) -> np.ndarray:
        idx = np.flatnonzero(mask)
        return pts[rng.choice(idx, max_points, replace=False) if len(idx) > max_points else idx]

    layers = [
        (subset(near & ~obj), 1.0, "#c8c8c8", "scene"),
        (subset(obj & ~tgt), 2.0, "#707070", "object"),
        (subset(tgt), 4.0, "#e0301e", "target area"),
    ]
    fig = plt.figure(figsize=(10, 4.8))
    for k, (elev, azim) in enumerate([(20, -90), (20, 0)]):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        for p, size, color, label in layers:
            if len(p):
                ax.scatter(
                    p[:, 0],
                    p[:, 1],
                    p[:, 2],
                    s=size,
                    c=color,
                    label=label,
                    depthshade=False,
                    linewidths=0,
                )
        if len(seg):
            lines = seg.reshape(-1, 2, 3)
            ax.add_collection3d(
                Line3DCollection(lines, colors=np.repeat(colors, 4, axis=0), linewidths=2.0)
            )
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
        ax.set_zlim(centre[2] - half, centre[2] + half)
        ax.set_box_aspect((1, 1, 1), zoom=1.35)
        ax.view_init(elev=elev, azim=azim)
        ax.set_axis_off()
        if k == 0:
            ax.legend(loc="upper left", fontsize=8, markerscale=3, frameon=False)
    if len(scores):
        lo, hi = float(np.min(scores)), float(np.max(scores))
        if hi <= lo:  # one score for all: the bar still shows where it lies (mid-scale)
            lo, hi = lo - 0.5, hi + 0.5
        sm = plt.cm.ScalarMappable(cmap="viridis", norm=matplotlib.colors.Normalize(lo, hi))
        cbar = fig.colorbar(sm, cax=fig.add_axes((0.9, 0.2, 0.015, 0.6)))
        cbar.set_label(score_label)
    fig.subplots_adjust(left=0.0, right=0.88, bottom=0.0, top=0.92, wspace=0.0)
    if title:
        fig.suptitle(title, fontsize=10)
    out = Path(path)
    fig.savefig(out, dpi=110, format="png")
    plt.close(fig)
    return out
