"""The physics suite under both presets through the trial loop of this tree and through the one
of ``--before``: every case's outcome, ``max_disp_shaking_m`` and ``width_m`` compared.

    python experiments/sim_bench/suite_same.py [--before COMMIT] [--out experiments/sim_bench/suite_same.txt]

``run_trial`` of ``--before`` is read with ``git show`` (:func:`speed.trial_at`) and put in place
of :func:`cgs.sim.evaluate.run_trial` for the second pass; everything else is this tree's.
Prints one line per preset and path (passed cases, CPU seconds) and the differing cases, and
writes the same to ``--out``.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

from speed import BEFORE, HERE, trial_at

import cgs.sim.evaluate as ev
from cgs.sim import list_presets, load_sim_config
from cgs.sim.suite import physics_cases, run_suite

FIELDS = ("outcome", "max_disp_shaking_m", "width_m")


def _same(a: object, b: object) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--before", default=BEFORE)
    ap.add_argument("--out", default=str(HERE / "suite_same.txt"))
    args = ap.parse_args()
    cases = physics_cases()
    paths = {"after": ev.run_trial, f"before ({args.before[:7]})": trial_at(args.before)}
    lines = []
    for preset in list_presets():
        cfg = load_sim_config(preset)
        rows = {}
        for name, trial in paths.items():
            ev.run_trial = trial
            t = time.process_time()
            rows[name] = run_suite(cases, cfg)
            cpu = time.process_time() - t
            ok = sum(r["passed"] for r in rows[name])
            lines.append(f"{preset:8s} {name:18s} {ok}/{len(cases)} passed, {cpu:.1f} CPU s")
        a, b = rows.values()
        diff = [
            x["case"]
            for x, y in zip(a, b, strict=True)
            if not all(_same(x[k], y[k]) for k in FIELDS)
        ]
        lines.append(
            f"{preset:8s} {len(cases) - len(diff)}/{len(cases)} cases with the same outcome, "
            f"max_disp_shaking_m and width_m (bit for bit); differing: {diff or 'none'}"
        )
    ev.run_trial = paths["after"]
    text = "\n".join(lines) + "\n"
    print(text, end="")
    Path(args.out).write_text(text)


if __name__ == "__main__":
    main()
