"""How much of each executed grasp's open gripper lies in the unseen band behind the seen
surface: 3 mm-5 cm (the shipped occlusion cost), and out to the mirrored back
(``SeenSurface.mirror_depth``, floored at 5 cm), split by what the shake test made of the grasp
(held; started in collision, placing the hand as ``ic_anatomy.py`` does; other failures).

    python experiments/grasp_quality/mirror_probe.py \
        experiments/table2/procedural/shipped/vcgs_constrained_budget100 > mirror_probe.txt
"""

from __future__ import annotations

import argparse
import collections
from pathlib import Path

import mujoco
import numpy as np
from omegaconf import OmegaConf

from cgs.data import CongStore
from cgs.geometry import get_gripper
from cgs.sampling.scene import SeenSurface, gripper_volume_points
from cgs.sim.config import load_sim_config
from cgs.sim.model import build_model


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("job", type=Path)
    args = ap.parse_args()
    cfg = OmegaConf.load(args.job / ".hydra" / "config.yaml")
    store = CongStore(str(Path(cfg.benchmark_set.path).expanduser()))
    sim_cfg = load_sim_config(str(cfg.sim.name))
    ex = np.load(args.job / "executed.npz")
    targets, poses, success = ex["target"], ex["poses"].astype(np.float64), ex["success"]
    spec = get_gripper("panda")
    n_vol = len(gripper_volume_points(spec))
    shares: dict[str, list[tuple[float, float]]] = collections.defaultdict(list)
    obj_of = {int(t): int(store[int(t)]["object_id"]) for t in np.unique(targets)}
    for obj in sorted(set(obj_of.values())):
        sm = build_model(store.sim_object(obj), sim_cfg, spec)
        m, d = sm.model, sm.data
        for t in [t for t, o in obj_of.items() if o == obj]:
            e = store[t]
            T_cam_obj = e["T_cam_obj"].astype(np.float64)
            seen = SeenSurface(e["points"].astype(np.float64), np.zeros(3))
            for g in np.flatnonzero(targets == t):
                T = poses[g]
                mujoco.mj_resetData(m, d)
                quat = np.empty(4)
                mujoco.mju_mat2Quat(quat, np.ascontiguousarray(T[:3, :3]).reshape(-1))
                d.mocap_pos[0] = T[:3, 3] - sm.com_obj
                d.mocap_quat[0] = quat
                mujoco.mj_forward(m, d)
                deepest = 0.0
                for i in range(d.ncon):
                    a, b = int(d.contact.geom[i][0]), int(d.contact.geom[i][1])
                    if sm.is_obj_geom[a] != sm.is_obj_geom[b]:
                        deepest = max(deepest, -float(d.contact.dist[i]))
                kind = (
                    "held"
                    if success[g]
                    else "initial collision"
                    if deepest > sim_cfg.initial_penetration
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
