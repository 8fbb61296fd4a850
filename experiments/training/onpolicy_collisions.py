"""Why the samplers' raw grasps fail: how many start in collision, whether the view shows it.

``python experiments/training/onpolicy_collisions.py [--onpolicy runs/pretrained/onpolicy]``
(after ``make pretrained`` has labelled the shipped samplers' grasps, ``cgs.data.onpolicy``):

1. the outcome shares of each sampler's raw grasps;
2. of 240 vcgs grasps drawn at random among those that start in collision, the share whose open
   gripper encloses points of the view they were sampled on (what the collision-aware ranking
   can see);
3. the same 240 moved back along the approach axis by 1, 2 and 3 cm and shake-tested again
   (is the collision only too deep an approach?).

Prints the figures (recorded in ``onpolicy_collisions.txt``).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from cgs.data.store import CongStore
from cgs.sampling.scene import gripper_collisions
from cgs.sim import evaluate_grasps, load_sim_config

OUTCOMES = ["success", "dropped", "initial_collision", "empty", "unstable"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--onpolicy", default="runs/pretrained/onpolicy")
    ap.add_argument("--store", default=None, help="default: the store the grasps came from")
    ap.add_argument("--n", type=int, default=240)
    args = ap.parse_args()
    z = np.load(Path(args.onpolicy) / "onpolicy.npz")
    for k, name in enumerate(z["samplers"]):
        o = z["outcome"][z["sampler"] == k]
        print(name, len(o), " ".join(f"{n} {np.mean(o == i):.1%}" for i, n in enumerate(OUTCOMES)))
    store = CongStore(
        args.store or json.loads((Path(args.onpolicy) / "meta.json").read_text())["store"]
    )
    cfg = load_sim_config("paper")
    rng = np.random.default_rng(0)
    sel = np.flatnonzero((z["sampler"] == 0) & (z["outcome"] == 2))
    sel = rng.choice(sel, min(args.n, len(sel)), replace=False)
    flag = []
    for i in sel:
        ex = store[int(z["example"][i])]
        g = ex["T_cam_obj"].astype(np.float64) @ z["pose"][i].astype(np.float64)
        flag.append(bool(gripper_collisions(g[None], ex["points"]).any[0]))
    print(f"{len(sel)} colliding vcgs grasps: {np.mean(flag):.1%} enclose points of their view")
    objs = z["object"][sel]
    for d in (0.01, 0.02, 0.03):
        out = []
        for o in np.unique(objs):
            g = z["pose"][sel[objs == o]].astype(np.float64).copy()
            g[:, :3, 3] -= d * g[:, :3, 2]  # back along the approach axis (+z)
            r = evaluate_grasps(store.sim_object(int(o)), g, cfg, seed=0, workers=1, progress=False)
            out.extend(r.outcome.tolist())
        res = np.asarray(out)
        shares = " ".join(f"{n} {np.mean(res == k):.0%}" for k, n in enumerate(OUTCOMES))
        print(f"moved back {100 * d:.0f} cm: {shares}", flush=True)


if __name__ == "__main__":
    main()
