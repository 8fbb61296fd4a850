"""DataLoader throughput (examples/s) of CongDataModule, per mode and worker count.

    MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=100000000000 \
        .venv/bin/python experiments/data/bench_loader.py --store /tmp/cgs_scale.zarr

Iterates shuffled training batches of 64 for ``--seconds`` per setting after one warm-up batch
and prints one JSON line per setting (also written to experiments/data/loader.json).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--store", required=True)
    ap.add_argument("--seconds", type=float, default=15.0)
    ap.add_argument("--modes", default="vcgs,graspnet,tai,evaluator")
    ap.add_argument("--workers", default="0,2")
    ap.add_argument("--split", default="all")
    ap.add_argument("--index-in-memory", action="store_true")
    args = ap.parse_args()

    from cgs.data import CongDataModule

    rows = []
    for mode in args.modes.split(","):
        for nw in (int(w) for w in args.workers.split(",")):
            dm = CongDataModule(
                path=args.store,
                mode=mode,
                batch_size=64,
                num_workers=nw,
                train_split=args.split,
                persistent_workers=False,
                index_in_memory=args.index_in_memory,
            )
            dm.setup("fit")
            it = iter(dm.train_dataloader())
            next(it)
            n, t = 0, time.perf_counter()
            while time.perf_counter() - t < args.seconds:
                try:
                    b = next(it)
                except StopIteration:
                    it = iter(dm.train_dataloader())
                    continue
                n += len(b["points"])
            row = {
                "store": args.store,
                "mode": mode,
                "num_workers": nw,
                "index_in_memory": args.index_in_memory,
                "examples_per_s": round(n / (time.perf_counter() - t), 1),
            }
            print(json.dumps(row), flush=True)
            rows.append(row)
    out = Path(__file__).with_name("loader.json")
    old = json.loads(out.read_text()) if out.exists() else []
    out.write_text(json.dumps(old + rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
