"""One-pass networks: one backbone pass serves every grasp, the same answers as one pass per
grasp would give, frames respected, and they learn."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from model_testing import SMALL, make_clouds, make_grasps

from cgs.models.components.onepass import OnePassCVAE, OnePassEvaluator
from cgs.models.cvae_module import GraspCVAEModule, landing_shares
from cgs.models.evaluator_module import binary_metrics

LAYOUT = {k: v for k, v in SMALL.items() if k != "fc_dims"}


def _cvae(**kw) -> OnePassCVAE:
    return OnePassCVAE(in_features=1, hidden=32, attention_dim=16, **LAYOUT, **kw).eval()


@pytest.mark.parametrize("attention", [True, False])
def test_grasps_of_a_cloud_do_not_interact(attention: bool) -> None:
    net = _cvae(attention=attention)
    pts = make_clouds(2, 128)
    feats = (pts[..., :1] > 0).float()
    grasps = make_grasps(6).reshape(2, 3, 4, 4)
    with torch.no_grad():
        together = net(pts, feats, grasps)["grasps"]  # (2, 3, 4, 4): 2 backbone passes
        alone = torch.stack(
            [
                net(pts[b : b + 1], feats[b : b + 1], grasps[b : b + 1, g : g + 1])["grasps"][0, 0]
                for b in range(2)
                for g in range(3)
            ]
        ).reshape(2, 3, 4, 4)
    torch.testing.assert_close(together, alone, atol=1e-5, rtol=1e-5)
    assert together.shape == (2, 3, 4, 4)


def test_cvae_is_translation_equivariant_and_samples() -> None:
    net = _cvae()
    pts = make_clouds(1, 128)
    feats = (pts[..., :1] > 0).float()
    z = torch.randn(5, 2)
    a = net.sample(pts[0], feats[0], 5, z=z)
    shift = torch.tensor([0.4, -0.3, 0.9])
    b = net.sample(pts[0] + shift, feats[0], 5, z=z)
    torch.testing.assert_close(b[:, :3, :3], a[:, :3, :3], atol=1e-5, rtol=0)
    torch.testing.assert_close(b[:, :3, 3], a[:, :3, 3] + shift, atol=1e-5, rtol=0)
    rot = b[:, :3, :3]
    torch.testing.assert_close(
        rot @ rot.transpose(1, 2), torch.eye(3).expand(5, 3, 3), atol=1e-5, rtol=0
    )
    many = net.sample_batch(pts.expand(3, -1, -1), feats.expand(3, -1, -1), 7)
    assert many.shape == (3, 7, 4, 4)


def test_evaluator_scores_each_grasp_independently_and_locally() -> None:
    net = OnePassEvaluator(hidden=32, local_dim=16, **LAYOUT).eval()
    pts = make_clouds(1, 256)
    grasps = make_grasps(4)
    with torch.no_grad():
        together = net.score(pts[0], grasps)
        alone = torch.cat([net.score(pts[0], grasps[i : i + 1]) for i in range(4)])
    torch.testing.assert_close(together, alone, atol=1e-6, rtol=1e-5)
    # Moving the cloud points nearest one grasp changes that grasp's score.
    g = torch.eye(4)[None]
    g[0, :3, 3] = pts[0, 0] - torch.tensor([0.0, 0.0, 0.089])
    far = pts.clone()
    near = (far[0] - pts[0, 0]).norm(dim=-1) < 0.02
    far[0, near] = far[0, near] * 1.3
    with torch.no_grad():
        assert not torch.allclose(net.score(pts[0], g), net.score(far[0], g))


@pytest.mark.slow
def test_one_pass_vcgs_learns_a_cloud_of_grasps() -> None:
    torch.manual_seed(0)
    model = GraspCVAEModule(hidden=64, attention_dim=16, lr=3e-3, **SMALL)
    pts = make_clouds(2, 128)
    batch = {
        "points": pts,
        "features": (pts[..., :1] > 0).float(),
        "grasps": make_grasps(16).reshape(2, 8, 4, 4),
    }
    opt = torch.optim.Adam(model.parameters(), lr=3e-3)
    model.train()
    losses = []
    for _ in range(150):
        g = batch["grasps"]
        out = model(batch["points"], batch["features"], g)
        terms = model.net.loss(
            {k: v.reshape(-1, *v.shape[2:]) for k, v in out.items()}, g.reshape(-1, 4, 4)
        )
        opt.zero_grad()
        terms["recon"].backward()
        opt.step()
        losses.append(float(terms["recon"]))
    assert np.mean(losses[-10:]) < 0.5 * np.mean(losses[:10])


def test_binary_metrics_match_hand_computed_values() -> None:
    s = torch.tensor([3.0, 2.0, 1.0, -1.0, -2.0, 0.5])
    y = torch.tensor([1.0, 1.0, 0.0, 1.0, 0.0, 0.0])
    m = binary_metrics(s, y)
    # Positives 3, 2, -1 vs negatives 1, -2, 0.5: pairs won 3 + 3 + 1 = 7 of 9.
    assert m["auroc"] == pytest.approx(7 / 9)
    # Ranked 3(+) 2(+) 1(-) 0.5(-) -1(+) -2(-): precision at positives 1, 1, 3/5.
    assert m["ap"] == pytest.approx((1 + 1 + 0.6) / 3)
    assert m["acc"] == pytest.approx(3 / 6)  # logit > 0: 3, 2, 1, 0.5 called positive
    assert binary_metrics(torch.tensor([1.0, 1.0]), torch.tensor([1.0, 0.0]))["auroc"] == 0.5
    assert np.isnan(binary_metrics(s, torch.ones(6))["auroc"])


def test_landing_shares() -> None:
    pts = torch.zeros(1, 4, 3)
    pts[0, :, 0] = torch.tensor([0.0, 0.1, 0.2, 0.3])
    mask = torch.tensor([[True, False, False, False]])
    g = torch.eye(4).repeat(1, 3, 1, 1)
    # Center point = origin + (0, 0, 0.089085): put the centers at x = 0.005, 0.1, 0.5.
    g[0, :, 0, 3] = torch.tensor([0.005, 0.1, 0.5])
    g[0, :, 2, 3] = -0.089085
    on_t, on_o = landing_shares(g, pts, mask)
    assert on_t.tolist() == [[True, False, False]]
    assert on_o.tolist() == [[True, True, False]]


def test_evaluator_sees_what_lies_under_a_finger_pad() -> None:
    """Points moved under a finger pad, 4 cm from the center point, change the local feature of
    the gripper anchors and not that of the center point alone."""
    from cgs.models.components.onepass import gripper_anchors

    anchors = gripper_anchors("panda")
    assert anchors.shape == (4, 3)
    assert np.allclose(anchors[1], (0.0399, 0.0, 0.08535)) and np.isclose(anchors[3][2], 0.066)
    torch.manual_seed(0)
    nets = {
        kind: OnePassEvaluator(center_input=False, local_points=4, local_anchors=kind).eval()
        for kind in ("gripper", "center")
    }
    nets["center"].load_state_dict(nets["gripper"].state_dict())
    gen = torch.Generator().manual_seed(0)
    centre = torch.tensor([0.0, 0.0, 0.089])
    cloud = torch.randn(1, 256, 3, generator=gen) * 0.01 + centre
    far = (cloud[0] - centre).norm(dim=-1).topk(8).indices  # never among the 4 nearest
    moved = cloud.clone()
    moved[0, far] = torch.tensor([0.039, 0.0, 0.085])  # under the +x pad
    grasp = torch.eye(4)[None, None]
    feats = {}
    with torch.no_grad():
        for kind, net in nets.items():
            for name, pc in (("before", cloud), ("after", moved)):
                enc, c = net.encode_cloud(pc)
                # Same SA1 features for both clouds: only the points the local branch picks differ.
                enc["point_feat"] = torch.zeros_like(enc["point_feat"])
                feats[kind, name] = net._local(enc, grasp[..., :3, :3], grasp[..., :3, 3] - c)
    assert torch.allclose(feats["center", "before"], feats["center", "after"])
    assert not torch.allclose(feats["gripper", "before"], feats["gripper", "after"])
    with pytest.raises(ValueError, match="local_anchors: expected one of"):
        OnePassEvaluator(local_anchors="fingers")


def test_evaluator_occupancy_counts_points_in_gripper_cells() -> None:
    """The occupancy grid counts cloud points per cell of the gripper frame, any grasp pose."""
    from cgs.geometry import random_rotations
    from cgs.models.components.onepass import OCCUPANCY_GRID, gripper_region

    lo, hi = gripper_region("panda")
    assert np.allclose(lo, (-0.0664, -0.0316, 0.046)) and np.allclose(hi, (0.0664, 0.0316, 0.1122))
    net = OnePassEvaluator(center_input=False, occupancy=True).eval()
    # 3 points between the pads at the center point, 2 under the +x pad, 1 far outside.
    local = torch.tensor(
        [[0.0, 0.0, 0.089]] * 3 + [[0.05, 0.0, 0.09]] * 2 + [[0.5, 0.0, 0.0]], dtype=torch.float32
    )
    rot = torch.as_tensor(random_rotations(1, 0)[0], dtype=torch.float32)
    t = torch.tensor([0.3, -0.2, 0.1])
    cloud = (local @ rot.T + t)[None]  # the same points placed at the grasp pose
    with torch.no_grad():
        occ = net._occupancy(cloud, rot[None, None], t[None, None])
    counts = torch.expm1(occ).round().reshape(OCCUPANCY_GRID)
    assert counts.sum() == 5 and counts.max() == 3
    ix = ((np.array([0.05, 0.0, 0.09]) - lo) / (hi - lo) * np.array(OCCUPANCY_GRID)).astype(int)
    assert counts[tuple(ix)] == 2


def test_gripper_penetration_sums_depths_inside_the_boxes() -> None:
    from cgs.models.components.cvae import gripper_penetration

    g = torch.eye(4).repeat(1, 2, 1, 1)
    g[0, 1, 2, 3] = 1.0  # the second gripper is 1 m away from every point
    # In the +x finger 10.1 mm deep (its inner face at x = 0.0399); above the palm (nothing);
    # at the finger's base: 1.5 mm into the finger and 6 mm into the hand box.
    pts = torch.tensor([[[0.05, 0.0, 0.08], [0.0, 0.0, 0.08], [0.05, 0.0, 0.06]]])
    pen = gripper_penetration(g, pts)
    assert pen[0, 0].item() == pytest.approx(0.0101 + 0.0015 + 0.006, abs=1e-6)
    assert pen[0, 1].item() == 0.0
    # A margin grows the boxes; the gradient pushes the gripper away from the finger's point.
    assert gripper_penetration(g, pts, margin=0.01)[0, 1].item() == 0.0
    assert gripper_penetration(g, pts, margin=0.01)[0, 0] > pen[0, 0]
    g.requires_grad_(True)
    gripper_penetration(g, pts[:, :1]).sum().backward()
    assert g.grad is not None and g.grad[0, 0, 0, 3].item() < 0  # moving -x raises the depth
    with pytest.raises(ValueError, match="points"):
        gripper_penetration(g.detach(), torch.zeros(2, 3, 3))
