"""Top-10 success of each sampler's ranked grasps (``cgs.data.onpolicy --ranked``), paired by area.

``python experiments/training/round10_ranked.py runs/r10/ranked_val [MORE ...] [--pair CANDIDATE
REFERENCE] > experiments/training/round10/ranked_val.txt``: per sampler of the folder (of several
folders of the same samplers, their areas pooled), the outcome shares of its labelled grasps and
the mean over areas of the success of its best 10 on each area (the grasps the benchmark
executes), and each later sampler's difference from the first (or each ``--pair``'s) on the same
areas with a 95 % bootstrap interval over the areas (2000 resamples, seed 0).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from cgs.sim import Outcome


def _load(folder: Path) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Sampler names, (samplers, outcomes) counts and (samplers, areas) top-10 success."""
    z = np.load(folder / "onpolicy.npz")
    obj, ex, s, out, ok = z["object"], z["example"], z["sampler"], z["outcome"], z["success"]
    names = [
        Path(str(n)).parent.parent.name if str(n).endswith(".ckpt") else str(n)
        for n in z["samplers"]
    ]
    areas = np.unique(ex)
    print(f"{folder}: {len(ok)} grasps on {len(areas)} areas of {len(np.unique(obj))} objects")
    counts = np.zeros((len(names), len(Outcome)))
    top = np.full((len(names), len(areas)), np.nan)
    for k in range(len(names)):
        m = s == k
        counts[k] = np.bincount(out[m], minlength=len(Outcome))
        for j, e in enumerate(areas):
            idx = np.flatnonzero(m & (ex == e))[:10]
            if len(idx):
                top[k, j] = ok[idx].mean()
    return names, counts, top


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="*", default=["runs/r10/ranked_val"])
    ap.add_argument(
        "--pair",
        nargs=2,
        action="append",
        metavar=("CANDIDATE", "REFERENCE"),
        help="sampler names to pair (repeatable); default: every sampler against the first",
    )
    args = ap.parse_args()
    folders = [Path(f) for f in args.folders]
    loaded = [_load(f) for f in folders]
    names = loaded[0][0]
    if any(n != names for n, _, _ in loaded):
        raise SystemExit(f"the folders' samplers differ: {[n for n, _, _ in loaded]}")
    counts = sum(c for _, c, _ in loaded)
    top = np.concatenate([t for _, _, t in loaded], axis=1)
    print("sampler   grasps  held   dropped  initial collision  empty  best 10 per area")
    for k, name in enumerate(names):
        c = counts[k] / max(counts[k].sum(), 1)
        print(
            f"{name:<9} {int(counts[k].sum()):6d}  {c[Outcome.SUCCESS]:.1%}  "
            f"{c[Outcome.DROPPED]:6.1%}  {c[Outcome.INITIAL_COLLISION]:16.1%}  "
            f"{c[Outcome.EMPTY]:5.1%}  {np.nanmean(top[k]):.1%} "
            f"({int(np.isfinite(top[k]).sum())} areas)"
        )
    pairs = [(names.index(a), names.index(b)) for a, b in args.pair or []] or [
        (k, 0) for k in range(1, len(names))
    ]
    rng = np.random.default_rng(0)
    for k, ref in pairs:
        both = np.isfinite(top[ref]) & np.isfinite(top[k])
        d = top[k, both] - top[ref, both]
        boot = [d[rng.integers(0, len(d), len(d))].mean() for _ in range(2000)]
        lo, hi = np.percentile(boot, [2.5, 97.5])
        print(
            f"{names[k]} - {names[ref]}: {100 * d.mean():+.1f} points [{100 * lo:+.1f}, "
            f"{100 * hi:+.1f}] on {int(both.sum())} areas"
        )


if __name__ == "__main__":
    main()
