"""Farthest point sampling, ball queries and on-target tests against brute-force references."""

import numpy as np
import pytest
import torch

import cgs.geometry as g


def brute_fps(points: np.ndarray, k: int, start: int) -> list[int]:
    chosen = [start]
    for _ in range(k - 1):
        d = np.array([min(np.sum((p - points[c]) ** 2) for c in chosen) for p in points])
        chosen.append(int(np.argmax(d)))
    return chosen


def test_fps_equals_brute_force() -> None:
    pts = np.random.default_rng(0).uniform(size=(200, 3))
    for start in (0, 17):
        assert g.farthest_point_sampling(pts, 12, start_idx=start).tolist() == brute_fps(
            pts, 12, start
        )


def test_fps_batched_torch_matches_per_cloud() -> None:
    pts = torch.rand(3, 150, 3, generator=torch.Generator().manual_seed(1), dtype=torch.float64)
    batched = g.farthest_point_sampling(pts, 10)
    for b in range(3):
        assert batched[b].tolist() == brute_fps(pts[b].numpy(), 10, 0)


def test_ball_query_equals_brute_force() -> None:
    rng = np.random.default_rng(2)
    pts = rng.uniform(-0.05, 0.05, size=(2, 300, 3))
    centers = pts[:, :20] + rng.normal(scale=0.01, size=(2, 20, 3))
    centers[0, 0] = 10.0  # a center with no neighbour
    idx, counts = g.ball_query(pts, centers, radius=0.02, nsample=16)
    assert idx.shape == (2, 20, 16) and counts.shape == (2, 20)
    for b in range(2):
        for m in range(20):
            inside = [i for i in range(300) if np.sum((pts[b, i] - centers[b, m]) ** 2) <= 0.02**2]
            first = inside[:16]
            assert counts[b, m] == len(first)
            expected = first + [first[0] if first else 0] * (16 - len(first))
            assert idx[b, m].tolist() == expected


def test_ball_neighbourhood_equals_brute_force() -> None:
    pts = np.random.default_rng(3).uniform(size=(500, 3))
    mask = g.ball_neighbourhood(pts, pts[4], 0.2)
    expected = np.linalg.norm(pts - pts[4], axis=1) <= 0.2
    np.testing.assert_array_equal(mask, expected)


def test_on_target_equals_brute_force() -> None:
    rng = np.random.default_rng(4)
    poses = g.rt_to_matrix(g.random_rotations(2000, rng), rng.uniform(-0.15, 0.15, size=(2000, 3)))
    target = rng.uniform(-0.05, 0.05, size=(300, 3))
    out = g.on_target(poses, target, d=0.02)
    centers = g.center_points(poses)
    dist = np.linalg.norm(centers[:, None] - target[None], axis=-1).min(1)
    np.testing.assert_array_equal(out, dist <= 0.02)
    assert 0 < out.sum() < len(out)  # the draw exercises both answers


def test_on_target_batched_shapes_torch_and_empty_target() -> None:
    poses = torch.eye(4).repeat(4, 5, 1, 1)
    hit = g.on_target(poses, torch.tensor([[0.0, 0.0, 0.1]]))
    assert isinstance(hit, torch.Tensor) and hit.shape == (4, 5) and bool(hit.all())
    miss = g.on_target(poses, torch.tensor([[0.0, 0.0, 0.2]]))
    assert not bool(miss.any())
    assert not g.on_target(np.eye(4)[None], np.zeros((0, 3))).any()


def test_target_bad_input() -> None:
    with pytest.raises(ValueError, match=r"k: expected 1 <= k <= N = 10, got 11"):
        g.farthest_point_sampling(np.zeros((10, 3)), 11)
    with pytest.raises(ValueError, match=r"target_points: expected shape \(M, 3\)"):
        g.on_target(np.eye(4)[None], np.zeros((3,)))
    with pytest.raises(ValueError, match="points: expected finite values"):
        g.farthest_point_sampling(np.full((5, 3), np.inf), 2)
