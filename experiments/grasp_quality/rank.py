"""Replay rankings on a labelled pool (``pool.py``): top-10 success of each, no new simulation.

Every kept grasp of the pool was shake-tested, so any ranking's top 10 can be scored offline.
This compares the shipped ranking (free of observed points and the plane first, then the
evaluator's score) with the occlusion-aware one (also free of the unseen space up to
``depth`` behind the observed surface, :func:`cgs.sampling.scene.occluded_points`), over a
grid of ``depth`` and ``min_points``, per sampler and view kind, with a paired bootstrap
interval against the shipped ranking; and how well the flag predicts an initial collision.

    python experiments/grasp_quality/rank.py POOL [--depths 0.01 0.02 0.03 0.05 0.1]
        [--min-points 1 3 10] [--json OUT.json]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from cgs.sampling.scene import collision_aware_order, gripper_volume_points, occluded_points
from cgs.sim.episode import Outcome

TOP_K = 10


def load(pool: Path) -> list[dict]:
    """One dict per (target, sampler): its kept grasps' columns, the target's cloud and its
    object's row."""
    out = []
    for f in sorted((pool / "shards").glob("object_*.npz")):
        z = dict(np.load(f))
        for j, ti in enumerate(z["t_index"]):
            for s in np.unique(z["sampler"]):
                sel = (z["target"] == ti) & (z["sampler"] == s)
                out.append(
                    {
                        "object": int(f.stem.split("_")[-1]),
                        "target": int(ti),
                        "sampler": int(s),
                        "free_view": bool(np.isnan(z["t_plane"][j]).all()),
                        "points": z["t_points"][j],
                        **{k: z[k][sel] for k in ("pose", "score", "cloud", "plane", "outcome")},
                    }
                )
    return out


def top_success(
    item: dict, extra: np.ndarray | None, cost: np.ndarray | None = None
) -> tuple[float, np.ndarray]:
    """Success share of the top 10 and their outcomes (-1: through the table); ``extra`` adds
    collision flags, ``cost`` is subtracted from the score."""
    collides = item["cloud"] | item["plane"]
    if extra is not None:
        collides = collides | extra
    score = item["score"] if cost is None else item["score"] - cost
    order = collision_aware_order(score, collides)[:TOP_K]
    o = item["outcome"][order]
    return (float((o == Outcome.SUCCESS).mean()) if len(o) else 0.0), o


def scored(
    res: list[tuple[float, np.ndarray]],
    base: np.ndarray,
    free: np.ndarray,
    rng: np.random.Generator,
) -> dict:
    """The fields every ranking's row has: top-10 success (per view kind), its gain over the
    shipped ranking with a paired bootstrap interval, and the executed grasps' collisions."""
    succ = np.array([r[0] for r in res])
    o = np.concatenate([r[1] for r in res])
    gain = succ - base
    boot = [gain[rng.integers(0, len(gain), len(gain))].mean() for _ in range(2000)]
    lo, hi = np.percentile(boot, [2.5, 97.5])
    return {
        "success": float(succ.mean()),
        "gain": float(gain.mean()),
        "gain_ci": [float(lo), float(hi)],
        "free": float(succ[free].mean()),
        "tabletop": float(succ[~free].mean()),
        "initial_collision": float((o == Outcome.INITIAL_COLLISION).mean()),
    }


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("pool", type=Path)
    ap.add_argument("--depths", type=float, nargs="+", default=[0.01, 0.02, 0.03, 0.05, 0.1])
    ap.add_argument("--min-points", type=int, nargs="+", default=[1, 3, 10])
    ap.add_argument("--weights", type=float, nargs="+", default=[0.5, 1, 2, 4])
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    meta = json.loads((args.pool / "pool.json").read_text())
    names = meta["samplers"]
    items = load(args.pool)
    rng = np.random.default_rng(0)
    report: dict = {
        "pool": str(args.pool),
        "targets": len({i["target"] for i in items}),
        "rows": [],
    }
    print(f"{report['targets']} targets; samplers {names}; top {TOP_K} of the kept grasps")
    for s, name in enumerate(names):
        its = [i for i in items if i["sampler"] == s]
        base = np.array([top_success(i, None)[0] for i in its])
        free = np.array([i["free_view"] for i in its])
        outs = np.concatenate([top_success(i, None)[1] for i in its])
        coll = float((outs == Outcome.INITIAL_COLLISION).mean())
        print(
            f"\n{name}: shipped ranking {100 * base.mean():.1f} % held "
            f"(free {100 * base[free].mean():.1f} / tabletop {100 * base[~free].mean():.1f}), "
            f"initial collision {100 * coll:.1f} % of executed"
        )
        print(
            "  depth  min  success   [95 % paired CI of the gain]  free/tabletop  coll%  "
            "flag: P(coll|flag) P(coll|free) flagged%"
        )
        ic = np.concatenate([i["outcome"] for i in its]) == Outcome.INITIAL_COLLISION
        counts_by_depth = {}
        for depth in args.depths:
            counts_by_depth[depth] = [
                occluded_points(i["pose"], i["points"], np.zeros(3), depth=depth) for i in its
            ]
        for depth in args.depths:
            for m in args.min_points:
                flags = [c >= m for c in counts_by_depth[depth]]
                res = [top_success(i, f) for i, f in zip(its, flags, strict=True)]
                allf = np.concatenate(flags)
                row = {
                    "sampler": name,
                    "depth": depth,
                    "min_points": m,
                    **scored(res, base, free, rng),
                    "p_coll_flagged": float(ic[allf].mean()) if allf.any() else float("nan"),
                    "p_coll_unflagged": float(ic[~allf].mean()),
                    "flagged": float(allf.mean()),
                }
                report["rows"].append(row)
                print(
                    f"  {depth:5.3f} {m:4d}  {100 * row['success']:5.1f} %  "
                    f"{100 * row['gain']:+5.1f} [{100 * row['gain_ci'][0]:+5.1f}, {100 * row['gain_ci'][1]:+5.1f}]   "
                    f"{100 * row['free']:5.1f}/{100 * row['tabletop']:5.1f}   "
                    f"{100 * row['initial_collision']:5.1f}   {row['p_coll_flagged']:.2f}  "
                    f"{row['p_coll_unflagged']:.2f}  {100 * row['flagged']:5.1f}"
                )
        print("  soft: score - w * (occluded share of the gripper's volume points)")
        print("  depth      w  success   [95 % paired CI]             free/tabletop  coll%")
        n_local = len(gripper_volume_points())
        for depth in args.depths:
            for w in args.weights:
                res = [
                    top_success(i, None, w * c / n_local)
                    for i, c in zip(its, counts_by_depth[depth], strict=True)
                ]
                row = {"sampler": name, "depth": depth, "weight": w, **scored(res, base, free, rng)}
                report["rows"].append(row)
                print(
                    f"  {depth:5.3f} {w:6.2f}  {100 * row['success']:5.1f} %  "
                    f"{100 * row['gain']:+5.1f} [{100 * row['gain_ci'][0]:+5.1f}, {100 * row['gain_ci'][1]:+5.1f}]   "
                    f"{100 * row['free']:5.1f}/{100 * row['tabletop']:5.1f}   "
                    f"{100 * row['initial_collision']:5.1f}"
                )
    if args.json:
        args.json.write_text(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
