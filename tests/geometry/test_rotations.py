"""Rotations and poses: float64 round trips, gradients, independent references, bad input."""

import numpy as np
import pytest
import torch
from scipy.spatial.transform import Rotation

import cgs.geometry as g


@pytest.fixture
def quats() -> np.ndarray:
    q = g.random_quaternions(500, rng=0)
    # Include the hard cases: identity and 180-degree turns about each axis.
    special = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1], [0, 0.6, 0.8, 0]])
    return np.concatenate([q, special.astype(np.float64)])


def test_quaternion_matrix_round_trip_float64(quats: np.ndarray) -> None:
    mats = g.quaternion_to_matrix(quats)
    back = g.matrix_to_quaternion(mats)
    # q and -q are one rotation; outputs have w >= 0, so compare up to sign.
    sign = np.sign(np.sum(back * quats, axis=-1, keepdims=True))
    np.testing.assert_allclose(back * sign, quats, atol=1e-12)
    np.testing.assert_allclose(g.quaternion_to_matrix(back), mats, atol=1e-12)


def test_quaternion_to_matrix_matches_scipy(quats: np.ndarray) -> None:
    # scipy orders quaternions (x, y, z, w): an independent implementation and convention.
    ref = Rotation.from_quat(quats[:, [1, 2, 3, 0]]).as_matrix()
    np.testing.assert_allclose(g.quaternion_to_matrix(quats), ref, atol=1e-12)


def test_matrix_to_quaternion_matches_scipy(quats: np.ndarray) -> None:
    mats = Rotation.from_quat(quats[:, [1, 2, 3, 0]]).as_matrix()
    ref = Rotation.from_matrix(mats).as_quat()[:, [3, 0, 1, 2]]
    ref *= np.where(ref[:, :1] < 0, -1, 1)
    out = g.matrix_to_quaternion(mats)
    sign = np.sign(np.sum(out * ref, axis=-1, keepdims=True))
    np.testing.assert_allclose(out * sign, ref, atol=1e-10)
    assert np.all(out[:, 0] >= 0)


def test_pose7_matrix_round_trip_batched() -> None:
    rng = np.random.default_rng(1)
    pose = np.concatenate([g.random_quaternions(24, rng), rng.normal(size=(24, 3))], axis=1)
    pose = pose.reshape(2, 3, 4, 7)
    mats = g.pose7_to_matrix(pose)
    assert mats.shape == (2, 3, 4, 4, 4)
    np.testing.assert_allclose(mats[..., 3, :], np.broadcast_to([0, 0, 0, 1.0], (2, 3, 4, 4)))
    np.testing.assert_allclose(g.matrix_to_pose7(mats), pose, atol=1e-12)
    g.check_rigid(mats)


def test_torch_and_numpy_agree_and_keep_type() -> None:
    q = g.random_quaternions(10, rng=3)
    out_np = g.quaternion_to_matrix(q)
    out_t = g.quaternion_to_matrix(torch.from_numpy(q))
    assert isinstance(out_np, np.ndarray) and isinstance(out_t, torch.Tensor)
    np.testing.assert_allclose(out_t.numpy(), out_np)


def test_gradients_are_finite_and_correct() -> None:
    q = torch.tensor(g.random_quaternions(4, rng=5), requires_grad=True)
    assert torch.autograd.gradcheck(g.quaternion_to_matrix, (q,))
    # 180-degree rotations are where naive formulas divide by zero.
    rots = torch.tensor(
        np.concatenate([g.random_rotations(4, rng=6), np.diag([1.0, -1, -1])[None]]),
        requires_grad=True,
    )
    q_out = g.matrix_to_quaternion(rots)
    q_out.sum().backward()
    assert torch.isfinite(rots.grad).all()
    angles = torch.tensor([[0.3, -0.2, 1.1]], dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(g.euler_to_matrix, (angles,))


def test_euler_matches_scipy_intrinsic_xyz() -> None:
    angles = np.random.default_rng(7).uniform(-np.pi, np.pi, size=(50, 3))
    ref = Rotation.from_euler("XYZ", angles).as_matrix()
    np.testing.assert_allclose(g.euler_to_matrix(angles), ref, atol=1e-12)


def test_random_rotations_are_uniform_and_seeded() -> None:
    a = g.random_rotations(20000, rng=11)
    np.testing.assert_array_equal(a, g.random_rotations(20000, rng=11))
    np.testing.assert_allclose(
        a @ a.transpose(0, 2, 1), np.broadcast_to(np.eye(3), a.shape), atol=1e-12
    )
    # Haar measure: E[R] = 0 and the rotation angle has density (1 - cos t) / pi, mean pi/2 + 2/pi.
    assert np.abs(a.mean(axis=0)).max() < 0.02
    angle = np.arccos(np.clip((np.trace(a, axis1=1, axis2=2) - 1) / 2, -1, 1))
    assert abs(angle.mean() - (np.pi / 2 + 2 / np.pi)) < 0.02


def test_non_unit_quaternions_are_normalised() -> None:
    q = np.array([[2.0, 0, 0, 0], [-3.0, 0, 0, -3.0]])
    np.testing.assert_allclose(g.quaternion_to_matrix(q)[0], np.eye(3))
    np.testing.assert_allclose(
        g.normalize_quaternion(q), [[1, 0, 0, 0], [0.5**0.5, 0, 0, 0.5**0.5]]
    )


@pytest.mark.parametrize(
    ("fn", "arg", "message"),
    [
        (g.quaternion_to_matrix, np.zeros((2, 4)), "q: expected non-zero quaternions"),
        (g.quaternion_to_matrix, np.full((1, 4), np.nan), "q: expected finite values"),
        (g.quaternion_to_matrix, np.ones((3, 3)), r"q: expected shape \(\.\.\., 4\)"),
        (g.matrix_to_quaternion, np.ones((2, 4, 4)), r"m: expected shape \(\.\.\., 3, 3\)"),
        (g.pose7_to_matrix, np.ones((5, 6)), r"pose: expected shape \(\.\.\., 7\)"),
        (g.matrix_to_pose7, np.ones((3,)), r"mat: expected shape \(\.\.\., 4, 4\)"),
    ],
)
def test_bad_input_names_the_argument(fn, arg, message) -> None:
    with pytest.raises(ValueError, match=message):
        fn(arg)


def test_check_rigid_rejects_scaled_and_nan_poses() -> None:
    good = np.eye(4)[None].repeat(3, 0)
    g.check_rigid(good)
    scaled = good.copy()
    scaled[1, :3, :3] *= 1.5
    with pytest.raises(
        ValueError, match=r"grasps: expected rigid .* 1 non-rigid ones \(first at flat index 1\)"
    ):
        g.check_rigid(scaled, "grasps")
    nan = good.copy()
    nan[2, 0, 3] = np.nan
    with pytest.raises(ValueError, match="grasps: expected finite values"):
        g.check_rigid(nan, "grasps")
    mirror = good.copy()
    mirror[0, 0, 0] = -1
    with pytest.raises(ValueError, match="non-rigid"):
        g.check_rigid(mirror, "grasps")
