"""Where the kept ratio comes from: the sampler, the snap or the refinement.

On ``--targets`` target areas of a benchmark set (picked as the benchmark picks them), each
shipped learned sampler's 100 grasps three ways, same seed: as the network samples them (no
snap, no refinement, no re-ranker), snapped, and as shipped (snapped, refined, re-ranked). For
each, the share of the grasps whose center is within 2 cm of the area (the kept ratio the
benchmark reports) and the share both on the area and free of the observed points and the
table. No simulation: it tells whether the snap or the refinement move grasps off the area,
or whether the kept ratio is the network's.

    python experiments/grasp_quality/kept.py [--store ~/.cache/cgs/stores/bench-procedural49-v2]
        [--targets 100] [--samplers vcgs graspnet] > experiments/grasp_quality/kept.txt
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "src"))

WAYS: dict[str, dict[str, object]] = {
    "as sampled": {"snap": False, "refine": 0, "reranker": None},
    "snapped": {"refine": 0, "reranker": None},
    "as shipped": {},
}
"""The three ways, as options of :meth:`cgs.GraspSampler.from_pretrained`."""


def main() -> None:
    from tqdm import tqdm

    from cgs import GraspSampler
    from cgs.data import CongStore
    from cgs.evaluation.targets import load_target, select_targets

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--store", default="~/.cache/cgs/stores/bench-procedural49-v2")
    ap.add_argument("--split", default="test")
    ap.add_argument("--targets", type=int, default=100)
    ap.add_argument("--samplers", nargs="+", default=["vcgs", "graspnet"])
    args = ap.parse_args()
    store = CongStore(Path(args.store).expanduser(), split="all")
    picked = select_targets(store, args.split, args.targets, "constrained")
    index = [i for rows in picked.values() for i in rows]
    print(
        f"{args.store}: {len(index)} targets ({args.split} split, picked by key), 100 grasps each"
    )
    start = time.perf_counter()
    for name in args.samplers:
        samplers = {w: GraspSampler.from_pretrained(name, **o) for w, o in WAYS.items()}
        rows: dict[str, list[tuple[float, float, bool]]] = {w: [] for w in WAYS}
        for i in tqdm(index, desc=name, file=sys.stderr):
            t = load_target(store, i, "constrained", 0.02)
            kw: dict[str, object] = {"viewpoint": np.zeros(3)}  # clouds in the camera frame
            if t.plane is not None:
                kw["plane"] = t.plane
            for w, s in samplers.items():
                g = s.sample(t.points, t.mask, 100, seed=0, **kw)
                free = g.on_target & ~g.collides
                rows[w].append((float(g.on_target.mean()), float(free.mean()), t.plane is None))
        print(f"\n{name}: | way | kept % | kept and free % | kept %, free views / tabletop views |")
        print("|---|---|---|---|")
        for w, r in rows.items():
            a = np.array(r)
            fv = a[:, 2].astype(bool)
            print(
                f"| {w} | {100 * a[:, 0].mean():.1f} | {100 * a[:, 1].mean():.1f} | "
                f"{100 * a[fv, 0].mean():.1f} / {100 * a[~fv, 0].mean():.1f} |"
            )
    print(f"\n{time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
