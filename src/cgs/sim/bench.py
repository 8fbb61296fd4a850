"""Grasp evaluations per second of the shake test: :func:`time_grasps` and the primitive case.

    python -m cgs.sim.bench [--grasps N] [--workers W] [--preset NAME]

times :func:`cgs.sim.evaluate_grasps` on the box of :mod:`cgs.sim.scenes`. The ACRONYM mug is
timed by the entry point ``python -m cgs.simbench`` (``make bench-sim``), which loads it with
:func:`cgs.data.objects.acronym.load_acronym` and calls :func:`time_grasps`: ``cgs.sim`` never
reads datasets (the layer arrow is data -> sim).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import time
from typing import Any

import numpy as np

from cgs.sim.config import SimConfig, load_sim_config
from cgs.sim.evaluate import evaluate_grasps
from cgs.sim.objects import SimObject
from cgs.sim.scenes import box_object, box_side_grasps

__all__ = ["bench_primitive", "time_grasps"]


def cpu_seconds() -> float:
    """CPU seconds (user + system) of this process and of its children that have ended (the
    worker pool of :func:`evaluate_grasps` is joined before it returns)."""
    own, kids = (
        resource.getrusage(resource.RUSAGE_SELF),
        resource.getrusage(resource.RUSAGE_CHILDREN),
    )
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def time_grasps(
    obj: SimObject, grasps_obj: np.ndarray, cfg: SimConfig, workers: int = 2
) -> tuple[float, dict[str, Any]]:
    """(grasps per second, outcome summary) of one :func:`evaluate_grasps` call.

    The summary also holds ``grasps_per_cpu_s`` (grasps per CPU second of this process and its
    workers: less dependent than the wall-clock rate on what else runs on the cores) and
    ``steps_per_trial`` (mean MuJoCo steps of a trial).

    Args:
        obj: the object.
        grasps_obj: (G, 4, 4) grasp poses, object frame.
        cfg: the protocol.
        workers: processes.
    """
    c, t = cpu_seconds(), time.perf_counter()
    res = evaluate_grasps(obj, grasps_obj, cfg, seed=0, workers=workers, progress=False)
    dt, dc = time.perf_counter() - t, cpu_seconds() - c
    summ = res.summary()
    summ["grasps_per_cpu_s"] = len(grasps_obj) / dc
    summ["steps_per_trial"] = float(res.steps.mean())
    return len(grasps_obj) / dt, summ


def bench_primitive(grasps: int, workers: int, preset: str) -> dict[str, Any]:
    """Time ``grasps`` side grasps on the 4 x 6 x 10 cm box; figures and load average."""
    cfg = load_sim_config(preset)
    out: dict[str, Any] = {"preset": preset, "workers": workers, "cpus": os.cpu_count()}
    out["loadavg_1min_before"] = os.getloadavg()[0]
    rate, summ = time_grasps(box_object(), box_side_grasps(grasps, seed=0), cfg, workers)
    print(
        f"primitive (box): {rate:.1f} grasps/s over {grasps} grasps, success "
        f"{summ['success_rate']:.2f}; {summ['grasps_per_cpu_s']:.1f} grasps per CPU second, "
        f"{summ['steps_per_trial']:.0f} steps per trial"
    )
    out["grasps_per_s_primitive"] = rate
    out["grasps_per_cpu_s_primitive"] = summ["grasps_per_cpu_s"]
    out["steps_per_trial_primitive"] = summ["steps_per_trial"]
    out["unstable_primitive"] = summ["unstable"]
    return out


def main(argv: list[str] | None = None) -> dict[str, Any]:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--grasps", type=int, default=400)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--preset", default="paper")
    args = ap.parse_args(argv)
    out = bench_primitive(args.grasps, args.workers, args.preset)
    out["loadavg_1min_after"] = os.getloadavg()[0]
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
