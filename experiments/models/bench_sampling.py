"""CPU timings of the cgs networks (random weights; speed does not depend on them).

Measures, on a synthetic 1024-point cloud with the default layout (REFERENCE section 2):

- one PointNet++ backbone forward (the decoder's, batch 1, eval, no grad), and its FPS / ball
  query share;
- CVAE sampling of 100 and 500 grasps: one decoder pass per latent on a copy of the cloud (the
  paper's way), FPS / ball-query indices shared by the copies;
- evaluator scoring of 100 grasps;
- training throughput (examples/s) at batch 64: forward + backward + Adam step, CVAE and
  evaluator, in float32 and with bf16 autocast.

Usage (from the repository root)::

    MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=100000000000 OMP_NUM_THREADS=1 \\
        python experiments/models/bench_sampling.py [--threads 1] [--repeats 3]

Prints one line per figure, then the figures as JSON on the last line.
"""

from __future__ import annotations

import argparse
import json
import os
import platform

import torch
from benchkit import median_seconds as timeit

from cgs.geometry import random_rotations, rt_to_matrix
from cgs.models import GraspCVAEModule, GraspEvaluatorModule


def cloud(n: int, seed: int = 0) -> torch.Tensor:
    """(n, 3) points on a 5 cm sphere, metres."""
    g = torch.Generator().manual_seed(seed)
    p = torch.randn(n, 3, generator=g)
    return p / p.norm(dim=-1, keepdim=True) * 0.05


def grasps(b: int, seed: int = 0) -> torch.Tensor:
    """(b, 4, 4) random rigid poses near the cloud."""
    rot = torch.as_tensor(random_rotations(b, seed), dtype=torch.float32)
    t = torch.randn(b, 3, generator=torch.Generator().manual_seed(seed)) * 0.05
    return rt_to_matrix(rot, t)  # type: ignore[return-value]


def main() -> None:
    """Run the benchmark and print the figures."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--threads", type=int, default=None, help="torch threads (default: as set)")
    ap.add_argument("--repeats", type=int, default=3, help="timed runs per figure (median)")
    ap.add_argument("--points", type=int, default=1024, help="points per cloud")
    ap.add_argument("--train-batch", type=int, default=64, help="batch size for throughput")
    ap.add_argument("--skip-500", action="store_true", help="skip the 500-grasp sampling figure")
    args = ap.parse_args()
    if args.threads is not None:
        torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    n, r = args.points, args.repeats
    results: dict[str, object] = {
        "torch": torch.__version__,
        "threads": torch.get_num_threads(),
        "cpu": platform.processor() or platform.machine(),
        "points": n,
        "malloc_mmap_max": os.environ.get("MALLOC_MMAP_MAX_"),
        "load_avg_1min": round(os.getloadavg()[0], 2),
    }

    def report(key: str, value: float, unit: str) -> None:
        results[key] = round(value, 4)
        print(f"{key:34s} {value:10.4f} {unit}", flush=True)

    cvae = GraspCVAEModule(input_mode="vcgs", in_features=1).eval()
    pts = cloud(n)
    feats = (pts[:, :1] > 0).float()

    # 1. One backbone forward (the decoder's: features = [flag, z]).
    backbone = cvae.net.decoder.backbone
    x = pts[None]
    f = torch.cat([feats, torch.zeros(n, 2)], -1)[None]
    with torch.no_grad():
        report("backbone_forward_1024_s", timeit(lambda: backbone(x, f), r), "s")
        report("backbone_grouping_s", timeit(lambda: backbone.group(x), r), "s")

    # 2. CVAE sampling, one decoder pass per latent on a copy of the cloud.
    gen = torch.Generator().manual_seed(0)
    report("cvae_sample_100_s", timeit(lambda: cvae.sample(pts, feats, 100, gen), r), "s")
    if not args.skip_500:
        t500 = timeit(lambda: cvae.sample(pts, feats, 500, gen), max(1, r - 1), warmup=0)
        report("cvae_sample_500_s", t500, "s")

    # 3. Evaluator scoring of 100 grasps.
    ev = GraspEvaluatorModule().eval()
    g100 = grasps(100)
    report("evaluator_score_100_s", timeit(lambda: ev.score(pts, g100), r), "s")

    # 4. Training throughput at batch B (forward + backward + Adam step).
    b = args.train_batch
    batch = {
        "points": cloud(n).expand(b, n, 3).contiguous() + 0.001 * torch.randn(b, n, 3),
        "features": feats.expand(b, n, 1).contiguous(),
        "grasps": grasps(b),
        "label": (torch.arange(b) % 2).float(),
    }
    # bf16: CPU autocast, what Lightning's Trainer(precision="bf16-mixed") does.
    runs = [("cvae", "fp32"), ("cvae", "bf16"), ("evaluator", "fp32"), ("evaluator", "bf16")]
    for name, precision in runs:
        module = GraspCVAEModule() if name == "cvae" else GraspEvaluatorModule()
        module.train()
        module.log = lambda *a, **k: None  # type: ignore[method-assign]  # no trainer attached
        opt = module.configure_optimizers()

        def step(module=module, opt=opt, bf16=precision == "bf16") -> None:
            opt.zero_grad(set_to_none=True)
            with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
                loss = module.training_step(batch, 0)
            loss.backward()
            opt.step()

        t = timeit(step, max(1, r - 1))
        report(f"{name}_train_examples_per_s_b{b}_{precision}", b / t, "examples/s")

    print(json.dumps(results))


if __name__ == "__main__":
    main()
