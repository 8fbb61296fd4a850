"""The snap (cgs.sampling.snap), picked on the validation objects of the default training store.

For each validation object of the store, ``--per-object`` target areas; on each, the shipped
sampler's 100 raw grasps (no evaluator, no collision check, no refinement); a random 10 of them
are shake-tested as sampled, and for each snap setting a random 10 of the grasps the snap found
a free pose for (topped up with unfound ones when fewer than 10 were found, as a ranking that
puts colliding grasps last would), so each row is the random-10 success of the sampler itself
with that snap. Same areas, same raw grasps for every row.

    python experiments/grasp_quality/snap.py [--sampler vcgs] [--per-object 4]
        [--out experiments/grasp_quality/snap]

Writes ``<out>/<sampler>.txt`` (the table) and ``<out>/<sampler>.json``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "src"))

SETTINGS: dict[str, dict[str, float]] = {
    "margin 0 mm": {"margin": 0.0},
    "margin 1 mm": {"margin": 0.001},
    "margin 2 mm": {"margin": 0.002},
    "margin 3 mm": {"margin": 0.003},
    "margin 4 mm": {"margin": 0.004},
    "margin 3 mm, closing +-20 mm": {"margin": 0.003, "closing": 0.02},
    "margin 3 mm, back 30 mm": {"margin": 0.003, "back": 0.03},
}
"""Snap settings compared (``snap_grasps`` margin, ``snap_shifts`` ranges)."""

OUTCOMES = ("success", "dropped", "initial_collision", "empty", "unstable", "table_collision")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sampler", default="vcgs")
    ap.add_argument("--store", default=None, help="default: the default training store")
    ap.add_argument("--per-object", type=int, default=4)
    ap.add_argument("--out", default=str(REPO / "experiments" / "grasp_quality" / "snap"))
    args = ap.parse_args()
    import torch
    from tqdm.auto import tqdm

    from cgs.data.store import CongStore
    from cgs.sampling.api import GraspSampler
    from cgs.sampling.snap import snap_grasps, snap_shifts
    from cgs.sim import evaluate_grasps, load_sim_config

    torch.set_num_threads(1)
    if args.store is None:
        sys.path.insert(0, str(REPO / "experiments" / "training"))
        from pretrained import main_store  # type: ignore[import-not-found]

        args.store = str(main_store())
    path = Path(args.store).expanduser()
    val, full = CongStore(path, split="val"), CongStore(path)
    sampler = GraspSampler.from_pretrained(args.sampler, evaluator=False, collision_check=False)
    cfg = load_sim_config("paper")
    by_object: dict[int, list[int]] = {}
    for i in range(len(val)):
        by_object.setdefault(val.global_index(i)[1], []).append(i)
    rows = ["raw", *SETTINGS]
    success: dict[str, list[np.ndarray]] = {r: [] for r in rows}
    outcome: dict[str, list[np.ndarray]] = {r: [] for r in rows}
    found_share: dict[str, list[float]] = {r: [] for r in SETTINGS}
    t0 = time.time()
    pick_rng = np.random.default_rng(0)
    for obj, ids in tqdm(sorted(by_object.items()), desc="val objects"):
        picked = pick_rng.choice(ids, size=min(args.per_object, len(ids)), replace=False)
        poses: dict[str, list[np.ndarray]] = {r: [] for r in rows}
        for e in picked:
            ex = val[int(e)]
            T_obj_cam = np.linalg.inv(ex["T_cam_obj"].astype(np.float64))
            g = sampler.sample(ex["points"], ex["target_mask"], n=100, seed=int(e)).poses
            pts = ex["points"].astype(np.float64)
            rng = np.random.default_rng(int(e))
            poses["raw"].append(T_obj_cam @ g[rng.choice(100, 10, replace=False)])
            for name, kw in SETTINGS.items():
                grid = {k: v for k, v in kw.items() if k != "margin"}
                res = snap_grasps(g, pts, margin=kw["margin"], shifts=snap_shifts(**grid))
                found_share[name].append(float(res.found.mean()))
                ok, bad = np.flatnonzero(res.found), np.flatnonzero(~res.found)
                r = np.random.default_rng(int(e) + 1)
                sel = (
                    r.choice(ok, 10, replace=False)
                    if len(ok) >= 10
                    else np.r_[ok, bad[: 10 - len(ok)]]
                )
                poses[name].append(T_obj_cam @ res.poses[sel])
        sim = full.sim_object(obj)
        for name in rows:
            res = evaluate_grasps(sim, np.concatenate(poses[name]), cfg, seed=0, progress=False)
            success[name].append(np.asarray(res.success, bool))
            outcome[name].append(np.asarray(res.outcome, np.int64))
    n_areas = sum(len(s) for s in success["raw"]) // 10
    lines = [
        f"$ python experiments/grasp_quality/snap.py --sampler {args.sampler} "
        f"--per-object {args.per_object}",
        f"store {path.name}, val split: {len(by_object)} objects, {n_areas} areas, a random 10 "
        f"grasps per area and row ({time.time() - t0:.0f} s)",
        "",
        f"| {args.sampler} raw grasps | random-10 success % [95 % CI, by area] | found % | "
        + " | ".join(f"{o} %" for o in OUTCOMES[1:4])
        + " |",
        "|---|---|---|---|---|---|",
    ]
    out: dict[str, dict[str, float]] = {}
    boot = np.random.default_rng(1)
    for name in rows:
        s = np.concatenate(success[name]).reshape(-1, 10).mean(axis=1)
        o = np.concatenate(outcome[name])
        means = s[boot.integers(0, len(s), (2000, len(s)))].mean(axis=1)
        lo, hi = np.percentile(means, [2.5, 97.5])
        shares = {k: float((o == i).mean()) for i, k in enumerate(OUTCOMES)}
        found = float(np.mean(found_share[name])) if name in found_share else float("nan")
        out[name] = {"success": float(s.mean()), "ci95": [float(lo), float(hi)], "found": found}
        out[name].update(shares)
        lines.append(
            f"| {name} | {100 * s.mean():.1f} [{100 * lo:.1f}, {100 * hi:.1f}] | "
            f"{'' if name == 'raw' else f'{100 * found:.0f}'} | "
            + " | ".join(f"{100 * shares[k]:.1f}" for k in OUTCOMES[1:4])
            + " |"
        )
    dest = Path(args.out)
    dest.mkdir(parents=True, exist_ok=True)
    (dest / f"{args.sampler}.txt").write_text("\n".join(lines) + "\n")
    (dest / f"{args.sampler}.json").write_text(json.dumps(out, indent=2))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
