"""Learned samplers load real checkpoints, feed each model its inputs and rank by the evaluator."""

from pathlib import Path

import numpy as np
import pytest

import cgs.geometry as g
from cgs.sampling import ModelSampler
from cgs.sampling.model import resample_target


def cloud(n: int = 256) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(0)
    p = rng.normal(size=(n, 3))
    p = 0.05 * p / np.linalg.norm(p, axis=1, keepdims=True)
    return p.astype(np.float32), p[:, 2] > 0.02


@pytest.mark.parametrize("mode", ["vcgs", "graspnet", "tai"])
def test_model_sampler_returns_rigid_scored_grasps(mode: str, untrained_checkpoints) -> None:
    pts, mask = cloud()
    sampler = ModelSampler(
        str(untrained_checkpoints[mode]), evaluator=str(untrained_checkpoints["evaluator"])
    )
    assert sampler.uses_target == (mode != "graspnet")
    res = sampler.sample(pts, mask, 7, seed=1)
    assert res.grasps.shape == (7, 4, 4) and res.scores.shape == (7,)
    g.check_rigid(res.grasps, atol=1e-4)
    assert np.all((res.scores >= 0) & (res.scores <= 1))
    again = sampler.sample(pts, mask, 7, seed=1)
    np.testing.assert_allclose(again.grasps, res.grasps, atol=1e-6)


def test_evaluator_checkpoint_is_not_a_sampler(untrained_checkpoints) -> None:
    with pytest.raises(ValueError, match="expected a grasp CVAE"):
        ModelSampler(str(untrained_checkpoints["evaluator"]))


def test_missing_checkpoint(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="no such file"):
        ModelSampler(str(tmp_path / "nope.ckpt"))


def test_resample_target_uses_only_target_points() -> None:
    pts, mask = cloud()
    out = resample_target(pts, mask, 256, np.random.default_rng(0))
    assert out.shape == (256, 3)
    assert np.all(out[:, 2] > 0.02)
    with pytest.raises(ValueError, match="at least one target point"):
        resample_target(pts, np.zeros(len(pts), bool), 4, np.random.default_rng(0))
