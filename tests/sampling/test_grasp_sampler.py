"""``cgs.GraspSampler``: exactly n grasps, in the input frame, any cloud size, ranked and kept."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

import cgs
import cgs.geometry as g
from cgs.models import GraspCVAEModule, GraspEvaluatorModule
from cgs.sampling.api import PRETRAINED, pretrained_path

SMALL = {
    "sa_npoints": [32, 8],
    "sa_radii": [0.02, 0.04],
    "sa_nsamples": [16, 16],
    "sa_mlps": [[16, 16], [16, 32], [32, 32]],
}


def cloud(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, 3))
    p = 0.05 * p / np.linalg.norm(p, axis=1, keepdims=True)
    return p, p[:, 2] > 0.03


@pytest.fixture(scope="module", params=["vcgs", "graspnet", "tai"])
def sampler(request: pytest.FixtureRequest) -> cgs.GraspSampler:
    torch.manual_seed(0)
    mode = request.param
    model = GraspCVAEModule(
        input_mode=mode, in_features=int(mode == "vcgs"), hidden=32, attention_dim=16, **SMALL
    )
    return cgs.GraspSampler(model, GraspEvaluatorModule(hidden=32, local_dim=16, **SMALL))


@pytest.mark.parametrize(("n_points", "n"), [(64, 1), (1024, 7), (5000, 150)])
def test_exactly_n_rigid_scored_grasps(sampler: cgs.GraspSampler, n_points: int, n: int) -> None:
    pts, mask = cloud(n_points)
    out = sampler.sample(pts.astype(np.float32), mask, n=n, seed=3)
    assert len(out) == n and out.poses.shape == (n, 4, 4) and out.poses.dtype == np.float64
    g.check_rigid(out.poses, atol=1e-4)
    assert out.scores.shape == (n,) and np.all((out.scores >= 0) & (out.scores <= 1))
    np.testing.assert_allclose(out.centers, g.center_points(out.poses), atol=1e-9)
    np.testing.assert_array_equal(out.on_target, g.on_target(out.poses, pts[mask], d=0.02))


def test_poses_come_back_in_the_input_frame(sampler: cgs.GraspSampler) -> None:
    """A camera 0.3-1.5 m away: translating the cloud translates the grasps, nothing else."""
    pts, mask = cloud(800)
    shift = np.array([0.3, -0.2, 1.1])
    a = sampler.sample(pts, mask, n=20, seed=1)
    b = sampler.sample(pts + shift, mask, n=20, seed=1)
    np.testing.assert_allclose(b.poses[:, :3, :3], a.poses[:, :3, :3], atol=1e-5)
    np.testing.assert_allclose(b.poses[:, :3, 3], a.poses[:, :3, 3] + shift, atol=1e-5)
    np.testing.assert_array_equal(a.on_target, b.on_target)
    c = sampler.sample(pts, mask, n=20, seed=1)
    np.testing.assert_array_equal(a.poses, c.poses)  # deterministic per seed


def test_top_and_kept(sampler: cgs.GraspSampler) -> None:
    pts, _ = cloud(500)
    out = sampler.sample(pts, None, n=30)  # None: the whole object is the target
    assert out.on_target.dtype == bool
    best = out.top(5)
    assert len(best) == 5 and np.all(np.diff(best.scores) <= 0)
    assert best.scores[0] == out.scores.max()
    kept = out.kept()
    assert len(kept) == int(out.on_target.sum()) and kept.on_target.all()
    assert len(out.top(100)) == 30


def test_antipodal_needs_no_weights() -> None:
    pts, mask = cloud(600)
    s = cgs.GraspSampler.from_pretrained("antipodal")
    out = s.sample(pts + np.array([0, 0, 0.8]), mask, n=12)
    assert len(out) == 12 and out.on_target.mean() > 0.5


@pytest.mark.parametrize("name", ["vcgs", "graspnet", "graspnet_tai"])
def test_shipped_weights_load_and_sample(name: str) -> None:
    for key in (name, "evaluator"):
        if not (Path(cgs.__file__).parent / "pretrained" / PRETRAINED[key]).is_file():
            pytest.skip(f"{key} weights not built in this tree (make pretrained)")
    s = cgs.GraspSampler.from_pretrained(name)
    assert s.evaluator is not None and s.sampler.arch == "fast"
    pts, mask = cloud(1024)
    out = s.sample(pts, mask, n=10)
    assert len(out) == 10
    assert pretrained_path(name).stat().st_size < 20e6


def test_own_weights_sample_in_the_shipped_pipeline(tmp_path: Path) -> None:
    """``from_pretrained(name, weights=CKPT)``: the checkpoint samples, everything else is
    as shipped (the shipped file under another name gives the same grasps); a checkpoint of
    another kind, or weights for the antipodal sampler, are refused by name."""
    from cgs.models import CheckpointError

    mine = tmp_path / "mine.ckpt"
    mine.write_bytes(pretrained_path("vcgs").read_bytes())
    shipped = cgs.GraspSampler.from_pretrained("vcgs")
    own = cgs.GraspSampler.from_pretrained("vcgs", weights=mine)
    assert own.latent_scale == shipped.latent_scale and own.refine == shipped.refine
    pts, mask = cloud(1024)
    a, b = shipped.sample(pts, mask, n=20, seed=3), own.sample(pts, mask, n=20, seed=3)
    np.testing.assert_array_equal(a.poses, b.poses)
    with pytest.raises(CheckpointError, match=r"mine\.ckpt.*expected a model of kind \['tai'\]"):
        cgs.GraspSampler.from_pretrained("graspnet_tai", weights=mine)
    with pytest.raises(ValueError, match="weights: the antipodal sampler"):
        cgs.GraspSampler.from_pretrained("antipodal", weights=mine)


@pytest.mark.parametrize("name", sorted(PRETRAINED))
def test_shipped_weights_have_their_model_card(name: str) -> None:
    ckpt = Path(cgs.__file__).parent / "pretrained" / PRETRAINED[name]
    if not ckpt.is_file():
        pytest.skip(f"{name} weights not built in this tree (make pretrained)")
    card = ckpt.with_suffix(".md")  # vcgs.ckpt -> vcgs.md, beside the weights
    assert card.is_file(), f"no model card {card.name} beside {ckpt.name}"
    text = card.read_text()
    for field in ("**Command**", "**Data**", "data hash", "**Commit**", "**Training time**"):
        assert field in text, f"{card.name} lacks {field}"
    assert f"file `{ckpt.name}`" in text, f"{card.name} does not name the weights it describes"


def test_latent_scale_reaches_the_network(sampler: cgs.GraspSampler) -> None:
    """GraspSampler(latent_scale=s) draws the same codes times s: at 1 it is the default
    sampler bit for bit, below 1 the raw grasps (no snap, no refinement) change."""
    if sampler.mode == "antipodal":
        pytest.skip("no latents")
    pts, mask = cloud(600)
    default = sampler.sample(pts, mask, n=30, seed=2)
    same = cgs.GraspSampler(sampler.sampler, sampler.evaluator, latent_scale=1.0)
    np.testing.assert_array_equal(same.sample(pts, mask, n=30, seed=2).poses, default.poses)
    cool = cgs.GraspSampler(sampler.sampler, sampler.evaluator, latent_scale=0.25)
    assert cool.latent_scale == 0.25
    assert not np.allclose(cool.sample(pts, mask, n=30, seed=2).poses, default.poses)


@pytest.mark.parametrize("bad", [0, -1.0, float("nan"), "1"])
def test_latent_scale_refuses_bad_values(sampler: cgs.GraspSampler, bad: object) -> None:
    with pytest.raises(ValueError, match="latent_scale: expected"):
        cgs.GraspSampler(sampler.sampler, sampler.evaluator, latent_scale=bad)


@pytest.mark.parametrize("name", ["vcgs", "graspnet", "graspnet_tai"])
def test_shipped_latent_scale_is_the_benchmark_configs(name: str) -> None:
    """The API's shipped temperature and the benchmark's sampler config agree, so the figures
    of conf/sampler/<name>.yaml are those of GraspSampler.from_pretrained(name)."""
    from omegaconf import OmegaConf

    from cgs.sampling.api import SHIPPED_LATENT_SCALE

    if not pretrained_path(name).is_file():
        pytest.skip("shipped weights missing")
    conf = Path(cgs.__file__).parent / "conf" / "sampler" / f"{name}.yaml"
    assert OmegaConf.load(conf).latent_scale == SHIPPED_LATENT_SCALE[name]
    assert cgs.GraspSampler.from_pretrained(name).latent_scale == SHIPPED_LATENT_SCALE[name]
    assert cgs.GraspSampler.from_pretrained(name, latent_scale=1.0).latent_scale == 1.0
