"""Collision-aware ranking and evaluator-guided refinement of ``cgs.GraspSampler``."""

from __future__ import annotations

import numpy as np
import pytest
import torch

import cgs
import cgs.geometry as g
from cgs.models import GraspCVAEModule, GraspEvaluatorModule
from cgs.sampling.base import SampleResult
from cgs.sampling.refine import refine_grasps
from cgs.sampling.scene import Plane, collision_aware_order, gripper_collisions

SMALL = {
    "sa_npoints": [32, 8],
    "sa_radii": [0.02, 0.04],
    "sa_nsamples": [16, 16],
    "sa_mlps": [[16, 16], [16, 32], [32, 32]],
}


def cloud(n: int = 600, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, 3))
    p = 0.05 * p / np.linalg.norm(p, axis=1, keepdims=True)
    return p, p[:, 2] > 0.02


@pytest.fixture(scope="module")
def sampler() -> cgs.GraspSampler:
    torch.manual_seed(0)
    model = GraspCVAEModule(input_mode="vcgs", in_features=1, hidden=32, attention_dim=16, **SMALL)
    return cgs.GraspSampler(model, GraspEvaluatorModule(hidden=32, local_dim=16, **SMALL))


def test_order_puts_every_free_grasp_first() -> None:
    scores = np.array([0.9, 0.1, 0.5, 0.8, 0.3])
    collides = np.array([True, False, False, True, False])
    assert collision_aware_order(scores, collides).tolist() == [2, 4, 1, 0, 3]
    res = SampleResult(np.tile(np.eye(4), (5, 1, 1)), scores, collides)
    assert res.top(2).scores.tolist() == [0.5, 0.3]
    assert SampleResult(res.grasps, scores).top(2).scores.tolist() == [0.9, 0.8]  # no flags


def test_flags_match_the_scene_check_and_rank_free_first(sampler: cgs.GraspSampler) -> None:
    pts, mask = cloud()
    out = sampler.sample(pts, mask, n=60, seed=2)
    flags = gripper_collisions(out.poses, pts, None, "panda")
    np.testing.assert_array_equal(out.collides_points, flags.cloud)
    np.testing.assert_array_equal(out.points_in_gripper, flags.cloud_points)
    assert not out.collides_plane.any()
    top = out.top(60)
    first_hit = np.flatnonzero(top.collides)
    if len(first_hit):  # every colliding grasp comes after every free one
        assert not top.collides[first_hit[0] :].__invert__().any()
    free = ~top.collides
    assert np.all(np.diff(top.scores[free]) <= 1e-12)


def test_a_plane_through_the_object_flags_grasps_from_below(sampler: cgs.GraspSampler) -> None:
    pts, mask = cloud()
    out = sampler.sample(pts, mask, n=60, seed=2, plane=[0.0, 0.0, 1.0, 0.0])
    # The support plane z = 0 cuts the sphere: grasps reaching below it are flagged.
    corners_z = out.poses[:, :3, 3][:, 2]
    assert out.collides_plane.any()
    assert (corners_z[~out.collides_plane] > -0.06).all()
    off = cgs.GraspSampler(sampler.sampler, sampler.evaluator, collision_check=False)
    raw = off.sample(pts, mask, n=60, seed=2, plane=[0.0, 0.0, 1.0, 0.0])
    assert not raw.collides.any()
    np.testing.assert_allclose(raw.poses, out.poses)  # the check ranks; it never resamples


def test_no_free_grasp_is_said(sampler: cgs.GraspSampler) -> None:
    pts, mask = cloud()
    dense = np.random.default_rng(0).uniform(-0.3, 0.3, size=(40000, 3))  # points everywhere
    out = sampler.sample(pts, mask, n=20, seed=0, obstacles=dense)
    assert out.collides.all() and out.problem is not None
    n = 3
    eye = np.tile(np.eye(4), (n, 1, 1))
    on = cgs.Grasps(eye, np.zeros(n), np.zeros((n, 3)), np.ones(n, bool), np.ones(n, bool))
    assert on.problem is not None and "no free grasp on the target area" in on.problem
    off = cgs.Grasps(eye, np.zeros(n), np.zeros((n, 3)), np.zeros(n, bool))
    assert off.problem == "none of the 3 grasps is on the target area"
    ok = cgs.Grasps(eye, np.zeros(n), np.zeros((n, 3)), np.ones(n, bool))
    assert ok.problem is None


def test_refinement_climbs_and_stays_on_the_area(sampler: cgs.GraspSampler) -> None:
    pts, mask = cloud()
    raw = sampler.sample(pts, mask, n=40, seed=5)
    ev_pts = pts[np.random.default_rng(0).choice(len(pts), 256)]
    out = refine_grasps(sampler.evaluator, ev_pts, raw.poses, pts[mask], steps=4, obstacles=pts)
    assert np.all(out.scores >= out.initial_scores - 1e-6)
    g.check_rigid(out.poses, atol=1e-5)
    dist = np.min(
        np.linalg.norm(g.center_points(out.poses)[:, None] - pts[mask][None], axis=-1), axis=1
    )
    assert (dist <= 0.02 + 1e-6).all()  # every refined center lies on the area
    was_free = ~gripper_collisions(raw.poses, pts, None).any
    now_hit = gripper_collisions(out.poses, pts, None).any
    moved = out.accepted > 0
    assert not (was_free & moved & now_hit).any()  # an accepted step never enters a collision
    # Through the sampler: geometric grasps over the whole ball, some on the area, some off.
    from cgs.sampling.antipodal import AntipodalSampler

    anti = cgs.GraspSampler(AntipodalSampler(use_target=False), sampler.evaluator)
    raw = anti.sample(pts, mask, n=40, seed=5)
    refined = anti.sample(pts, mask, n=40, seed=5, refine=4)
    assert refined.refined == 4 and raw.on_target.any() and not raw.on_target.all()
    assert refined.on_target[raw.on_target].all()  # the area's grasps stay on it
    off = ~raw.on_target  # the others are left as sampled, not brought onto the area
    np.testing.assert_allclose(refined.poses[off], raw.poses[off])
    top = cgs.GraspSampler(anti.sampler, sampler.evaluator, refine=4, refine_top=3)
    few = top.sample(pts, mask, n=40, seed=5)  # the sampler's own default, 3 grasps refined
    moved = np.abs(few.poses - raw.poses).reshape(40, -1).max(axis=1) > 1e-9
    assert moved.sum() <= 3 and few.refined == 4


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"refine": -1}, "refine: expected an integer >= 0"),
        ({"refine": 1.5}, "refine: expected an integer >= 0"),
        ({"refine": True}, "refine: expected an integer >= 0"),
        ({"plane": [0.0, 0.0, 0.0, 1.0]}, "normal"),
        ({"plane": [0.0, float("nan"), 1.0, 0.0]}, "finite"),
        ({"plane": Plane(np.array([0.0, 0.0, 2.0]), 0.0)}, "unit normal"),
        ({"obstacles": np.zeros((5, 2))}, r"obstacles: expected \(M, 3\)"),
        ({"viewpoint": [0.0, 0.0]}, "viewpoint: expected 3 finite numbers"),
        ({"viewpoint": [0.0, float("inf"), 0.0]}, "viewpoint: expected 3 finite numbers"),
        ({"viewpoint": "camera"}, "viewpoint: expected 3 finite numbers"),
    ],
)
def test_bad_arguments_are_named(sampler: cgs.GraspSampler, kwargs: dict, match: str) -> None:
    pts, mask = cloud()
    with pytest.raises(ValueError, match=match):
        sampler.sample(pts, mask, n=5, **kwargs)


def test_bad_settings_are_named(sampler: cgs.GraspSampler) -> None:
    pts, mask = cloud()
    with pytest.raises(ValueError, match="collision_margin"):
        cgs.GraspSampler(sampler.sampler, collision_margin=-0.01)
    with pytest.raises(ValueError, match="collision_min_points"):
        cgs.GraspSampler(sampler.sampler, collision_min_points=0)
    with pytest.raises(ValueError, match="occlusion_depth"):
        cgs.GraspSampler(sampler.sampler, occlusion_depth=-0.01)
    with pytest.raises(ValueError, match="occlusion_weight"):
        cgs.GraspSampler(sampler.sampler, occlusion_weight=float("nan"))
    with pytest.raises(ValueError, match="refine: 3 steps need an evaluator"):
        cgs.GraspSampler(sampler.sampler).sample(pts, mask, n=5, refine=3)


def test_colliding_grasps_find_free_space(sampler: cgs.GraspSampler) -> None:
    """Top grasps on a 5 cm ball pushed 2 mm too deep (the palm touches its top): the random
    proposals back them off into free space, where a 0.5 mm gradient step cannot."""
    rng = np.random.default_rng(0)
    p = rng.normal(size=(1500, 3))
    pts = 0.025 * p / np.linalg.norm(p, axis=1, keepdims=True)
    mask = pts[:, 2] > 0.01
    poses = np.tile(np.eye(4), (12, 1, 1))
    for k, yaw in enumerate(np.linspace(0, np.pi, 12, endpoint=False)):
        c, s_ = np.cos(yaw), np.sin(yaw)
        down = np.array([[c, s_, 0.0], [s_, -c, 0.0], [0.0, 0.0, -1.0]])  # approach -z
        poses[k, :3, :3] = down
        poses[k, :3, 3] = [0.0, 0.0, 0.0891]  # center at the ball's center, palm at z = 0.023
    assert gripper_collisions(poses, pts).any.all()
    ev_pts = pts[rng.choice(len(pts), 256)]
    kw = {"steps": 1, "step_m": 0.0005, "d": 0.03, "obstacles": pts, "seed": 1}  # 0.5 mm: too short
    grad = refine_grasps(sampler.evaluator, ev_pts, poses, pts[mask], proposals=0, **kw)
    assert gripper_collisions(grad.poses, pts).any.all()
    searched = refine_grasps(sampler.evaluator, ev_pts, poses, pts[mask], proposals=8, **kw)
    hit = gripper_collisions(searched.poses, pts).any
    assert hit.sum() <= 6  # most are free now
    dist = np.min(np.linalg.norm(g.center_points(searched.poses)[:, None] - pts[mask], axis=-1), 1)
    assert (dist <= 0.03 + 1e-6).all()  # and still on the area
    again = refine_grasps(sampler.evaluator, ev_pts, poses, pts[mask], proposals=8, **kw)
    np.testing.assert_array_equal(again.poses, searched.poses)  # seeded


def test_a_viewpoint_ranks_grasps_reaching_behind_the_seen_surface_lower(
    sampler: cgs.GraspSampler,
) -> None:
    """The front half of a ball seen from a camera 40 cm away: with the camera known, each
    grasp's share of its gripper in the space just behind that surface is measured and costs
    ``occlusion_weight`` times that share in the ranking; without it (or with
    ``occlusion_depth`` 0) the ranking is the evaluator's alone."""
    rng = np.random.default_rng(3)
    p = rng.normal(size=(2000, 3))
    p = 0.05 * p / np.linalg.norm(p, axis=1, keepdims=True)
    seen = p[p[:, 2] < 0] + [0.0, 0.0, 0.4]  # the camera at the origin looks along +z
    mask = seen[:, 2] < 0.37
    aware = cgs.GraspSampler(
        sampler.sampler, sampler.evaluator, occlusion_depth=0.05, occlusion_weight=4.0
    )
    blind = aware.sample(seen, mask, n=200, seed=1)
    known = aware.sample(seen, mask, n=200, seed=1, viewpoint=[0.0, 0.0, 0.0])
    np.testing.assert_array_equal(blind.poses, known.poses)  # no refinement: the same grasps
    assert not blind.occluded_share.any()
    assert known.occluded_share.any() and known.occluded_share.max() <= 1.0
    np.testing.assert_allclose(known.ranking_scores, known.scores - 4.0 * known.occluded_share)
    np.testing.assert_array_equal(known.collides, blind.collides)  # a cost, not a collision
    order = known.order()
    assert np.array_equal(order, collision_aware_order(known.ranking_scores, known.collides))
    top = known.top(5)
    np.testing.assert_allclose(top.occluded_share, known.occluded_share[order[:5]])
    off = cgs.GraspSampler(sampler.sampler, sampler.evaluator, occlusion_depth=0.0)
    assert not off.sample(seen, mask, n=50, seed=1, viewpoint=[0, 0, 0]).occluded_share.any()
    # occlusion_in_refinement=False: refinement climbs the score alone (the same poses as with
    # no camera), the cost acting in the ranking only.
    kw = {"occlusion_depth": 0.05, "occlusion_weight": 4.0, "refine": 2}
    ranked = cgs.GraspSampler(
        sampler.sampler, sampler.evaluator, occlusion_in_refinement=False, **kw
    ).sample(seen, mask, n=30, seed=2, viewpoint=[0, 0, 0])
    plain = cgs.GraspSampler(sampler.sampler, sampler.evaluator, **kw).sample(
        seen, mask, n=30, seed=2
    )
    np.testing.assert_allclose(ranked.poses, plain.poses)
    np.testing.assert_allclose(ranked.ranking_scores, ranked.scores - 4.0 * ranked.occluded_share)


def test_refinement_rounds_go_on_while_too_few_grasps_are_free(sampler: cgs.GraspSampler) -> None:
    """Untrained grasps on a 4 cm ball mostly enclose its points: refining only the best 8
    frees about those 8, further rounds refine the next 8 until enough are free."""
    rng = np.random.default_rng(0)
    p = rng.normal(size=(1500, 3))
    pts = 0.02 * p / np.linalg.norm(p, axis=1, keepdims=True)
    mask = np.ones(len(pts), bool)
    kw = {"refine": 2, "refine_top": 8}

    def free(g: cgs.Grasps) -> int:
        return int((g.on_target & ~g.collides).sum())

    one = cgs.GraspSampler(sampler.sampler, sampler.evaluator, **kw)
    base = one.sample(pts, mask, n=60, seed=4)
    same = cgs.GraspSampler(sampler.sampler, sampler.evaluator, refine_rounds=1, **kw)
    np.testing.assert_array_equal(same.sample(pts, mask, n=60, seed=4).poses, base.poses)
    many = cgs.GraspSampler(
        sampler.sampler, sampler.evaluator, refine_rounds=6, refine_min_free=60, **kw
    )
    more = many.sample(pts, mask, n=60, seed=4)
    assert free(base) <= 8 < free(more)
    # enough free after the first round: no second one
    enough = cgs.GraspSampler(
        sampler.sampler,
        sampler.evaluator,
        refine_rounds=6,
        refine_min_free=max(1, free(base)),
        **kw,
    )
    np.testing.assert_array_equal(enough.sample(pts, mask, n=60, seed=4).poses, base.poses)
    for bad in ({"refine_rounds": 0}, {"refine_min_free": -1}, {"refine_rounds": 2.0}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            cgs.GraspSampler(sampler.sampler, sampler.evaluator, **bad)
