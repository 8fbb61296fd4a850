"""The shipped models on the held-out test objects of the default training store
(``train_store`` in ``conf/train.yaml``).

``python experiments/training/heldout.py [--store PATH] [--areas 60] [--max-cover 0.3]``:

- samplers (vcgs, graspnet, graspnet_tai; ``cgs.GraspSampler.from_pretrained``): 100 grasps
  on each of ``--areas`` test-split target areas covering under ``--max-cover`` of their
  cloud; the share whose center lies within 2 cm of the area (on target) and within 2 cm of
  the cloud (on the object); mean over areas;
- evaluator: AUROC, average precision and accuracy against the shake test's labels of the
  test objects' grasps (every grasp of every test object, scored on ``--views`` views each);
- with ``--onpolicy DIR`` (``python -m cgs.data.onpolicy``), the same figures on the
  samplers' own grasps of the test objects, each scored on the view it was sampled on: the
  distribution the evaluator ranks in the benchmark (per sampler and pooled).
  ``--evaluator-ckpt`` scores with another evaluator checkpoint than the shipped one.
- ``--weights DIR`` measures the ``<name>.ckpt`` files of DIR (earlier weights, say
  ``runs/weights-<commit>``) instead of the shipped ones, snapped as shipped, so two rounds
  compare on the same objects.

Writes ``heldout.json`` beside this script and prints a table.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
import torch

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "src"))


def main() -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from pretrained import main_store

    from cgs import GraspSampler
    from cgs.data.store import CongStore
    from cgs.models import load_model
    from cgs.models.evaluator_module import binary_metrics
    from cgs.sampling.api import pretrained_path

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    # The default training store (conf/train.yaml): its test objects were never trained on.
    ap.add_argument("--store", default=str(main_store()))
    ap.add_argument("--split", default="test")
    ap.add_argument("--areas", type=int, default=60)
    ap.add_argument("--max-cover", type=float, default=0.3)
    ap.add_argument("--views", type=int, default=4)
    ap.add_argument("--samplers", nargs="*", default=["vcgs", "graspnet", "graspnet_tai"])
    ap.add_argument("--evaluator", action=argparse.BooleanOptionalAction, default=True)
    ap.add_argument("--evaluator-ckpt", default=None, help="default: the shipped evaluator")
    ap.add_argument("--onpolicy", default=None, help="on-policy grasps of --store (a folder)")
    ap.add_argument("--weights", default=None, help="folder of <name>.ckpt; default: shipped")
    ap.add_argument("--out", default=str(Path(__file__).with_name("heldout.json")))
    args = ap.parse_args()
    if args.weights and not args.evaluator_ckpt:
        args.evaluator_ckpt = str(Path(args.weights) / "evaluator.ckpt")
    torch.set_num_threads(2)
    store = CongStore(args.store, split=args.split)
    rng = np.random.default_rng(0)
    order = rng.permutation(len(store))
    picked = []
    for i in order:
        ex = store[int(i)]
        if ex["target_mask"].mean() < args.max_cover:
            picked.append(int(i))
        if len(picked) == args.areas:
            break
    res: dict = {
        "store": args.store,
        "split": args.split,
        "objects": sorted({store[i]["object_name"] for i in picked}),
        "areas": len(picked),
        "max_cover": args.max_cover,
        "load_average_1min": os.getloadavg()[0],
        "weights": args.weights or "shipped",
    }
    for name in args.samplers:
        if args.weights:
            sampler = GraspSampler.from_checkpoint(Path(args.weights) / f"{name}.ckpt", snap=True)
        else:
            sampler = GraspSampler.from_pretrained(name, evaluator=False)
        on_t, on_o = [], []
        t0 = time.perf_counter()
        for k, i in enumerate(picked):
            ex = store[i]
            g = sampler.sample(ex["points"], ex["target_mask"], n=100, seed=k)
            on_t.append(g.on_target.mean())
            dist = np.linalg.norm(g.centers[:, None] - ex["points"][None], axis=-1).min(1)
            on_o.append((dist <= 0.02).mean())
        res[name] = {
            "on_target": float(np.mean(on_t)),
            "on_object": float(np.mean(on_o)),
            "seconds": time.perf_counter() - t0,
        }
        print(
            f"{name:<13} on target {np.mean(on_t):6.1%}   on object {np.mean(on_o):6.1%}",
            flush=True,
        )
    if not args.evaluator:
        Path(args.out).write_text(json.dumps(res, indent=1))
        print(json.dumps(res))
        return
    ev = load_model(args.evaluator_ckpt or pretrained_path("evaluator"), expected=["evaluator"])
    res["evaluator_checkpoint"] = str(args.evaluator_ckpt or "shipped")
    logits, labels = [], []
    views_seen: dict[int, set[int]] = {}
    for i in order:
        ex = store[int(i)]
        obj, v = ex["object_id"], ex["view_id"]
        seen = views_seen.setdefault(obj, set())
        if len(seen) >= args.views or v in seen:
            continue
        seen.add(v)
        g = store.object_grasps(obj)
        grasps = ex["T_cam_obj"] @ g["pose"]
        pts = ex["points"] - ex["points"].mean(0)
        grasps = grasps.astype(np.float32)
        grasps[:, :3, 3] -= ex["points"].mean(0)
        p = ev.score(torch.from_numpy(pts.astype(np.float32)), torch.from_numpy(grasps)).double()
        logits.append(torch.logit(p.clamp(1e-7, 1 - 1e-7)))
        labels.append(torch.from_numpy(g["success"].astype(np.float32)))
    m = binary_metrics(torch.cat(logits), torch.cat(labels))
    res["evaluator"] = m | {
        "grasps_scored": int(sum(len(x) for x in labels)),
        "positive_share": float(torch.cat(labels).mean()),
    }
    print(f"evaluator     AUROC {m['auroc']:.3f}   AP {m['ap']:.3f}   acc {m['acc']:.3f}")
    if args.onpolicy:
        res["evaluator_on_sampler_grasps"] = onpolicy_metrics(store, ev, args.onpolicy)
        for name, mm in res["evaluator_on_sampler_grasps"].items():
            print(
                f"  on {name:<11} grasps: AUROC {mm['auroc']:.3f}   AP {mm['ap']:.3f}   "
                f"held {mm['positive_share']:.1%} of {mm['grasps_scored']}"
            )
    Path(args.out).write_text(json.dumps(res, indent=1))
    print(json.dumps(res))


def onpolicy_metrics(store, ev, path: str) -> dict:
    """AUROC / AP / accuracy of ``ev`` on the samplers' own grasps of ``store``'s objects."""
    from cgs.data.onpolicy import load_onpolicy
    from cgs.data.store import CongStore
    from cgs.models.evaluator_module import binary_metrics

    grasps = load_onpolicy(path)
    a = grasps.arrays
    everything = CongStore(store.path)  # examples are indexed in split "all"
    keep = np.isin(a["object"], store.objects)
    logits = np.zeros(len(a["object"]))
    for e in np.unique(a["example"][keep]):
        idx = np.flatnonzero(keep & (a["example"] == e))
        ex = everything[int(e)]
        centre = ex["points"].mean(0)
        g = (ex["T_cam_obj"] @ a["pose"][idx]).astype(np.float32)
        g[:, :3, 3] -= centre
        pts = torch.from_numpy((ex["points"] - centre).astype(np.float32))
        p = ev.score(pts, torch.from_numpy(g)).double().clamp(1e-7, 1 - 1e-7)
        logits[idx] = torch.logit(p).numpy()
    ranked = np.asarray([n.endswith("+ranked") for n in grasps.samplers])
    groups: list[tuple[str, np.ndarray]] = [("all", keep)]
    if ranked.any() and not ranked.all():  # a merged folder: raw and ranked grasps pooled apart
        is_ranked = ranked[a["sampler"]]
        groups += [("raw", keep & ~is_ranked), ("ranked", keep & is_ranked)]
    groups += [(name, keep & (a["sampler"] == k)) for k, name in enumerate(grasps.samplers)]
    out = {}
    for name, sel in groups:
        lab = torch.from_numpy(a["success"][sel].astype(np.float32))
        m = binary_metrics(torch.from_numpy(logits[sel]), lab)
        out[name] = m | {"grasps_scored": int(sel.sum()), "positive_share": float(lab.mean())}
    return out


if __name__ == "__main__":
    main()
