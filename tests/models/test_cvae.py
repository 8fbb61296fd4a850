"""The grasp CVAE: losses by hand, gradients, sampling, frames."""

from __future__ import annotations

import math

import pytest
import torch
from model_testing import SMALL, cvae_batch, make_clouds, make_grasps, rot_z

from cgs.geometry import get_gripper
from cgs.models.components.cvae import (
    GraspCVAE,
    control_point_l1,
    encode_grasps,
    kl_divergence,
    prior_latents,
)


def test_control_point_l1_by_hand() -> None:
    target = make_grasps(3)
    assert torch.equal(control_point_l1(target, target), torch.zeros(3))
    # A pure translation moves every control point by d: each L1 is |dx| + |dy| + |dz|.
    shifted = target.clone()
    shifted[:, :3, 3] += torch.tensor([0.01, -0.02, 0.03])
    torch.testing.assert_close(control_point_l1(shifted, target), torch.full((3,), 0.06))
    # Half a turn about the approach axis maps (x, y, z) to (-x, -y, z) in the grasp frame:
    # the two origin points stay, the four finger points move by 2|x| + 2|y| (the L1 norm is
    # taken in the caller's frame, so use grasps with identity rotation and any translation).
    cps = torch.tensor(get_gripper("panda").control_points)
    expected = (2 * cps[:, 0].abs() + 2 * cps[:, 1].abs()).sum() / 6
    upright = torch.eye(4).repeat(3, 1, 1)
    upright[:, :3, 3] = target[:, :3, 3]
    flipped = upright @ rot_z(math.pi)
    torch.testing.assert_close(control_point_l1(flipped, upright), expected.expand(3))
    assert float(expected) == pytest.approx(4 * (2 * 0.05268743 + 2 * 5.9955e-05) / 6)


def test_kl_by_hand() -> None:
    zero = torch.zeros(2, 2)
    assert torch.equal(kl_divergence(zero, zero), torch.zeros(2))
    # KL(N(1, 1) || N(0, 1)) = 0.5 per dimension; KL(N(0, e) || N(0, 1)) = 0.5 (e - 1 - 1).
    torch.testing.assert_close(kl_divergence(torch.ones(2, 2), zero), torch.ones(2))
    expected = 0.5 * (math.e - 2) * 2
    torch.testing.assert_close(kl_divergence(zero, torch.ones(2, 2)), torch.full((2,), expected))


def test_loss_is_zero_for_a_perfect_prediction() -> None:
    net = GraspCVAE(**SMALL)
    g = make_grasps(4)
    zero = torch.zeros(4, 2)
    terms = net.loss({"grasps": g, "mu": zero, "logvar": zero}, g, kl_weight=0.01)
    assert {k: float(v) for k, v in terms.items()} == {"loss": 0.0, "recon": 0.0, "kl": 0.0}


def test_grasp_encodings() -> None:
    g = make_grasps(2)
    assert encode_grasps(g, "mat16").shape == (2, 16)
    p7 = encode_grasps(g, "pose7")
    assert p7.shape == (2, 7)
    torch.testing.assert_close(p7[:, 4:], g[:, :3, 3])
    with pytest.raises(ValueError, match="grasp_encoding: expected one of"):
        encode_grasps(g, "euler")


@pytest.mark.parametrize(
    ("c", "encoding", "prior"),
    [(1, "mat16", "normal"), (0, "mat16", "uniform"), (0, "pose7", "normal")],
)
def test_forward_backward_finite(c: int, encoding: str, prior: str) -> None:
    net = GraspCVAE(in_features=c, grasp_encoding=encoding, latent_prior=prior, **SMALL)
    batch = cvae_batch(4, 256, c)
    out = net(batch["points"], batch["features"], batch["grasps"])
    assert out["grasps"].shape == (4, 4, 4) and out["mu"].shape == (4, 2)
    terms = net.loss(out, batch["grasps"])
    assert all(torch.isfinite(v) for v in terms.values())
    terms["loss"].backward()
    grads = [p.grad for p in net.parameters() if p.requires_grad]
    assert all(g is not None and torch.isfinite(g).all() for g in grads)
    assert sum(float(g.abs().sum()) for g in grads if g is not None) > 0


def test_sample_shapes_unit_quaternions_and_rigid_poses() -> None:
    net = GraspCVAE(in_features=1, **SMALL)
    batch = cvae_batch(1, 256, 1)
    pts, feats = batch["points"][0], batch["features"][0]
    gen = torch.Generator().manual_seed(3)
    grasps = net.sample(pts, feats, 7, generator=gen, chunk_size=3)
    assert grasps.shape == (7, 4, 4)
    rot = grasps[:, :3, :3]
    torch.testing.assert_close(rot @ rot.transpose(1, 2), torch.eye(3).expand(7, 3, 3))
    torch.testing.assert_close(torch.linalg.det(rot), torch.ones(7))
    torch.testing.assert_close(grasps[:, 3], torch.tensor([0.0, 0, 0, 1]).expand(7, 4))
    # Same generator seed, same grasps (chunking does not matter in eval mode); sampling
    # leaves the training flag alone.
    assert net.training
    again = net.sample(pts, feats, 7, generator=torch.Generator().manual_seed(3))
    torch.testing.assert_close(again, grasps)
    # The decoder's quaternion head is L2-normalised.
    z = net.sample_latents(5)
    q, t = net.decoder(pts[None].expand(5, -1, -1), feats[None].expand(5, -1, -1), z)
    torch.testing.assert_close(q.norm(dim=-1), torch.ones(5))
    assert t.shape == (5, 3)


def test_sample_matches_batched_decode() -> None:
    net = GraspCVAE(in_features=1, **SMALL).eval()
    batch = cvae_batch(1, 256, 1)
    z = net.sample_latents(4, torch.Generator().manual_seed(0))
    sampled = net.sample(batch["points"], batch["features"], 4, z=z)
    decoded = net.decode(batch["points"].expand(4, -1, -1), batch["features"].expand(4, -1, -1), z)
    torch.testing.assert_close(sampled, decoded)


def test_uniform_prior_bounds() -> None:
    net = GraspCVAE(latent_prior="uniform", **SMALL)
    z = net.sample_latents(1000, torch.Generator().manual_seed(0))
    assert z.shape == (1000, 2) and z.abs().max() <= 2.0 and z.abs().max() > 1.9


def test_outputs_follow_a_translation_of_the_frame() -> None:
    net = GraspCVAE(in_features=1, **SMALL).eval()
    batch = cvae_batch(2, 256, 1)
    shift = torch.tensor([0.3, -0.2, 0.5])
    g = batch["grasps"]
    g_shift = g.clone()
    g_shift[:, :3, 3] += shift
    out = net(batch["points"], batch["features"], g)
    out_shift = net(batch["points"] + shift, batch["features"], g_shift)
    torch.testing.assert_close(out_shift["mu"], out["mu"], rtol=1e-4, atol=1e-4)
    expected = out["grasps"].clone()
    expected[:, :3, 3] += shift
    torch.testing.assert_close(out_shift["grasps"], expected, rtol=1e-4, atol=1e-4)


def test_bad_inputs_name_the_argument() -> None:
    net = GraspCVAE(in_features=1, **SMALL)
    pts = make_clouds(2, 64)
    with pytest.raises(ValueError, match=r"features: expected shape \(2, 64, 1\)"):
        net(pts, torch.zeros(2, 64, 2), make_grasps(2))
    with pytest.raises(ValueError, match="features: expected a"):
        net.decode(pts, None, torch.zeros(2, 2))
    with pytest.raises(ValueError, match=r"grasps: expected shape \(2, 4, 4\)"):
        net(pts, torch.zeros(2, 64, 1), make_grasps(3))
    with pytest.raises(ValueError, match="latent_prior: expected one of"):
        GraspCVAE(latent_prior="cauchy")
    with pytest.raises(ValueError, match="points: expected one cloud"):
        net.sample(make_clouds(2, 64), torch.zeros(2, 64, 1), 3)


def test_bf16_autocast_keeps_poses_and_loss_in_float32() -> None:
    net = GraspCVAE(in_features=1, **SMALL)
    batch = cvae_batch(4, 256, 1)
    with torch.autocast("cpu", dtype=torch.bfloat16):
        out = net(batch["points"], batch["features"], batch["grasps"])
        terms = net.loss(out, batch["grasps"])
    assert out["grasps"].dtype == torch.float32 and terms["loss"].dtype == torch.float32
    assert torch.isfinite(terms["loss"])
    terms["loss"].backward()
    rot = out["grasps"][:, :3, :3].detach()
    torch.testing.assert_close(torch.linalg.det(rot), torch.ones(4))


def test_training_reduces_the_reconstruction_error() -> None:
    torch.manual_seed(0)
    net = GraspCVAE(in_features=1, **SMALL)
    batch = cvae_batch(8, 128, 1)
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    recon = []
    for _ in range(60):
        out = net(batch["points"], batch["features"], batch["grasps"])
        terms = net.loss(out, batch["grasps"])
        opt.zero_grad()
        terms["loss"].backward()
        opt.step()
        recon.append(terms["recon"].item())
    late = sum(recon[-5:]) / 5
    assert late < 0.6 * recon[0], (recon[0], late)


def test_float64_inputs_are_cast_to_the_weights_dtype() -> None:
    net = GraspCVAE(in_features=1, **SMALL).eval()
    batch = cvae_batch(2, 128, 1)
    out = net(batch["points"], batch["features"], batch["grasps"])
    out64 = net(batch["points"].double(), batch["features"].double(), batch["grasps"].double())
    assert out64["grasps"].dtype == torch.float32
    torch.testing.assert_close(out64["grasps"], out["grasps"])


@pytest.mark.parametrize("prior", ["normal", "uniform"])
def test_latent_scale_multiplies_the_prior_draws(prior: str) -> None:
    """The temperature scales the very codes the prior gives for the same seed."""
    like = torch.zeros(1)
    base = prior_latents((500, 2), prior, like, torch.Generator().manual_seed(4))
    half = prior_latents((500, 2), prior, like, torch.Generator().manual_seed(4), scale=0.5)
    torch.testing.assert_close(half, 0.5 * base)
    if prior == "uniform":
        assert half.abs().max() <= 1.0


@pytest.mark.parametrize("bad", [0, -0.5, float("nan"), float("inf"), "0.5", True])
def test_latent_scale_must_be_a_finite_positive_number(bad: object) -> None:
    with pytest.raises(ValueError, match="latent_scale: expected"):
        prior_latents((3, 2), "normal", torch.zeros(1), None, scale=bad)  # type: ignore[arg-type]


def test_sample_with_a_latent_scale_decodes_the_scaled_codes() -> None:
    net = GraspCVAE(in_features=1, **SMALL).eval()
    batch = cvae_batch(1, 256, 1)
    z = net.sample_latents(4, torch.Generator().manual_seed(1))
    cooled = net.sample(
        batch["points"], batch["features"], 4, torch.Generator().manual_seed(1), latent_scale=0.3
    )
    torch.testing.assert_close(cooled, net.sample(batch["points"], batch["features"], 4, z=0.3 * z))
