"""Objects short of 400 candidates: would more sampling rounds find them?

70 of the 539 objects of ``procedural650-v2`` have fewer than the recipe's 400 collision-free
antipodal candidates after its 20 rounds (the Shapes at scale issue asks for 400 each). For the
objects of the default training recipe (``conf/train_store/procedural650.yaml``: master seed 100)
whose shipped label cache entry holds fewer than ``--below`` candidates, this samples again with
``grasps.max_rounds`` 20 (as shipped), and each of ``--rounds``, and prints the candidates found
and the CPU seconds spent (sampling only: ray casts and the collision test, no shake test).

    python experiments/data/candidate_rounds.py [--below 400] [--rounds 100 400] [--limit 20]
        > experiments/data/candidate_rounds.txt
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

import numpy as np
import yaml

from cgs.data.config import GraspConfig
from cgs.data.grasps import sample_antipodal_grasps
from cgs.data.objects.procedural.build import ProceduralObjectSet

REPO = Path(__file__).resolve().parents[2]
RECIPE = REPO / "src/cgs/conf/train_store/procedural650.yaml"
LABELS = REPO / "src/cgs/data/labels/procedural-seed100-v1.npz"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--below", type=int, default=400)
    ap.add_argument("--rounds", type=int, nargs="+", default=[100, 400])
    ap.add_argument("--limit", type=int, default=20, help="objects at most, evenly spaced")
    args = ap.parse_args()
    recipe = yaml.safe_load(RECIPE.read_text())
    z = np.load(LABELS)
    names = [str(n) for n in z["names"]]
    objects = ProceduralObjectSet(
        len(names), seed=recipe["objects"]["seed"], families=recipe["objects"]["families"]
    )
    row = {n: k for k, n in enumerate(objects.names())}  # the cache is in name order
    short = sorted(row[n] for n, c in zip(names, z["n_cand"], strict=True) if 0 < c < args.below)
    if len(short) > args.limit:
        short = [short[int(k)] for k in np.linspace(0, len(short) - 1, args.limit)]
    base = GraspConfig(**recipe["grasps"])
    seed = int(recipe.get("seed", 0))  # the store's master seed (conf/generate.yaml: 0)
    variants = [base.max_rounds, *args.rounds]
    print(f"{len(short)} objects with 1..{args.below - 1} cached candidates; rounds {variants}")
    print(
        "object                   cache       "
        + "  ".join(f"{r:>4d} rounds (cpu s)" for r in variants)
    )
    totals = np.zeros((len(variants), 2))
    for i in short:
        a = objects.load(i)
        cells = [f"{int(z['n_cand'][names.index(a.name)]):4d} cached  "]
        for k, r in enumerate(variants):
            cfg = dataclasses.replace(base, max_rounds=r)
            # The pipeline's draws for this object (cgs.data.pipeline.process_object).
            rng = np.random.default_rng(np.random.SeedSequence([seed, i]))
            surface = np.asarray(a.mesh.sample(cfg.collision_points, seed=int(rng.integers(2**31))))
            t = time.process_time()
            n = len(sample_antipodal_grasps(a.mesh, cfg, rng, "panda", surface))
            dt = time.process_time() - t
            totals[k] += (n, dt)
            cells.append(f"{n:4d} ({dt:6.1f})      ")
        print(f"{a.name:24s} " + "  ".join(cells), flush=True)
    print(
        "mean                                 "
        + "  ".join(f"{c / len(short):6.1f} ({s / len(short):6.1f})    " for c, s in totals)
    )


if __name__ == "__main__":
    main()
