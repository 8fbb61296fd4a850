"""Shake-test throughput on a primitive and on the ACRONYM mug (``make bench-sim``).

    python -m cgs.simbench [--grasps N] [--workers W] [--preset NAME] [--acronym DIR]

Times :func:`cgs.sim.bench.time_grasps` on the box of :mod:`cgs.sim.scenes` and, where the
ACRONYM sample is found (``--acronym``, default ``../shared/data/acronym`` beside the repository),
on its mug (decomposition cached first, not timed). Prints the figures, the load average before
and after (other processes on these cores slow the figures down) and grasps/s per worker, then
one JSON line with ``grasps_per_s_primitive`` and ``grasps_per_s_mesh`` (null without the mug),
their ``grasps_per_cpu_s_*`` (per CPU second of all processes) and ``steps_per_trial_*``.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from cgs.data.objects.acronym import load_acronym
from cgs.sim import SimObject, load_sim_config
from cgs.sim.bench import bench_primitive, time_grasps

DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "acronym"


def bench_mug(data: Path, grasps: int) -> tuple[SimObject, np.ndarray] | None:
    """The ACRONYM mug under ``data`` (``grasps/*.h5``, ``meshes/``) as a simulated object and
    ``grasps`` of its grasps in a seed-0 random order; None where the sample is absent."""
    h5s = sorted((data / "grasps").glob("*.h5")) if data.is_dir() else []
    if not h5s:
        return None
    d = load_acronym(h5s[0], data / "meshes")
    obj = SimObject.from_mesh(
        d["mesh"],
        d["name"],
        mass=d["mass"],
        friction=d["friction"] or 1.0,
        com=d["com"],
        inertia=d["inertia"],
    )
    return obj, d["grasps"][np.random.default_rng(0).permutation(len(d["grasps"]))[:grasps]]


def main(argv: list[str] | None = None) -> dict[str, Any]:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--grasps", type=int, default=400)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--preset", default="paper")
    ap.add_argument("--acronym", default=str(DATA))
    args = ap.parse_args(argv)
    if args.grasps < 1 or args.workers < 1:
        raise SystemExit(
            f"--grasps and --workers: expected >= 1, got {args.grasps}, {args.workers}"
        )
    out = bench_primitive(args.grasps, args.workers, args.preset)
    out["grasps_per_s_mesh"] = None
    data = Path(args.acronym)
    mug = bench_mug(data, args.grasps)
    if mug is not None:
        obj, g = mug
        rate, summ = time_grasps(obj, g, load_sim_config(args.preset), args.workers)
        print(
            f"mesh ({obj.name}, {len(obj.parts)} hulls): {rate:.1f} grasps/s over {len(g)} "
            f"grasps, success {summ['success_rate']:.2f}, unstable {summ['unstable']}; "
            f"{summ['grasps_per_cpu_s']:.1f} grasps per CPU second, "
            f"{summ['steps_per_trial']:.0f} steps per trial"
        )
        out["grasps_per_s_mesh"] = rate
        out["grasps_per_cpu_s_mesh"] = summ["grasps_per_cpu_s"]
        out["steps_per_trial_mesh"] = summ["steps_per_trial"]
        out["unstable_mesh"] = summ["unstable"]
        out["num_hulls"] = len(obj.parts)
    else:
        print(f"mesh: skipped, no ACRONYM sample under {data.resolve()}")
    out["loadavg_1min_after"] = os.getloadavg()[0]
    for k in ("grasps_per_s_primitive", "grasps_per_s_mesh"):
        if out.get(k) is not None:
            out[k.replace("grasps_per_s", "per_worker")] = out[k] / args.workers
    print(
        f"load average {out['loadavg_1min_before']:.1f} before, {out['loadavg_1min_after']:.1f} "
        f"after, {os.cpu_count()} cores (other processes on these cores slow the figures down)"
    )
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
