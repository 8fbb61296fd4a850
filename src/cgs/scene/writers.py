"""What ``cgs.sample`` writes to ``out`` (all files or none, :func:`cgs.io.write_all`), the
check that ``out`` holds no file of those names that this command did not write, and the
summary printed to the terminal."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from cgs.geometry import get_gripper, matrix_to_quaternion
from cgs.io import write_json, write_npz
from cgs.io.robot import to_base, to_panda_hand
from cgs.sampling.api import Grasps
from cgs.scene.config import SampleConfig
from cgs.scene.flags import Sampled
from cgs.scene.select import Prepared

__all__ = ["OUTPUTS", "check_out", "format_summary", "summarize", "writers"]

OUTPUTS = ("grasps.npz", "grasps.json", "grasps.png", "grasps.glb", "grasps.html")
"""What ``cgs.sample`` writes to ``out``."""

WRITTEN_BY = "cgs.sample"
"""``grasps.json``'s ``written_by``: the mark of a folder this command wrote."""


def _ours(out: Path) -> set[str]:
    """The output names a previous ``cgs.sample`` run wrote to ``out`` (its grasps.json says)."""
    try:
        doc = json.loads((out / "grasps.json").read_text())
    except (OSError, ValueError):
        return set()
    if not isinstance(doc, dict) or doc.get("written_by") != WRITTEN_BY:
        return set()
    outputs = doc.get("summary", {}).get("outputs", [])
    return {Path(str(p)).name for p in outputs} | {"grasps.json"}


def check_out(out: Path) -> None:
    """Refuse an ``out`` that is a file (or lies under one), or that holds files of the output
    names which this command did not write (a user's own ``grasps.json``, say): checked before
    any work, so that nothing is sampled for a folder that cannot take the results.

    Raises:
        ValueError: naming the folder and the files found.
    """
    if out.exists() and not out.is_dir():
        raise ValueError(f"out {out}: expected a folder for the outputs, got a file")
    for parent in out.parents:
        if parent.exists():
            if not parent.is_dir():
                raise ValueError(f"out {out}: expected a folder, but {parent} is a file")
            break
    clash = [n for n in OUTPUTS if (out / n).exists()]
    foreign = [n for n in clash if n not in _ours(out)]
    if foreign:
        raise ValueError(
            f"out {out}: already holds {foreign}, which this command did not write; choose "
            "another out= or move them away (nothing was written)"
        )


def summarize(
    cfg: SampleConfig, target: str, sampler: Any, prep: Prepared, s: Sampled
) -> dict[str, Any]:
    """The run's summary (printed, and stored in ``grasps.json``); plain types only."""
    g, plane = s.grasps, prep.plane
    assert g.collides_plane is not None and g.collides_points is not None
    return {
        "input": str(cfg.input),
        "kind": prep.scene.kind,
        "sampler": str(getattr(sampler, "name", type(sampler).__name__)),
        "gripper": get_gripper(cfg.gripper).name,
        "target": target,
        "input_points": len(prep.scene.points),
        "object_points": int(prep.object_mask.sum()),
        "target_points": int(prep.target_mask.sum()),
        "plane_mode": prep.support.mode,
        "plane_note": prep.support.note,
        "plane": plane.coefficients if plane is not None else None,
        "plane_points": int(plane.inliers.sum()) if plane and plane.inliers is not None else 0,
        "n": cfg.n,
        "rounds": s.rounds,
        "max_rounds": cfg.max_rounds,
        "top_k": cfg.top_k,
        "sampled": len(g),
        "on_target": int(g.on_target.sum()),
        "colliding_plane": int(g.collides_plane.sum()),
        "colliding_points": int(g.collides_points.sum()),
        "snapped": int(np.asarray(g.snapped).sum()),
        "kept": int(s.kept.sum()),
        "dropped": s.dropped(),
    }


def drawn_scores(g: Grasps, best: np.ndarray) -> tuple[np.ndarray, str]:
    """What the drawn grasps are coloured by, and its name: the re-ranker's probability that a
    grasp holds where every drawn grasp has one (they were ranked by it), else the score."""
    assert g.rerank_probability is not None
    p = g.rerank_probability[best]
    if len(p) and np.isfinite(p).all():
        return p, "P(holds), re-ranker"
    return g.scores[best], "grasp score"


def writers(
    cfg: SampleConfig,
    out: Path,
    prep: Prepared,
    s: Sampled,
    T_base_cam: np.ndarray | None,
    summary: dict[str, Any],
) -> dict[Path, Callable[[Path], object]]:
    """The output files (written by :func:`cgs.io.write_all`), grasps best first."""
    from cgs.viz import build_scene, draw_grasps_png, export_glb, export_html

    g, kept = s.grasps, s.kept
    grasps = g.poses
    assert g.collides_plane is not None and g.collides_points is not None
    arrays: dict[str, np.ndarray] = {
        "poses": grasps,
        "scores": g.scores,
        "on_target": g.on_target,
        "collides_plane": g.collides_plane,
        "collides_points": g.collides_points,
        "points_in_gripper": np.asarray(g.points_in_gripper),
        "kept": kept,
    }
    if get_gripper(cfg.gripper).name == "panda":
        arrays["poses_panda_hand"] = to_panda_hand(grasps)
    if T_base_cam is not None:
        arrays["poses_base"] = to_base(T_base_cam, grasps)
        arrays["T_base_cam"] = T_base_cam
    assert g.rerank_probability is not None
    arrays["rerank_probability"] = g.rerank_probability
    assert g.snapped is not None
    arrays["snapped"] = g.snapped
    quat = np.asarray(matrix_to_quaternion(grasps[:, :3, :3])) if len(grasps) else np.zeros((0, 4))
    rows = []
    for i in range(len(grasps)):
        row: dict[str, Any] = {
            "rank": i,
            "score": float(g.scores[i]),
            "on_target": bool(g.on_target[i]),
            "collides_plane": bool(g.collides_plane[i]),
            "collides_points": bool(g.collides_points[i]),
            "rerank_probability": (
                float(g.rerank_probability[i]) if np.isfinite(g.rerank_probability[i]) else None
            ),
            "snapped": bool(g.snapped[i]),
            "kept": bool(kept[i]),
            "position": grasps[i, :3, 3].tolist(),
            "quaternion_wxyz": quat[i].tolist(),
            "pose": grasps[i].tolist(),
        }
        for key, name in (("poses_panda_hand", "pose_panda_hand"), ("poses_base", "pose_base")):
            if key in arrays:
                row[name] = arrays[key][i].tolist()
        rows.append(row)
    doc = {
        "written_by": WRITTEN_BY,
        "summary": summary,
        "frames": "pose: T_input_grasp (cgs grasp frame: +z approach, fingers close along x, "
        "origin at the hand base); pose_panda_hand: the franka_ros panda_hand frame (+90 deg "
        "about z); pose_base: T_base_cam @ pose. Metres, quaternions w x y z.",
        "ranking": "free grasps first, then by score (cgs.sampling.scene.collision_aware_order)",
        "grasps": rows,
    }
    files: dict[Path, Callable[[Path], object]] = {
        out / "grasps.npz": write_npz(arrays),
        out / "grasps.json": write_json(doc),
    }
    best = np.flatnonzero(kept)[: cfg.top_k]
    d = summary["dropped"]  # the terminal summary's counts (format_summary), so the two agree
    title = (
        f"{summary['sampler']}: {summary['kept']} of {summary['sampled']} grasps kept (dropped "
        f"{d['off_target']} off the target, {d['plane']} below the plane, {d['points']} "
        f"enclosing points); best {len(best)} drawn"
    )
    plane = prep.plane
    up = cfg.up if cfg.up is not None else (plane.normal if plane is not None else (0.0, -1.0, 0.0))
    pts, obj, tgt = prep.scene.points, prep.object_mask, prep.target_mask
    colour, label = drawn_scores(g, best)
    if cfg.png:
        files[out / "grasps.png"] = lambda p: draw_grasps_png(
            p, pts, obj, tgt, grasps[best], colour, cfg.gripper, tuple(up), title, score_label=label
        )
    if cfg.glb or cfg.html:
        scene3d = build_scene(pts, obj, tgt, grasps[best], colour, cfg.gripper)
        if cfg.glb:
            files[out / "grasps.glb"] = lambda p: export_glb(scene3d, p)
        if cfg.html:
            files[out / "grasps.html"] = lambda p: export_html(scene3d, p)
    return files


def format_summary(s: dict[str, Any]) -> str:
    """One paragraph for the terminal: what was found, sampled, kept, and why others were not."""
    d = s["dropped"]
    sizes = ", ".join(str(s["n"] * 2**r) for r in range(s["rounds"]))
    rounds = f" in {s['rounds']} rounds ({sizes})" if s["rounds"] > 1 else ""
    text = (
        f"{s['input']}: support plane {s['plane_note']}. {s['object_points']} object points, "
        f"{s['target_points']} on the target ({s['target']}). {s['sampler']} sampled "
        f"{s['sampled']} grasps{rounds} in {s['sample_s']:.2f} s: {s['kept']} kept; dropped "
        f"{d['off_target']} off the target, {d['plane']} on it reaching below the support "
        f"plane, {d['points']} on it enclosing observed points."
    )
    if s["kept"] < s["top_k"]:
        text += (
            f"\n  fewer than top_k={s['top_k']} kept after {s['rounds']} rounds (max_rounds="
            f"{s['max_rounds']}): raise max_rounds or n, widen the target, or see why above"
        )
    return text + "".join(f"\n  {p}" for p in s.get("outputs", []))
