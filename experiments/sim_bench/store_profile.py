"""Where a procedural store's labelling time goes: CoACD against the trials, and steps per trial.

Builds a small store with the default training store's recipe (master seed 100, all families in
turn, 400 candidates + 50 hard negatives, 10 free + 6 tabletop views) with one worker, timing
each object's decomposition (``cgs.data.grasps._sim_object``) and shake tests
(``cgs.sim.evaluate_grasps``) from inside the process, and counting the MuJoCo steps of every
trial by outcome.

    python experiments/sim_bench/store_profile.py OUT [COUNT] > experiments/sim_bench/store_profile.txt
"""

from __future__ import annotations

import sys
import time

import numpy as np
from hydra import compose, initialize_config_module

import cgs.data.grasps as grasps
import cgs.sim as sim
from cgs.schemas import register_all

SECONDS = {"coacd": 0.0, "trials": 0.0}
OUTCOMES: list[int] = []
STEPS: list[int] = []
_sim_object, _evaluate = grasps._sim_object, sim.evaluate_grasps


def timed_sim_object(asset, cache_dir):
    t = time.perf_counter()
    out = _sim_object(asset, cache_dir)
    SECONDS["coacd"] += time.perf_counter() - t
    return out


def timed_evaluate(*args, **kwargs):
    t = time.perf_counter()
    res = _evaluate(*args, **kwargs)
    SECONDS["trials"] += time.perf_counter() - t
    OUTCOMES.extend(np.asarray(res.outcome).tolist())
    STEPS.extend(np.asarray(res.steps).tolist())
    return res


def main() -> None:
    out, count = sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 6
    grasps._sim_object = timed_sim_object  # label_grasps looks both up at call time
    sim.evaluate_grasps = timed_evaluate
    from cgs.generate import run

    register_all()
    with initialize_config_module("cgs.conf", version_base=None):
        cfg = compose(
            "generate",
            overrides=[
                "objects=procedural",
                f"objects.count={count}",
                "objects.seed=100",
                "grasps.num_candidates=400",
                "grasps.hard_negatives=50",
                "render.views=10",
                "render.tabletop_views=6",
                "workers=1",
                f"out={out}",
            ],
        )
    t0 = time.time()
    run(cfg)
    wall = time.time() - t0
    oc, st = np.array(OUTCOMES), np.array(STEPS)
    print(
        f"{count} objects, 1 worker: {wall:.0f} s wall; CoACD {SECONDS['coacd']:.0f} s "
        f"({100 * SECONDS['coacd'] / wall:.0f} %), trials {SECONDS['trials']:.0f} s "
        f"({100 * SECONDS['trials'] / wall:.0f} %)"
    )
    print(
        f"{len(oc)} trials, {len(oc) / SECONDS['trials']:.1f} per second, "
        f"{st.mean():.0f} steps each on average"
    )
    for k, name in enumerate(sim.Outcome.__members__):
        if (oc == k).any():
            print(
                f"  {name.lower():<18} {int((oc == k).sum()):5d} trials, {st[oc == k].mean():6.0f} steps"
            )


if __name__ == "__main__":
    main()
