"""Replay ACRONYM grasps in the MuJoCo shake test and compare with the FleX labels.

    python -m cgs.simcheck acronym_h5=PATH mesh_root=DIR num_grasps=400 sim=acronym seed=0

Draws ``num_grasps`` grasps (half FleX positives, half negatives) from one ACRONYM HDF5 file,
simulates them with ``cgs.sim`` and prints, as its last line, one JSON object with
``agreement``, ``balanced_accuracy``, ``tp``, ``tn``, ``fp``, ``fn``, ``grasps_per_s`` and the
agreement per bin of object width between the finger pads (a diagnostic computed from the mesh;
the labels are never an input to the simulator).
"""

from __future__ import annotations

import itertools
import json
import time
from pathlib import Path
from typing import Any

import hydra
import numpy as np
from omegaconf import DictConfig, OmegaConf

from cgs.geometry import get_gripper
from cgs.sim import SimConfig, SimObject, evaluate_grasps

WIDTH_BINS = (0.0, 0.02, 0.05, 0.075, np.inf)
"""Edges (m) of the object-width-between-pads bins of the report."""


def _resolve_mesh(mesh_root: Path, rel: str, h5: Path) -> Path:
    cands = [mesh_root / rel, mesh_root.parent / rel, h5.parent.parent / rel]
    parts = Path(rel).parts
    if len(parts) > 1:
        cands.append(mesh_root / Path(*parts[1:]))
    for c in cands:
        if c.is_file():
            return c
    raise FileNotFoundError(
        f"mesh_root: object/file {rel!r} not found; tried {[str(c) for c in cands]}"
    )


def load_acronym(h5_path: str | Path, mesh_root: str | Path) -> dict[str, Any]:
    """Read one ACRONYM file: the scaled mesh, object properties, grasps and FleX figures."""
    import h5py
    import trimesh

    h5 = Path(h5_path)
    if not h5.is_file():
        raise FileNotFoundError(f"acronym_h5: no such file {h5}")
    with h5py.File(h5, "r") as f:
        rel = f["object/file"][()]
        rel = rel.decode() if isinstance(rel, bytes) else str(rel)
        out = {
            "file": rel,
            "scale": float(f["object/scale"][()]),
            "mass": float(f["object/mass"][()]),
            "friction": float(f["object/friction"][()]),
            "com": np.asarray(f["object/com"][()], float),
            "grasps": np.asarray(f["grasps/transforms"][()], float),
            "labels": np.asarray(f["grasps/qualities/flex/object_in_gripper"][()]).astype(bool),
        }
        flex = f["grasps/qualities/flex"]
        for k in flex:
            if k.startswith("object_motion"):
                out[k] = np.asarray(flex[k][()], float)
    mesh_path = _resolve_mesh(Path(mesh_root), rel, h5)
    mesh = trimesh.load(mesh_path, force="mesh", process=True)
    mesh.apply_scale(out["scale"])
    out["mesh"] = mesh
    out["name"] = Path(rel).stem
    return out


def width_between_pads(
    mesh: Any, grasps_obj: np.ndarray, gripper: str = "panda", n: int = 20000
) -> np.ndarray:
    """Object extent along the closing axis inside the finger-pad region of each grasp.

    Args:
        mesh: the scaled mesh, object frame.
        grasps_obj: (G, 4, 4) grasp poses, object frame.

    Returns:
        (G,) widths, metres (0 where no surface point lies between the pads).
    """
    spec = get_gripper(gripper)
    rng = np.random.default_rng(0)
    pts, _ = _sample_surface(mesh, n, rng)
    z0, z1 = spec.finger_z_range
    hw = spec.finger_half_width
    half = spec.max_opening / 2
    out = np.zeros(len(grasps_obj))
    for i, T in enumerate(grasps_obj):
        p = (pts - T[:3, 3]) @ T[:3, :3]
        sel = (
            (np.abs(p[:, 1]) <= hw) & (p[:, 2] >= z0) & (p[:, 2] <= z1) & (np.abs(p[:, 0]) <= half)
        )
        if sel.any():
            out[i] = p[sel, 0].max() - p[sel, 0].min()
    return out


def _sample_surface(mesh: Any, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    # Area-weighted surface samples with our own generator (deterministic across versions).
    tri = np.asarray(mesh.triangles)
    area = np.asarray(mesh.area_faces)
    face = rng.choice(len(tri), size=n, p=area / area.sum())
    u, v = rng.random(n), rng.random(n)
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    t = tri[face]
    pts = t[:, 0] + u[:, None] * (t[:, 1] - t[:, 0]) + v[:, None] * (t[:, 2] - t[:, 0])
    return pts, face


def balanced_sample(labels: np.ndarray, num: int, seed: int) -> np.ndarray:
    """Indices of ``num`` grasps, half positives and half negatives (fewer if one side runs out)."""
    rng = np.random.default_rng(seed)
    pos, neg = np.flatnonzero(labels), np.flatnonzero(~labels)
    k = min(num // 2, len(pos), len(neg))
    idx = np.concatenate([rng.choice(pos, k, replace=False), rng.choice(neg, k, replace=False)])
    return np.sort(idx)


def agreement_report(
    pred: np.ndarray, truth: np.ndarray, width: np.ndarray | None = None
) -> dict[str, Any]:
    """Confusion counts, agreement, balanced accuracy, and the same per width bin."""
    pred, truth = np.asarray(pred, bool), np.asarray(truth, bool)
    tp = int(np.sum(pred & truth))
    tn = int(np.sum(~pred & ~truth))
    fp = int(np.sum(pred & ~truth))
    fn = int(np.sum(~pred & truth))
    tpr = tp / max(tp + fn, 1)
    tnr = tn / max(tn + fp, 1)
    rep: dict[str, Any] = {
        "agreement": (tp + tn) / max(len(pred), 1),
        "balanced_accuracy": 0.5 * (tpr + tnr),
        "tp": tp,
        "tn": tn,
        "fp": fp,
        "fn": fn,
        "tpr": tpr,
        "tnr": tnr,
    }
    if width is not None:
        bins = {}
        for lo, hi in itertools.pairwise(WIDTH_BINS):
            sel = (width >= lo) & (width < hi)
            key = f"{lo * 100:g}-{hi * 100:g}cm" if np.isfinite(hi) else f">={lo * 100:g}cm"
            n = int(sel.sum())
            bins[key] = {
                "n": n,
                "flex_held": float(truth[sel].mean()) if n else None,
                "sim_held": float(pred[sel].mean()) if n else None,
                "agreement": float((pred[sel] == truth[sel]).mean()) if n else None,
            }
        rep["by_width"] = bins
    return rep


def run(cfg: DictConfig) -> dict[str, Any]:
    """Run the check described by the ``simcheck`` config and return the metrics."""
    if not cfg.get("acronym_h5"):
        raise ValueError("acronym_h5: expected the path of an ACRONYM .h5 file, got nothing")
    if not cfg.get("mesh_root"):
        raise ValueError("mesh_root: expected the folder holding the ACRONYM meshes, got nothing")
    sim_cfg = SimConfig.from_dict(OmegaConf.to_container(cfg.sim, resolve=True))  # type: ignore[arg-type]
    data = load_acronym(cfg.acronym_h5, cfg.mesh_root)
    decomposition = (
        OmegaConf.to_container(cfg.decomposition, resolve=True) if cfg.get("decomposition") else {}
    )
    t0 = time.perf_counter()
    obj = SimObject.from_mesh(
        data["mesh"],
        name=data["name"],
        mass=cfg.mass if cfg.get("mass") is not None else data["mass"],
        friction=cfg.friction if cfg.get("friction") is not None else data["friction"],
        com=data["com"] if cfg.use_h5_com else None,
        cache_dir=cfg.get("cache_dir"),
        **decomposition,  # type: ignore[arg-type]
    )
    t_decomp = time.perf_counter() - t0
    idx = balanced_sample(data["labels"], int(cfg.num_grasps), int(cfg.seed))
    grasps = data["grasps"][idx]
    truth = data["labels"][idx]
    t1 = time.perf_counter()
    res = evaluate_grasps(
        obj,
        grasps,
        sim_cfg,
        seed=int(cfg.seed),
        workers=int(cfg.workers),
        progress=bool(cfg.progress),
    )
    t_sim = time.perf_counter() - t1
    width = width_between_pads(data["mesh"], grasps)
    rep = agreement_report(res.success, truth, width)
    rep.update(
        {
            "sim": sim_cfg.name,
            "object": data["name"],
            "num_grasps": len(idx),
            "num_hulls": len(obj.parts),
            "grasps_per_s": len(idx) / t_sim if t_sim > 0 else float("nan"),
            "sim_seconds": t_sim,
            "decomposition_seconds": t_decomp,
            "outcomes": {
                k: v
                for k, v in res.summary().items()
                if k in ("success", "dropped", "initial_collision", "empty", "unstable")
            },
        }
    )
    # FleX's own motion figures next to ours (medians over FleX positives / negatives).
    motion = {}
    for ours, theirs in (
        ("ang_disp_closing_rad", "object_motion_during_closing_angular"),
        ("ang_disp_shaking_rad", "object_motion_during_shaking_angular"),
        ("lin_disp_closing_m", "object_motion_during_closing_linear"),
        ("lin_disp_shaking_m", "object_motion_during_shaking_linear"),
    ):
        if theirs in data:
            f = data[theirs][idx]
            o = getattr(res, ours)
            motion[ours] = {
                "flex_pos": float(np.nanmedian(f[truth])),
                "flex_neg": float(np.nanmedian(f[~truth])),
                "sim_pos": float(np.nanmedian(o[truth])) if np.isfinite(o[truth]).any() else None,
                "sim_neg": float(np.nanmedian(o[~truth])) if np.isfinite(o[~truth]).any() else None,
            }
    rep["motion_medians"] = motion
    if cfg.get("out"):
        out = Path(cfg.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        per = {
            "index": idx.tolist(),
            "flex": truth.astype(int).tolist(),
            "outcome": res.outcome.astype(int).tolist(),
            "width_m": width.tolist(),
        }
        out.write_text(
            json.dumps(
                {
                    "report": rep,
                    "per_grasp": per,
                    "config": OmegaConf.to_container(cfg, resolve=True),
                },
                indent=1,
            )
        )
    return rep


@hydra.main(config_path="pkg://cgs.conf", config_name="simcheck", version_base="1.3")
def main(cfg: DictConfig) -> None:
    rep = run(cfg)
    print(json.dumps(rep))


def _entry() -> None:
    from cgs.schemas import register_all

    register_all()
    main()


if __name__ == "__main__":
    _entry()
