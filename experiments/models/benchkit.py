"""What the model benchmarks share: the default model configs and a median wall-clock timer.

Imported by the scripts beside it (``bench_latency.py``, ``bench_sampling.py``,
``bench_variants.py``) and by ``experiments/training/bench_throughput.py``, which puts this
folder on ``sys.path``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import yaml

import cgs

CONF = Path(cgs.__file__).resolve().parent / "conf" / "model"
"""The shipped model configs, ``conf/model/<name>.yaml``."""


def model_kwargs(name: str, arch: str) -> dict:
    """The keyword arguments of ``conf/model/<name>.yaml`` with ``arch`` set."""
    d = yaml.safe_load((CONF / f"{name}.yaml").read_text())
    d = {k: v for k, v in d.items() if not k.startswith("_")}
    return d | {"arch": arch}


def median_seconds(fn: Callable[[], object], repeats: int, warmup: int = 1) -> float:
    """Median wall time of ``fn`` in seconds over ``repeats`` runs after ``warmup`` runs."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))
