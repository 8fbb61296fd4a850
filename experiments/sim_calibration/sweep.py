"""Calibration sweep of the shake test against the ACRONYM FleX labels on the mug sample.

    python experiments/sim_calibration/sweep.py NAME [hydra overrides of conf/simcheck.yaml ...]

Runs ``cgs.simcheck.run`` with the overrides, writes ``runs/NAME.json`` (report, per-grasp
outcomes, config) and appends one row to ``results.csv``. Every row of README.md's table was
produced by this script; the exact override list is in the CSV's ``overrides`` column.
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

from hydra import compose, initialize_config_module

from cgs.sim.config import register_configs
from cgs.simcheck import run

HERE = Path(__file__).resolve().parent
DATA = HERE.parents[1] / ".." / "shared" / "data" / "acronym"


def main() -> None:
    name, overrides = sys.argv[1], sys.argv[2:]
    h5 = next((DATA / "grasps").glob("*.h5"))
    base = [
        f"acronym_h5={h5}",
        f"mesh_root={DATA / 'meshes'}",
        "num_grasps=400",
        "seed=0",
        "progress=false",
    ]
    from hydra.core.config_store import ConfigStore

    register_configs(ConfigStore.instance())
    with initialize_config_module("cgs.conf", version_base="1.3"):
        cfg = compose(
            "simcheck", overrides=[*base, *overrides, f"out={HERE / 'runs' / (name + '.json')}"]
        )
    rep = run(cfg)
    bins = rep["by_width"]
    row = {
        "name": name,
        "sim": rep["sim"],
        "n": rep["num_grasps"],
        "balanced_accuracy": round(rep["balanced_accuracy"], 3),
        "agreement": round(rep["agreement"], 3),
        "tpr": round(rep["tpr"], 3),
        "tnr": round(rep["tnr"], 3),
        **{
            f"agree_{k}": (round(v["agreement"], 3) if v["agreement"] is not None else "")
            for k, v in bins.items()
        },
        **{
            f"simheld_{k}": (round(v["sim_held"], 3) if v["sim_held"] is not None else "")
            for k, v in bins.items()
        },
        "grasps_per_s": round(rep["grasps_per_s"], 1),
        "outcomes": json.dumps(rep["outcomes"]),
        "overrides": " ".join(overrides),
    }
    path = HERE / "results.csv"
    new = not path.exists()
    with path.open("a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(row))
        if new:
            w.writeheader()
        w.writerow(row)
    print(json.dumps(row))


if __name__ == "__main__":
    main()
