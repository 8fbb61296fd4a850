"""The snap (``cgs.sampling.snap``): raw grasps moved to the nearest free pose that closes on the
observed points, and ``cgs.GraspSampler(snap=True)``."""

from __future__ import annotations

import numpy as np
import pytest
import torch
import trimesh

import cgs
from cgs.geometry import get_gripper
from cgs.models import GraspCVAEModule
from cgs.sampling.scene import Plane, gripper_collisions
from cgs.sampling.snap import SNAP_SHIFTS, snap_grasps, snap_shifts

SMALL = {
    "sa_npoints": [32, 8],
    "sa_radii": [0.02, 0.04],
    "sa_nsamples": [16, 16],
    "sa_mlps": [[16, 16], [16, 32], [32, 32]],
}


def _box_cloud() -> np.ndarray:
    """3000 points on a 4 x 6 x 8 cm box standing on z = 0."""
    box = trimesh.creation.box([0.04, 0.06, 0.08])
    box.apply_translation([0.0, 0.0, 0.04])
    return np.asarray(box.sample(3000, seed=0))


def _from_above(center: np.ndarray) -> np.ndarray:
    """A grasp approaching down -z, closing along x, its center point at ``center``."""
    T = np.eye(4)
    T[:3, :3] = np.stack([[1.0, 0, 0], [0, -1.0, 0], [0, 0, -1.0]], axis=1)
    T[:3, 3] = center - T[:3, :3] @ np.asarray(get_gripper("panda").center_point)
    return T


def test_shifts_grid_is_ordered_and_sized() -> None:
    assert SNAP_SHIFTS.shape == (35, 3)
    np.testing.assert_array_equal(SNAP_SHIFTS[0], 0.0)
    l1 = np.abs(SNAP_SHIFTS).sum(axis=1)
    assert np.all(np.diff(l1) >= -1e-12)
    assert np.all(SNAP_SHIFTS[:, 2] <= 0) and np.all(SNAP_SHIFTS[:, 1] == 0)
    assert snap_shifts(closing=0.02, back=0.03).shape == (11 * 7, 3)


def test_snap_frees_a_grasp_off_centre_and_too_deep() -> None:
    pts = _box_cloud()
    good = _from_above(np.array([0.0, 0.0, 0.06]))  # across the 4 cm side, 2 cm down
    off = _from_above(np.array([0.024, 0.0, 0.06]))  # 2.4 cm off: the -x finger in the box
    deep = _from_above(np.array([0.0, 0.0, 0.06]))
    deep[:3, 3] += np.array([0.0, 0.0, -0.015])  # 1.5 cm deeper: the palm in the box's top
    g = np.stack([good, off, deep])
    assert gripper_collisions(g, pts).cloud.tolist() == [False, True, True]
    res = snap_grasps(g, pts, margin=0.003)
    assert res.found.tolist() == [True, True, True]
    assert res.moved.tolist() == [False, True, True]
    assert not gripper_collisions(res.poses, pts, margin=0.003).cloud.any()
    # The off-centre grasp moved along its closing axis only, toward the box; the deep one back
    # along its approach: orientations never change.
    np.testing.assert_allclose(res.poses[:, :3, :3], g[:, :3, :3])
    assert res.shift[1, 0] != 0 and res.shift[1, 2] == 0
    assert res.shift[2, 2] < 0
    np.testing.assert_allclose(
        res.poses[:, :3, 3], g[:, :3, 3] + np.einsum("gij,gj->gi", g[:, :3, :3], res.shift)
    )


def test_snap_leaves_what_it_cannot_free_and_respects_the_plane() -> None:
    pts = _box_cloud()
    inside = _from_above(np.array([0.0, 0.0, 0.0]))  # palm 6 cm deep in the box
    empty = _from_above(np.array([0.0, 0.3, 0.06]))  # 30 cm away: nothing to close on
    res = snap_grasps(np.stack([inside, empty]), pts)
    assert res.found.tolist() == [False, False]
    np.testing.assert_array_equal(res.poses, np.stack([inside, empty]))
    # A 3 cm high box on a table, grasped from above with the center point at half its height:
    # the fingertips (2.3 cm beyond the center point) end 8 mm below the table.
    low_box = trimesh.creation.box([0.04, 0.06, 0.03])
    low_box.apply_translation([0.0, 0.0, 0.015])
    side = np.asarray(low_box.sample(3000, seed=0))
    side = side[side[:, 2] > 1e-4]  # the table's points removed, as a user's pipeline does
    table = Plane.from_coefficients([0, 0, 1, 0])
    sunk = _from_above(np.array([0.0, 0.0, 0.015]))
    assert gripper_collisions(sunk[None], side, table).plane.tolist() == [True]
    without = snap_grasps(sunk[None], side)
    assert without.found[0] and not without.moved[0]  # free of the points: left alone
    res = snap_grasps(sunk[None], side, table, margin=0.003)
    # Backed off by the smallest shift that clears the table by 3 mm: 15 mm (10 mm leaves 2).
    assert res.found[0]
    np.testing.assert_allclose(res.shift[0], [0.0, 0.0, -0.015], atol=1e-12)
    assert not gripper_collisions(res.poses, side, table, margin=0.003).any[0]


def _between_count(poses: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Observed points in each pose's closing region (the fingers' sweep, 5 mm wider)."""
    fp = get_gripper("panda").box("finger_pos")
    local = np.einsum("gji,gnj->gni", poses[:, :3, :3], pts[None] - poses[:, None, :3, 3])
    x, y, z = local[..., 0], local[..., 1], local[..., 2]
    inner, half_y = float(fp.min[0]), float(fp.max[1]) + 0.005
    return ((np.abs(x) < inner) & (np.abs(y) < half_y) & (z > fp.min[2]) & (z < fp.max[2])).sum(
        axis=1
    )


IRREGULAR = np.vstack([SNAP_SHIFTS[:30], [[0.002, 0.001, -0.003]]])  # not a grid: the loop


@pytest.mark.parametrize("shifts", [SNAP_SHIFTS, IRREGULAR], ids=["grid", "irregular"])
def test_snap_takes_the_first_valid_shift_of_a_brute_force_search(shifts: np.ndarray) -> None:
    # 60 grasps near the box's surface, roughly toward its centre: each shift of each grasp checked
    # one by one with the collision check and a direct count of the points between the fingers.
    pts = _box_cloud()
    table = Plane.from_coefficients([0, 0, 1, 0.0])
    rng = np.random.default_rng(3)
    grasps = []
    for i in range(60):
        c = pts[i] + rng.uniform(-0.01, 0.01, 3)  # near the surface, approaching it
        a = np.array([0.0, 0.0, 0.04]) - c + rng.normal(scale=0.02, size=3)
        a /= np.linalg.norm(a)
        x = np.cross(a, rng.normal(size=3))
        x /= np.linalg.norm(x)
        T = np.eye(4)
        T[:3, :3] = np.stack([x, np.cross(a, x), a], axis=1)
        T[:3, 3] = c - T[:3, :3] @ np.asarray(get_gripper("panda").center_point)
        grasps.append(T)
    g = np.stack(grasps)
    res = snap_grasps(g, pts, table, margin=0.002, shifts=shifts)
    order = shifts[np.argsort(np.abs(shifts).sum(axis=1), kind="stable")]
    expect_first = np.full(len(g), -1)
    for k, s in enumerate(order):
        moved = g.copy()
        moved[:, :3, 3] += g[:, :3, :3] @ s
        flags = gripper_collisions(moved, pts, table, margin=0.002)
        ok = ~flags.cloud & ~flags.plane & (_between_count(moved, pts) >= 3)
        expect_first[(expect_first < 0) & ok] = k
    found = expect_first >= 0
    assert 0.2 < found.mean() < 0.95 and res.moved.any()  # both paths, and moves, checked
    np.testing.assert_array_equal(res.found, found)
    np.testing.assert_allclose(res.shift[found], order[expect_first[found]])
    np.testing.assert_allclose(res.poses[~found], g[~found])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"margin": -0.001}, "snap_margin"),
        ({"margin": "3mm"}, "snap_margin"),
        ({"min_between": 0}, "min_between"),
        ({"shifts": np.zeros((0, 3))}, "shifts"),
        ({"shifts": np.full((2, 3), np.nan)}, "shifts"),
    ],
)
def test_bad_snap_arguments_are_named(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        snap_grasps(np.eye(4)[None], np.zeros((5, 3)), **kwargs)
    with pytest.raises(ValueError, match="grasps"):
        snap_grasps(np.eye(4), np.zeros((5, 3)))
    with pytest.raises(ValueError, match="obstacles"):
        snap_grasps(np.eye(4)[None], np.zeros((5, 2)))


def test_grasp_sampler_snaps_before_scoring(monkeypatch: pytest.MonkeyPatch) -> None:
    torch.manual_seed(0)
    model = GraspCVAEModule(input_mode="vcgs", in_features=1, hidden=32, attention_dim=16, **SMALL)
    rng = np.random.default_rng(0)
    p = rng.normal(size=(1500, 3))
    centre = np.array([0.1, -0.2, 0.6])
    pts = 0.025 * p / np.linalg.norm(p, axis=1, keepdims=True) + centre
    mask = pts[:, 2] > centre[2] + 0.01
    # The CVAE's grasps (network frame: the cloud's centroid at the origin): from above at the
    # ball's top, off centre along the closing axis by up to 2 cm and up to 1.5 cm too deep.
    local = centre - pts.mean(axis=0)
    raw = []
    for dx, dz in zip(rng.uniform(-0.02, 0.02, 40), rng.uniform(0.0, 0.015, 40), strict=True):
        T = _from_above(local + np.array([dx, 0.0, 0.012 - dz]))
        raw.append(T)
    raw_t = torch.from_numpy(np.stack(raw).astype(np.float32))
    monkeypatch.setattr(model, "sample", lambda *a, **k: raw_t.clone())
    plain = cgs.GraspSampler(model).sample(pts, mask, n=40, seed=1)
    snapped = cgs.GraspSampler(model, snap=True).sample(pts, mask, n=40, seed=1)
    ref = snap_grasps(plain.poses, pts, margin=0.003)
    assert plain.collides.mean() > 0.3 and ref.found.mean() > 0.8
    assert snapped.collides.mean() < plain.collides.mean() - 0.2
    np.testing.assert_allclose(snapped.poses, ref.poses, atol=1e-5)
    # Every grasp the snap found a pose for is free; the others are as sampled.
    assert not snapped.collides[ref.found].any()
    np.testing.assert_array_equal(snapped.collides[~ref.found], plain.collides[~ref.found])
    # Grasps says which ones the snap moved, and keeps it through ranking.
    np.testing.assert_array_equal(snapped.snapped, ref.moved)
    assert 0 < snapped.snapped.sum() < 40 and not plain.snapped.any()
    best = snapped.order()[:10]
    np.testing.assert_array_equal(snapped.top(10).snapped, ref.moved[best])
    # Off with the collision check (the paper's protocol): the grasps as sampled.
    paper = cgs.GraspSampler(model, snap=True, collision_check=False).sample(
        pts, mask, n=40, seed=1
    )
    np.testing.assert_allclose(paper.poses, plain.poses)
    assert not paper.snapped.any()
    with pytest.raises(ValueError, match="snap_margin"):
        cgs.GraspSampler(model, snap=True, snap_margin=-1.0)
    with pytest.raises(ValueError, match="snap"):
        cgs.GraspSampler(model, snap="yes")
