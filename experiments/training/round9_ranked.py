"""What became of the ranked grasps of ``round9.sh`` (``cgs.data.onpolicy --ranked 100 1000``).

``python experiments/training/round9_ranked.py [runs/r9/ranked] > experiments/training/round9/ranked.txt``:
per budget and sampler, the outcome shares of the labelled grasps (the 24 best-ranked on each
area) and the mean success of each area's best 10 (the grasps the benchmark would execute).
Each object's first labelled area ran at budget 100, its second at 1000.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from cgs.sim import Outcome


def main() -> None:
    folder = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/r9/ranked")
    z = np.load(folder / "onpolicy.npz")
    obj, ex, s, out, ok = z["object"], z["example"], z["sampler"], z["outcome"], z["success"]
    budget = np.zeros(len(obj), int)
    for o in np.unique(obj):
        i = obj == o
        for k, e in enumerate(dict.fromkeys(ex[i].tolist())):  # in labelling order
            budget[i & (ex == e)] = (100, 1000)[k % 2]
    print(f"{folder}: {len(ok)} grasps of {len(np.unique(obj))} objects, {ok.mean():.1%} held")
    print("budget  sampler    grasps  held  dropped  initial collision  empty  best 10 per area")
    for b in (100, 1000):
        for k, name in enumerate(z["samplers"]):
            m = (budget == b) & (s == k)
            c = np.bincount(out[m], minlength=len(Outcome)) / m.sum()
            top10 = [ok[np.flatnonzero(m & (ex == e))[:10]].mean() for e in np.unique(ex[m])]
            print(
                f"{b:6d}  {name:<9} {m.sum():7d}  {c[Outcome.SUCCESS]:.1%}  "
                f"{c[Outcome.DROPPED]:6.1%}  {c[Outcome.INITIAL_COLLISION]:16.1%}  "
                f"{c[Outcome.EMPTY]:5.1%}  {np.mean(top10):.1%} ({len(top10)} areas)"
            )


if __name__ == "__main__":
    main()
