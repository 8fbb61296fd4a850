"""CPU cost of a box trial at the pad damping ratios 1.0 (before) and 1.5 (adopted).

    python experiments/sim_bench/damp_cost.py [--grasps 100]

One worker, CPU time (``time.process_time``), so the figure does not depend much on what else
the cores run: grasps per CPU second and mean MuJoCo steps per trial of the ``paper`` preset on
the 4 x 6 x 10 cm box's side grasps, everything but ``solref`` unchanged.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

from cgs.sim.config import load_sim_config
from cgs.sim.evaluate import evaluate_grasps
from cgs.sim.scenes import box_object, box_side_grasps


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--grasps", type=int, default=100)
    args = ap.parse_args()
    grasps = box_side_grasps(args.grasps, seed=0)
    for dampratio in (1.0, 1.5):
        cfg = dataclasses.replace(load_sim_config("paper"), solref=(0.01, dampratio))
        t = time.process_time()
        res = evaluate_grasps(box_object(), grasps, cfg, seed=0, workers=1, progress=False)
        cpu = time.process_time() - t
        s = res.summary()
        print(
            f"dampratio {dampratio}: {args.grasps / cpu:.1f} grasps per CPU second, "
            f"{float(np.mean(res.steps)):.0f} steps per trial, "
            f"{s['success']} of {s['num_grasps']} held, {s['unstable']} unstable"
        )


if __name__ == "__main__":
    main()
