"""Training throughput (grasp examples/s) of both architectures, side by side, on this CPU.

``python experiments/training/bench_throughput.py [--seconds 20]``: for each model (vcgs,
evaluator) and architecture, the default config (``conf/model/*.yaml``) takes optimiser steps
(forward, backward, Adam) on batches shaped as training serves them: ``fast`` B = 8 clouds x
G = 128 grasps (``conf/data/cong.yaml``), ``paper`` one cloud copied per grasp, 16 grasps a
step (more does not fit its memory on this machine any faster). Synthetic 1024-point clouds
and random grasps: the cost does not depend on the values. Examples/s = grasps per step x
steps / time, timed after two warm-up steps. Prints a table and a last JSON line with the
load average.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "models"))
from benchkit import model_kwargs

from cgs.geometry import random_rotations, rt_to_matrix
from cgs.models import GraspCVAEModule, GraspEvaluatorModule

SHAPES = {"fast": (8, 128), "paper": (1, 16)}
"""arch -> (clouds B, grasps per cloud G) per step."""


def batch(b: int, g: int, evaluator: bool) -> dict[str, torch.Tensor]:
    pts = torch.randn(b, 1024, 3)
    pts = 0.05 * pts / pts.norm(dim=-1, keepdim=True)
    rot = torch.as_tensor(random_rotations(b * g, 0), dtype=torch.float32)
    grasps = rt_to_matrix(rot, 0.05 * torch.randn(b * g, 3)).reshape(b, g, 4, 4)
    out = {"points": pts, "grasps": grasps}
    if evaluator:
        out["label"] = (torch.rand(b, g) > 0.5).float()
    else:
        out["features"] = (pts[..., :1] > 0.02).float()
    return out


def throughput(model: torch.nn.Module, data: dict, seconds: float) -> float:
    opt = torch.optim.Adam(model.parameters(), lr=1e-4)
    model.train()
    evaluator = isinstance(model, GraspEvaluatorModule)

    def step() -> None:
        if evaluator:
            loss = model.net.loss(model(data["points"], data["grasps"]), data["label"])
        else:
            g = data["grasps"]
            out = model(data["points"], data["features"], g)
            loss = model.net.loss(
                {k: v.reshape(-1, *v.shape[2:]) for k, v in out.items()}, g.reshape(-1, 4, 4)
            )["loss"]
        opt.zero_grad()
        loss.backward()
        opt.step()

    for _ in range(2):
        step()
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds or steps < 2:
        step()
        steps += 1
    per_step = data["grasps"].shape[0] * data["grasps"].shape[1]
    return steps * per_step / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    res: dict[str, float] = {}
    print(f"{'model':<10} {'arch':<6} {'B x G':>7} {'examples/s':>11}")
    for name, cls in (("vcgs", GraspCVAEModule), ("evaluator", GraspEvaluatorModule)):
        for arch, (b, g) in SHAPES.items():
            model = cls(**model_kwargs(name, arch))
            eps = throughput(model, batch(b, g, name == "evaluator"), args.seconds)
            res[f"{name}_{arch}"] = round(eps, 1)
            print(f"{name:<10} {arch:<6} {f'{b}x{g}':>7} {eps:>11.1f}", flush=True)
        res[f"{name}_speedup"] = round(res[f"{name}_fast"] / res[f"{name}_paper"], 1)
    res["load_average_1min"] = os.getloadavg()[0]
    res["threads"] = args.threads
    print(json.dumps(res))


if __name__ == "__main__":
    main()
