"""What each one-pass idea costs: parameters and time per 1000 grasps on one 1024-point cloud.

``python experiments/models/bench_variants.py``: the VCGS decoder with and without attention
to the SA centres (global feature + z only), and the evaluator with and without the local
gripper-frame PointNet (global feature + pose only), default widths otherwise, random weights,
2 threads, median of 5 runs after a warm-up. Backbone time is reported apart (one pass per
cloud, shared by all grasps). Last line: JSON with the load average.
"""

from __future__ import annotations

import json
import os

import torch
from bench_latency import cloud
from benchkit import median_seconds, model_kwargs

from cgs.models import GraspCVAEModule, GraspEvaluatorModule


@torch.inference_mode()
def main() -> None:
    torch.set_num_threads(2)
    torch.manual_seed(0)
    pts, mask = cloud()
    x = torch.from_numpy(pts - pts.mean(0)).float()[None]
    f = torch.from_numpy(mask).float()[None, :, None]
    res: dict = {}
    print(f"{'variant':<34} {'params':>9} {'backbone s':>11} {'1000 grasps s':>14}")
    for att in (True, False):
        m = GraspCVAEModule(**model_kwargs("vcgs", "fast") | {"attention": att}).eval()
        code, cen = m.net.encode_cloud(x, f)
        z = torch.randn(1, 1000, 2)
        tb = median_seconds(lambda m=m: m.net.encode_cloud(x, f), 5)
        td = median_seconds(lambda m=m, code=code, cen=cen, z=z: m.net.decode(code, cen, z), 5)
        name = f"vcgs decoder, attention={att}"
        n = sum(p.numel() for p in m.parameters())
        res[name] = {"params": n, "backbone_s": tb, "per_1000_s": td}
        print(f"{name:<34} {n:>9,} {tb:>11.4f} {td:>14.4f}", flush=True)
        grasps = m.net.decode(code, cen, z)
    for local in (True, False):
        e = GraspEvaluatorModule(**model_kwargs("evaluator", "fast") | {"local": local}).eval()
        enc, cen = e.net.encode_cloud(x)
        tb = median_seconds(lambda e=e: e.net.encode_cloud(x), 5)
        ts = median_seconds(lambda e=e, enc=enc, cen=cen: e.net.score_encoded(enc, cen, grasps), 5)
        name = f"evaluator, local={local}"
        n = sum(p.numel() for p in e.parameters())
        res[name] = {"params": n, "backbone_s": tb, "per_1000_s": ts}
        print(f"{name:<34} {n:>9,} {tb:>11.4f} {ts:>14.4f}", flush=True)
    res["load_average_1min"] = os.getloadavg()[0]
    print(json.dumps(res))


if __name__ == "__main__":
    main()
