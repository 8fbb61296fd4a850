"""CoACD search settings against the shipped ones on procedural objects of the training seed:
CPU seconds (time.process_time, in this process) and the hulls' fit (95th percentiles outside and
missing, mm; the tolerance is 2 mm).

    python experiments/sim_bench/coacd_search.py 14,0,48 > experiments/sim_bench/coacd_search.txt

Argument: object indices of conf/train_store/procedural250.yaml's set.
"""

import json
import sys
import time

import coacd
import numpy as np
import yaml

from cgs.data.objects.procedural.build import ProceduralObjectSet
from cgs.sim.objects import COACD_DEFAULTS, surface_fit

coacd.set_log_level("error")
fams = yaml.safe_load(open("conf/train_store/procedural250.yaml"))["objects"]["families"]
s = ProceduralObjectSet(250, seed=100, families=fams)
idx = [int(x) for x in sys.argv[1].split(",")]
variants = {
    "shipped": {},
    "it50n10": {"mcts_iterations": 50, "mcts_nodes": 10},
    "it30n10d2": {"mcts_iterations": 30, "mcts_nodes": 10, "mcts_max_depth": 2},
    "res500": {"resolution": 500},
}
for i in idx:
    a = s.load(i)
    m = a.mesh
    for name, v in variants.items():
        o = {**COACD_DEFAULTS, **v, "preprocess_mode": "off"}
        t = time.process_time()
        parts = coacd.run_coacd(coacd.Mesh(np.asarray(m.vertices), np.asarray(m.faces)), **o)
        dt = time.process_time() - t
        hulls = [np.asarray(p[0]) for p in parts]
        out, miss = surface_fit(m, hulls)
        print(
            json.dumps(
                {
                    "obj": a.name,
                    "faces": len(m.faces),
                    "v": name,
                    "cpu_s": round(dt, 1),
                    "hulls": len(hulls),
                    "out_mm": round(out * 1e3, 2),
                    "miss_mm": round(miss * 1e3, 2),
                }
            ),
            flush=True,
        )
