"""Scale test: a >= 10^5-example store written by the real writer, read at random, RSS flat.

The content is synthetic (random clouds, masks and grasp lists from
``cgs.data.testing.synthetic_record``) but the format, chunking, compression and the writer are
the real ones, with paper-like shapes: 100 views x 50 areas per object, 2000 grasps per object,
about 250 positives per area. Run:

    MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=100000000000 \
        .venv/bin/python experiments/data/bench_scale.py --objects 20 --out /tmp/cgs_scale.zarr

Prints one JSON line (also written to experiments/data/<--result>, e.g. scale_100k.json).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np


def rss_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--objects", type=int, default=20)
    ap.add_argument("--views", type=int, default=100)
    ap.add_argument("--areas", type=int, default=50)
    ap.add_argument("--reads", type=int, default=5000)
    ap.add_argument("--out", default="/tmp/cgs_scale.zarr")
    ap.add_argument("--keep", action="store_true", help="reuse an existing store")
    ap.add_argument("--result", default="scale.json", help="file name beside this script")
    args = ap.parse_args()

    from cgs.data import CongStore, CongStoreWriter
    from cgs.data.config import StoreConfig
    from cgs.data.testing import synthetic_record

    out = Path(args.out)
    res: dict[str, float | int | str] = {"content": "synthetic (real format and writer)"}
    if not (args.keep and out.exists()):
        if out.exists():
            shutil.rmtree(out)
        rng = np.random.default_rng(0)
        w = CongStoreWriter(out, 1024, StoreConfig(), {"config_hash": "scale-bench"})
        t_gen = t_write = 0.0
        for i in range(args.objects):
            t = time.perf_counter()
            rec = synthetic_record(i, rng, views=args.views, areas_per_view=args.areas)
            t_gen += time.perf_counter() - t
            t = time.perf_counter()
            w.append(rec, "train")
            t_write += time.perf_counter() - t
        w.finish({"summary": {}})
        res["write_seconds"] = round(t_write, 2)
        res["write_examples_per_s"] = round(w.counts["examples"] / t_write, 1)
    size = int(
        subprocess.run(["du", "-sb", str(out)], capture_output=True, text=True).stdout.split()[0]
    )
    rss0 = rss_mb()
    store = CongStore(out)
    n = len(store)
    rss_open = rss_mb()
    rng = np.random.default_rng(1)
    idx = rng.integers(0, n, args.reads)
    rss_trace = []
    t = time.perf_counter()
    grasps = 0
    for k, i in enumerate(idx):
        ex = store[int(i)]
        grasps += len(ex["grasps"])
        if k % (args.reads // 10) == 0:
            rss_trace.append(round(rss_mb(), 1))
    dt = time.perf_counter() - t
    res.update(
        examples=n,
        objects=args.objects,
        store_bytes=size,
        store_gb=round(size / 1e9, 3),
        bytes_per_example=round(size / n, 1),
        gb_per_million_examples=round(size / n * 1e6 / 1e9, 2),
        paper_scale_examples=2889 * 100 * 50,
        paper_scale_gb=round(size / n * 2889 * 100 * 50 / 1e9, 1),
        random_reads=args.reads,
        random_read_examples_per_s=round(args.reads / dt, 1),
        random_read_ms=round(1000 * dt / args.reads, 2),
        mean_grasps_per_example=round(grasps / args.reads, 1),
        rss_mb_before_open=round(rss0, 1),
        rss_mb_after_open=round(rss_open, 1),
        rss_mb_during_reads=str(rss_trace),
        rss_mb_after_reads=round(rss_mb(), 1),
        pid=os.getpid(),
    )
    print(json.dumps(res))
    Path(__file__).with_name(args.result).write_text(json.dumps(res, indent=1) + "\n")


if __name__ == "__main__":
    main()
