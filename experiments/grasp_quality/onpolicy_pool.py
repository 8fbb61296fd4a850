"""Turn ranked on-policy grasps (``cgs.data.onpolicy --ranked``) into a pool ``reranker.py`` reads.

``python experiments/grasp_quality/onpolicy_pool.py ONPOLICY_DIR OUT``: one shard per object in
``pool.py``'s layout (camera-frame poses, the view's cloud and table, collision flags as the
shipped sampler computes them, shake-test outcomes; a grasp through a tabletop view's table gets
outcome -1, as in ``pool.py``), so the grasps of a training store can join the re-ranker's fit
(``reranker.py ... --extra OUT``) without being measured (they are not the tuning set's objects).
Scores are left at 0: ``reranker.py --evaluator CKPT`` scores every grasp again.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import numpy as np


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        raise SystemExit(__doc__.splitlines()[2].strip())
    src, out = Path(argv[0]), Path(argv[1])
    meta = json.loads((src / "meta.json").read_text())
    if not meta.get("ranked"):
        raise SystemExit(f"{src}: expected grasps labelled with --ranked, got {meta}")
    import cgs
    from cgs.data.onpolicy import load_onpolicy
    from cgs.data.store import CongStore
    from cgs.data.tabletop import crosses_plane
    from cgs.sampling.scene import as_plane

    store = CongStore(meta["store"])
    grasps = load_onpolicy(src)
    a = grasps.arrays
    checker = cgs.GraspSampler.from_pretrained("vcgs", evaluator=False)
    (out / "shards").mkdir(parents=True, exist_ok=True)
    (out / "pool.json").write_text(
        json.dumps({"from": str(src), "samplers": grasps.samplers, "set": meta["store"]}, indent=1)
    )
    for obj in np.unique(a["object"]):
        idx = grasps.of_object(int(obj))
        cols: dict[str, list] = {k: [] for k in ("target", "sampler", "pose", "cloud", "plane")}
        per_t: dict[str, list] = {k: [] for k in ("t_index", "t_points", "t_plane")}
        outcome = []
        for e in np.unique(a["example"][idx]):
            ex = store[int(e)]
            plane = store.view_plane(int(ex["view_id"]))
            per_t["t_index"].append(int(e))
            per_t["t_points"].append(ex["points"].astype(np.float32))
            per_t["t_plane"].append(np.full(4, np.nan) if plane is None else plane)
            for s in np.unique(a["sampler"][idx]):
                sel = idx[(a["example"][idx] == e) & (a["sampler"][idx] == s)]
                poses = ex["T_cam_obj"].astype(np.float64) @ a["pose"][sel].astype(np.float64)
                flags = checker.collisions(poses, ex["points"].astype(np.float64), as_plane(plane))
                o = a["outcome"][sel].astype(np.int8)
                if plane is not None and len(sel):
                    o[crosses_plane(poses, plane, store.gripper)] = -1
                cols["target"].append(np.full(len(sel), int(e)))
                cols["sampler"].append(np.full(len(sel), int(s)))
                cols["pose"].append(poses)
                cols["cloud"].append(np.asarray(flags.cloud, bool))
                cols["plane"].append(np.asarray(flags.plane, bool))
                outcome.append(o)
        arr = {k: np.concatenate(v) for k, v in cols.items()}
        arr["outcome"] = np.concatenate(outcome)
        arr["success"] = arr["outcome"] == 0
        arr["score"] = np.zeros(len(arr["pose"]))
        shard = out / "shards" / f"object_{int(obj)}.npz"
        np.savez_compressed(
            shard.with_suffix(".tmp.npz"),
            **arr,
            t_points=np.stack(per_t["t_points"]),
            t_plane=np.stack(per_t["t_plane"]),
            t_index=np.asarray(per_t["t_index"]),
        )
        os.replace(shard.with_suffix(".tmp.npz"), shard)
    print(f"{out}: {len(a['object'])} grasps of {len(np.unique(a['object']))} objects")


if __name__ == "__main__":
    main()
