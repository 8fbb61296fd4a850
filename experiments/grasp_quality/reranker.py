"""Fit the re-ranker on a labelled pool (``pool.py``) and measure it with objects held out.

Every kept grasp of the pool was shake-tested, so a ranking's top 10 can be scored offline
(``rank.py``). This computes :func:`cgs.sampling.rerank.grasp_features` for every grasp, then:

1. **Held-out objects:** the pool's objects are split into ``--folds`` groups; each group's
   targets are ranked by a model fitted on the other groups' grasps. The top-10 success of the
   shipped ranking (collision flags last, then the score less the occlusion cost; without the
   camera: the score) and of the re-ranker (collision flags last, then its probability; only
   the ``--top`` best of the shipped ranking are re-ordered) are compared per sampler, with a
   paired bootstrap interval over the targets, for the camera model and the one without it.
2. **The shipped file:** both models fitted on every grasp of the pool, written to ``--out``
   (``src/cgs/pretrained/reranker.json``) with the held-out figures in its ``meta``.

    python experiments/grasp_quality/reranker.py POOL [POOL ...] [--out FILE] [--folds 5]
        [--top 20] [--l2 1e-3] [--json REPORT.json] [--evaluator CKPT]

``--evaluator`` scores the pool's grasps again with that evaluator before fitting (on the
target's cloud in the network frame, as :class:`cgs.GraspSampler` scores them), so a retrained
evaluator gets a re-ranker that weighs its own scores without shake-testing a new pool; the
grasps and their labels stay those of the samplers that made the pool.

Several pools of one set (the same objects, e.g. sampled with and without the camera) are fitted
together; the folds group every pool's grasps of an object.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from rank import TOP_K, load

from cgs.sampling.api import SHIPPED_OCCLUSION
from cgs.sampling.rerank import CAMERA_FEATURES, FEATURES, Reranker, fit_reranker, grasp_features
from cgs.sampling.scene import collision_aware_order
from cgs.sim.episode import Outcome

NO_CAMERA = tuple(f for f in FEATURES if f not in CAMERA_FEATURES)


def executed(item: dict, rank_by: np.ndarray, base: np.ndarray, top: int) -> np.ndarray:
    """Outcomes of the top 10: the ``top`` best by ``base`` (collision flags last), re-ordered by
    ``rank_by`` (flags last)."""
    collides = item["cloud"] | item["plane"]
    head = collision_aware_order(base, collides)[:top]
    order = head[collision_aware_order(rank_by[head], collides[head])][:TOP_K]
    return item["outcome"][order]


def summary(outs: list[np.ndarray]) -> dict:
    """Top-10 success per target, and the executed grasps' outcome shares."""
    succ = np.array([float((o == Outcome.SUCCESS).mean()) if len(o) else 0.0 for o in outs])
    o = np.concatenate(outs)
    return {
        "per_target": succ,
        "success": float(succ.mean()),
        "initial_collision": float((o == Outcome.INITIAL_COLLISION).mean()),
        "empty": float((o == Outcome.EMPTY).mean()),
        "dropped": float((o == Outcome.DROPPED).mean()),
        "table": float((o == -1).mean()),
    }


def auroc(score: np.ndarray, y: np.ndarray) -> float:
    """Area under the ROC curve of ``score`` for the labels ``y`` (ties count half)."""
    from scipy.stats import rankdata

    y = np.asarray(y, bool)
    r = rankdata(score)
    n1, n0 = int(y.sum()), int((~y).sum())
    return float((r[y].sum() - n1 * (n1 + 1) / 2) / (n1 * n0))


def paired(a: np.ndarray, b: np.ndarray, rng: np.random.Generator) -> tuple[float, float, float]:
    gain = a - b
    boot = [gain[rng.integers(0, len(gain), len(gain))].mean() for _ in range(2000)]
    lo, hi = np.percentile(boot, [2.5, 97.5])
    return float(gain.mean()), float(lo), float(hi)


def card(report: dict, fitted: dict, names: list[str], n_objects: int, items: list, args) -> str:
    """The re-ranker's model card: what it is, how it was made, what it gains held out."""
    command = "python experiments/grasp_quality/reranker.py " + " ".join(sys.argv[1:])
    lines = [
        "# reranker.json: the re-ranker of the shipped samplers",
        "",
        "A logistic model over the evaluator's score and the grasp's geometry against the observed",
        "cloud (`cgs.sampling.rerank`: what lies between the fingers, clearance, the unseen space",
        "behind the seen surface, the line of sight). `cgs.GraspSampler.from_pretrained` re-orders",
        f"the best {args.top} grasps on the target area with it (`rerank_top`); `reranker=None` (or",
        "`sampler.rerank=false` in the benchmark) turns it off. It was fitted on the shipped",
        "evaluator's scores: after retraining the evaluator, refit it (`make reranker`).",
        "",
        f"- Command: `{command}`",
        f"- Pools: {', '.join(f'`{p}`' for p in args.pool)} (`experiments/grasp_quality/pool.py`:",
        "  every kept grasp of the shipped samplers on the tuning set `benchmark_set=tune`,",
        "  shake-tested; never the default benchmark set)",
        f"- Samplers: {', '.join(names)}; {n_objects} objects, "
        f"{sum(len(it['y']) for it in items)} grasps, "
        f"{100 * np.mean(np.concatenate([it['y'] for it in items])):.1f} % held",
        f"- L2 penalty {args.l2}, {args.folds} folds by object for the figures below",
        "",
        "## Top-10 success with the objects held out in turn",
        "",
        "The shipped ranking before it (colliding grasps last, then the score less the occlusion",
        "cost; without the camera the score alone) against the re-ranker, per (target, sampler),",
        "paired bootstrap 95 % interval:",
        "",
        "| model | sampler | view | targets | before | re-ranked | gain [95 % CI] | initial collision | empty |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in report["rows"]:
        lines.append(
            f"| {r['model']} | {r['sampler']} | {r['view']} | {r['targets']} | "
            f"{100 * r['shipped']:.1f} % | {100 * r['reranked']:.1f} % | "
            f"{100 * r['gain']:+.1f} [{100 * r['gain_ci'][0]:+.1f}, {100 * r['gain_ci'][1]:+.1f}] | "
            f"{100 * r['shipped_initial_collision']:.1f} -> {100 * r['reranked_initial_collision']:.1f} % | "
            f"{100 * r['shipped_empty']:.1f} -> {100 * r['reranked_empty']:.1f} % |"
        )
    lines += [
        "",
        "AUROC over every grasp of the pools (objects held out in turn), the evaluator's score",
        "against the re-ranker's logit:",
        "",
        "| model | sampler | evaluator | re-ranker |",
        "|---|---|---|---|",
    ]
    for r in report["auroc"]:
        lines.append(
            f"| {r['model']} | {r['sampler']} | {r['evaluator']:.3f} | {r['reranker']:.3f} |"
        )
    lines += ["", "## Weights (per standard deviation of each feature, fitted on every grasp)", ""]
    for kind in ("camera", "no_camera"):
        m = fitted[kind]
        lines.append(
            f"- {kind}: bias {m.bias:+.2f}; "
            + ", ".join(f"{f} {w:+.2f}" for f, w in zip(m.features, m.weights, strict=True))
        )
    return "\n".join(lines) + "\n"


def rescore(items: list[dict], checkpoint: Path) -> None:
    """Replace every item's ``score`` by ``checkpoint``'s success probability of its grasps."""
    import torch

    from cgs.models import load_model

    ev = load_model(checkpoint, expected=["evaluator"]).eval()
    n = int(ev.hparams.get("num_points", 1024))
    rng = np.random.default_rng(0)
    for it in items:
        pts = it["points"].astype(np.float64)
        centroid = pts.mean(axis=0)  # the network frame of GraspSampler.sample
        pick = rng.choice(len(pts), size=n, replace=len(pts) < n)
        poses = it["pose"].astype(np.float64).copy()
        poses[:, :3, 3] -= centroid
        if len(poses) == 0:
            it["score"] = np.zeros(0)
            continue
        with torch.no_grad():
            it["score"] = (
                ev.score(
                    torch.from_numpy((pts[pick] - centroid).astype(np.float32)),
                    torch.from_numpy(poses.astype(np.float32)),
                )
                .double()
                .numpy()
            )


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("pool", type=Path, nargs="+")
    ap.add_argument("--out", type=Path, default=None, help="write the fitted re-ranker here")
    ap.add_argument("--folds", type=int, default=5)
    ap.add_argument("--top", type=int, default=20, help="re-order this many of the shipped top")
    ap.add_argument("--l2", type=float, default=1e-3)
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("--card", type=Path, default=None, help="write the model card here (.md)")
    ap.add_argument(
        "--evaluator",
        type=Path,
        default=None,
        help="score the pool's grasps with this evaluator checkpoint first (default: the pool's scores)",
    )
    ap.add_argument(
        "--extra",
        type=Path,
        nargs="*",
        default=[],
        help="pools fitted on in every fold but never measured (onpolicy_pool.py: grasps of "
        "training objects, not of the tuning set); needs --evaluator",
    )
    args = ap.parse_args(argv)
    for f in (args.out, args.json, args.card):
        if f is not None:
            f.parent.mkdir(parents=True, exist_ok=True)
    if args.extra and args.evaluator is None:
        raise SystemExit("--extra: its pools carry no scores; give --evaluator CKPT")
    metas = [json.loads((p / "pool.json").read_text()) for p in args.pool]
    names = metas[0]["samplers"]
    if any(m["samplers"] != names or m["set"] != metas[0]["set"] for m in metas):
        raise SystemExit(
            "pool: expected pools of one set and the same samplers, got "
            + str([(m["set"], m["samplers"]) for m in metas])
        )
    items = [it for p in args.pool for it in load(p)]
    extra = [it | {"object": -1 - it["object"]} for p in args.extra for it in load(p)]
    for p in args.extra:
        if json.loads((p / "pool.json").read_text())["samplers"] != names:
            raise SystemExit(f"--extra {p}: expected the samplers {names}")
    if args.evaluator is not None:
        rescore(items + extra, args.evaluator)
    w = SHIPPED_OCCLUSION["weight"]
    for it in items + extra:
        it["X"] = grasp_features(
            it["pose"], it["score"], it["points"], it["cloud"] | it["plane"], np.zeros(3)
        )
        it["y"] = it["outcome"] == Outcome.SUCCESS
        # the shipped rankings: with the camera, the score less the occlusion cost
        it["base_camera"] = it["score"] - w * it["X"][:, FEATURES.index("occluded_5cm")]
        it["base_no_camera"] = it["score"]
    objects = np.array(sorted({it["object"] for it in items}))
    rng = np.random.default_rng(0)
    folds = np.array_split(rng.permutation(objects), args.folds)
    print(
        f"{' + '.join(map(str, args.pool))}: {len(objects)} objects, {len({it['target'] for it in items})} targets, "
        f"{sum(len(it['y']) for it in items)} grasps, {100 * np.mean(np.concatenate([it['y'] for it in items])):.1f} % held; "
        f"samplers {names}; {args.folds} folds by object; the shipped ranking's top {args.top} re-ordered"
    )
    report: dict = {
        "pool": [str(p) for p in args.pool],
        "argv": sys.argv[1:],
        "extra": [str(p) for p in args.extra],
        "rows": [],
        "auroc": [],
    }
    fitted: dict[str, object] = {}
    for kind, cols in (("camera", FEATURES), ("no_camera", NO_CAMERA)):
        new: dict[int, np.ndarray] = {}
        held_out_logits: dict[int, np.ndarray] = {}
        for fold in folds:
            train = [it for it in items if it["object"] not in fold] + extra
            model = fit_reranker(
                np.concatenate([it["X"] for it in train]),
                np.concatenate([it["y"] for it in train]),
                cols,
                args.l2,
            )
            for i, it in enumerate(items):
                if it["object"] in fold:
                    new[i] = executed(it, model.logits(it["X"]), it[f"base_{kind}"], args.top)
                    held_out_logits[i] = model.logits(it["X"])
        print(f"\n{kind.replace('_', ' ')} model ({len(cols)} features):")
        print(
            "  sampler        view      shipped  re-ranked  gain [95 % CI]        IC% empty% (shipped -> re-ranked)"
        )
        for s, name in enumerate(names):
            for view in ("all", "free", "tabletop"):
                idx = [
                    i
                    for i, it in enumerate(items)
                    if it["sampler"] == s and (view == "all" or it["free_view"] == (view == "free"))
                ]
                if not idx:
                    continue
                base = summary(
                    [
                        executed(
                            items[i], items[i][f"base_{kind}"], items[i][f"base_{kind}"], args.top
                        )
                        for i in idx
                    ]
                )
                re = summary([new[i] for i in idx])
                g, lo, hi = paired(re["per_target"], base["per_target"], rng)
                row = {
                    "model": kind,
                    "sampler": name,
                    "view": view,
                    "targets": len(idx),
                    "shipped": base["success"],
                    "reranked": re["success"],
                    "gain": g,
                    "gain_ci": [lo, hi],
                    **{f"shipped_{k}": base[k] for k in ("initial_collision", "empty", "dropped")},
                    **{f"reranked_{k}": re[k] for k in ("initial_collision", "empty", "dropped")},
                }
                report["rows"].append(row)
                print(
                    f"  {name:<14} {view:<9} {100 * row['shipped']:5.1f} %  {100 * row['reranked']:5.1f} %  "
                    f"{100 * g:+5.1f} [{100 * lo:+5.1f}, {100 * hi:+5.1f}]   "
                    f"{100 * base['initial_collision']:4.1f} -> {100 * re['initial_collision']:4.1f}  "
                    f"{100 * base['empty']:4.1f} -> {100 * re['empty']:4.1f}"
                )
        for s, name in enumerate(names):
            idx = [i for i, it in enumerate(items) if it["sampler"] == s]
            y = np.concatenate([items[i]["y"] for i in idx])
            ev = auroc(np.concatenate([items[i]["score"] for i in idx]), y)
            re = auroc(np.concatenate([held_out_logits[i] for i in idx]), y)
            report["auroc"].append(
                {"model": kind, "sampler": name, "evaluator": ev, "reranker": re}
            )
            print(
                f"  {name}: AUROC over its {len(y)} grasps, held-out objects: evaluator {ev:.3f}, re-ranker {re:.3f}"
            )
        fitted[kind] = fit_reranker(
            np.concatenate([it["X"] for it in items + extra]),
            np.concatenate([it["y"] for it in items + extra]),
            cols,
            args.l2,
        )
        m = fitted[kind]
        print("  fitted on all grasps, weights per standard deviation:")
        print(
            "   " + ", ".join(f"{f} {wt:+.2f}" for f, wt in zip(m.features, m.weights, strict=True))
        )
    if args.out:
        held = {
            f"{r['model']}/{r['sampler']}": {
                k: r[k] for k in ("shipped", "reranked", "gain", "gain_ci")
            }
            for r in report["rows"]
            if r["view"] == "all"
        }
        Reranker(
            fitted["camera"],  # type: ignore[arg-type]
            fitted["no_camera"],  # type: ignore[arg-type]
            {
                "pool": [str(p) for p in args.pool],
                **({"extra": [str(p) for p in args.extra]} if args.extra else {}),
                "pool_samplers": names,
                "grasps": int(sum(len(it["y"]) for it in items)),
                "objects": len(objects),
                "l2": args.l2,
                "top": args.top,
                "held_out_objects": held,
                "command": "python experiments/grasp_quality/reranker.py " + " ".join(sys.argv[1:]),
            },
        ).save(args.out)
        print(f"\nwrote {args.out}")
    if args.card:
        args.card.write_text(card(report, fitted, names, len(objects), items, args))
        print(f"wrote {args.card}")
    if args.json:
        for r in report["rows"]:
            r.pop("per_target", None)
        args.json.write_text(json.dumps(report, indent=1) + "\n")


if __name__ == "__main__":
    main()
