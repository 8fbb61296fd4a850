"""The kept ratio of vcgs weights on a store's val (or test) areas, free and tabletop views apart.

``python experiments/training/round10_kept.py STORE NAME=CKPT [NAME=CKPT ...] [--split val]
[--areas 4] [--n 100] [--json OUT]``: for ``--areas`` target areas of every object of the split
(spread over its views, as ``cgs.data.onpolicy`` picks them), each checkpoint samples ``--n``
grasps through the shipped pipeline (``GraspSampler.from_pretrained("vcgs", weights=CKPT)``:
the shipped evaluator, snap, refinement and re-ranker, the view's camera and, on tabletop views,
its table) with the same seed, and the share whose centre lies within 2 cm of the area is
counted (the benchmark's kept), with the share of those also free of the observed points and
the table. ``shipped`` as CKPT means the shipped weights. No simulation.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from tqdm import tqdm

from cgs.data.onpolicy import _pick_examples
from cgs.data.store import SPLIT_CODES, CongStore
from cgs.sampling.api import GraspSampler


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("store")
    ap.add_argument("weights", nargs="+", help="NAME=CKPT (CKPT 'shipped': the shipped vcgs)")
    ap.add_argument("--split", default="val", choices=["val", "test"])
    ap.add_argument("--areas", type=int, default=4)
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    store = CongStore(Path(args.store).expanduser())
    samplers = {}
    for spec in args.weights:
        name, _, ckpt = spec.partition("=")
        samplers[name] = GraspSampler.from_pretrained(
            "vcgs", weights=None if ckpt == "shipped" else ckpt
        )
    objs = np.flatnonzero(store.object_split == SPLIT_CODES[args.split])
    rows: list[dict[str, object]] = []
    for obj in tqdm(objs.tolist(), desc=f"{args.split} objects"):
        rng = np.random.default_rng([args.seed, obj])
        for e in _pick_examples(store, obj, args.areas, rng).tolist():
            ex = store[e]
            plane = store.view_plane(int(ex["view_id"]))
            seed = int(rng.integers(2**31))
            row: dict[str, object] = {"object": obj, "example": e, "tabletop": plane is not None}
            for name, s in samplers.items():
                g = s.sample(
                    ex["points"],
                    ex["target_mask"],
                    n=args.n,
                    seed=seed,
                    plane=plane,
                    viewpoint=np.zeros(3),
                )
                free = ~np.asarray(g.collides, bool)
                row[name] = [float(g.on_target.mean()), float((g.on_target & free).mean())]
            rows.append(row)
    print(f"{args.store} {args.split}: {len(rows)} areas of {len(objs)} objects, n={args.n}")
    print("weights          kept % (free views / tabletop views)   kept and free %")
    summary = {}
    for name in samplers:
        kept = np.array([r[name][0] for r in rows])  # type: ignore[index]
        both = np.array([r[name][1] for r in rows])  # type: ignore[index]
        table = np.array([bool(r["tabletop"]) for r in rows])
        summary[name] = {
            "kept": float(kept.mean()),
            "kept_free_views": float(kept[~table].mean()),
            "kept_tabletop_views": float(kept[table].mean()),
            "kept_and_free": float(both.mean()),
        }
        m = summary[name]
        print(
            f"{name:<16} {100 * m['kept']:5.1f} ({100 * m['kept_free_views']:.1f} / "
            f"{100 * m['kept_tabletop_views']:.1f})                  "
            f"{100 * m['kept_and_free']:5.1f}"
        )
    print(f"areas: {int((~table).sum())} on free views, {int(table.sum())} on tabletop views")
    if args.json:
        Path(args.json).write_text(json.dumps({"summary": summary, "areas": rows}, indent=1))


if __name__ == "__main__":
    main()
