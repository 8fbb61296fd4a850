"""Sampling + scoring latency of both architectures on one 1024-point cloud with a target area.

``make bench-latency`` (or ``python experiments/models/bench_latency.py [--repeats 3]``):
for each architecture, a VCGS sampler and an evaluator with the default configs
(``conf/model/vcgs.yaml``, ``conf/model/evaluator.yaml``; random weights: the time does not
depend on them) go through ``cgs.GraspSampler.sample`` (door checks, centring, resampling,
sampling, scoring, on-target test, collision check: the shipped ranking) for n grasps; the
median of ``--repeats`` runs after one warm-up is reported. The one-pass network is also timed
without the collision check (``collision_check=False``: the paper's ranking), and the shipped
vcgs + evaluator with and without its 5 steps of refinement (random weights rarely reach the
target area, where refinement works); rows marked occlusion give the camera (``viewpoint``), so
the occlusion-aware check runs too. Prints a table, then as its last line one JSON object with
``t100_paper``, ``t1000_paper``, ``t100_fast``, ``t1000_fast``, ``t10000_fast``,
``t<n>_fast_nocheck``, ``t<n>_fast_occlusion``, ``t<n>_fast_shipped_norefine``,
``t<n>_fast_shipped_refine5`` (and their ``_occlusion`` twins), ``t<n>_fast_shipped_norefine_norerank``
and ``t<n>_fast_shipped_norefine_occlusion_norerank`` (the shipped sampler without its re-ranker),
``t<n>_fast_shipped_norefine_nosnap`` and ``t<n>_fast_shipped_refine5_nosnap`` (without its snap;
seconds) and ``speedup_1000``
(paper / fast at 1000), plus the load average and thread count.
"""

from __future__ import annotations

import argparse
import json
import os

import numpy as np
import torch
from benchkit import median_seconds, model_kwargs

import cgs
from cgs.models import GraspCVAEModule, GraspEvaluatorModule
from cgs.sampling.api import SHIPPED_OCCLUSION


def cloud(n: int = 1024, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """A 1024-point partial cloud of a 10 cm object 0.6 m from a camera, and a target area
    (the points within 3 cm of one surface point: about 15 % of the cloud)."""
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(4 * n, 3))
    p = 0.05 * p / np.linalg.norm(p, axis=1, keepdims=True)
    p = p[p[:, 2] < 0.01][:n] + np.array([0.05, -0.02, 0.6])  # the camera-facing part
    mask = np.linalg.norm(p - p[0], axis=1) < 0.03
    return p, mask


def median_time(
    sampler: cgs.GraspSampler,
    pts: np.ndarray,
    mask: np.ndarray,
    n: int,
    r: int,
    refine: int = 0,
    viewpoint: np.ndarray | None = None,
) -> float:
    seeds = iter(range(r + 1))  # the warm-up samples with seed 0, timed run i with seed i + 1

    def run() -> None:
        g = sampler.sample(pts, mask, n=n, seed=next(seeds), refine=refine, viewpoint=viewpoint)
        assert len(g) == n

    return median_seconds(run, r)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    pts, mask = cloud()
    res: dict[str, float] = {}
    # (arch, variant, collision check, refinement steps, budgets, camera known)
    rows = [
        ("paper", "", True, 0, (100, 1000), False),
        ("fast", "", True, 0, (100, 1000, 10000), False),
        ("fast", "_nocheck", False, 0, (100, 1000, 10000), False),
        ("fast", "_occlusion", True, 0, (100, 1000, 10000), True),
    ]
    eye = np.zeros(3)  # the cloud is in the camera frame
    print(
        f"cloud: {len(pts)} points, target area {mask.mean():.0%} of them; threads {args.threads}"
    )
    print(f"{'arch':<6} {'ranking':<20} {'n':>6} {'seconds':>9} {'grasps/s':>9}")
    nets = {
        arch: (
            GraspCVAEModule(**model_kwargs("vcgs", arch)),
            GraspEvaluatorModule(**model_kwargs("evaluator", arch)),
        )
        for arch in ("paper", "fast")
    }
    for arch, variant, check, refine, ns, camera in rows:
        sampler = cgs.GraspSampler(
            *nets[arch],
            collision_check=check,
            occlusion_depth=SHIPPED_OCCLUSION["depth"],
            occlusion_weight=SHIPPED_OCCLUSION["weight"],
        )
        what = (
            ("collision check" if check else "score only")
            + (f", refine {refine}" * bool(refine))
            + (" + occlusion" if camera else "")
        )
        for n in ns:
            t = median_time(sampler, pts, mask, n, args.repeats, refine, eye if camera else None)
            res[f"t{n}_{arch}{variant}"] = round(t, 4)
            print(f"{arch:<6} {what:<20} {n:>6} {t:>9.4f} {n / t:>9.0f}", flush=True)
    # Refinement moves the grasps on the target area, which random weights rarely reach: it is
    # timed with the shipped weights (vcgs + evaluator), with and without it.
    # The shipped sampler re-ranks its best 20 on the area (cgs.sampling.rerank); "no rerank"
    # rows time it with reranker=None.
    shipped = cgs.GraspSampler.from_pretrained("vcgs")
    plain = cgs.GraspSampler.from_pretrained("vcgs", reranker=None)
    # ... and snaps the raw grasps free before scoring (cgs.sampling.snap): "no snap" rows
    # time it with snap=False.
    nosnap = cgs.GraspSampler.from_pretrained("vcgs", snap=False)
    for refine, variant, camera, s in (
        (0, "_shipped_norefine", False, shipped),
        (5, "_shipped_refine5", False, shipped),
        (0, "_shipped_norefine_occlusion", True, shipped),
        (5, "_shipped_refine5_occlusion", True, shipped),
        (0, "_shipped_norefine_norerank", False, plain),
        (0, "_shipped_norefine_occlusion_norerank", True, plain),
        (0, "_shipped_norefine_nosnap", False, nosnap),
        (5, "_shipped_refine5_nosnap", False, nosnap),
    ):
        for n in (100, 1000):
            t = median_time(s, pts, mask, n, args.repeats, refine, eye if camera else None)
            res[f"t{n}_fast{variant}"] = round(t, 4)
            what = (
                f"shipped, refine {refine}"
                + (" + occl." if camera else "")
                + (" no rerank" if s is plain else "")
                + (" no snap" if s is nosnap else "")
            )
            print(f"{'fast':<6} {what:<20} {n:>6} {t:>9.4f} {n / t:>9.0f}", flush=True)
    res["speedup_1000"] = round(res["t1000_paper"] / res["t1000_fast"], 1)
    res["load_average_1min"] = os.getloadavg()[0]
    res["threads"] = args.threads
    res["repeats"] = args.repeats
    print(json.dumps(res))


if __name__ == "__main__":
    main()
