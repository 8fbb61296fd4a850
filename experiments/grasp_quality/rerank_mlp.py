"""The re-ranker's logistic model against a small MLP on the same features, objects held out.

Loads the tuning pools as ``reranker.py`` does (scores from ``--evaluator``, the
:func:`cgs.sampling.rerank.grasp_features` of every grasp, cached in ``--cache``), splits the
31 objects into the same 5 folds, and for each model ranks every held-out target's best 20 of
the shipped ranking (colliding grasps last) by the model's logit. Prints the top-10 success
per sampler, its paired gain over the ranking before the re-ranker and over the logistic model.

    python experiments/grasp_quality/rerank_mlp.py --hidden 16 --weight-decay 1e-4 \
        > experiments/grasp_quality/rerank_mlp.txt
"""

from __future__ import annotations

import argparse
import pickle
from pathlib import Path

import numpy as np
import torch
from rank import load
from reranker import executed, paired, rescore, summary

from cgs.sampling.api import SHIPPED_OCCLUSION
from cgs.sampling.rerank import FEATURES, fit_reranker, grasp_features
from cgs.sim.episode import Outcome

POOLS = ("experiments/grasp_quality/pool_tune", "experiments/grasp_quality/pool_tune_cam")


def items_of(cache: Path, evaluator: Path) -> list[dict]:
    if cache.is_file():
        return pickle.loads(cache.read_bytes())
    items = [it for p in POOLS for it in load(Path(p))]
    rescore(items, evaluator)
    w = SHIPPED_OCCLUSION["weight"]
    for it in items:
        collides = it["cloud"] | it["plane"]
        it["X"] = grasp_features(it["pose"], it["score"], it["points"], collides, np.zeros(3))
        it["y"] = it["outcome"] == Outcome.SUCCESS
        it["base"] = it["score"] - w * it["X"][:, FEATURES.index("occluded_5cm")]
        del it["points"]
    cache.parent.mkdir(parents=True, exist_ok=True)
    cache.write_bytes(pickle.dumps(items))
    return items


def fit_mlp(x: np.ndarray, y: np.ndarray, hidden: int, wd: float, epochs: int):
    """A one-hidden-layer tanh MLP on standardised features (Adam, batches of 4096, seeded)."""
    torch.manual_seed(0)
    mean, scale = x.mean(0), x.std(0)
    scale[scale < 1e-6] = 1.0
    xt = torch.tensor((x - mean) / scale, dtype=torch.float32)
    yt = torch.tensor(y, dtype=torch.float32)
    net = torch.nn.Sequential(
        torch.nn.Linear(x.shape[1], hidden), torch.nn.Tanh(), torch.nn.Linear(hidden, 1)
    )
    opt = torch.optim.Adam(net.parameters(), lr=1e-2, weight_decay=wd)
    for _ in range(epochs):
        perm = torch.randperm(len(xt))
        for b in range(0, len(xt), 4096):
            i = perm[b : b + 4096]
            loss = torch.nn.functional.binary_cross_entropy_with_logits(net(xt[i])[:, 0], yt[i])
            opt.zero_grad()
            loss.backward()
            opt.step()

    def logits(z: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            t = torch.tensor((z - mean) / scale, dtype=torch.float32)
            return net(t)[:, 0].double().numpy()

    return logits


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hidden", type=int, default=16)
    ap.add_argument("--weight-decay", type=float, default=1e-4)
    ap.add_argument("--epochs", type=int, default=30)
    ap.add_argument("--top", type=int, default=20)
    ap.add_argument("--evaluator", type=Path, default=Path("src/cgs/pretrained/evaluator.ckpt"))
    ap.add_argument("--cache", type=Path, default=Path("runs/rerank_mlp/pool_items.pkl"))
    args = ap.parse_args()
    items = items_of(args.cache, args.evaluator)
    objects = np.array(sorted({it["object"] for it in items}))
    folds = np.array_split(np.random.default_rng(0).permutation(objects), 5)
    new: dict[str, dict[int, np.ndarray]] = {"logistic": {}, "mlp": {}}
    for fold in folds:
        train = [it for it in items if it["object"] not in fold]
        x = np.concatenate([it["X"] for it in train])
        y = np.concatenate([it["y"] for it in train])
        models = {
            "logistic": fit_reranker(x, y, FEATURES, 1e-3).logits,
            "mlp": fit_mlp(x, y, args.hidden, args.weight_decay, args.epochs),
        }
        for i, it in enumerate(items):
            if it["object"] in fold:
                for name, f in models.items():
                    new[name][i] = executed(it, f(it["X"]), it["base"], args.top)
    print(
        f"{len(objects)} objects, 5 folds; the best {args.top} re-ordered; MLP {args.hidden} "
        f"tanh units, weight decay {args.weight_decay}, {args.epochs} epochs"
    )
    for s, sampler in enumerate(("vcgs", "graspnet")):
        idx = [i for i, it in enumerate(items) if it["sampler"] == s]
        before = summary(
            [executed(items[i], items[i]["base"], items[i]["base"], args.top) for i in idx]
        )
        got = {k: summary([v[i] for i in idx]) for k, v in new.items()}
        print(f"\n{sampler}: ranking before the re-ranker {100 * before['success']:.1f} %")
        for name, r in got.items():
            g, lo, hi = paired(r["per_target"], before["per_target"], np.random.default_rng(1))
            print(
                f"  {name:<9} {100 * r['success']:.1f} %  gain {100 * g:+.1f} [{100 * lo:+.1f}, "
                f"{100 * hi:+.1f}]  IC {100 * r['initial_collision']:.1f} %  empty {100 * r['empty']:.1f} %"
            )
        g, lo, hi = paired(
            got["mlp"]["per_target"], got["logistic"]["per_target"], np.random.default_rng(1)
        )
        print(f"  mlp - logistic {100 * g:+.1f} [{100 * lo:+.1f}, {100 * hi:+.1f}]")


if __name__ == "__main__":
    main()
