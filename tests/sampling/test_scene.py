"""Support plane by RANSAC and the gripper-vs-scene collision flags."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from cgs.geometry import get_gripper, random_rotations
from cgs.sampling.scene import (
    Plane,
    fit_plane,
    gripper_box_corners,
    gripper_collisions,
    gripper_volume_points,
    occluded_points,
)


def _tilted_table_scene(seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A 40 cm table with a 4 x 6 x 8 cm box on it, noisy, in a random rigid frame.

    Returns the points, the rotation R and translation t of that frame (p_frame = R p + t).
    """
    rng = np.random.default_rng(seed)
    table = np.c_[rng.uniform(-0.2, 0.2, (4000, 2)), rng.normal(0, 0.002, 4000)]
    box = trimesh.creation.box([0.04, 0.06, 0.08])
    box.apply_translation([0.0, 0.0, 0.04])
    pts = np.concatenate([table, box.sample(1500, seed=seed)])
    R = random_rotations(1, rng)[0]
    t = np.array([0.05, -0.1, 0.6])
    return pts @ R.T + t, R, t


def test_ransac_finds_the_table_and_points_its_normal_at_the_objects() -> None:
    pts, R, t = _tilted_table_scene()
    plane = fit_plane(pts, threshold=0.008, seed=0)
    up = R @ np.array([0.0, 0.0, 1.0])
    assert np.degrees(np.arccos(np.clip(plane.normal @ up, -1, 1))) < 1.0
    assert abs(plane.distance(t)) < 0.002  # the table's centre lies on it
    assert plane.inliers is not None and plane.inliers[:4000].mean() > 0.99
    height = ((pts - t) @ R)[:, 2]  # above the table, in the table's own frame
    assert not plane.inliers[4000:][height[4000:] > 0.01].any()  # the box is not the table
    # The same seed gives the same plane.
    again = fit_plane(pts, threshold=0.008, seed=0)
    np.testing.assert_array_equal(again.normal, plane.normal)


def test_ransac_refuses_a_cloud_without_a_plane() -> None:
    d = np.random.default_rng(0).normal(size=(3000, 3))
    ball = 0.2 * d / np.linalg.norm(d, axis=1, keepdims=True)
    with pytest.raises(ValueError, match="no support plane found"):
        fit_plane(ball, threshold=0.005)


def test_given_plane_is_normalised_and_checked() -> None:
    plane = Plane.from_coefficients([0.0, 0.0, 2.0, -1.0])
    np.testing.assert_allclose(plane.normal, [0, 0, 1])
    assert plane.offset == pytest.approx(-0.5)
    assert plane.distance(np.array([0.0, 0.0, 0.7])) == pytest.approx(0.2)
    with pytest.raises(ValueError, match="the normal"):
        Plane.from_coefficients([0, 0, 0, 1])
    with pytest.raises(ValueError, match=r"4 finite numbers"):
        Plane.from_coefficients([0, 0, 1])


def _grasp(center: np.ndarray, approach: list[float], gripper: str = "panda") -> np.ndarray:
    """A grasp whose center point is at ``center``, approaching along ``approach`` (a world
    axis other than x), its fingers closing along the world's x."""
    z = np.asarray(approach, float)
    x = np.array([1.0, 0.0, 0.0])
    T = np.eye(4)
    T[:3, :3] = np.stack([x, np.cross(z, x), z], axis=1)
    T[:3, 3] = center - T[:3, :3] @ np.asarray(get_gripper(gripper).center_point)
    return T


def test_collision_flags_against_the_table_and_the_points() -> None:
    table = Plane.from_coefficients([0, 0, 1, 0])  # z = 0, objects above
    rng = np.random.default_rng(0)
    box = trimesh.creation.box([0.04, 0.06, 0.08])
    box.apply_translation([0.0, 0.0, 0.04])
    pts = box.sample(3000, seed=0)
    top = _grasp(np.array([0.0, 0.0, 0.07]), [0, 0, -1])  # from above across the 4 cm side
    low = _grasp(np.array([0.0, 0.0, 0.005]), [0, 0, -1])  # fingers 3 cm into the table
    side = _grasp(np.array([0.0, -0.012, 0.04]), [0, 1, 0])  # from the side: palm 5 mm clear
    through = _grasp(np.array([0.0, 0.0, 0.0]), [0, 0, -1])  # palm inside the box
    flags = gripper_collisions(np.stack([top, low, side, through]), pts, table)
    assert flags.plane.tolist() == [False, True, False, True]
    assert flags.cloud.tolist() == [False, True, False, True]
    assert flags.cloud_points[0] == 0 and flags.cloud_points[3] > 100
    assert flags.any.tolist() == [False, True, False, True]
    # A clearance margin turns the side grasp's 8 mm gap to the table into a hit.
    corners = gripper_box_corners().reshape(-1, 3) @ side[:3, :3].T + side[:3, 3]
    gap = float(table.distance(corners).min())
    assert gap == pytest.approx(0.04 - 0.0316)
    hit = gripper_collisions(side[None], np.zeros((0, 3)), table, margin=gap + 1e-3)
    assert hit.plane.tolist() == [True]
    # min_points tolerates a few noisy points inside the boxes.
    noisy = np.concatenate([pts, top[:3, 3] + rng.normal(0, 1e-3, (2, 3)) + top[:3, 2] * 0.03])
    assert gripper_collisions(top[None], noisy).cloud.tolist() == [True]
    assert gripper_collisions(top[None], noisy, min_points=3).cloud.tolist() == [False]


def test_collisions_follow_the_gripper_spec() -> None:
    # The Robotiq's fingers reach 5 cm further out: a point 13 cm up its approach axis is in its
    # finger pads but beyond the Panda's finger tips.
    point = np.array([[0.048, 0.0, 0.125]])
    eye = np.eye(4)[None]
    assert gripper_collisions(eye, point, gripper="robotiq_2f85").cloud.tolist() == [True]
    assert gripper_collisions(eye, point, gripper="panda").cloud.tolist() == [False]
    assert gripper_box_corners("robotiq_2f85").shape == (5, 8, 3)


def test_collision_counts_match_a_brute_force_count() -> None:
    rng = np.random.default_rng(1)
    pts = rng.uniform(-0.15, 0.15, (4000, 3))
    grasps = np.tile(np.eye(4), (20, 1, 1))
    grasps[:, :3, :3] = random_rotations(20, rng)
    grasps[:, :3, 3] = rng.uniform(-0.1, 0.1, (20, 3))
    flags = gripper_collisions(grasps, pts)
    spec = get_gripper("panda")
    for g, count in zip(grasps, flags.cloud_points, strict=True):
        local = (pts - g[:3, 3]) @ g[:3, :3]
        inside = np.zeros(len(pts), bool)
        for b in spec.boxes:
            inside |= np.all((local >= b.min) & (local <= b.max), axis=1)
        assert count == inside.sum()
    assert flags.cloud_points.sum() > 0


def _seen_sphere(radius: float = 0.05, z: float = 0.5) -> np.ndarray:
    """What a camera at the origin looking along +z sees of a ball at (0, 0, z): the first hit
    of each ray (ray casting, as the renderer does)."""
    ball = trimesh.creation.icosphere(4, radius=radius)
    ball.apply_translation([0.0, 0.0, z])
    u = np.stack(np.meshgrid(np.linspace(-0.12, 0.12, 90), np.linspace(-0.12, 0.12, 90)), -1)
    rays = np.c_[u.reshape(-1, 2), np.ones(90 * 90)]
    rays /= np.linalg.norm(rays, axis=1, keepdims=True)
    hits, _, _ = ball.ray.intersects_location(np.zeros_like(rays), rays, multiple_hits=False)
    return hits


def test_gripper_volume_points_fill_the_boxes() -> None:
    pts = gripper_volume_points()
    spec = get_gripper("panda")
    inside = np.zeros(len(pts), bool)
    for b in spec.boxes:
        inside |= np.all((pts >= np.asarray(b.min) - 1e-12) & (pts <= np.asarray(b.max) + 1e-12), 1)
    assert inside.all()
    for b in spec.boxes:  # every box holds some points: both fingers and the palm's underside
        assert np.all((pts >= b.min) & (pts <= b.max), axis=1).sum() >= 8
    palm = spec.box("hand")
    in_palm = np.all((pts >= palm.min) & (pts <= palm.max), axis=1)
    assert pts[in_palm, 2].min() >= palm.max[2] - 0.03 - 1e-12


def test_occluded_points_see_what_the_camera_could_not() -> None:
    """A 10 cm ball 50 cm in front of the camera: a grasp from the camera's side whose fingers
    slide past the visible cap into the ball's unseen body reaches into the occluded space; one
    well off the ball, or wholly in front of it, does not; a thicker band flags more."""
    seen = _seen_sphere()
    eye = np.zeros(3)
    wrap = _grasp(np.array([0.0, 0.0, 0.5]), [0, 0, 1])  # fingers inside the ball's sides
    beside = _grasp(np.array([0.2, 0.0, 0.5]), [0, 0, 1])  # 15 cm to the side: rays miss it
    front = _grasp(np.array([0.0, 0.0, 0.3]), [0, 0, 1])  # between the camera and the ball
    grasps = np.stack([wrap, beside, front])
    thin = occluded_points(grasps, seen, eye, depth=0.01)
    thick = occluded_points(grasps, seen, eye, depth=0.05)
    assert thick[0] > 0 and thick[1] == 0 and thick[2] == 0
    assert thick[0] >= thin[0]
    # A point cloud that does not know the camera is not flagged; one that does, is.
    flags = gripper_collisions(grasps, seen, viewpoint=eye, occlusion_depth=0.05)
    np.testing.assert_allclose(flags.occluded_share, thick / len(gripper_volume_points()))
    assert flags.occluded_share[0] > 0 and not flags.occluded_share[1:].any()
    assert (flags.any == gripper_collisions(grasps, seen).any).all()  # a cost, not a collision
    assert not gripper_collisions(grasps, seen).occluded_share.any()
    assert not gripper_collisions(grasps, seen, viewpoint=eye).occluded_share.any()
    # The brute-force count: a gripper point is occluded when the nearest-direction seen point
    # is between 3 mm and `depth` nearer the camera than it.
    local = gripper_volume_points()
    q = local @ wrap[:3, :3].T + wrap[:3, 3]
    r_seen = np.linalg.norm(seen, axis=1)
    u_seen = seen / r_seen[:, None]
    spacing = np.sort(np.linalg.norm(u_seen[:, None] - u_seen[None], axis=-1), axis=1)[:, 1]
    radius = 2 * np.median(spacing)
    count = 0
    for x in q:
        r = np.linalg.norm(x)
        dist = np.linalg.norm(u_seen - x / r, axis=1)
        j = int(dist.argmin())
        count += bool(dist[j] <= radius and 0.003 < r - r_seen[j] < 0.05)
    assert thick[0] == count


def test_mirror_depth_finds_the_hidden_back_of_a_ball() -> None:
    """The cloud reflected at its farthest point: on a ball seen from the camera, the point
    facing the camera gets about the diameter (a little less: under perspective the farthest seen
    points, the silhouette, lie in front of the centre), a point at the rim almost nothing; with
    ``mirror`` the band behind the seen surface grows to that depth (never below ``depth``)."""
    from cgs.sampling.scene import SeenSurface

    seen_pts = _seen_sphere(radius=0.05)
    surface = SeenSurface(seen_pts, np.zeros(3))
    front = int(np.argmin(np.linalg.norm(seen_pts[:, :2], axis=1)))
    rim = int(np.argmax(np.linalg.norm(seen_pts[:, :2], axis=1)))
    assert 0.07 < surface.mirror_depth[front] <= 0.1
    assert surface.mirror_depth[rim] < 0.02
    # A grasp whose fingers reach 6-9 cm behind the front: beyond a 5 cm band, inside the ball's
    # mirrored back.
    deep = _grasp(np.array([0.0, 0.0, 0.53]), [0, 0, 1])
    plain = surface.occluded_points(deep[None], depth=0.05)[0]
    mirrored = surface.occluded_points(deep[None], depth=0.05, mirror=True)[0]
    assert mirrored > plain
    floor = surface.occluded_points(deep[None], depth=0.2, mirror=True)[0]
    assert floor == surface.occluded_points(deep[None], depth=0.2)[0]
