"""The grasp evaluator: input layout, gradients, and learning a trivially separable toy set."""

from __future__ import annotations

import math

import pytest
import torch
from model_testing import SMALL, evaluator_batch, make_clouds, make_grasps

from cgs.geometry import control_points, euler_to_matrix, rt_to_matrix
from cgs.models.components.evaluator import GraspEvaluator, evaluator_input


def test_evaluator_input_layout() -> None:
    pts, g = make_clouds(2, 50), make_grasps(2)
    xyz, flags = evaluator_input(pts, g)
    assert xyz.shape == (2, 56, 3) and flags.shape == (2, 56, 1)
    assert torch.equal(xyz[:, :50], pts)
    torch.testing.assert_close(xyz[:, 50:], control_points(g))
    assert flags[:, :50].sum() == 0 and bool((flags[:, 50:] == 1).all())
    with pytest.raises(ValueError, match=r"grasps: expected shape \(2, 4, 4\)"):
        evaluator_input(pts, make_grasps(3))


def test_forward_backward_finite_and_differentiable_in_the_grasp() -> None:
    net = GraspEvaluator(**SMALL)
    batch = evaluator_batch(4, 256)
    grasps = batch["grasps"].clone().requires_grad_(True)
    logits = net(batch["points"], grasps)
    assert logits.shape == (4,)
    loss = net.loss(logits, batch["label"])
    assert torch.isfinite(loss)
    loss.backward()
    assert grasps.grad is not None and torch.isfinite(grasps.grad).all()
    assert float(grasps.grad.abs().sum()) > 0
    assert all(torch.isfinite(p.grad).all() for p in net.parameters() if p.grad is not None)
    with pytest.raises(ValueError, match="labels: expected shape"):
        net.loss(logits, batch["label"][:2])


def test_score_shape_and_range() -> None:
    net = GraspEvaluator(**SMALL)
    probs = net.score(make_clouds(1, 128)[0], make_grasps(5), chunk_size=2)
    assert probs.shape == (5,) and bool(((probs >= 0) & (probs <= 1)).all())
    assert net.training


def _toy_set(n_each: int = 8) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """One cloud; positives approach it from above (+z down onto it), negatives point away."""
    pts = make_clouds(1, 128).expand(2 * n_each, -1, -1)
    yaw = torch.linspace(0, math.pi, n_each)
    zeros = torch.zeros(n_each)
    # Approach -z (towards the cloud) from 15 cm above it; negatives flip it about x.
    down = euler_to_matrix(torch.stack([torch.full((n_each,), math.pi), zeros, yaw], -1))
    up = euler_to_matrix(torch.stack([zeros, zeros, yaw], -1))
    t = torch.tensor([0.0, 0.0, 0.15]).expand(n_each, 3)
    grasps = torch.cat([rt_to_matrix(down, t), rt_to_matrix(up, t)])  # type: ignore[list-item]
    labels = torch.cat([torch.ones(n_each), torch.zeros(n_each)])
    return pts.contiguous(), grasps, labels


def test_evaluator_learns_a_separable_toy_set() -> None:
    torch.manual_seed(0)
    net = GraspEvaluator(**SMALL)
    pts, grasps, labels = _toy_set()
    opt = torch.optim.Adam(net.parameters(), lr=3e-3)

    def margin() -> tuple[float, float]:
        # BatchNorm running averages lag weights that move this fast: recompute them on the
        # toy set itself (cumulative average) before scoring in eval mode.
        with torch.no_grad():
            for m in net.modules():
                if isinstance(m, torch.nn.BatchNorm1d):
                    m.reset_running_stats()
                    m.momentum = None
            net(pts, grasps)
        net.eval()
        with torch.no_grad():
            p = torch.sigmoid(net(pts, grasps))
        net.train()
        return float(p[labels == 1].mean() - p[labels == 0].mean()), float(p[labels == 1].mean())

    before, pos_before = margin()
    for _ in range(20):
        opt.zero_grad()
        net.loss(net(pts, grasps), labels).backward()
        opt.step()
    after, pos_after = margin()
    assert pos_after > pos_before + 0.2, (pos_before, pos_after)
    assert after > 0.5 and after > before + 0.4, (before, after)


def test_float64_inputs_are_cast_to_the_weights_dtype() -> None:
    net = GraspEvaluator(**SMALL).eval()
    batch = evaluator_batch(2, 128)
    out64 = net(batch["points"].double(), batch["grasps"].double())
    assert out64.dtype == torch.float32
    torch.testing.assert_close(out64, net(batch["points"], batch["grasps"]))
