"""Grasp evaluations per second of the shake test on this machine (``make bench-sim``).

    python -m cgs.sim.bench [--grasps N] [--workers W] [--preset NAME]

Times :func:`cgs.sim.evaluate_grasps` on a box primitive and, where the ACRONYM sample is found
beside the repository (``../shared/data/acronym``), on its mug (decomposition cached first, not
timed). Prints figures, then one JSON line with ``grasps_per_s_primitive`` and
``grasps_per_s_mesh`` (null when the mug is absent).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

from cgs.sim import evaluate_grasps, load_sim_config
from cgs.sim.scenes import box_object, box_side_grasps

DATA = Path(__file__).resolve().parents[3] / ".." / "shared" / "data" / "acronym"


def _time(obj, grasps, cfg, workers: int) -> tuple[float, dict]:
    t = time.perf_counter()
    res = evaluate_grasps(obj, grasps, cfg, seed=0, workers=workers, progress=False)
    dt = time.perf_counter() - t
    return len(grasps) / dt, res.summary()


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grasps", type=int, default=400)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--preset", default="acronym")
    args = ap.parse_args(argv)
    cfg = load_sim_config(args.preset)
    out: dict = {"preset": args.preset, "workers": args.workers, "cpus": os.cpu_count()}
    out["loadavg_1min_before"] = os.getloadavg()[0]
    rate, summ = _time(box_object(), box_side_grasps(args.grasps, seed=0), cfg, args.workers)
    print(
        f"primitive (box): {rate:.1f} grasps/s over {args.grasps} grasps, success {summ['success_rate']:.2f}"
    )
    out["grasps_per_s_primitive"] = rate
    out["grasps_per_s_mesh"] = None
    h5s = sorted((DATA / "grasps").glob("*.h5")) if DATA.is_dir() else []
    if h5s:
        from cgs.sim import SimObject
        from cgs.simcheck import load_acronym

        d = load_acronym(h5s[0], DATA / "meshes")
        obj = SimObject.from_mesh(
            d["mesh"], d["name"], mass=d["mass"], friction=d["friction"], com=d["com"]
        )
        g = d["grasps"][np.random.default_rng(0).permutation(len(d["grasps"]))[: args.grasps]]
        rate, summ = _time(obj, g, cfg, args.workers)
        print(
            f"mesh ({d['name']}, {len(obj.parts)} hulls): {rate:.1f} grasps/s over {len(g)} grasps, "
            f"success {summ['success_rate']:.2f}"
        )
        out["grasps_per_s_mesh"] = rate
        out["num_hulls"] = len(obj.parts)
    else:
        print(f"mesh: skipped, no ACRONYM sample under {DATA.resolve()}")
    out["loadavg_1min_after"] = os.getloadavg()[0]
    print(
        f"load average {out['loadavg_1min_before']:.1f} before, {out['loadavg_1min_after']:.1f} after "
        "(other processes on these cores slow the figures down)"
    )
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
