"""Label every grasp the shipped samplers keep on a set's targets (the tuning pool).

The benchmark executes the top 10 of a ranking; to compare rankings without re-simulating,
this script shake-tests *every* kept grasp (centre within d of the area) of each sampler on
each target, and writes them with their scores, collision flags and the target's cloud, so
``rank.py`` can replay any ranking offline. Settings of the shipped ranking are picked on the
tuning set (``benchmark_set=tune``), never on the default benchmark set.

    python experiments/grasp_quality/pool.py OUT [--set tune] [--samplers vcgs graspnet]
        [--areas 160] [--budget 100] [--viewpoint] [--occlusion-depth 0.02]

``OUT/shards/object_<row>.npz`` per finished object (an interrupted run resumes from them);
per kept grasp: ``target``, ``sampler``, ``pose`` (camera frame), ``score``, ``cloud``,
``plane`` (collision flags as sampled), ``outcome`` (:class:`cgs.sim.Outcome`; -1 reaches
through a tabletop view's table, not simulated), ``success``; per target: ``t_index``,
``t_points``, ``t_mask``, ``t_plane`` (NaN for a free view), ``t_share``, ``t_family``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np


def _store(name: str):
    """The benchmark set ``name`` as ``python -m cgs.benchmark benchmark_set=NAME`` opens it."""
    from hydra import compose, initialize_config_module

    from cgs.benchmark import open_store
    from cgs.schemas import register_all

    register_all()
    with initialize_config_module("cgs.conf", version_base=None):
        return open_store(compose("benchmark", overrides=[f"benchmark_set={name}"]))


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--set", default="tune", help="benchmark_set name (conf/benchmark_set)")
    ap.add_argument("--samplers", nargs="+", default=["vcgs", "graspnet"])
    ap.add_argument("--areas", type=int, default=160, help="targets, spread over the objects")
    ap.add_argument("--budget", type=int, default=100)
    ap.add_argument("--refine", type=int, default=None, help="default: as shipped")
    ap.add_argument("--viewpoint", action="store_true", help="tell the sampler the camera")
    ap.add_argument("--occlusion-depth", type=float, default=None)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)

    import cgs
    from cgs.data.tabletop import crosses_plane
    from cgs.evaluation.targets import load_target, select_targets
    from cgs.sim import evaluate_grasps, load_sim_config

    store = _store(args.set)
    targets = select_targets(store, "test", args.areas, "constrained", pick="spread")
    sim_cfg = load_sim_config("paper")
    opts = {} if args.occlusion_depth is None else {"occlusion_depth": args.occlusion_depth}
    if args.refine is not None:
        opts["refine"] = args.refine
    samplers = [cgs.GraspSampler.from_pretrained(n, **opts) for n in args.samplers]
    shards = args.out / "shards"
    shards.mkdir(parents=True, exist_ok=True)
    (args.out / "pool.json").write_text(
        json.dumps({"argv": sys.argv, **vars(args), "out": str(args.out)}, indent=1)
    )
    start = time.time()
    for n_obj, (obj, idxs) in enumerate(targets.items()):
        shard = shards / f"object_{obj}.npz"
        if shard.exists():
            continue
        cols: dict[str, list] = {
            k: []
            for k in ("target", "sampler", "pose", "score", "cloud", "plane", "table", "pose_obj")
        }
        per_t: dict[str, list] = {
            k: [] for k in ("t_index", "t_points", "t_mask", "t_plane", "t_share", "t_family")
        }
        for i in idxs:
            t = load_target(store, i, "constrained", 0.02)
            per_t["t_index"].append(i)
            per_t["t_points"].append(t.points.astype(np.float32))
            per_t["t_mask"].append(t.mask)
            per_t["t_plane"].append(np.full(4, np.nan) if t.plane is None else t.plane)
            per_t["t_share"].append(t.share)
            per_t["t_family"].append(t.family)
            for k, s in enumerate(samplers):
                kw = {"viewpoint": np.zeros(3)} if args.viewpoint else {}
                g = s.sample(t.points, t.mask, n=args.budget, seed=i, plane=t.plane, **kw)
                on = np.flatnonzero(g.on_target)
                poses = g.poses[on]
                cols["target"].append(np.full(len(on), i))
                cols["sampler"].append(np.full(len(on), k))
                cols["pose"].append(poses)
                cols["score"].append(g.scores[on])
                cols["cloud"].append(g.collides_points[on])
                cols["plane"].append(g.collides_plane[on])
                table = (
                    crosses_plane(poses, t.plane, store.gripper)
                    if t.plane is not None and len(on)
                    else np.zeros(len(on), bool)
                )
                cols["table"].append(table)
                cols["pose_obj"].append(np.linalg.inv(t.T_cam_obj) @ poses)
        arr = {k: np.concatenate(v) for k, v in cols.items()}
        outcome = np.full(len(arr["pose"]), -1, np.int8)
        success = np.zeros(len(arr["pose"]), bool)
        sim = np.flatnonzero(~arr["table"])
        if len(sim):
            res = evaluate_grasps(
                store.sim_object(obj),
                arr["pose_obj"][sim],
                sim_cfg,
                workers=args.workers,
                progress=False,
            )
            outcome[sim] = np.asarray(res.outcome, np.int8)
            success[sim] = np.asarray(res.success, bool)
        arr.pop("table")
        arr.pop("pose_obj")
        np.savez_compressed(
            shard.with_suffix(".tmp.npz"),
            **arr,
            outcome=outcome,
            success=success,
            t_points=np.stack(per_t["t_points"]),
            t_mask=np.stack(per_t["t_mask"]),
            t_plane=np.stack(per_t["t_plane"]),
            t_index=np.asarray(per_t["t_index"]),
            t_share=np.asarray(per_t["t_share"]),
            t_family=np.asarray(per_t["t_family"]),
        )
        os.replace(shard.with_suffix(".tmp.npz"), shard)
        print(
            f"object {obj} ({n_obj + 1}/{len(targets)}): {len(idxs)} targets, "
            f"{len(success)} grasps, {success.mean():.2f} held, {time.time() - start:.0f} s",
            flush=True,
        )


if __name__ == "__main__":
    main()
