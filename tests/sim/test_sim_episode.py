"""Shake-test episodes on primitives: every preset steps without NaN, outcome categories, determinism."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cgs.sim import (
    Outcome,
    Primitive,
    ShakeResult,
    SimObject,
    evaluate_grasps,
    list_presets,
    load_sim_config,
)
from cgs.sim.scenes import BOX_HALF, box_object, box_side_grasps, grasp_at

FIGURES = (
    "lin_disp_closing_m",
    "ang_disp_closing_rad",
    "lin_disp_shaking_m",
    "ang_disp_shaking_rad",
    "width_m",
)


def good_box_grasp() -> np.ndarray:
    """Side approach along -x squeezing the 6 cm (y) faces, pads 1.5 cm deep on the box."""
    a = BOX_HALF[0]
    return grasp_at(np.array([a - 0.015, 0.0, 0.0]), np.array([-1.0, 0, 0]), np.array([0, 1.0, 0]))


@pytest.mark.parametrize("preset", list_presets())
def test_one_episode_per_preset_succeeds_without_nan(preset: str) -> None:
    cfg = load_sim_config(preset)
    res = evaluate_grasps(box_object(), good_box_grasp()[None], cfg, workers=1, progress=False)
    assert isinstance(res, ShakeResult) and len(res) == 1
    assert res.outcome[0] == Outcome.SUCCESS, res.summary()
    for k in FIGURES:
        v = getattr(res, k)
        assert np.all(np.isfinite(v)), (k, v)
    # squeezed 6 cm box: the gap after closing is about its width (soft contacts sink a little)
    assert 0.05 < res.width_m[0] < 0.062
    assert res.lin_disp_shaking_m[0] < 0.01
    assert res.steps[0] == cfg.episode_steps - 1 or res.steps[0] <= cfg.max_steps


def test_outcome_categories() -> None:
    cfg = load_sim_config("paper")
    inside = np.eye(4)  # the palm sits in the middle of the box
    far = grasp_at(np.array([0.5, 0.0, 0.0]), np.array([-1.0, 0, 0]), np.array([0, 1.0, 0]))
    poses = np.stack([good_box_grasp(), inside, far])
    res = evaluate_grasps(box_object(), poses, cfg, workers=1, progress=False)
    assert res.outcome.tolist() == [Outcome.SUCCESS, Outcome.INITIAL_COLLISION, Outcome.EMPTY]
    assert res.success.tolist() == [True, False, False]
    s = res.summary()
    assert s["success"] == 1 and s["initial_collision"] == 1 and s["empty"] == 1
    assert s["num_grasps"] == 3


def test_heavy_slippery_box_is_dropped_under_gravity() -> None:
    cfg = load_sim_config("paper", closing_force=5.0)
    obj = box_object(mass=2.0, friction=0.1)
    res = evaluate_grasps(obj, good_box_grasp()[None], cfg, workers=1, progress=False)
    assert res.outcome[0] == Outcome.DROPPED
    assert res.lin_disp_shaking_m[0] > 0.01


def test_primitives_of_every_kind_run() -> None:
    parts = [
        Primitive("cylinder", (0.02, 0.04)),
        Primitive("sphere", (0.025,), pos=(0.0, 0.0, 0.06)),
        Primitive("capsule", (0.01, 0.02), pos=(0.0, 0.0, -0.06)),
    ]
    obj = SimObject.from_primitives(parts, "mixed", density=300.0)
    assert obj.mass > 0
    g = grasp_at(np.array([0.01, 0.0, 0.0]), np.array([-1.0, 0, 0]), np.array([0, 1.0, 0]))
    res = evaluate_grasps(obj, g[None], load_sim_config("acronym"), workers=1, progress=False)
    assert res.outcome[0] == Outcome.SUCCESS


def test_deterministic_across_runs_and_worker_counts() -> None:
    cfg = load_sim_config("acronym", pose_noise_m=0.003, pose_noise_rad=0.05)
    grasps = box_side_grasps(8, seed=1)
    r1 = evaluate_grasps(box_object(), grasps, cfg, seed=7, workers=1, progress=False, chunk_size=3)
    r2 = evaluate_grasps(box_object(), grasps, cfg, seed=7, workers=2, progress=False, chunk_size=2)
    r3 = evaluate_grasps(box_object(), grasps, cfg, seed=7, workers=1, progress=False)
    for r in (r2, r3):
        assert np.array_equal(r1.outcome, r.outcome)
        for k in FIGURES:
            np.testing.assert_array_equal(getattr(r1, k), getattr(r, k))


def test_seed_changes_only_noisy_runs() -> None:
    grasps = box_side_grasps(3, seed=2)
    cfg = load_sim_config("acronym")
    a = evaluate_grasps(box_object(), grasps, cfg, seed=0, workers=1, progress=False)
    b = evaluate_grasps(box_object(), grasps, cfg, seed=1, workers=1, progress=False)
    np.testing.assert_array_equal(a.width_m, b.width_m)  # no noise configured: seed is irrelevant


def test_empty_batch_and_single_pose() -> None:
    cfg = load_sim_config("acronym")
    r0 = evaluate_grasps(box_object(), np.zeros((0, 4, 4)), cfg, workers=2, progress=False)
    assert len(r0) == 0
    r1 = evaluate_grasps(box_object(), good_box_grasp(), cfg, workers=2, progress=False)
    assert len(r1) == 1


def test_a_failing_trial_is_unstable_and_the_batch_goes_on(monkeypatch) -> None:
    import cgs.sim.evaluate as ev

    real = ev.run_trial
    calls = {"n": 0}

    def flaky(sm, T, cfg):
        calls["n"] += 1
        if calls["n"] == 2:
            raise FloatingPointError("simulated blow-up")
        return real(sm, T, cfg)

    monkeypatch.setattr(ev, "run_trial", flaky)
    g = np.stack([good_box_grasp()] * 3)
    res = evaluate_grasps(box_object(), g, load_sim_config("acronym"), workers=1, progress=False)
    assert res.outcome.tolist() == [Outcome.SUCCESS, Outcome.UNSTABLE, Outcome.SUCCESS]


def test_exploding_state_is_unstable() -> None:
    cfg = load_sim_config("acronym", max_speed=1e-9)  # any motion at all counts as exploding
    res = evaluate_grasps(box_object(), good_box_grasp()[None], cfg, workers=1, progress=False)
    assert res.outcome[0] == Outcome.UNSTABLE


def test_a_custom_gripper_from_yaml_works(tmp_path) -> None:
    import yaml

    import cgs.geometry as geo

    src = yaml.safe_load((Path(geo.__file__).parent / "grippers" / "panda.yaml").read_text())
    src["name"] = "wide_panda_test"
    src["max_opening"] = 0.1  # fingers 1 cm further out each
    for b in src["boxes"]:
        if b["link"] == "finger_pos":
            b["min"][0] += 0.01
            b["max"][0] += 0.01
        elif b["link"] == "finger_neg":
            b["min"][0] -= 0.01
            b["max"][0] -= 0.01
    path = tmp_path / "wide.yaml"
    path.write_text(yaml.safe_dump(src))
    geo.register_gripper_yaml(path, overwrite=True)
    cfg = load_sim_config("acronym")
    res = evaluate_grasps(
        box_object(),
        good_box_grasp()[None],
        cfg,
        workers=1,
        progress=False,
        gripper="wide_panda_test",
    )
    assert res.outcome[0] == Outcome.SUCCESS
    assert 0.05 < res.width_m[0] < 0.062
    with pytest.raises(ValueError, match="unknown name"):
        evaluate_grasps(
            box_object(), good_box_grasp()[None], cfg, workers=1, progress=False, gripper="nope"
        )


def test_tapered_fingers_follow_the_panda_finger_profile() -> None:
    """finger_shape=tapered: the inner face is the box's at the tip, 2.5 mm back at the base,
    18 mm wide at the tip; a centred box grasp still holds and a miss is still empty."""
    import dataclasses

    from cgs.geometry import get_gripper
    from cgs.sim.model import tapered_finger

    panda = get_gripper("panda")
    for link, sign in (("finger_pos", 1.0), ("finger_neg", -1.0)):
        v = tapered_finger(panda, link)
        box = panda.box(link)
        inner = v[np.argmin(sign * v[:, 0])]
        tip, base = v[v[:, 2] == box.max[2]], v[v[:, 2] == box.min[2]]
        assert np.isclose(np.abs(tip[:, 0]).min(), 0.0399)
        assert np.isclose(np.abs(base[:, 0]).min(), 0.0399 + 0.0025)
        assert np.isclose(np.abs(tip[:, 1]).max(), 0.009) and np.isclose(inner[2], box.max[2])
    cfg = dataclasses.replace(load_sim_config("paper"), finger_shape="tapered")
    far = grasp_at(np.array([0.5, 0.0, 0.0]), np.array([-1.0, 0, 0]), np.array([0, 1.0, 0]))
    res = evaluate_grasps(
        box_object(), np.stack([good_box_grasp(), far]), cfg, workers=1, progress=False
    )
    assert res.outcome.tolist() == [Outcome.SUCCESS, Outcome.EMPTY], res.summary()
    # The faces lie 1.1 mm back at the center point: a 3 mm rod held there leaves the joints
    # under 1 mm apart, yet the fingers have not met (the gap is measured at the center point).
    from cgs.sim.suite import physics_cases

    rod = next(c for c in physics_cases(fast=True) if c.name.startswith("rod_d3mm"))
    res = evaluate_grasps(rod.obj, rod.grasp[None], cfg, workers=1, progress=False)
    assert res.outcome.tolist() == [Outcome.SUCCESS], res.summary()
    assert 0.0015 < res.width_m[0] < 0.003
    with pytest.raises(ValueError, match="finger_shape: expected one of"):
        dataclasses.replace(cfg, finger_shape="round")
