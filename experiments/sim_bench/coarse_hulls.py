"""Fewer convex hulls for procedural objects: do they fit, and do the shake test's verdicts hold?

Labelling a procedural store spends about a third of its time in CoACD and most of the rest in
trials whose contacts are between the fingers and up to 24 hulls. A coarser decomposition would
cut both, if its hulls still fit the mesh and the verdicts stay the same. For objects
``--start`` to ``--start + --count`` of the default training store's recipe (master seed 100,
all families in turn), this decomposes each with the shipped options
(:data:`cgs.sim.objects.COACD_DEFAULTS`) and with coarser ones (``--threshold``,
``--max-hulls``, ``--resolution``), measures both fits (:func:`cgs.sim.objects.surface_fit`:
95th percentiles of the hulls' distance outside the mesh and of the mesh missing from the hulls),
and shake-tests the same 150 antipodal candidates on both.

    python experiments/sim_bench/coarse_hulls.py [--start 0] [--count 4] [--threshold 0.1]
        [--max-hulls 8] [--resolution 500] > experiments/sim_bench/coarse_hulls.txt
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from cgs.data.config import GraspConfig
from cgs.data.grasps import _sim_object, sample_antipodal_grasps
from cgs.data.objects.registry import make_object_set
from cgs.sim import evaluate_grasps, load_sim_config
from cgs.sim.objects import FIT_TOLERANCE_M, surface_fit


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--start", type=int, default=0)
    ap.add_argument("--count", type=int, default=4)
    ap.add_argument("--threshold", type=float, default=0.1)
    ap.add_argument("--max-hulls", type=int, default=8)
    ap.add_argument("--resolution", type=int, default=500)
    ap.add_argument("--grasps", type=int, default=150)
    args = ap.parse_args()
    coarse = {
        "threshold": args.threshold,
        "max_convex_hull": args.max_hulls,
        "resolution": args.resolution,
    }
    objects = make_object_set(
        {"kind": "procedural", "count": args.start + args.count, "seed": 100, "families": []}
    )
    sim = load_sim_config("paper")
    print(f"coarse options {coarse}; fit tolerance {FIT_TOLERANCE_M * 1e3:.1f} mm")
    print(
        "object                   hulls     fit out,miss mm (shipped / coarse)   "
        "held (shipped / coarse)   same verdict"
    )
    agree = total = 0
    seconds = {"coacd": [0.0, 0.0], "trials": [0.0, 0.0]}
    for i in range(args.start, args.start + args.count):
        a = objects.load(i)
        cand = sample_antipodal_grasps(
            a.mesh, GraspConfig(num_candidates=args.grasps), np.random.default_rng(i)
        )
        if not len(cand):
            print(f"{a.name:24s} no candidates")
            continue
        sims, results = [], []
        for k, opts in enumerate(({}, coarse)):
            with tempfile.TemporaryDirectory() as cache:  # decompose afresh, timed
                t = time.perf_counter()
                o = _sim_object(a, Path(cache), **opts)
                seconds["coacd"][k] += time.perf_counter() - t
            t = time.perf_counter()
            r = evaluate_grasps(o, cand, sim, seed=0, workers=1, progress=False)
            seconds["trials"][k] += time.perf_counter() - t
            sims.append((o, surface_fit(a.mesh, o.parts)))
            results.append(np.asarray(r.success, bool))
        same = results[0] == results[1]
        agree += int(same.sum())
        total += len(same)
        (o1, f1), (o2, f2) = sims
        print(
            f"{a.name:24s} {len(o1.parts):2d} / {len(o2.parts):2d}   "
            f"{f1[0] * 1e3:4.1f},{f1[1] * 1e3:4.1f} / {f2[0] * 1e3:4.1f},{f2[1] * 1e3:4.1f}   "
            f"{results[0].mean():.2f} / {results[1].mean():.2f}   {same.mean():.3f}",
            flush=True,
        )
    print(
        f"same verdict on {agree} of {total} grasps ({100 * agree / max(total, 1):.1f} %); "
        f"CoACD {seconds['coacd'][0]:.0f} -> {seconds['coacd'][1]:.0f} s, "
        f"trials {seconds['trials'][0]:.0f} -> {seconds['trials'][1]:.0f} s"
    )


if __name__ == "__main__":
    main()
