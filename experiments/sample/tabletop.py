"""``cgs.sample`` with its defaults on tabletop depth images of held-out objects, then shaken.

Eight built-in objects of the default benchmark set (master seed 1, never in training), each
standing on a table, are ray cast into a 640x480 16-bit depth PNG (millimetres) by a camera
with RealSense-like intrinsics (fx = fy = 615 px) 0.55-0.7 m away, ~40 degrees down
(:mod:`cgs.io.synthetic`). The target is a 2.5 cm sphere around a visible point of the
object's upper part (the visible points above 75 % of its height, the one nearest their
mean). ``python -m cgs.sample`` runs with its command-line defaults (composed from
``conf/sample.yaml``: ``sampler=vcgs``, ``plane=auto``, ``n=100``, ``top_k=10``,
``max_rounds=5``); the best 10 kept grasps are moved to the object frame and shaken
(:func:`cgs.sim.evaluate_grasps`, the ``paper`` preset). Writes ``tabletop.md`` beside this
file.

    python experiments/sample/tabletop.py [--images 8] [--out runs/tabletop]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from cgs.data.objects.builtin import BuiltinObjectSet
from cgs.data.objects.parts import parts_to_primitives
from cgs.io import depth_to_cloud
from cgs.io.depth import Intrinsics
from cgs.io.synthetic import render_tabletop, save_view

HERE = Path(__file__).resolve().parent
INTRINSICS = Intrinsics(fx=615.0, fy=615.0, cx=320.0, cy=240.0, width=640, height=480)
OBJECTS = (6, 5, 7, 13, 11, 0, 1, 4)  # mug, bottle, bowl, spray_can, hammer, box, cylinder, cone
RADIUS_M = 0.025
TOP_K = 10


def upper_target(view) -> np.ndarray:
    """(3,) camera-frame centre of the target sphere: a visible point of the object's upper part."""
    pts, pixels = depth_to_cloud(view.depth, view.intrinsics)
    pts = pts[view.object_mask.reshape(-1)[pixels]]
    z_world = pts @ view.T_world_cam[:3, :3].T[:, 2] + view.T_world_cam[2, 3]
    upper = pts[z_world >= 0.75 * z_world.max()]
    return upper[np.argmin(np.linalg.norm(upper - upper.mean(axis=0), axis=1))]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--images", type=int, default=8)
    ap.add_argument("--out", type=Path, default=None, help="keep the inputs and outputs here")
    args = ap.parse_args()

    from hydra import compose, initialize_config_module

    from cgs.sample import run
    from cgs.schemas import register_all
    from cgs.sim import Outcome, SimObject, evaluate_grasps, load_sim_config

    register_all()
    sim = load_sim_config("paper")
    objects = BuiltinObjectSet(14, seed=1)
    rng = np.random.default_rng(0)
    root = args.out or Path(tempfile.mkdtemp(prefix="tabletop_"))
    rows = []
    with initialize_config_module("cgs.conf", version_base="1.3"):
        for i in OBJECTS[: args.images]:
            asset = objects.load(i)
            dist, elev = rng.uniform(0.55, 0.7), np.radians(rng.uniform(35.0, 45.0))
            az = rng.uniform(-np.pi, np.pi)
            eye = dist * np.array([np.cos(elev) * np.sin(az), -np.cos(elev) * np.cos(az), 0])
            eye[2] = dist * np.sin(elev)
            view = render_tabletop(asset.mesh, INTRINSICS, eye=tuple(eye), yaw=rng.uniform(0, 6.3))
            files = save_view(view, root / asset.name)
            c = upper_target(view)
            out = root / asset.name / "grasps"
            t0 = time.perf_counter()
            s = run(
                compose(
                    "sample",
                    overrides=[
                        f"input={files[0]}",
                        f"camera.intrinsics={files[2]}",
                        "target=sphere",
                        f"target.center=[{c[0]:.5f},{c[1]:.5f},{c[2]:.5f}]",
                        f"target.radius={RADIUS_M}",
                        "glb=false",
                        "html=false",
                        f"out={out}",
                    ],
                )
            )
            wall = time.perf_counter() - t0
            z = np.load(out / "grasps.npz")
            best_cam = z["poses"][z["kept"]][:TOP_K]
            T_obj_cam = np.linalg.inv(view.T_world_obj) @ view.T_world_cam
            held = 0
            failed = {"dropped": 0, "initial_collision": 0, "empty": 0, "unstable": 0}
            if len(best_cam):
                assert asset.parts is not None  # built-in objects are exact primitives
                obj = SimObject.from_primitives(
                    parts_to_primitives(asset.parts),
                    asset.name,
                    mass=asset.mass,
                    density=asset.density,
                    friction=asset.friction,
                )
                res = evaluate_grasps(obj, T_obj_cam @ best_cam, sim, workers=2, progress=False)
                held = int(np.asarray(res.success).sum())
                failed = {
                    k: int((np.asarray(res.outcome) == Outcome[k.upper()]).sum()) for k in failed
                }
            rows.append(
                {
                    "object": asset.name,
                    "camera_m": round(float(dist), 3),
                    "plane": s["plane_note"].split(":")[0] if s["plane"] else "none",
                    "object_points": s["object_points"],
                    "rounds": s["rounds"],
                    "sampled": s["sampled"],
                    "kept": s["kept"],
                    "dropped": s["dropped"],
                    "executed": len(best_cam),
                    "held": held,
                    "failed": failed,
                    "prepare_s": s["prepare_s"],
                    "sample_s": s["sample_s"],
                    "run_s": round(wall, 2),
                }
            )
            print(rows[-1], flush=True)
    write_report(rows)


FAILS = ("initial_collision", "empty", "dropped", "unstable")
"""Shake-test outcomes other than success, as the report counts them."""


def write_report(rows: list[dict]) -> None:
    five = sum(r["kept"] >= 5 for r in rows)
    executed = sum(r["executed"] for r in rows)
    held = sum(r["held"] for r in rows)
    lines = [
        "# `cgs.sample` defaults on tabletop depth images (held-out objects)",
        "",
        "Written by `python experiments/sample/tabletop.py` (see its docstring): 640x480 16-bit "
        "depth PNGs, fx = fy = 615 px, camera 0.55-0.7 m away and 35-45 deg down, target a "
        f"{RADIUS_M} m sphere on the object's upper part, command-line defaults (`sampler=vcgs`, "
        "`plane=auto`, `n=100`, `top_k=10`, `max_rounds=5`), best 10 kept grasps shaken "
        "(`paper` preset).",
        "",
        f"**{five} of {len(rows)} images with >= 5 kept grasps; {held} of {executed} executed "
        f"grasps held ({100 * held / max(executed, 1):.0f} %).** Median sample time "
        f"{np.median([r['sample_s'] for r in rows]):.2f} s, prepare "
        f"{np.median([r['prepare_s'] for r in rows]):.2f} s per image (CPU, the shared 2 cores). "
        "The others failed as: "
        + ", ".join(f"{k.replace('_', ' ')} {sum(r['failed'][k] for r in rows)}" for k in FAILS)
        + ".",
        "",
        "| object | camera (m) | plane | object points | rounds | sampled | kept | dropped: off "
        "target / plane / points | held / executed | failed: collision / empty / dropped | "
        "prepare (s) | sample (s) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        d, f = r["dropped"], r["failed"]
        lines.append(
            f"| {r['object']} | {r['camera_m']} | {r['plane']} | {r['object_points']} | "
            f"{r['rounds']} | {r['sampled']} | {r['kept']} | {d['off_target']} / {d['plane']} / "
            f"{d['points']} | {r['held']} / {r['executed']} | {f['initial_collision']} / "
            f"{f['empty']} / {f['dropped']} | {r['prepare_s']} | {r['sample_s']} |"
        )
    (HERE / "tabletop.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
