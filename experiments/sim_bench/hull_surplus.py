"""How far the simulator's convex hulls stand out of each object's mesh, per object of a store.

The shake test collides the hand with an object's CoACD hulls (`cgs.sim.objects`). Hull
surface points that lie outside the true mesh are surplus volume the real object does not
have: a grasp whose finger passes there starts in collision in the simulator only. For every
object of STORE this samples 3,000 points of the hulls' surface, keeps those outside the mesh
(signed distance < 0: the faces between neighbouring hulls lie inside and do not count, unlike
`surface_fit`'s unsigned distance) and prints the 95th and 99th percentiles and the maximum of
their distance to the mesh, worst first; objects made of exact primitives are skipped.

    python experiments/sim_bench/hull_surplus.py ~/.cache/cgs/stores/bench-procedural49-v1 \
        > experiments/sim_bench/hull_surplus.txt

``--objects NAME ... --coacd KEY=VALUE ...`` decomposes those objects again with the given
CoACD options (in a temporary cache, the store's untouched; ``preprocess_mode`` off as for a
watertight solid) and reports the same figures beside the wall time of the decomposition.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
import trimesh

from cgs.data import CongStore
from cgs.sim.config import parse_overrides
from cgs.sim.objects import FIT_TOLERANCE_M, convex_decomposition


def surplus(mesh: trimesh.Trimesh, hulls: list[np.ndarray], samples: int) -> np.ndarray:
    """Distances to ``mesh`` of hull-surface samples outside it (0 for those inside)."""
    union = trimesh.util.concatenate([trimesh.Trimesh(h).convex_hull for h in hulls])
    sd = trimesh.proximity.signed_distance(mesh, union.sample(samples, seed=0))
    return np.maximum(-sd, 0.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("store", type=Path)
    ap.add_argument("--samples", type=int, default=3000)
    ap.add_argument("--objects", nargs="+", default=None, help="only these objects (by name)")
    ap.add_argument("--coacd", nargs="+", default=None, help="decompose again: KEY=VALUE ...")
    args = ap.parse_args()
    store = CongStore(str(args.store.expanduser()))
    options = parse_overrides(args.coacd) if args.coacd else None
    rows = []
    for obj, name in enumerate(store.object_names):
        if args.objects and name not in args.objects:
            continue
        mesh = store.object_asset(obj).mesh
        if options is None:
            hulls = [p for p in store.sim_object(obj).parts if isinstance(p, np.ndarray)]
        else:
            start = time.perf_counter()
            with tempfile.TemporaryDirectory() as tmp:
                d = convex_decomposition(
                    mesh, cache_dir=tmp, name=name, preprocess_mode="off", **options
                )
            hulls = d.hulls
            name = f"{name} ({time.perf_counter() - start:.0f} s)"
        if not hulls:
            continue
        out = surplus(mesh, hulls, args.samples)
        rows.append((name, len(hulls), *np.percentile(out, [95, 99]), out.max()))
    rows.sort(key=lambda r: -r[2])
    print(
        f"store: {args.store}; {len(rows)} objects with hulls; tolerance {1e3 * FIT_TOLERANCE_M:g} mm"
    )
    print(f"{'object':<32}{'hulls':>6}{'p95 mm':>8}{'p99 mm':>8}{'max mm':>8}")
    for name, n, p95, p99, mx in rows:
        print(f"{name:<32}{n:>6}{1e3 * p95:>8.1f}{1e3 * p99:>8.1f}{1e3 * mx:>8.1f}")
    over = [r for r in rows if r[2] > FIT_TOLERANCE_M]
    print(
        f"\n{len(over)} of {len(rows)} objects stand out by more than the tolerance at the 95th percentile"
    )


if __name__ == "__main__":
    main()
