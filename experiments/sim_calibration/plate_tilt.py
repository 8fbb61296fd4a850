"""Why the `paper` preset drops `plate_t10mm_m0.2_mu0.5`: the plate's tilt in the pads, step by step.

    python experiments/sim_calibration/plate_tilt.py [CASE] [PRESET] [--mesh]

Runs one physics-suite case and prints, for every 2 ms step around the first step where a pad
loses contact points after closing, the number of contact points per pad, the deepest
penetration, the plate's tilt (angle of its face normal from the closing axis, object frame),
the finger travels and the pad forces. It also prints the plate's inertia about the tilt axis
and the angular acceleration that the two pad forces give it when they press opposite ends.
``--mesh`` gives the plate as an 8-vertex convex mesh instead of a MuJoCo box (and prints the
suite's box cases under both).
"""

from __future__ import annotations

import itertools
import sys
from dataclasses import replace

import mujoco
import numpy as np

from cgs.geometry import get_gripper
from cgs.sim import episode
from cgs.sim.config import load_sim_config
from cgs.sim.model import build_model
from cgs.sim.objects import Primitive, SimObject
from cgs.sim.suite import physics_cases, run_suite


def as_mesh(obj: SimObject) -> SimObject | None:
    """The object with its box primitives as convex meshes (None if it has other parts)."""
    if obj.is_mesh or not all(isinstance(p, Primitive) and p.kind == "box" for p in obj.parts):
        return None
    parts = []
    for p in obj.parts:
        v = np.array(list(itertools.product((-1, 1), repeat=3))) * np.asarray(p.size)
        R = np.empty(9)
        mujoco.mju_quat2Mat(R, np.asarray(p.quat, float))
        parts.append(v @ R.reshape(3, 3).T + np.asarray(p.pos))
    return SimObject(name=obj.name + "_mesh", parts=parts, mass=obj.mass, friction=obj.friction)


def main() -> None:
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    name = args[0] if args else "plate_t10mm_m0.2_mu0.5"
    preset = args[1] if len(args) > 1 else "paper"
    cfg = load_sim_config(preset)
    if "--mesh" in sys.argv:
        boxes = [c for c in physics_cases() if as_mesh(c.obj) is not None]
        for label, cases in (
            ("box", boxes),
            ("mesh", [replace(c, obj=as_mesh(c.obj)) for c in boxes]),
        ):
            rows = run_suite(cases, cfg)
            bad = [f"{r['case']}:{r['outcome']}" for r in rows if not r["passed"]]
            print(f"{preset} plates and boxes as {label}: {len(rows) - len(bad)}/{len(rows)} {bad}")
        return
    case = next(c for c in physics_cases() if c.name == name)
    sm = build_model(case.obj, cfg, get_gripper("panda"))
    m = sm.model
    closing_axis = case.grasp[:3, 0]  # the grasp's x axis in the object frame
    rows = []
    step = mujoco.mj_step

    def logged_step(model: mujoco.MjModel, data: mujoco.MjData, n: int = 1) -> None:
        for _ in range(n):
            step(model, data)
            counts = [0, 0]
            for i in range(data.ncon):
                g = data.contact.geom[i]
                if sm.is_obj_geom[g[0]] == sm.is_obj_geom[g[1]]:
                    continue
                other = g[1] if sm.is_obj_geom[g[0]] else g[0]
                for k in (0, 1):
                    counts[k] += int(other == sm.finger_geoms[k])
            _, _, depth = episode._contacts(sm)
            R = data.xmat[sm.obj_body].reshape(3, 3)
            # tilt: angle between the object's closing axis (where it started) and the hand's
            hand_x = data.xmat[sm.hand_body].reshape(3, 3)[:, 0]
            tilt = float(np.arccos(np.clip(abs(hand_x @ (R @ closing_axis)), -1, 1)))
            q = data.qpos[sm.finger_qpos]
            rows.append((data.time, *counts, depth, tilt, q[0], q[1], *data.actuator_force[:2]))

    episode.mujoco.mj_step = logged_step
    try:
        out = episode.run_trial(sm, case.grasp, cfg)
    finally:
        episode.mujoco.mj_step = step
    print(f"{name} under {preset}: {episode.Outcome(int(out['outcome'])).name}")
    print("first step after closing where both pads are down to fewer than 4 contact points:")
    L = np.asarray(rows)
    lost = [
        i
        for i in range(1, len(L))
        if max(L[i, 1:3]) < 4 and L[i - 1, 5] > 0.03 and min(L[i - 1, 1:3]) >= 2
    ]
    if not lost:
        print("none")
        return
    i = lost[0]
    print(" t(s)   pts+ pts-  depth(mm)  tilt(rad)  travel+ travel-(mm)  force+ force-(N)")
    for r in L[max(0, i - 3) : i + 6]:
        print(
            f" {r[0]:.3f}  {int(r[1]):4d} {int(r[2]):4d}  {r[3] * 1e3:8.2f}  {r[4]:9.4f}"
            f"  {r[5] * 1e3:7.2f} {r[6] * 1e3:7.2f}  {r[7]:7.2f} {r[8]:7.2f}"
        )
    # the plate tilts about the grasp's y axis; the pads press it at the ends of its extent
    # along the approach (grasp z) axis
    tilt_axis, along = case.grasp[:3, 1], case.grasp[:3, 2]
    plate = case.obj.parts[0]
    half = float(np.abs(along) @ np.asarray(plate.size))
    Ri = np.empty(9)
    mujoco.mju_quat2Mat(Ri, m.body_iquat[sm.obj_body])
    Ri = Ri.reshape(3, 3)
    I_tilt = float(tilt_axis @ Ri @ np.diag(m.body_inertia[sm.obj_body]) @ Ri.T @ tilt_axis)
    couple = 2 * cfg.closing_force * half
    alpha = couple / I_tilt
    dt = cfg.timestep
    print(
        f"pad forces at opposite ends ({half * 1e3:.0f} mm from the center): couple {couple:.2f} N m on an inertia of {I_tilt:.2e} kg m^2"
        f" = {alpha:.0f} rad/s^2, {0.5 * alpha * dt**2:.3f} rad in one {dt * 1e3:g} ms step"
    )


if __name__ == "__main__":
    main()
