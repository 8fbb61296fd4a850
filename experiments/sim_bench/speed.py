"""Labelling cost of the shake test before and after a change of ``cgs.sim.episode``: grasps per
CPU second, MuJoCo steps per trial, and whether every verdict and figure is the same.

    python experiments/sim_bench/speed.py [--before COMMIT] [--grasps N] [--preset NAME]
        [--acronym DIR] [--block B] [--out experiments/sim_bench/speed.txt]

Runs the grasps of ``make bench-sim`` (``--grasps`` side grasps on the box, ``--grasps`` random
ACRONYM grasps on the mug) through :func:`cgs.sim.episode.run_trial` of this tree and through
``run_trial`` of ``src/cgs/sim/episode.py`` at ``--before`` (read with ``git show``; the rest of
the package is this tree's, so only the trial loop differs), in one process, on one compiled
scene per object. The two paths alternate in blocks of ``--block`` grasps so that both see the
same machine load; each block is timed with ``time.process_time`` (CPU seconds of this process,
not wall time). Prints a table and writes it to ``--out``: per object and path the CPU seconds,
grasps per CPU second, mean steps per trial and the outcome counts, then how many grasps have
the same outcome and how many have every figure bit-identical.
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from cgs.geometry import get_gripper
from cgs.sim import Outcome, load_sim_config
from cgs.sim.config import SimConfig
from cgs.sim.episode import TrialFigures, run_trial
from cgs.sim.model import SceneModel, build_model
from cgs.sim.scenes import box_object, box_side_grasps
from cgs.simbench import bench_mug

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
DATA = ROOT / ".." / "shared" / "data" / "acronym"
BEFORE = "b6894576174163c7e935b2e2e61468137cc51d26"
"""The last commit with the per-check numpy trial loop (``run_trial`` before the views)."""

Trial = Callable[[SceneModel, np.ndarray, SimConfig], TrialFigures]


def trial_at(commit: str) -> Trial:
    """``run_trial`` of ``src/cgs/sim/episode.py`` at ``commit``, imported from a temporary file."""
    src = subprocess.run(
        ["git", "show", f"{commit}:src/cgs/sim/episode.py"],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    path = Path(tempfile.mkdtemp()) / "episode_before.py"
    path.write_text(src)
    spec = importlib.util.spec_from_file_location("episode_before", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules["episode_before"] = mod
    spec.loader.exec_module(mod)
    return mod.run_trial


def same(a: TrialFigures, b: TrialFigures) -> bool:
    """Every figure bit-identical (NaN equal to NaN)."""
    if a.keys() != b.keys():
        return False
    return all(
        (math.isnan(x) and math.isnan(y)) or x == y
        for x, y in ((float(a[k]), float(b[k])) for k in a)
    )


def compare(
    sm: SceneModel, grasps: np.ndarray, cfg: SimConfig, paths: dict[str, Trial], block: int
) -> tuple[dict[str, float], dict[str, list[TrialFigures]]]:
    """CPU seconds and per-grasp figures of each path, the paths alternating per block."""
    cpu = dict.fromkeys(paths, 0.0)
    rows: dict[str, list[TrialFigures]] = {k: [] for k in paths}
    for s in range(0, len(grasps), block):
        for name, trial in paths.items():
            t = time.process_time()
            rows[name].extend(trial(sm, T, cfg) for T in grasps[s : s + block])
            cpu[name] += time.process_time() - t
    return cpu, rows


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--before", default=BEFORE)
    ap.add_argument("--grasps", type=int, default=400)
    ap.add_argument("--preset", default="paper")
    ap.add_argument("--acronym", default=str(DATA))
    ap.add_argument("--block", type=int, default=25)
    ap.add_argument("--out", default=str(HERE / "speed.txt"))
    args = ap.parse_args()
    cfg = load_sim_config(args.preset)
    paths = {f"before ({args.before[:7]})": trial_at(args.before), "after": run_trial}
    cases = [("box", box_object(), box_side_grasps(args.grasps, seed=0))]
    m = bench_mug(Path(args.acronym), args.grasps)
    if m is not None:
        cases.append(("mug", *m))
    lines = [
        f"preset {args.preset}, {args.grasps} grasps per object, one process, CPU seconds "
        f"(time.process_time), paths alternating in blocks of {args.block}",
        "",
        f"| object | path | CPU s | grasps/CPU-s | steps/trial | "
        f"{' | '.join(o.name.lower() for o in Outcome)} |",
        "|---|---|---|---|---|" + "---|" * len(Outcome),
    ]
    tail = []
    for label, obj, grasps in cases:
        sm = build_model(obj, cfg, get_gripper("panda"))
        cpu, rows = compare(sm, grasps, cfg, paths, args.block)
        rates = {}
        for name in paths:
            oc = np.array([int(r["outcome"]) for r in rows[name]])
            steps = np.array([float(r["steps"]) for r in rows[name]])
            rates[name] = len(grasps) / cpu[name]
            counts = " | ".join(str(int(np.sum(oc == o))) for o in Outcome)
            lines.append(
                f"| {label} | {name} | {cpu[name]:.1f} | {rates[name]:.1f} | "
                f"{steps.mean():.0f} | {counts} |"
            )
        a, b = rows.values()
        n_out = sum(int(x["outcome"]) == int(y["outcome"]) for x, y in zip(a, b, strict=True))
        n_all = sum(same(x, y) for x, y in zip(a, b, strict=True))
        r = list(rates.values())
        tail.append(
            f"{label}: {r[1] / r[0]:.2f}x grasps per CPU second; same outcome on {n_out} of "
            f"{len(grasps)} grasps, every figure bit-identical on {n_all} of {len(grasps)}"
        )
    text = "\n".join([*lines, "", *tail]) + "\n"
    print(text, end="")
    Path(args.out).write_text(text)


if __name__ == "__main__":
    main()
