"""Timings of the geometry hot paths on this machine; the last line is JSON.

    python experiments/geometry/bench_geometry.py

on_target: 10^5 grasps against a 10^3-point target area (the issue's size); FPS: 50 query
points from a 1024-point cloud (one CONG view) and 128 from 1024 for a batch of 64 (PointNet++
SA1); ball query: SA1's 128 centers x 64 neighbours on a batch of 64 clouds.
"""

from __future__ import annotations

import json
import time

import numpy as np
import torch

import cgs.geometry as g


def best_of(fn, repeat: int = 5) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def main() -> None:
    rng = np.random.default_rng(0)
    poses = g.rt_to_matrix(g.random_rotations(100_000, rng), rng.uniform(-0.15, 0.15, (100_000, 3)))
    target = rng.uniform(-0.05, 0.05, (1000, 3))
    cloud = rng.uniform(-0.05, 0.05, (1024, 3))
    batch = torch.rand(64, 1024, 3) * 0.1
    centers = batch[:, :128]
    out = {
        "on_target_1e5x1e3_ms": 1e3 * best_of(lambda: g.on_target(poses, target, d=0.02)),
        "center_points_1e5_ms": 1e3 * best_of(lambda: g.center_points(poses)),
        "fps_1024_to_50_ms": 1e3 * best_of(lambda: g.farthest_point_sampling(cloud, 50)),
        "fps_64x1024_to_128_ms": 1e3 * best_of(lambda: g.farthest_point_sampling(batch, 128)),
        "ball_query_64x128x64_ms": 1e3 * best_of(lambda: g.ball_query(batch, centers, 0.02, 64)),
        "torch_threads": torch.get_num_threads(),
    }
    for k, v in out.items():
        print(f"{k:28s} {v:10.2f}" if isinstance(v, float) else f"{k:28s} {v:10d}")
    print(json.dumps({k: round(v, 3) if isinstance(v, float) else v for k, v in out.items()}))


if __name__ == "__main__":
    main()
