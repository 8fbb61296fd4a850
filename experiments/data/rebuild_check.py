"""Does a benchmark set rebuild the same? Generate it again into another folder (another
worker count, so other processes and another order of work) and compare it with the cached one
array by array.

    python experiments/data/rebuild_check.py [--set default] [--workers 1] [--out DIR]

Prints, per array of the store (objects, grasps, views, examples), whether the two builds hold
the same values (exactly, and within 1e-6 for floats), the number of target areas of each and
the objects whose tabletop views differ, and exits 1 if anything differs. The cached store is
built first if it is missing (``python -m cgs.benchmark`` builds it on first use).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--set", default="default", help="conf/benchmark_set/<name>.yaml")
    ap.add_argument("--workers", type=int, default=1, help="workers of the rebuild")
    ap.add_argument("--out", type=Path, default=None, help="folder of the rebuild (default: temp)")
    args = ap.parse_args(argv)

    from hydra import compose, initialize_config_module
    from omegaconf import OmegaConf

    from cgs.data.store import read_all_arrays
    from cgs.schemas import register_all
    from cgs.train import ensure_store

    register_all()
    with initialize_config_module("cgs.conf", version_base="1.3"):
        node = compose("benchmark", overrides=[f"benchmark_set={args.set}"]).benchmark_set
    cached = ensure_store(node, "the cached build")
    out = args.out or Path(tempfile.mkdtemp(prefix="rebuild_"))
    again = OmegaConf.merge(node, {"path": str(out), "workers": args.workers})
    ensure_store(again, "the rebuild")
    a, b = read_all_arrays(cached), read_all_arrays(out)
    bad = []
    for k in sorted(set(a) | set(b)):
        x, y = a.get(k), b.get(k)
        if x is None or y is None or x.shape != y.shape:
            shapes = (None if x is None else x.shape, None if y is None else y.shape)
            print(f"{k:28s} DIFFERENT shapes {shapes}")
            bad.append(k)
            continue
        floats = x.dtype.kind == "f"  # a free view's plane is NaN in both: equal
        exact = bool(np.array_equal(x, y, equal_nan=floats))
        close = exact or (floats and bool(np.allclose(x, y, atol=1e-6, equal_nan=True)))
        print(f"{k:28s} {'same' if exact else 'within 1e-6' if close else 'DIFFERENT'}")
        if not close:
            bad.append(k)
    names = [str(n) for n in a["objects/name"]]
    print(f"target areas: {len(a['examples/view'])} cached, {len(b['examples/view'])} rebuilt")
    if "views/T_cam_obj" not in bad and len(a["views/object"]) == len(b["views/object"]):
        diff = np.abs(a["views/T_cam_obj"] - b["views/T_cam_obj"]).reshape(
            len(a["views/object"]), -1
        )
        objs = sorted({names[int(o)] for o in a["views/object"][diff.max(axis=1) > 1e-6]})
        print(f"objects whose view poses differ: {objs or 'none'}")
    print(f"{cached} and {out}: {'the same' if not bad else 'differ in ' + ', '.join(bad)}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
