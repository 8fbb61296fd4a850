"""The occlusion cost out to the mirrored back of the object, replayed on a labelled pool.

The shipped occlusion cost (``occlusion_depth`` 0.05, ``occlusion_weight`` 8) counts the open
gripper's volume in the unseen space up to 5 cm behind the observed surface. Half of the shipped
vcgs's executed grasps that start in collision on the default set collide farther behind
(``ic_anatomy.py``). ``SeenSurface.mirror_depth`` extends each ray's band to the object's
mirrored back (the cloud reflected through the plane square to the line of sight at its
farthest point), with the constant depth as the floor.

For every (depth, mirror, weight) this ranks each target's kept grasps of the pool
(``pool.py --viewpoint``: every kept grasp shake-tested, so no new simulation) by the score
less ``weight`` x the occluded share, colliding grasps last, and reports the top-10 success,
its paired gain over the shipped cost with a bootstrap interval over targets, and the executed
grasps' initial collisions and empty closings.

    python experiments/grasp_quality/mirror.py experiments/grasp_quality/pool_tune_cam \
        > experiments/grasp_quality/mirror.txt
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from rank import TOP_K, load, scored, top_success

from cgs.sampling.scene import SeenSurface, gripper_volume_points
from cgs.sim.episode import Outcome

SHIPPED = (0.05, False, 8.0)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("pool", type=Path)
    ap.add_argument("--depths", type=float, nargs="+", default=[0.02, 0.05])
    ap.add_argument("--weights", type=float, nargs="+", default=[2, 4, 8, 16, 32])
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    names = json.loads((args.pool / "pool.json").read_text())["samplers"]
    items = load(args.pool)
    n_vol = len(gripper_volume_points())
    shares: dict[tuple[float, bool], list[np.ndarray]] = {}
    for depth in args.depths:
        for mirror in (False, True):
            shares[(depth, mirror)] = []
    for it in items:
        seen = SeenSurface(it["points"], np.zeros(3))
        for depth in args.depths:
            for mirror in (False, True):
                c = seen.occluded_points(it["pose"], depth=depth, mirror=mirror)
                shares[(depth, mirror)].append(c / n_vol)
    rng = np.random.default_rng(0)
    rows = []
    print(f"{len({i['target'] for i in items})} targets; samplers {names}; top {TOP_K} of the kept")
    for s, name in enumerate(names):
        idx = [k for k, i in enumerate(items) if i["sampler"] == s]
        free = np.array([items[k]["free_view"] for k in idx])
        sh0 = shares[(SHIPPED[0], SHIPPED[1])]
        base = np.array([top_success(items[k], None, SHIPPED[2] * sh0[k])[0] for k in idx])
        print(f"\n{name}: shipped cost (0.05 m, weight 8) {100 * base.mean():.1f} % held")
        print(
            "  depth  mirror  weight  success  gain [95 % CI]        free / tabletop  coll %  empty %"
        )
        for (depth, mirror), sh in shares.items():
            for w in args.weights:
                res = [top_success(items[k], None, w * sh[k]) for k in idx]
                o = np.concatenate([r[1] for r in res])
                row = {
                    "sampler": name,
                    "depth": depth,
                    "mirror": mirror,
                    "weight": w,
                    **scored(res, base, free, rng),
                    "empty": float((o == Outcome.EMPTY).mean()),
                }
                lo, hi = row["gain_ci"]
                rows.append(row)
                print(
                    f"  {depth:<6} {mirror!s:<7} {w:>6g}  {100 * row['success']:6.1f}  "
                    f"{100 * row['gain']:+5.1f} [{100 * lo:+5.1f}, {100 * hi:+5.1f}]  "
                    f"{100 * row['free']:5.1f} / {100 * row['tabletop']:5.1f}   "
                    f"{100 * row['initial_collision']:5.1f}  {100 * row['empty']:6.1f}"
                )
    if args.json:
        args.json.write_text(json.dumps({"pool": str(args.pool), "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
