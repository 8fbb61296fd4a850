"""The physics sanity suite under one preset with field overrides (a calibration variant).

    python experiments/sim_calibration/suite_variant.py NAME PRESET [FIELD=VALUE ...] [--fast]

Runs :func:`cgs.sim.suite.run_suite` on every case (or the fast subset with ``--fast``) under
``conf/sim/PRESET.yaml`` with the overrides (values parsed as YAML: ``pad_penetration=0.002``),
prints the failed cases and appends one row to ``suite_variants.csv`` (name, preset, overrides,
passed, cases, unstable, the failed cases and their outcomes).
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

from cgs.sim.config import load_sim_config, parse_overrides
from cgs.sim.suite import physics_cases, run_suite

HERE = Path(__file__).resolve().parent


def main() -> None:
    args = [a for a in sys.argv[1:] if a != "--fast"]
    fast = "--fast" in sys.argv[1:]
    if len(args) < 2:
        raise SystemExit(__doc__)
    name, preset, pairs = args[0], args[1], args[2:]
    overrides = parse_overrides(pairs)
    cfg = load_sim_config(preset, **overrides)
    rows = run_suite(physics_cases(fast=fast), cfg, progress=True)
    failed = [f"{r['case']}:{r['outcome']}" for r in rows if not r["passed"]]
    row = {
        "name": name,
        "preset": preset,
        "overrides": " ".join(pairs),
        "fast": fast,
        "passed": sum(r["passed"] for r in rows),
        "cases": len(rows),
        "unstable": sum(r["outcome"] == "unstable" for r in rows),
        "failed": " ".join(failed),
    }
    print(row)
    out = HERE / "suite_variants.csv"
    new = not out.exists()
    with out.open("a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(row))
        if new:
            w.writeheader()
        w.writerow(row)


if __name__ == "__main__":
    main()
