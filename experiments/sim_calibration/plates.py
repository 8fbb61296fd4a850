"""The issue's thin heavy plates: centred grasps across flat boxes 6-20 mm thick, 0.2-0.6 kg.

    python experiments/sim_calibration/plates.py [FIELD=VALUE ...]

(``FIELD=VALUE``: SimConfig overrides for every preset, values parsed as YAML, e.g.
``"solref=[0.01, 1.5]"``.)

Boxes of 4 x 6 cm and 6/10/20 mm, 0.2/0.4/0.6 kg, friction 0.5 and 1.0, squeezed across their
thickness by a centred grasp from either side (36 trials per preset). Statics says every one
holds (20 N grip: margin 2.4-14). Prints the outcome counts per preset and the failures.
"""

from __future__ import annotations

import json
import sys

import numpy as np

from cgs.sim import Outcome, Primitive, SimObject, evaluate_grasps, list_presets, load_sim_config
from cgs.sim.config import parse_overrides
from cgs.sim.scenes import grasp_at


def main() -> None:
    overrides = parse_overrides(sys.argv[1:])
    grasps = np.stack(
        [
            grasp_at(np.zeros(3), np.array([-1.0, 0, 0]), np.array([0, 0, 1.0])),
            grasp_at(np.zeros(3), np.array([1.0, 0, 0]), np.array([0, 0, -1.0])),
        ]
    )
    for preset in list_presets():
        cfg = load_sim_config(preset, **overrides)
        counts = {o.name.lower(): 0 for o in Outcome}
        failed = []
        for t in (0.006, 0.01, 0.02):
            for m in (0.2, 0.4, 0.6):
                for mu in (0.5, 1.0):
                    plate = SimObject.from_primitives(
                        [Primitive("box", (0.02, 0.03, t / 2))], "plate", mass=m, friction=mu
                    )
                    res = evaluate_grasps(plate, grasps, cfg, workers=1, progress=False)
                    for side, o in enumerate(res.outcome):
                        counts[Outcome(int(o)).name.lower()] += 1
                        if o != Outcome.SUCCESS:
                            failed.append(
                                f"t{t * 1000:g}mm m{m} mu{mu} side{side}: {Outcome(int(o)).name}"
                            )
        print(json.dumps({"preset": preset, "trials": sum(counts.values()), **counts}))
        for f in failed:
            print("  ", f)


if __name__ == "__main__":
    main()
