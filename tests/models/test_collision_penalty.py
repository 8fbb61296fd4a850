"""The CVAE's collision penalty: prior grasps decoded with gradients, pushed out of the object."""

from __future__ import annotations

import pytest
import torch
from model_testing import SMALL, cvae_batch

from cgs.models import GraspCVAEModule
from cgs.models.components.cvae import gripper_penetration

LAYOUT = {k: v for k, v in SMALL.items() if k != "fc_dims"}


def _module(**kw) -> GraspCVAEModule:
    torch.manual_seed(0)
    return GraspCVAEModule(hidden=32, attention_dim=16, val_samples=0, **LAYOUT, **kw)


def _batch() -> dict[str, torch.Tensor]:
    b = cvae_batch(2, 256, 1)
    b["grasps"] = b["grasps"][:, None].expand(-1, 4, -1, -1).clone()
    b["object_points"] = b["points"].clone()
    return b


def test_the_penalty_adds_the_prior_grasps_penetration_to_the_elbo(monkeypatch) -> None:
    m = _module(collision_weight=0.5, collision_samples=8)
    logged: dict[str, float] = {}
    monkeypatch.setattr(
        m, "log", lambda name, v, **_: logged.__setitem__(name, float(torch.as_tensor(v).detach()))
    )
    batch = _batch()
    loss = m._step(batch, "train")
    assert logged["train/penetration"] > 0  # an untrained decoder lands inside the sphere
    assert 0 < logged["train/collides_object"] <= 1
    elbo = logged["train/recon"] + 0.01 * logged["train/kl"]
    assert loss.item() == pytest.approx(elbo + 0.5 * logged["train/penetration"], rel=1e-5)
    loss.backward()
    # Without the weight the step logs no penetration and the loss is the ELBO alone.
    plain = _module()
    logged.clear()
    monkeypatch.setattr(
        plain,
        "log",
        lambda name, v, **_: logged.__setitem__(name, float(torch.as_tensor(v).detach())),
    )
    plain._step(_batch(), "train")
    assert "train/penetration" not in logged


def test_training_with_the_penalty_moves_sampled_grasps_out_of_the_object() -> None:
    m = _module(collision_weight=5.0, collision_samples=16, lr=3e-3)
    m.log = lambda *a, **k: None  # type: ignore[method-assign]
    batch = _batch()
    opt = torch.optim.Adam(m.parameters(), lr=3e-3)

    def prior_depth() -> float:
        with torch.no_grad():
            g = torch.stack(
                [
                    m.net.sample(p, f, 64, torch.Generator().manual_seed(1))
                    for p, f in zip(batch["points"], batch["features"], strict=True)
                ]
            )
            return gripper_penetration(g, batch["object_points"]).mean().item()

    before = prior_depth()
    m.train()
    for _ in range(40):
        opt.zero_grad()
        m._step(batch, "train").backward()
        opt.step()
    assert prior_depth() < 0.5 * before


def test_bad_settings_and_a_missing_surface_are_refused() -> None:
    with pytest.raises(ValueError, match="collision_weight, collision_margin"):
        _module(collision_weight=-1.0)
    with pytest.raises(ValueError, match="collision_weight, collision_margin"):
        _module(collision_samples=0)
    with pytest.raises(ValueError, match="landing_weight"):
        _module(landing_weight=-1.0)
    with pytest.raises(ValueError, match="needs arch 'fast'"):
        GraspCVAEModule(arch="paper", collision_weight=1.0, **SMALL)
    m = _module(collision_weight=1.0)
    batch = _batch()
    del batch["object_points"]
    with pytest.raises(KeyError, match=r"data\.object_points"):
        m._step(batch, "train")


def test_off_target_is_the_distance_beyond_the_area_by_hand() -> None:
    from cgs.geometry import center_points

    m = _module(collision_weight=1.0, landing_weight=2.0)
    view = torch.tensor([[[0.0, 0.0, 0.0], [0.0, 0.0, 0.01], [1.0, 0.0, 0.0]]])
    batch = {"view_points": view, "view_mask": torch.tensor([[True, True, False]])}
    g = torch.eye(4).repeat(1, 2, 1, 1)
    offset = center_points(g, "panda")[0, 0]
    g[0, 0, :3, 3] = torch.tensor([0.05, 0.0, 0.0]) - offset  # 5 cm from the area: 3 cm beyond
    g[0, 1, :3, 3] = torch.tensor([0.0, 0.0, 0.005]) - offset  # on it
    # The far point (not in the area) is nearer to neither: only target points count.
    assert m._off_target(batch, g).item() == pytest.approx(0.03 / 2, abs=1e-6)
    graspnet = _module(input_mode="graspnet", in_features=0, landing_weight=2.0)
    g[0, 1, :3, 3] = torch.tensor([0.99, 0.0, 0.0]) - offset  # near the far point
    assert graspnet._off_target(batch, g).item() == pytest.approx(0.03 / 2, abs=1e-6)


def test_the_landing_penalty_keeps_the_sampled_grasps_on_the_area(monkeypatch) -> None:
    m = _module(collision_weight=0.5, landing_weight=2.0, collision_samples=8)
    logged: dict[str, float] = {}
    monkeypatch.setattr(
        m, "log", lambda name, v, **_: logged.__setitem__(name, float(torch.as_tensor(v).detach()))
    )
    batch = _batch()
    batch["view_points"], batch["view_mask"] = batch["points"], batch["features"][..., 0] > 0
    loss = m._step(batch, "train")
    elbo = logged["train/recon"] + 0.01 * logged["train/kl"]
    want = elbo + 0.5 * logged["train/penetration"] + 2.0 * logged["train/off_target"]
    assert loss.item() == pytest.approx(want, rel=1e-5)
