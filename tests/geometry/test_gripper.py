"""Gripper descriptions, control points and center points."""

from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

import cgs.geometry as g


def test_panda_center_point_identity_pose() -> None:
    np.testing.assert_allclose(g.center_points(np.eye(4)), [0.0, 0.0, 0.089085], atol=1e-12)


def test_panda_center_point_is_mean_of_pad_corners() -> None:
    # REFERENCE.md: mean of (+-0.041, 0, 0.066) and (+-0.041, 0, 0.11217).
    corners = np.array(
        [[0.041, 0, 0.066], [-0.041, 0, 0.066], [0.041, 0, 0.11217], [-0.041, 0, 0.11217]]
    )
    np.testing.assert_allclose(g.center_points(np.eye(4)), corners.mean(0), atol=1e-9)


def test_control_points_match_independent_transform() -> None:
    rng = np.random.default_rng(0)
    rot = g.random_rotations(7, rng)
    trans = rng.normal(size=(7, 3))
    poses = g.rt_to_matrix(rot, trans)
    cp = np.asarray(g.get_gripper("panda").control_points)
    expected = np.stack([[rot[i] @ p + trans[i] for p in cp] for i in range(7)])
    np.testing.assert_allclose(g.control_points(poses), expected, atol=1e-12)
    center = np.array([0, 0, 0.089085])
    np.testing.assert_allclose(g.center_points(poses), rot @ center + trans, atol=1e-12)


def test_control_points_batched_torch_differentiable() -> None:
    poses = torch.eye(4, dtype=torch.float64).repeat(2, 3, 1, 1).requires_grad_(True)
    out = g.control_points(poses)
    assert out.shape == (2, 3, 6, 3)
    out.sum().backward()
    assert torch.isfinite(poses.grad).all()


def test_panda_spec_dimensions() -> None:
    spec = g.get_gripper("panda")
    assert spec.max_opening == pytest.approx(0.08)
    assert spec.finger_z_range == pytest.approx((0.0585, 0.1122))
    assert spec.palm_z == pytest.approx(0.066)
    inner = spec.box("finger_pos").min[0] - spec.box("finger_neg").max[0]
    assert inner == pytest.approx(0.0798)


def test_unknown_gripper_lists_valid_names() -> None:
    with pytest.raises(
        ValueError, match=r"unknown name 'robotiq'; registered grippers are \[.*'panda'"
    ):
        g.center_points(np.eye(4), gripper="robotiq")


def test_register_gripper_from_yaml(tmp_path: Path) -> None:
    desc = yaml.safe_load((Path(g.__file__).parent / "grippers" / "panda.yaml").read_text())
    desc["name"] = "wide_test_gripper"
    desc["max_opening"] = 0.12
    desc["center_point"] = [0.0, 0.0, 0.1]
    path = tmp_path / "wide.yaml"
    path.write_text(yaml.safe_dump(desc))
    spec = g.register_gripper_yaml(path)
    assert "wide_test_gripper" in g.list_grippers()
    np.testing.assert_allclose(g.center_points(np.eye(4), gripper="wide_test_gripper"), [0, 0, 0.1])
    assert spec.max_opening == 0.12


def test_bad_gripper_yaml_is_explained(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({"name": "x", "max_opening": 0.1}))
    with pytest.raises(
        ValueError, match=r"missing keys \['boxes', 'center_point', 'control_points'\]"
    ):
        g.register_gripper_yaml(path)
    with pytest.raises(FileNotFoundError, match="no such file"):
        g.register_gripper_yaml(tmp_path / "absent.yaml")


def test_poses_shape_error() -> None:
    with pytest.raises(
        ValueError, match=r"poses: expected shape \(\.\.\., 4, 4\) grasp poses, got \(3, 4\)"
    ):
        g.control_points(np.zeros((3, 4)))
