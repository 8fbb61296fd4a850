"""Pad sink and contact timeconst on a box squeezed at the grip force, by mass and dampratio.

    python experiments/sim_calibration/pad_sink.py [--dampratios 1.0 1.5]

A centred side grasp on a 4 x 6 x 10 cm box (`paper` preset, ``solref`` dampratio overridden):
the depth each flat pad face sinks into the box at 20 N, and the hand-object contact
timeconst the scene solved for the pad stiffness (``cgs.sim.model.contact_solref``), against
MuJoCo's stability floor of 2 timesteps. While the timeconst stays above the floor, the pad
stiffness, and so the sink, is the same at every mass.
"""

from __future__ import annotations

import argparse

import numpy as np

from cgs.geometry import get_gripper
from cgs.sim import Primitive, SimObject, evaluate_grasps, load_sim_config
from cgs.sim.model import build_model
from cgs.sim.scenes import grasp_at


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--dampratios", type=float, nargs="+", default=[1.0, 1.5])
    ap.add_argument("--masses", type=float, nargs="+", default=[0.01, 0.013, 0.1, 1.0])
    args = ap.parse_args()
    panda = get_gripper("panda")
    g = grasp_at(np.zeros(3), np.array([-1.0, 0, 0]), np.array([0, 1.0, 0]))
    face_gap = 0.0798  # the box fingers' inner faces when fully open (panda.yaml)
    for z in args.dampratios:
        cfg = load_sim_config("paper", solref=[0.01, z])
        for m in args.masses:
            box = SimObject.from_primitives([Primitive("box", (0.02, 0.03, 0.05))], "b", mass=m)
            res = evaluate_grasps(box, g[None], cfg, workers=1, progress=False)
            sink = (0.06 - (res.width_m[0] - (panda.max_opening - face_gap))) / 2
            tc = build_model(box, cfg, panda).solref[0]
            print(
                f"dampratio {z:g}, mass {m:g} kg: face sink {sink * 1e3:.3f} mm, "
                f"timeconst {tc * 1e3:.2f} ms (floor {2 * cfg.timestep * 1e3:g} ms)"
            )


if __name__ == "__main__":
    main()
