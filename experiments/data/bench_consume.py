"""What training consumes: VCGS CVAE training steps per second on this CPU, fed by CongDataModule.

    MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=100000000000 \
        .venv/bin/python experiments/data/bench_consume.py --store /tmp/cgs_bench_generate

Runs ``--steps`` optimisation steps of ``GraspCVAEModule`` (default layout, batch 64) on batches
from the loader, after 2 warm-up steps, and prints examples/s of training alone and of the
loader alone (``consume.json``).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import torch


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--store", required=True)
    ap.add_argument("--steps", type=int, default=6)
    ap.add_argument("--batch", type=int, default=64)
    args = ap.parse_args()

    from cgs.data import CongDataModule
    from cgs.models import GraspCVAEModule

    torch.set_num_threads(2)
    dm = CongDataModule(
        path=args.store, mode="vcgs", batch_size=args.batch, num_workers=0, train_split="all"
    )
    dm.setup("fit")
    batches = []
    it = iter(dm.train_dataloader())
    t = time.perf_counter()
    for _ in range(args.steps + 2):
        batches.append(next(it))
    load_rate = args.batch * len(batches) / (time.perf_counter() - t)
    model = GraspCVAEModule(input_mode="vcgs", in_features=1)
    opt = torch.optim.Adam(model.parameters(), lr=2e-4)
    model.train()

    def step(b: dict[str, torch.Tensor]) -> None:
        opt.zero_grad()
        out = model.training_step(b, 0)
        loss = out["loss"] if isinstance(out, dict) else out
        loss.backward()
        opt.step()

    for b in batches[:2]:
        step(b)
    t = time.perf_counter()
    for b in batches[2:]:
        step(b)
    train_rate = args.batch * args.steps / (time.perf_counter() - t)
    res = {
        "store": args.store,
        "batch": args.batch,
        "steps": args.steps,
        "train_examples_per_s": round(train_rate, 1),
        "loader_examples_per_s_0_workers": round(load_rate, 1),
    }
    print(json.dumps(res))
    Path(__file__).with_name("consume.json").write_text(json.dumps(res, indent=1) + "\n")


if __name__ == "__main__":
    main()
