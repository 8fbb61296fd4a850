"""The re-ranker: its features, its fit, its file, and how ``cgs.GraspSampler`` uses it."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

import cgs
from cgs.evaluation.samplers import LearnedSampler
from cgs.geometry import get_gripper
from cgs.models import GraspCVAEModule, GraspEvaluatorModule
from cgs.sampling.api import (
    RERANKER_FILE,
    SHIPPED_REFINE_ROUNDS,
    SHIPPED_RERANK_TOP,
    pretrained_file,
)
from cgs.sampling.rerank import (
    CAMERA_FEATURES,
    FEATURES,
    Reranker,
    RerankModel,
    fit_reranker,
    grasp_features,
)
from cgs.sampling.scene import SeenSurface, occluded_points

SMALL = {
    "sa_npoints": [32, 8],
    "sa_radii": [0.02, 0.04],
    "sa_nsamples": [16, 16],
    "sa_mlps": [[16, 16], [16, 32], [32, 32]],
}
COL = {f: k for k, f in enumerate(FEATURES)}


def slab(thickness: float = 0.02, n: int = 2000, seed: int = 0) -> np.ndarray:
    """Points on the faces x = +-thickness/2 of a 10 x 10 cm slab, 0.5 m in front of the
    camera at the origin along z (grasps below approach along +z)."""
    rng = np.random.default_rng(seed)
    yz = rng.uniform(-0.05, 0.05, size=(n, 2))
    x = np.where(rng.random(n) < 0.5, -thickness / 2, thickness / 2)
    return np.column_stack([x, yz[:, 0], 0.5 + yz[:, 1]])


def wall(n: int = 2000, seed: int = 0) -> np.ndarray:
    """Points on a 10 x 10 cm face 0.45 m in front of the camera at the origin, facing it."""
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-0.05, 0.05, size=(n, 2)), np.full(n, 0.45)])


def grasp_at(center: np.ndarray) -> np.ndarray:
    """A grasp approaching along +z (away from the camera), closing along x, with its center
    point (between the finger pads) at ``center``."""
    t = np.eye(4)
    t[:3, 3] = center - np.array(get_gripper("panda").center_point)
    return t


def test_features_measure_what_lies_between_the_fingers() -> None:
    pts = slab(0.02)
    g = np.stack(
        [
            grasp_at(np.array([0.0, 0.0, 0.45])),  # the slab's near edge between the fingers
            grasp_at(np.array([0.025, 0.0, 0.45])),  # off to one side: the slab by one finger
            grasp_at(np.array([0.5, 0.0, 0.45])),  # far away: nothing
        ]
    )
    x = grasp_features(g, np.array([0.5, 0.5, 0.5]), pts, np.zeros(3, bool))
    assert x.shape == (3, len(FEATURES))
    centred, side, away = x
    assert centred[COL["points_between"]] > 0 and centred[COL["few_between"]] == 0
    np.testing.assert_allclose(centred[COL["width_between"]], 0.02 / 0.08, atol=1e-6)
    assert centred[COL["off_centre"]] < 0.05
    assert side[COL["off_centre"]] > 0.3
    assert away[COL["points_between"]] == 0 and away[COL["few_between"]] == 1
    assert away[COL["off_centre"]] == 1 and away[COL["near_10mm"]] == 0
    np.testing.assert_allclose(x[:, COL["score_logit"]], 0.0, atol=1e-12)
    # without the camera its features are 0
    assert not x[:, [COL[f] for f in CAMERA_FEATURES]].any()


def test_camera_features_match_the_occlusion_count_and_the_line_of_sight() -> None:
    pts = wall()  # the hand behind it reaches into what the camera cannot see
    g = np.stack([grasp_at(np.array([0.0, 0.0, 0.47])), grasp_at(np.array([0.0, 0.0, 0.3]))])
    x = grasp_features(g, np.array([0.9, 0.2]), pts, np.zeros(2, bool), np.zeros(3))
    n_vol = 170
    for f, depth in (("occluded_2cm", 0.02), ("occluded_5cm", 0.05), ("occluded_10cm", 0.1)):
        expect = occluded_points(g, pts, np.zeros(3), depth=depth) / n_vol
        np.testing.assert_allclose(x[:, COL[f]], expect)
    assert x[0, COL["occluded_5cm"]] > 0 and x[1, COL["occluded_10cm"]] == 0
    # approach along +z, camera at the origin looking along +z: the line of sight
    np.testing.assert_allclose(x[:, COL["view_cos"]], 1.0, atol=1e-3)
    # a SeenSurface built once gives the same
    y = grasp_features(
        g, np.array([0.9, 0.2]), pts, np.zeros(2, bool), SeenSurface(pts, np.zeros(3))
    )
    np.testing.assert_array_equal(x, y)


def test_occluded_counts_at_several_depths_match_one_at_a_time() -> None:
    pts = wall()
    rng = np.random.default_rng(1)
    g = np.stack([grasp_at(np.array([0.0, 0.0, z])) for z in rng.uniform(0.4, 0.6, 8)])
    seen = SeenSurface(pts, np.zeros(3))
    both = seen.occluded_counts(g, depths=(0.02, 0.1))
    assert both[:, 1].any()
    np.testing.assert_array_equal(both[:, 0], seen.occluded_points(g, depth=0.02))
    np.testing.assert_array_equal(both[:, 1], seen.occluded_points(g, depth=0.1))


def test_bad_feature_inputs_are_named() -> None:
    with pytest.raises(ValueError, match="grasps"):
        grasp_features(np.eye(4), np.ones(1), slab(), np.zeros(1, bool))
    with pytest.raises(ValueError, match="scores, collides"):
        grasp_features(np.tile(np.eye(4), (2, 1, 1)), np.ones(3), slab(), np.zeros(2, bool))


def test_fit_finds_the_feature_that_decides() -> None:
    rng = np.random.default_rng(0)
    x = rng.normal(size=(2000, len(FEATURES)))
    y = x[:, COL["points_between"]] - 0.5 * x[:, COL["collides"]] + 0.3 * rng.normal(size=2000) > 0
    m = fit_reranker(x, y)
    w = dict(zip(m.features, m.weights, strict=True))
    assert w["points_between"] > 2 and w["collides"] < -1
    assert max(abs(w[f]) for f in FEATURES if f not in ("points_between", "collides")) < 0.5
    # the logits order grasps as the rule does
    z = m.logits(x)
    assert np.mean((z > 0) == y) > 0.9
    with pytest.raises(ValueError, match="at least one success and one failure"):
        fit_reranker(x, np.ones(2000, bool))


def test_file_round_trip_and_bad_files(tmp_path) -> None:
    rng = np.random.default_rng(0)
    x = rng.normal(size=(200, len(FEATURES)))
    y = x[:, 0] > 0
    no_cam = tuple(f for f in FEATURES if f not in CAMERA_FEATURES)
    r = Reranker(fit_reranker(x, y), fit_reranker(x, y, no_cam), {"pool": "test"})
    r.save(tmp_path / "r.json")
    back = Reranker.load(tmp_path / "r.json")
    np.testing.assert_array_equal(back.probabilities(x, True), r.probabilities(x, True))
    np.testing.assert_array_equal(back.probabilities(x, False), r.probabilities(x, False))
    assert back.meta == {"pool": "test"}
    (tmp_path / "bad.json").write_text(json.dumps({"version": 1, "camera": {}}))
    with pytest.raises(ValueError, match=r"bad\.json: not a re-ranker file"):
        Reranker.load(tmp_path / "bad.json")
    (tmp_path / "junk.json").write_text("not json")
    with pytest.raises(ValueError, match=r"junk\.json"):
        Reranker.load(tmp_path / "junk.json")
    with pytest.raises(FileNotFoundError):
        Reranker.load(tmp_path / "missing.json")
    with pytest.raises(ValueError, match="no camera features"):
        Reranker(r.camera, r.camera)
    with pytest.raises(ValueError, match="unknown"):
        RerankModel(["volume"], [0.0], [1.0], [1.0], 0.0)
    with pytest.raises(ValueError, match="weights: expected 1 numbers"):
        RerankModel(["collides"], [0.0], [1.0], [1.0, 2.0], 0.0)
    with pytest.raises(ValueError, match="finite"):
        RerankModel(["collides"], [0.0], [1.0], [float("nan")], 0.0)


def test_the_shipped_file_loads_and_says_how_it_was_made() -> None:
    r = Reranker.load(pretrained_file(RERANKER_FILE))
    assert r.camera.features == list(FEATURES)
    assert r.meta["command"].startswith("python experiments/grasp_quality/reranker.py")
    assert r.meta["grasps"] > 1000
    # its weights say what the tuning pool says: the score helps, a collision flag hurts
    w = dict(zip(r.camera.features, r.camera.weights, strict=True))
    assert w["score_logit"] > 0 and w["collides"] < 0


@pytest.fixture(scope="module")
def models() -> tuple[GraspCVAEModule, GraspEvaluatorModule]:
    torch.manual_seed(0)
    model = GraspCVAEModule(input_mode="vcgs", in_features=1, hidden=32, attention_dim=16, **SMALL)
    return model, GraspEvaluatorModule(hidden=32, local_dim=16, **SMALL)


def small_cloud() -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(0)
    p = rng.normal(size=(600, 3))
    p = 0.05 * p / np.linalg.norm(p, axis=1, keepdims=True) + np.array([0.0, 0.0, 0.5])
    return p, np.ones(len(p), bool)


def test_the_sampler_reorders_its_best_grasps_on_the_area(models) -> None:
    cvae, ev = models
    pts, mask = small_cloud()
    plain = cgs.GraspSampler(cvae, ev, refine=0)
    shipped = pretrained_file(RERANKER_FILE)
    s = cgs.GraspSampler(cvae, ev, refine=0, reranker=shipped, rerank_top=8)
    a = plain.sample(pts, mask, n=50, seed=3, viewpoint=np.zeros(3))
    b = s.sample(pts, mask, n=50, seed=3, viewpoint=np.zeros(3))
    np.testing.assert_array_equal(a.poses, b.poses)  # the same grasps, only ranked anew
    assert np.isnan(a.rerank_probability).all()
    re = np.flatnonzero(np.isfinite(b.rerank_probability))
    on = b.on_target
    assert len(re) == min(8, int(on.sum())) and on[re].all()
    # the re-ranked ones are the 8 best of the ranking before, now first in the re-ranker's order
    before = [i for i in a.order() if on[i]][:8]
    assert sorted(before) == sorted(re.tolist())
    free_first = b.order()
    head = [i for i in free_first if i in set(re.tolist())]
    top = b.top(len(b))
    n_free_re = int((~b.collides[re]).sum())
    assert set(free_first[:n_free_re].tolist()) <= set(re.tolist())
    p = b.rerank_probability[head]
    fr = ~b.collides[head]
    assert np.all(np.diff(p[fr]) <= 1e-12)
    assert np.isfinite(top.rerank_probability[:n_free_re]).all()
    # with the paper's ranking nothing is re-ranked
    off = cgs.GraspSampler(cvae, ev, refine=0, reranker=shipped, collision_check=False)
    assert np.isnan(off.sample(pts, mask, n=20, seed=3).rerank_probability).all()


def test_reranker_settings_are_named(models) -> None:
    cvae, ev = models
    shipped = pretrained_file(RERANKER_FILE)
    with pytest.raises(ValueError, match="reranker: it weighs the evaluator's score"):
        cgs.GraspSampler(cvae, None, reranker=shipped)
    with pytest.raises(ValueError, match="reranker: expected a Reranker"):
        cgs.GraspSampler(cvae, ev, reranker=3)
    for bad in (0, 2.5, True):
        with pytest.raises(ValueError, match="rerank_top"):
            cgs.GraspSampler(cvae, ev, reranker=shipped, rerank_top=bad)


def test_shipped_samplers_rerank_unless_told_not_to() -> None:
    s = cgs.GraspSampler.from_pretrained("vcgs")
    assert s.reranker is not None and s.rerank_top == SHIPPED_RERANK_TOP
    assert s.refine_rounds == SHIPPED_REFINE_ROUNDS > 1
    assert (
        LearnedSampler("vcgs", refine_rounds=SHIPPED_REFINE_ROUNDS).load()._sampler.refine_rounds
        > 1
    )
    assert cgs.GraspSampler.from_pretrained("vcgs", reranker=None).reranker is None
    assert cgs.GraspSampler.from_pretrained("vcgs", evaluator=False).reranker is None
    on = LearnedSampler("graspnet", rerank=True).load()
    assert on._sampler.reranker is not None and "reranker" in on.weights()
    off = LearnedSampler("graspnet", rerank=False).load()
    assert off._sampler.reranker is None and "reranker" not in off.weights()
    paper = LearnedSampler("graspnet", rerank=True, collision_check=False).load()
    assert paper._sampler.reranker is None
