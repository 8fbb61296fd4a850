"""Offscreen pictures of a trial: MuJoCo's renderer where an OpenGL context exists (set
``MUJOCO_GL=egl`` in the entry point before importing mujoco), else ``None``.

    MUJOCO_GL=egl python -m cgs.sim.render docs/sim_trial.png

renders the box of :mod:`cgs.sim.scenes` before
closing and after closing, side by side, and saves a PNG.
"""

from __future__ import annotations

import sys
from pathlib import Path

import mujoco
import numpy as np

from cgs.geometry import get_gripper
from cgs.sim.config import SimConfig, steps_for
from cgs.sim.model import build_model
from cgs.sim.objects import SimObject

__all__ = ["render_grasp"]


def render_grasp(
    obj: SimObject,
    grasp_obj: np.ndarray,
    cfg: SimConfig,
    width: int = 480,
    height: int = 360,
    gripper: str = "panda",
) -> np.ndarray | None:
    """Two views of a grasp, open and after closing, as one (height, 2 * width, 3) uint8 image.

    Returns None where no offscreen OpenGL context can be made (nothing is raised).
    """
    sm = build_model(obj, cfg, get_gripper(gripper))
    m, d = sm.model, sm.data
    m.vis.headlight.ambient[:] = 0.45
    m.vis.headlight.diffuse[:] = 0.7
    m.vis.headlight.specular[:] = 0.1
    m.vis.global_.offwidth = max(int(m.vis.global_.offwidth), width)
    m.vis.global_.offheight = max(int(m.vis.global_.offheight), height)
    try:
        renderer = mujoco.Renderer(m, height, width)
    except Exception:
        return None
    try:
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, np.ascontiguousarray(grasp_obj[:3, :3]).reshape(-1))
        grasp_obj = grasp_obj.copy()
        grasp_obj[:3, 3] -= sm.com_obj  # the scene's origin is the center of mass
        d.mocap_pos[0] = grasp_obj[:3, 3]
        d.mocap_quat[0] = quat
        mujoco.mj_forward(m, d)
        # Look along the grasp's y axis (across the closing direction) at the center point,
        # tilted a little, so both fingers and the object between them show.
        spec = get_gripper(gripper)
        fwd = grasp_obj[:3, 1] * 0.9 - grasp_obj[:3, 2] * 0.3 + np.array([0.0, 0.0, -0.3])
        fwd /= np.linalg.norm(fwd)
        cam = mujoco.MjvCamera()
        cam.lookat[:] = grasp_obj[:3, :3] @ np.asarray(spec.center_point) + grasp_obj[:3, 3]
        cam.distance = 0.32
        cam.azimuth = float(np.degrees(np.arctan2(fwd[1], fwd[0])))
        cam.elevation = float(np.degrees(np.arcsin(np.clip(fwd[2], -1, 1))))
        frames = []
        renderer.update_scene(d, cam)
        frames.append(renderer.render().copy())
        n = steps_for(cfg.closing_duration(sm.travel), cfg.timestep)
        for i in range(n):
            d.ctrl[:] = min(
                sm.travel + cfg.grip_overshoot, (i + 1) * cfg.closing_speed * cfg.timestep
            )
            d.qvel[sm.shake_qvel] = 0.0
            mujoco.mj_step(m, d)
        renderer.update_scene(d, cam)
        frames.append(renderer.render().copy())
        return np.concatenate(frames, axis=1)
    except Exception:
        return None
    finally:
        renderer.close()


def main(argv: list[str] | None = None) -> int:
    from PIL import Image

    from cgs.sim.config import load_sim_config
    from cgs.sim.scenes import box_object, box_side_grasps

    args = sys.argv[1:] if argv is None else argv
    out = Path(args[0] if args else "docs/sim_trial.png")
    cfg = load_sim_config("acronym")
    # The box of cgs.sim.scenes (cgs.sim never reads datasets: pictures of ACRONYM objects are
    # made by callers that load them, e.g. with cgs.data.objects.acronym.load_acronym).
    obj, grasp = box_object(), box_side_grasps(1, seed=3)[0]
    img = render_grasp(obj, grasp, cfg)
    if img is None:
        print("render: no offscreen OpenGL context here (try MUJOCO_GL=egl); skipped")
        return 0
    out.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(img).save(out)
    print(f"render: wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
