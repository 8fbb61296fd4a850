"""Paired difference of two Table II jobs on the same target areas.

    python experiments/table2/paired.py RUN_A RUN_B [--resamples 10000] [--seed 0]

RUN_A and RUN_B are job folders of ``cgs.benchmark`` (each holds ``per_target.csv``), e.g.
``experiments/table2/runs/vcgs_constrained_budget100``. Both must have run on the same
benchmark set. Prints, for the success rate (held / executed, pooled over the targets as
``metrics.json`` does) and the kept ratio, A, B, A - B and a 95 % percentile interval of A - B
from a bootstrap that resamples targets (the same targets for both jobs, so that the objects
and areas both samplers faced are paired), and the share of resamples where A - B <= 0; then
both jobs' kept ratio and success rate per area-size bin (the target area's share of the cloud).
Where both jobs shake-tested a random 10 of the kept grasps (``benchmark.random_k``), their
success is compared the same way ("random-10 success").
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

COLUMNS = ("successes", "executed", "kept", "sampled", "successes_random", "executed_random")
"""The per-target counts compared (a job without a random 10 has none: 0)."""


def _load(run: Path) -> dict[int, tuple[list[float], str]]:
    """Per target: its :data:`COLUMNS` counts and its area-size bin."""
    path = run / "per_target.csv"
    if not path.is_file():
        raise SystemExit(f"{run}: expected a benchmark job folder with per_target.csv, found none")
    with path.open() as f:
        return {
            int(r["target"]): ([float(r.get(c) or 0) for c in COLUMNS], r["share_bin"])
            for r in csv.DictReader(f)
        }


def _rate(x: np.ndarray, num: int, den: int, sel: np.ndarray | slice = slice(None)) -> np.ndarray:
    """Pooled ratio of columns ``num`` / ``den`` over the targets ``sel`` (the last axis)."""
    return x[sel, num].sum(axis=-1) / np.maximum(x[sel, den].sum(axis=-1), 1.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_a", type=Path)
    ap.add_argument("run_b", type=Path)
    ap.add_argument("--resamples", type=int, default=10000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    a, b = _load(args.run_a), _load(args.run_b)
    if set(a) != set(b):
        raise SystemExit(
            f"the two jobs ran on different targets ({len(a)} and {len(b)}, "
            f"{len(set(a) ^ set(b))} not shared): expected the same benchmark set"
        )
    keys = sorted(a)
    A = np.array([a[k][0] for k in keys])
    B = np.array([b[k][0] for k in keys])
    bins = np.array([a[k][1] for k in keys])
    rng = np.random.default_rng(args.seed)
    idx = rng.integers(0, len(keys), size=(args.resamples, len(keys)))
    print(f"{args.run_a.name} (A) vs {args.run_b.name} (B), {len(keys)} paired targets")
    rows = [("success", 0, 1), ("kept", 2, 3)]
    if A[:, 5].sum() > 0 and B[:, 5].sum() > 0:  # both jobs shake-tested a random 10 too
        rows.append(("random-10 success", 4, 5))
    for name, num, den in rows:
        ra, rb = _rate(A, num, den), _rate(B, num, den)
        diff = ra - rb
        boot = _rate(A, num, den, idx) - _rate(B, num, den, idx)
        lo, hi = np.percentile(boot, [2.5, 97.5])
        print(
            f"  {name}: A {ra * 100:.1f} %, B {rb * 100:.1f} %, A - B {diff * 100:+.1f} "
            f"points [{lo * 100:+.1f}, {hi * 100:+.1f}], share of resamples with A - B <= 0: "
            f"{float((boot <= 0).mean()):.3f}"
        )
    order = ["<10%", "10-30%", "30-60%", ">=60%"]  # cgs.evaluation's share bins
    for name in sorted(set(bins), key=lambda s: order.index(s) if s in order else len(order)):
        sel = np.flatnonzero(bins == name)
        print(
            f"  area {name} ({len(sel)} targets): kept A {_rate(A, 2, 3, sel) * 100:.0f} %, "
            f"B {_rate(B, 2, 3, sel) * 100:.0f} %; success A {_rate(A, 0, 1, sel) * 100:.0f} %, "
            f"B {_rate(B, 0, 1, sel) * 100:.0f} %"
        )


if __name__ == "__main__":
    main()
