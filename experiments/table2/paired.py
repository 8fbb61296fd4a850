"""Paired difference of two Table II jobs on the same target areas.

    python experiments/table2/paired.py RUN_A RUN_B [--resamples 10000] [--seed 0]

RUN_A and RUN_B are job folders of ``cgs.benchmark`` (each holds ``per_target.csv``), e.g.
``experiments/table2/runs/vcgs_constrained_budget100``. Both must have run on the same
benchmark set. Prints, for the success rate (held / executed, pooled over the targets as
``metrics.json`` does) and the kept ratio, A, B, A - B and a 95 % percentile interval of A - B
from a bootstrap that resamples targets (the same targets for both jobs, so that the objects
and areas both samplers faced are paired), and the share of resamples where A - B <= 0; then
both jobs' kept ratio and success rate per area-size bin (the target area's share of the cloud).
Targets are paired by their area key (``object/view/area`` in ``per_target.csv``), which names
the same area in a rebuild of the set that numbers the store otherwise, and by store index
where a job has no such column (jobs written before it).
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


Row = tuple[int, list[float], str, str]
"""A target's store index, its :data:`COLUMNS` counts, its area-size bin and its area key."""


def _load(run: Path) -> dict[int, Row]:
    """Per target (by store index): its :class:`Row`; the area key (``object/view/area``) is
    empty in jobs written before the column."""
    path = run / "per_target.csv"
    if not path.is_file():
        raise SystemExit(f"{run}: expected a benchmark job folder with per_target.csv, found none")
    with path.open() as f:
        rows = [
            (
                int(r["target"]),
                [float(r.get(c) or 0) for c in COLUMNS],
                r["share_bin"],
                r.get("area") or "",
            )
            for r in csv.DictReader(f)
        ]
    return {r[0]: r for r in rows}


def _by_area(rows: dict[int, Row]) -> dict[str, Row] | None:
    """The same rows keyed by area, which names an area in any rebuild of the set where the
    store index does not; None where a row has no area key."""
    if not rows or not all(r[3] for r in rows.values()):
        return None
    return {r[3]: r for r in rows.values()}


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
    a_rows, b_rows = _load(args.run_a), _load(args.run_b)
    a_area, b_area = _by_area(a_rows), _by_area(b_rows)
    # Pair by area where both jobs name their areas (a rebuild of the set may number them
    # otherwise), else by store index; either way in the order of A's store indices.
    a, b = (a_area, b_area) if a_area is not None and b_area is not None else (a_rows, b_rows)
    if set(a) != set(b):
        raise SystemExit(
            f"the two jobs ran on different targets ({len(a)} and {len(b)}, "
            f"{len(set(a) ^ set(b))} not shared): expected the same benchmark set"
        )
    keys = sorted(a, key=lambda k: a[k][0])
    A = np.array([a[k][1] for k in keys])
    B = np.array([b[k][1] for k in keys])
    bins = np.array([a[k][2] for k in keys])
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
