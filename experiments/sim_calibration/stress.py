"""Stress run of the shake test: random antipodal grasps over every builtin family at masses
10 g - 1 kg, and the ACRONYM mug, counted by outcome (UNSTABLE must be 0).

    python experiments/sim_calibration/stress.py [--total 20000] [--chunk 200] [--preset paper]
        [--out experiments/sim_calibration/stress] [--set FIELD=VALUE ...]

Works in chunks: chunk ``k`` is one object (family ``k mod 14`` or the mug every 15th chunk) at a
log-uniform mass, with ``--chunk`` antipodal grasps from ``cgs.data.grasps``; each finished chunk
is one JSON line in ``<out>/chunks.jsonl``, so an interrupted run resumes where it stopped (the
chunks are a function of their index, nothing else). ``<out>/summary.json`` holds the totals.
``--set`` overrides SimConfig fields of the preset (values parsed as YAML, e.g.
``--set "solref=[0.01, 1.5]"``); use a separate ``--out`` for each setting.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from cgs.data.config import GraspConfig
from cgs.data.grasps import _sim_object, sample_antipodal_grasps
from cgs.data.objects.acronym import load_acronym
from cgs.data.objects.builtin import FAMILIES, make_builtin
from cgs.sim import Outcome, SimObject, evaluate_grasps, load_sim_config
from cgs.sim.config import parse_overrides

HERE = Path(__file__).resolve().parent
DATA = HERE.parents[1] / ".." / "shared" / "data" / "acronym"


def chunk_object(k: int, mug: dict | None) -> tuple[str, SimObject, np.ndarray]:
    """(label, object, surface mesh) of chunk ``k``."""
    rng = np.random.default_rng([7, k])
    mass = float(np.exp(rng.uniform(np.log(0.01), np.log(1.0))))
    fams = sorted(FAMILIES)
    if mug is not None and k % 15 == 14:
        obj = SimObject.from_mesh(
            mug["mesh"], "acronym_mug", mass=mass, com=mug["com"], friction=1.0
        )
        return "acronym_mug", obj, mug["mesh"]
    fam = fams[k % len(fams)]
    asset = make_builtin(fam, np.random.SeedSequence([7, k]))
    asset.mass = mass
    asset.friction = float(rng.uniform(0.2, 1.0))
    return fam, _sim_object(asset, None), asset.mesh


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--total", type=int, default=20000)
    ap.add_argument("--chunk", type=int, default=200)
    ap.add_argument("--preset", default="paper")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=str(HERE / "stress"))
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE")
    args = ap.parse_args()
    overrides = parse_overrides(args.set)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    log = out / "chunks.jsonl"
    done = {}
    if log.is_file():
        for line in log.read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                done[r["chunk"]] = r
    h5s = sorted((DATA / "grasps").glob("*.h5")) if DATA.is_dir() else []
    mug = load_acronym(h5s[0], DATA / "meshes") if h5s else None
    cfg = load_sim_config(args.preset, **overrides)
    n_chunks = -(-args.total // args.chunk)
    bar = tqdm(
        total=n_chunks * args.chunk, initial=sum(r["n"] for r in done.values()), unit="grasp"
    )
    gcfg = GraspConfig(num_candidates=args.chunk)
    for k in range(n_chunks):
        if k in done:
            continue
        label, obj, mesh = chunk_object(k, mug)
        grasps = sample_antipodal_grasps(mesh, gcfg, np.random.default_rng([11, k]))
        t = time.perf_counter()
        res = evaluate_grasps(obj, grasps, cfg, seed=k, workers=args.workers, progress=False)
        row = {
            "chunk": k,
            "object": label,
            "mass": obj.mass,
            "friction": obj.friction,
            "n": len(res),
            "seconds": time.perf_counter() - t,
            **{o.name.lower(): int(np.sum(res.outcome == o)) for o in Outcome},
        }
        with log.open("a") as f:
            f.write(json.dumps(row) + "\n")
        done[k] = row
        bar.update(len(res))
        bar.set_postfix(unstable=sum(r["unstable"] for r in done.values()))
    bar.close()
    rows = list(done.values())
    summary = {
        "preset": args.preset,
        "overrides": args.set,
        "chunks": len(rows),
        "grasps": sum(r["n"] for r in rows),
        **{o.name.lower(): sum(r[o.name.lower()] for r in rows) for o in Outcome},
        "by_object": {},
    }
    for r in rows:
        b = summary["by_object"].setdefault(r["object"], {o.name.lower(): 0 for o in Outcome})
        for o in Outcome:
            b[o.name.lower()] += r[o.name.lower()]
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    print(json.dumps({k: v for k, v in summary.items() if k != "by_object"}))


if __name__ == "__main__":
    main()
