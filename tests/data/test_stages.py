"""Grasp candidates, rendering and CONG target areas against brute-force references."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from cgs.data.config import GraspConfig, LabelConfig, RenderConfig
from cgs.data.cong import target_areas
from cgs.data.grasps import (
    geometric_labels,
    gripper_collides,
    perturb_grasps,
    sample_antipodal_grasps,
)
from cgs.data.objects import make_builtin
from cgs.data.render import render_views
from cgs.geometry import ball_neighbourhood, center_points, check_rigid, get_gripper, on_target


def test_gripper_collides_matches_a_pointwise_reference() -> None:
    rng = np.random.default_rng(0)
    spec = get_gripper("panda")
    pts = rng.uniform(-0.12, 0.15, (400, 3))
    poses = np.tile(np.eye(4), (3, 1, 1))
    poses[1, :3, 3] = [0.0, 0.0, 0.5]
    poses[2, :3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    got = gripper_collides(poses, pts, spec)
    for g, T in enumerate(poses):
        local = (pts - T[:3, 3]) @ T[:3, :3]
        ref = any(np.all((local >= b.min) & (local <= b.max), axis=1).any() for b in spec.boxes)
        assert got[g] == ref
    # A point between the open fingers does not collide; one inside the palm does.
    between = np.array([[0.0, 0.0, 0.09]])
    palm = np.array([[0.0, 0.0, 0.03]])
    assert not gripper_collides(np.eye(4)[None], between)[0]
    assert gripper_collides(np.eye(4)[None], palm)[0]


@pytest.mark.parametrize("family", ["box", "mug", "torus"])
def test_antipodal_candidates_are_collision_free_and_grip_the_object(family: str) -> None:
    a = make_builtin(family, 1)
    cfg = GraspConfig(num_candidates=150)
    surface = a.mesh.sample(5000, seed=1)
    g = sample_antipodal_grasps(a.mesh, cfg, np.random.default_rng(0), surface=surface)
    assert len(g) >= 50
    check_rigid(g)
    assert not gripper_collides(g, surface).any()
    # The closing line through the center point meets the object between the finger faces.
    spec = get_gripper("panda")
    half = spec.max_opening / 2
    for T in g[:20]:
        hits = 0
        for z in np.linspace(cfg.depth_range[0], cfg.depth_range[1], 8):
            o = T[:3, 3] + T[:3, 2] * z - T[:3, 0] * half
            loc, _, _ = a.mesh.ray.intersects_location([o], [T[:3, 0]], multiple_hits=True)
            hits += int(any(np.linalg.norm(p - o) <= 2 * half for p in loc))
        assert hits > 0


def test_sampling_is_reproducible() -> None:
    a = make_builtin("cylinder", 2)
    cfg = GraspConfig(num_candidates=60)
    g1 = sample_antipodal_grasps(a.mesh, cfg, np.random.default_rng(5))
    g2 = sample_antipodal_grasps(a.mesh, cfg, np.random.default_rng(5))
    assert np.array_equal(g1, g2)


def test_perturbations_stay_within_bounds() -> None:
    rng = np.random.default_rng(0)
    src = np.tile(np.eye(4), (1, 1, 1))
    cfg = GraspConfig(perturb_translation=0.03, perturb_euler=[0.6, 0.2, 0.6])
    p = perturb_grasps(src, 500, cfg, rng)
    check_rigid(p)
    assert np.abs(p[:, :3, 3]).max() <= 0.03 + 1e-12
    assert np.abs(p[:, :3, 3]).max() > 0.02


def test_geometric_labels_prefer_centred_grasps() -> None:
    a = make_builtin("sphere", 0)
    r = a.mesh.extents[0] / 2
    good = np.eye(4)
    good[:3, 3] = [0, 0, -0.089085]  # center point at the sphere's centre
    off = np.eye(4)
    off[:3, 3] = [
        0,
        0,
        -0.089085 + r + 0.03,
    ]  # center point beyond the sphere: fingers close on air
    lab = geometric_labels(a.mesh, np.stack([good, off]), LabelConfig(method="geometric"))
    assert lab.tolist() == [True, False]


def test_render_gives_n_points_on_the_visible_surface() -> None:
    a = make_builtin("mug", 0)
    cfg = RenderConfig(views=3, num_points=1024, width=200, height=150)
    pts, T, hits = render_views(a.mesh, cfg, np.random.default_rng(0))
    assert pts.shape == (3, 1024, 3) and pts.dtype == np.float32 and T.shape == (3, 4, 4)
    assert (hits >= 1024).all()
    assert (pts[..., 2] > 0).all()  # in front of the camera (+z forward)
    for v in range(3):
        check_rigid(T[v].astype(np.float64), atol=1e-5)
        Tinv = np.linalg.inv(T[v].astype(np.float64))
        p_obj = pts[v] @ Tinv[:3, :3].T + Tinv[:3, 3]
        _, dist, _ = trimesh.proximity.closest_point(a.mesh, p_obj[:200])
        assert dist.max() < 1e-5
        # Visible side only: the camera-facing normals.
        _, _, tri = trimesh.proximity.closest_point(a.mesh, p_obj[:200])
        n_cam = a.mesh.face_normals[tri] @ T[v, :3, :3].T
        view_dir = pts[v][:200] / np.linalg.norm(pts[v][:200], axis=1, keepdims=True)
        assert ((n_cam * view_dir).sum(1) < 1e-6).mean() > 0.97


def test_render_noise_moves_points_along_rays() -> None:
    a = make_builtin("box", 0)
    clean = render_views(
        a.mesh, RenderConfig(views=1, width=120, height=90), np.random.default_rng(0)
    )[0]
    noisy = render_views(
        a.mesh,
        RenderConfig(views=1, width=120, height=90, noise_std=0.002),
        np.random.default_rng(0),
    )[0]
    assert not np.allclose(clean, noisy)


@pytest.mark.parametrize(("d", "rmax"), [(0.02, 0.15), (0.002, 0.075)])
def test_target_areas_match_brute_force(d: float, rmax: float) -> None:
    rng = np.random.default_rng(1)
    pts = rng.normal(size=(1024, 3)) * 0.04
    poses = np.tile(np.eye(4), (600, 1, 1))
    poses[:, :3, 3] = rng.normal(size=(600, 3)) * 0.04
    centres = np.asarray(center_points(poses))
    va = target_areas(pts, centres, 50, rmax, d, np.random.default_rng(2), drop_empty=False)
    assert len(va.query) == 50 and va.dropped == 0
    assert len(set(va.query.tolist())) == 50
    for a in range(50):
        m = np.asarray(ball_neighbourhood(pts, pts[va.query[a]], float(va.radius[a])))
        assert np.array_equal(m, va.mask[a]) and m[va.query[a]]
        ref = np.flatnonzero(on_target(poses, pts[m], d=d))
        assert np.array_equal(ref, va.grasps[a])
    kept = target_areas(pts, centres, 50, rmax, d, np.random.default_rng(2), drop_empty=True)
    assert kept.dropped == sum(len(g) == 0 for g in va.grasps)
    assert all(len(g) for g in kept.grasps)
    assert (va.radius <= rmax).all()


def test_a_grasp_centred_exactly_on_a_point_is_on_its_area() -> None:
    pts = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.2, 0.0, 0.0]])
    centres = np.array([[0.1, 0.0, 0.0], [0.5, 0.0, 0.0]])  # distance 0 to point 1; far away
    va = target_areas(pts, centres, 3, 1e-9, 0.02, np.random.default_rng(0), drop_empty=False)
    by_query = {int(q): g.tolist() for q, g in zip(va.query, va.grasps, strict=True)}
    assert by_query == {0: [], 1: [0], 2: []}
