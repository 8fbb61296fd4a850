"""Pictures: a PNG drawn offscreen, a GLB that loads back, a self-contained HTML page."""

from __future__ import annotations

import base64
import re
from pathlib import Path

import numpy as np
import pytest
import trimesh
from PIL import Image

from cgs.geometry import get_gripper
from cgs.viz import (
    build_scene,
    display_rotation,
    draw_grasps_png,
    export_glb,
    export_html,
    gripper_segments,
    score_colors,
    segments_at,
)


@pytest.fixture(scope="module")
def scene() -> dict[str, np.ndarray]:
    """A box cloud with a target patch and three grasps from above."""
    box = trimesh.creation.box([0.04, 0.06, 0.08])
    pts = np.asarray(box.sample(1500, seed=0)) + np.array([0.0, 0.0, 0.5])
    target = pts[:, 2] > 0.53
    grasps = np.tile(np.eye(4), (3, 1, 1))
    grasps[:, :3, 3] = np.array([[0.0, 0.0, 0.38], [0.005, 0.0, 0.38], [-0.005, 0.0, 0.38]])
    return {
        "points": pts,
        "object": np.ones(len(pts), bool),
        "target": target,
        "grasps": grasps,
        "scores": np.array([0.9, 0.5, 0.1]),
    }


def test_markers_follow_the_gripper() -> None:
    for name in ("panda", "robotiq_2f85"):
        spec = get_gripper(name)
        seg = gripper_segments(name)
        assert seg.shape == (4, 2, 3)
        # The finger lines run along the inner pad faces up to the finger tips.
        assert np.isclose(np.abs(seg[2:, :, 0]).max(), spec.box("finger_pos").min[0])
        assert np.isclose(seg[2:, 1, 2].max(), spec.finger_z_range[1])
    pose = np.eye(4)
    pose[:3, 3] = [1.0, 2.0, 3.0]
    np.testing.assert_allclose(segments_at(pose[None])[0], gripper_segments() + pose[:3, 3])


def test_score_colours_and_display_rotation() -> None:
    c = score_colors(np.array([0.0, 1.0, 0.5]))
    assert c.shape == (3, 4)
    assert c[1, 1] > c[0, 1]  # viridis: the best is the brightest (yellow), the worst dark
    same = score_colors(np.array([0.3, 0.3]))
    np.testing.assert_allclose(same[0], same[1])
    R = display_rotation(np.array([0.0, -1.0, 0.0]))
    np.testing.assert_allclose(R @ [0.0, -1.0, 0.0], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(
        R @ [1.0, 0.0, 0.0], [1, 0, 0], atol=1e-12
    )  # image right stays right
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)


def test_png_is_drawn_offscreen(scene: dict[str, np.ndarray], tmp_path: Path) -> None:
    path = draw_grasps_png(
        tmp_path / "g.png",
        scene["points"],
        scene["object"],
        scene["target"],
        scene["grasps"],
        scene["scores"],
        up=(0.0, -1.0, 0.0),
        title="three grasps",
    )
    img = np.asarray(Image.open(path).convert("RGB")).astype(int)
    assert img.shape[0] > 300 and img.shape[1] > 600
    red = (img[..., 0] > 180) & (img[..., 1] < 90) & (img[..., 2] < 70)  # the target's colour
    best = score_colors(scene["scores"])[0, :3] * 255  # the best marker's colour
    marker = np.abs(img - best).sum(axis=-1) < 40
    assert red.sum() > 100 and marker.sum() > 50


def test_glb_loads_back_with_every_marker(scene: dict[str, np.ndarray], tmp_path: Path) -> None:
    s = build_scene(
        scene["points"], scene["object"], scene["target"], scene["grasps"], scene["scores"]
    )
    path = export_glb(s, tmp_path / "g.glb")
    back = trimesh.load(path)
    names = sorted(back.geometry)
    assert [n for n in names if n.startswith("grasp_")] == ["grasp_000", "grasp_001", "grasp_002"]
    assert {"object_points", "target_points"} <= set(names)
    # The markers sit where the grasps are: the best one's box spans its marker segments.
    seg = segments_at(scene["grasps"][:1])[0].reshape(-1, 3)
    lo, hi = back.geometry["grasp_000"].bounds
    assert np.all(lo <= seg.min(0) + 1e-6) and np.all(hi >= seg.max(0) - 1e-6)
    assert np.all(hi - lo < seg.max(0) - seg.min(0) + 0.005)


def test_html_is_self_contained(scene: dict[str, np.ndarray], tmp_path: Path) -> None:
    s = build_scene(
        scene["points"], scene["object"], scene["target"], scene["grasps"], scene["scores"]
    )
    html = export_html(s, tmp_path / "g.html").read_text()
    assert html.lstrip().lower().startswith("<!doctype html") or "<html" in html[:500].lower()
    # No script or stylesheet comes from the network; the scene is inlined as base64 GLB.
    assert not re.search(r"<script[^>]+src=[\"']https?:", html)
    blob = re.search(r"[A-Za-z0-9+/]{1000,}={0,2}", html)
    assert blob is not None and base64.b64decode(blob.group(0))[:4] == b"glTF"


def test_the_picture_shows_a_median_small_area_not_the_hardest() -> None:
    from cgs.viz.compare import pick_target

    shares = {0: 0.02, 1: 0.08, 2: 0.12, 3: 0.2, 4: 0.6, 5: 0.25}
    success = {0: 0.5, 1: 0.0, 2: 0.9, 3: 0.4, 4: 0.7, 5: 0.6}
    executed = [np.arange(6), np.array([1, 2, 3, 4, 5])]  # target 0 only one sampler executed
    # In the 5-30 % range: 1 (0.0), 3 (0.4), 5 (0.6), 2 (0.9): the lower median is target 3.
    assert pick_target(executed, shares, success) == 3
    assert pick_target(executed, shares) == 1  # without successes: the smallest in the range
    assert pick_target([np.array([4])], shares, success) == 4  # nothing in range: what there is
    with pytest.raises(ValueError, match="every sampler"):
        pick_target([np.array([1]), np.array([2])], shares, success)
