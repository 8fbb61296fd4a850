"""Meshes that are not watertight: CoACD with and without its remeshing, against the surface.

    python experiments/sim_calibration/holed_mesh.py

Two meshes whose holes ``trimesh.repair.fill_holes`` cannot close, as raw ShapeNetSem files
often are: the ACRONYM mug with five 6 mm patches of faces removed, and a 4 x 6 x 10 cm box
with a patch of 5 faces removed. Each is split by CoACD without preprocessing (``off``) and with
its manifold remeshing (``on``, the grid of ``cgs.sim.objects.preprocess_resolution_for``); for
each split it prints the time, the hull count and ``cgs.sim.objects.surface_fit`` (95th
percentiles of hull surface outside the mesh and of mesh surface missing from the hulls), and
whether :meth:`SimObject.from_mesh` would accept the unremeshed split
(``cgs.sim.objects.FIT_TOLERANCE_M``). Fresh cache folder per run; one JSON line per split.
"""

from __future__ import annotations

import json
import tempfile
import time
from pathlib import Path

import numpy as np
import trimesh

from cgs.data.objects.acronym import load_acronym
from cgs.sim.objects import (
    FIT_TOLERANCE_M,
    decompose_mesh,
    preprocess_resolution_for,
    surface_fit,
)

HERE = Path(__file__).resolve().parent
DATA = HERE.parents[1] / ".." / "shared" / "data" / "acronym"


def holed(mesh: trimesh.Trimesh, keep: np.ndarray) -> trimesh.Trimesh:
    out = trimesh.Trimesh(mesh.vertices, mesh.faces[keep], process=False)
    filled = out.copy()
    trimesh.repair.fill_holes(filled)
    assert not out.is_watertight and not filled.is_watertight
    return out


def main() -> None:
    meshes = {}
    h5s = sorted((DATA / "grasps").glob("*.h5"))
    if h5s:
        mug = load_acronym(h5s[0], DATA / "meshes")["mesh"]
        keep = np.ones(len(mug.faces), bool)
        for c in mug.sample(5, seed=1):
            keep &= np.linalg.norm(mug.triangles_center - c, axis=1) > 0.006
        meshes["mug_5_holes"] = holed(mug, keep)
    box = trimesh.creation.box((0.04, 0.06, 0.1)).subdivide().subdivide()
    keep = np.ones(len(box.faces), bool)
    keep[np.argsort(np.linalg.norm(box.triangles_center - [0.02, 0.0, 0.0], axis=1))[:5]] = False
    meshes["box_1_hole"] = holed(box, keep)
    for name, mesh in meshes.items():
        for mode in ("off", "on"):
            with tempfile.TemporaryDirectory() as cache:
                t = time.perf_counter()
                opts = {"preprocess_mode": mode}
                if mode == "on":
                    opts["preprocess_resolution"] = preprocess_resolution_for(mesh)
                hulls, _ = decompose_mesh(mesh, cache_dir=cache, **opts)
                secs = time.perf_counter() - t
            out, miss = surface_fit(mesh, hulls)
            row = {
                "mesh": name,
                "preprocessing": mode,
                "seconds": round(secs, 1),
                "hulls": len(hulls),
                "outside_p95_mm": round(out * 1e3, 2),
                "missing_p95_mm": round(miss * 1e3, 2),
            }
            if mode == "off":
                row["accepted"] = max(out, miss) <= FIT_TOLERANCE_M
            print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
