"""A shorter CoACD search: does it change the shake test's verdicts more than CoACD's own seed does?

Half of a procedural store's labelling time is CoACD (``store_profile.txt``), and a shorter tree
search halves CoACD's time on the mug (``coacd_search.txt``). Its hulls are other hulls, so some
verdicts change; the question is whether they change more than they do between two seeds of the
shipped search, which is the noise the store already carries. For objects of the default training
store's recipe (``conf/train_store/procedural650.yaml``: master seed 100), this decomposes each
object three ways (fresh, no cache):

- ``shipped``: :data:`cgs.sim.objects.COACD_DEFAULTS` (seed 0), as the stores are labelled;
- ``seed1``: the same options with CoACD's seed 1;
- ``short``: seed 0 with ``--short`` (default ``mcts_iterations=50 mcts_nodes=10``);

times each decomposition in CPU seconds (the child process that runs CoACD, through
``resource.getrusage(RUSAGE_CHILDREN)``), measures each fit (:func:`cgs.sim.objects.surface_fit`,
95th percentiles outside / missing, mm) and shake-tests the same ``--grasps`` antipodal candidates
(the store's sampler) on all three (``paper`` preset, one worker, CPU seconds).

    python experiments/sim_bench/coacd_agreement.py --objects 0-30 > experiments/sim_bench/coacd_agreement.txt

One JSON line per object, then the totals.
"""

from __future__ import annotations

import argparse
import json
import resource
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from cgs.data.config import GraspConfig
from cgs.data.grasps import _sim_object, sample_antipodal_grasps
from cgs.data.objects.procedural.build import ProceduralObjectSet
from cgs.sim import evaluate_grasps, load_sim_config
from cgs.sim.objects import surface_fit

RECIPE = Path(__file__).resolve().parents[2] / "src/cgs/conf/train_store/procedural650.yaml"


def _indices(spec: str) -> list[int]:
    out: list[int] = []
    for part in spec.split(","):
        lo, _, hi = part.partition("-")
        out += list(range(int(lo), int(hi) + 1)) if hi else [int(lo)]
    return out


def _options(spec: str) -> dict[str, int | float]:
    opts: dict[str, int | float] = {}
    for kv in spec.split():
        k, _, v = kv.partition("=")
        opts[k] = float(v) if "." in v else int(v)
    return opts


def _child_cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--objects", default="0-30", help="indices, e.g. 0-30 or 3,14,48")
    ap.add_argument("--grasps", type=int, default=150)
    ap.add_argument("--short", default="mcts_iterations=50 mcts_nodes=10")
    args = ap.parse_args()
    recipe = yaml.safe_load(RECIPE.read_text())["objects"]
    idx = _indices(args.objects)
    objects = ProceduralObjectSet(max(idx) + 1, seed=recipe["seed"], families=recipe["families"])
    sim = load_sim_config("paper")
    variants = {"shipped": {}, "seed1": {"seed": 1}, "short": _options(args.short)}
    total = {v: {"coacd_cpu_s": 0.0, "trial_cpu_s": 0.0} for v in variants}
    same = {"seed1": 0, "short": 0}
    held = dict.fromkeys(variants, 0)
    n = 0
    for i in idx:
        a = objects.load(i)
        cand = sample_antipodal_grasps(
            a.mesh, GraspConfig(num_candidates=args.grasps), np.random.default_rng(i)
        )
        if len(cand) < 10:
            print(json.dumps({"obj": a.name, "skipped": f"{len(cand)} candidates"}), flush=True)
            continue
        row: dict[str, object] = {"obj": a.name, "faces": len(a.mesh.faces), "grasps": len(cand)}
        verdicts = {}
        for name, opts in variants.items():
            with tempfile.TemporaryDirectory() as cache:  # decompose afresh
                c0 = _child_cpu_s()
                o = _sim_object(a, Path(cache), **opts)
                coacd_s = _child_cpu_s() - c0
            t = time.process_time()
            r = evaluate_grasps(o, cand, sim, seed=0, workers=1, progress=False)
            trial_s = time.process_time() - t
            out, miss = surface_fit(a.mesh, o.parts)
            verdicts[name] = np.asarray(r.success, bool)
            total[name]["coacd_cpu_s"] += coacd_s
            total[name]["trial_cpu_s"] += trial_s
            held[name] += int(verdicts[name].sum())
            row[name] = {
                "hulls": len(o.parts),
                "coacd_cpu_s": round(coacd_s, 2),
                "trial_cpu_s": round(trial_s, 2),
                "fit_mm": [round(out * 1e3, 2), round(miss * 1e3, 2)],
                "held": round(float(verdicts[name].mean()), 3),
            }
        for name in same:
            k = int((verdicts[name] == verdicts["shipped"]).sum())
            same[name] += k
            row[f"same_{name}"] = round(k / len(cand), 3)
        n += len(cand)
        print(json.dumps(row), flush=True)
    summary = {
        "grasps": n,
        "same_verdict_seed1": round(same["seed1"] / max(n, 1), 4),
        "same_verdict_short": round(same["short"] / max(n, 1), 4),
        "held": {v: round(held[v] / max(n, 1), 4) for v in variants},
        "cpu_s": {v: {k: round(x, 1) for k, x in t.items()} for v, t in total.items()},
        "short": args.short,
    }
    print(json.dumps({"summary": summary}), flush=True)


if __name__ == "__main__":
    main()
