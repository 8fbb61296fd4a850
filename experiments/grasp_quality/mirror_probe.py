"""How much of each executed grasp's open gripper lies in the unseen band behind the seen
surface: 3 mm-5 cm (the shipped occlusion cost), and out to the mirrored back
(``SeenSurface.mirror_depth``, floored at 5 cm), split by what the shake test made of the grasp
(held; started in collision, placing the hand with ``ic_anatomy.deepest_contact``; other failures).

    python experiments/grasp_quality/mirror_probe.py \
        experiments/table2/procedural/shipped/vcgs_constrained_budget100 > mirror_probe.txt
"""

from __future__ import annotations

import argparse
import collections
from pathlib import Path

import numpy as np
from ic_anatomy import Job, deepest_contact

from cgs.geometry import get_gripper
from cgs.sampling.scene import SeenSurface, gripper_volume_points
from cgs.sim.model import build_model


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("job", type=Path)
    args = ap.parse_args()
    job = Job.load(args.job)
    spec = get_gripper("panda")
    n_vol = len(gripper_volume_points(spec))
    shares: dict[str, list[tuple[float, float]]] = collections.defaultdict(list)
    for obj, object_targets in job.by_object().items():
        sm = build_model(job.store.sim_object(obj), job.sim_cfg, spec)
        for t in object_targets:
            e = job.store[t]
            T_cam_obj = e["T_cam_obj"].astype(np.float64)
            seen = SeenSurface(e["points"].astype(np.float64), np.zeros(3))
            for g in np.flatnonzero(job.targets == t):
                T = job.poses[g]
                deepest, _, _ = deepest_contact(sm, T)
                kind = (
                    "held"
                    if job.success[g]
                    else "initial collision"
                    if deepest > job.sim_cfg.initial_penetration
                    else "other failure"
                )
                cam = (T_cam_obj @ T)[None]
                plain = seen.occluded_points(cam, spec, depth=0.05)[0] / n_vol
                mirrored = seen.occluded_points(cam, spec, depth=0.05, mirror=True)[0] / n_vol
                shares[kind].append((plain, mirrored))
    print(f"job: {args.job}")
    print("share of the open gripper's volume points in the band behind the seen surface")
    print(
        f"{'executed grasps':<20}{'n':>6}  {'mean 5 cm':>10}{'mean mirror':>12}"
        f"{'>= 0.1: 5 cm':>14}{'mirror':>8}"
    )
    for kind in ("held", "initial collision", "other failure"):
        v = np.asarray(shares[kind]).reshape(-1, 2)
        mean, big = v.mean(0), (v >= 0.1).mean(0)
        print(
            f"{kind:<20}{len(v):>6}  {mean[0]:>10.3f}{mean[1]:>12.3f}{big[0]:>14.2f}{big[1]:>8.2f}"
        )


if __name__ == "__main__":
    main()
