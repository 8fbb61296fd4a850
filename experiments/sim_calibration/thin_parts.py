"""Do thin parts survive the convex decomposition? Tables with 3-20 mm tops and legs, as meshes.

    python experiments/sim_calibration/thin_parts.py [--sizes 0.3 0.6 1.0] [--tops 0.003 0.006 0.012 0.02]

For each table (a top ``size`` x 0.6 ``size`` and ``top`` thick on four legs of 1.5 x ``top``
diameter; one mesh of five closed parts, not watertight as a whole, like a raw ShapeNetSem
file) it runs the decomposition the simulator uses (``SimObject.from_mesh``: CoACD straight on a watertight
solid, with its manifold preprocessing on the grid of
``cgs.sim.objects.preprocess_resolution_for`` otherwise) and prints:

- the top's thickness in the hulls (median over 6 vertical rays through the middle of the
  top: where they enter and leave the hulls) against the true
  one, and the largest distance of a hull surface sample from the true surface;
- the shake test (``acronym`` preset) of centred grasps across the top's thickness at its edge,
  on the hull object and on the same table built from exact primitives: both should hold, as the
  physics suite's plates do.

One JSON line per table (``--out`` appends them to a file).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import trimesh

from cgs.sim import Outcome, SimObject, evaluate_grasps, load_sim_config
from cgs.sim.objects import (
    Primitive,
    _watertight_solid,
    preprocess_resolution_for,
    primitive_mesh,
)
from cgs.sim.scenes import grasp_at

HERE = Path(__file__).resolve().parent


def table_parts(size: float, top: float) -> list[Primitive]:
    """Top (``size`` x 0.6 ``size`` x ``top``) on four legs ``0.5 size`` tall, object frame."""
    leg_r, leg_h = 0.75 * top, 0.25 * size
    parts = [Primitive("box", (size / 2, 0.3 * size, top / 2), pos=(0.0, 0.0, 2 * leg_h + top / 2))]
    for sx in (-1, 1):
        for sy in (-1, 1):
            parts.append(
                Primitive(
                    "cylinder",
                    (leg_r, leg_h),
                    pos=(sx * (size / 2 - 2 * leg_r), sy * (0.3 * size - 2 * leg_r), leg_h),
                )
            )
    return parts


def as_mesh(parts: list[Primitive]) -> trimesh.Trimesh:
    """One mesh of the closed parts (overlapping where the legs meet the top)."""
    return trimesh.util.concatenate([primitive_mesh(p, sections=32) for p in parts])


def edge_grasps(size: float, top: float, n: int) -> np.ndarray:
    """Grasps closing along z across the top, approaching its long edges from outside (+-y),
    spread along x over the middle half of the edge; the pads cover 2 cm of the top."""
    z = 0.5 * size + top / 2
    out = []
    for i, x in enumerate(np.linspace(-size / 4, size / 4, n)):
        side = 1.0 if i % 2 else -1.0
        edge = np.array([x, side * (0.3 * size - 0.02), z])  # center point 2 cm inside the edge
        out.append(grasp_at(edge, np.array([0.0, -side, 0.0]), np.array([0.0, 0.0, 1.0])))
    return np.stack(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--sizes", type=float, nargs="+", default=[0.3, 0.6, 1.0])
    ap.add_argument("--tops", type=float, nargs="+", default=[0.003, 0.006, 0.012, 0.02])
    ap.add_argument("--grasps", type=int, default=8)
    ap.add_argument("--mass", type=float, default=0.1)
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    cfg = load_sim_config("acronym")
    rng = np.random.default_rng(0)
    for size in args.sizes:
        for top in args.tops:
            parts = table_parts(size, top)
            mesh = as_mesh(parts)
            t0 = time.perf_counter()
            hulls = SimObject.from_mesh(mesh, f"table_{size:g}m_{top * 1000:g}mm", mass=args.mass)
            secs = time.perf_counter() - t0
            exact = SimObject.from_primitives(parts, "table_exact", mass=args.mass)
            # the top in the hulls: where vertical rays through its middle enter and leave them
            union = trimesh.util.concatenate(
                [trimesh.Trimesh(np.asarray(h)).convex_hull for h in hulls.parts]
            )
            xy = np.stack(np.meshgrid([-size / 8, 0.0, size / 8], [-0.05 * size, 0.05 * size]), -1)
            xy = xy.reshape(-1, 2)
            origins = np.column_stack([xy, np.full(len(xy), 2.0 * size)])
            loc, ray, _ = union.ray.intersects_location(
                origins, np.tile([0.0, 0.0, -1.0], (len(xy), 1)), multiple_hits=True
            )
            z_top = 0.5 * size + top / 2
            thick = []
            for r in range(len(xy)):
                z = loc[ray == r, 2]
                z = z[np.abs(z - z_top) < top + 0.02]
                thick.append(float(z.max() - z.min()) if len(z) >= 2 else 0.0)
            hull_top = float(np.median(thick))
            # hull surface samples against the true surface
            pts = union.sample(2000, seed=int(rng.integers(1 << 31)))
            _, dist, _ = trimesh.proximity.closest_point(mesh, pts)
            g = edge_grasps(size, top, args.grasps)
            res = {
                name: evaluate_grasps(obj, g, cfg, workers=2, progress=False)
                for name, obj in (("hulls", hulls), ("exact", exact))
            }
            row = {
                "size_m": size,
                "top_mm": top * 1000,
                # what SimObject.from_mesh chose: no remeshing of a watertight solid
                "preprocessing": "off"
                if _watertight_solid(mesh)[0] is not None
                else f"on, resolution {preprocess_resolution_for(mesh)}",
                "hulls": len(hulls.parts),
                "decomposition_s": round(secs, 1),
                "hull_top_mm": round(hull_top * 1000, 2),
                "surface_dev_mm_p50_p95_max": [
                    round(float(np.percentile(dist, q)) * 1000, 2) for q in (50, 95, 100)
                ],
                "held_hulls": int((res["hulls"].outcome == Outcome.SUCCESS).sum()),
                "held_exact": int((res["exact"].outcome == Outcome.SUCCESS).sum()),
                "grasps": len(g),
                "outcomes_hulls": [Outcome(int(o)).name.lower() for o in res["hulls"].outcome],
            }
            line = json.dumps(row)
            print(line, flush=True)
            if args.out is not None:
                with args.out.open("a") as f:
                    f.write(line + "\n")


if __name__ == "__main__":
    main()
