"""Replay ACRONYM grasps in the MuJoCo shake test and compare with the FleX labels, or run the
physics sanity suite.

    python -m cgs.simcheck acronym_h5=PATH mesh_root=DIR num_grasps=400 sim=acronym seed=0
    python -m cgs.simcheck suite=physics [suite_fast=true]

``suite=physics`` runs :mod:`cgs.sim.suite` under every shipped preset and prints a table by case
and preset, then one JSON line with the pass counts (exit status 1 when a case fails).

Draws ``num_grasps`` grasps (half FleX positives, half negatives) from one ACRONYM HDF5 file,
simulates them with ``cgs.sim`` and prints, as its last line, one JSON object with
``agreement``, ``balanced_accuracy``, ``tp``, ``tn``, ``fp``, ``fn``, ``grasps_per_s`` and the
agreement per bin of object width between the finger pads (a diagnostic computed from the mesh;
the labels are never an input to the simulator), and ``decomposition_method``: how the mesh became
hulls (CoACD runs in a child process; a mesh that crashes it falls back, one that cannot be
simulated is refused with a ``ValueError`` naming the file and the reason).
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

from cgs.data.objects.acronym import load_acronym
from cgs.geometry import get_gripper
from cgs.sim import SimConfig, SimObject, evaluate_grasps, list_presets, load_sim_config

WIDTH_BINS = (0.0, 0.02, 0.05, 0.075, np.inf)
"""Edges (m) of the object-width-between-pads bins of the report."""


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
    """Indices of ``num`` grasps, half positives and half negatives (fewer if one side runs out).

    Raises:
        ValueError: when the labels hold no positives or no negatives (nothing to balance).
    """
    rng = np.random.default_rng(seed)
    labels = np.asarray(labels, bool)
    pos, neg = np.flatnonzero(labels), np.flatnonzero(~labels)
    if len(pos) == 0 or len(neg) == 0:
        raise ValueError(
            f"labels: balanced accuracy is undefined with {len(pos)} positives and {len(neg)} "
            "negatives (FleX object_in_gripper must hold both)"
        )
    k = min(num // 2, len(pos), len(neg))
    idx = np.concatenate([rng.choice(pos, k, replace=False), rng.choice(neg, k, replace=False)])
    return np.sort(idx)


def agreement_report(
    pred: np.ndarray, truth: np.ndarray, width: np.ndarray | None = None
) -> dict[str, Any]:
    """Confusion counts, agreement, balanced accuracy, and the same per width bin.

    Balanced accuracy needs both classes in ``truth``: with only positives (or only negatives)
    it is undefined and reported as None (``balanced_accuracy_note`` says why), never as 0.
    """
    pred, truth = np.asarray(pred, bool), np.asarray(truth, bool)
    tp = int(np.sum(pred & truth))
    tn = int(np.sum(~pred & ~truth))
    fp = int(np.sum(pred & ~truth))
    fn = int(np.sum(~pred & truth))
    tpr = tp / max(tp + fn, 1)
    tnr = tn / max(tn + fp, 1)
    both = (tp + fn) > 0 and (tn + fp) > 0
    rep: dict[str, Any] = {
        "agreement": (tp + tn) / max(len(pred), 1),
        "balanced_accuracy": 0.5 * (tpr + tnr) if both else None,
        "tp": tp,
        "tn": tn,
        "fp": fp,
        "fn": fn,
        "tpr": tpr if tp + fn else None,
        "tnr": tnr if tn + fp else None,
    }
    if not both:
        rep["balanced_accuracy_note"] = (
            f"undefined: the labels hold {tp + fn} positives and {tn + fp} negatives; balanced "
            "accuracy needs both"
        )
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


def run_physics_suite(fast: bool = False, presets: list[str] | None = None) -> dict[str, Any]:
    """Run :mod:`cgs.sim.suite` under each preset; print the table; return the counts and rows."""
    from cgs.sim.suite import physics_cases, run_suite

    cases = physics_cases(fast=fast)
    names = presets or list_presets()
    table: dict[str, dict[str, dict[str, Any]]] = {}
    for name in names:
        for r in run_suite(cases, load_sim_config(name), progress=True):
            table.setdefault(r["case"], {})[name] = r
    w = max(len(c) for c in table)
    print(f"{'case':<{w}}  {'family':<15} {'expect':<17} " + " ".join(f"{n:<24}" for n in names))
    for case, by in table.items():
        first = next(iter(by.values()))
        cells = []
        for n in names:
            r = by[n]
            mark = "ok " if r["passed"] else "FAIL"
            cells.append(f"{mark} {r['outcome']:<19}"[:24].ljust(24))
        print(f"{case:<{w}}  {first['family']:<15} {first['expect']:<17} " + " ".join(cells))
    summary = {
        n: {
            "passed": sum(by[n]["passed"] for by in table.values()),
            "cases": len(table),
            "unstable": sum(by[n]["outcome"] == "unstable" for by in table.values()),
        }
        for n in names
    }
    failed = {n: [c for c, by in table.items() if not by[n]["passed"]] for n in names}
    return {"suite": "physics", "fast": fast, "by_preset": summary, "failed": failed}


def _check_num_grasps(v: Any) -> int:
    try:
        n = int(v)
    except (TypeError, ValueError):
        raise ValueError(f"num_grasps: expected an integer >= 2, got {v!r}") from None
    if n < 2:
        raise ValueError(
            f"num_grasps: expected an integer >= 2 (half positives, half negatives), got {n}"
        )
    return n


def run(cfg: DictConfig) -> dict[str, Any]:
    """Run the check described by the ``simcheck`` config and return the metrics."""
    if cfg.get("suite"):
        if cfg.suite != "physics":
            raise ValueError(f"suite: expected 'physics' or null, got {cfg.suite!r}")
        return run_physics_suite(fast=bool(cfg.get("suite_fast", False)))
    if not cfg.get("acronym_h5"):
        raise ValueError("acronym_h5: expected the path of an ACRONYM .h5 file, got nothing")
    if not cfg.get("mesh_root"):
        raise ValueError("mesh_root: expected the folder holding the ACRONYM meshes, got nothing")
    num_grasps = _check_num_grasps(cfg.get("num_grasps"))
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
        inertia=data["inertia"] if cfg.use_h5_com and cfg.get("use_h5_inertia", True) else None,
        cache_dir=cfg.get("cache_dir"),
        source=data["mesh_path"],
        timeout_s=cfg.get("decomposition_timeout_s"),
        **decomposition,  # type: ignore[arg-type]
    )
    t_decomp = time.perf_counter() - t0
    idx = balanced_sample(data["labels"], num_grasps, int(cfg.seed))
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
            "decomposition_method": obj.decomposition_method,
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
    if rep.get("suite") == "physics" and any(rep["failed"].values()):
        raise SystemExit(1)


def _entry() -> None:
    from cgs.schemas import register_all

    register_all()
    main()


if __name__ == "__main__":
    _entry()
