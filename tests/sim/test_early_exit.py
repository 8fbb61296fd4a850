"""A trial that stops once its verdict is decided gives the verdict of one simulated to the end,
and the speed work on the trial loop left the stores' config hash as it was."""

from __future__ import annotations

import dataclasses
import hashlib
import json

import numpy as np
import pytest

from cgs.geometry import get_gripper
from cgs.sim import Outcome, SimConfig, load_sim_config
from cgs.sim.episode import run_trial
from cgs.sim.model import build_model
from cgs.sim.scenes import BOX_HALF, box_object, box_side_grasps, grasp_at

S, D, C, E = Outcome.SUCCESS, Outcome.DROPPED, Outcome.INITIAL_COLLISION, Outcome.EMPTY

# The verdicts of grasps() under run_trial of commit b689457 (before the trial loop read the
# data through cached views), the same under both presets.
BEFORE = {
    "box": [S] * 9 + [E] * 5 + [S] * 6 + [C, S, E],
    "heavy_slippery_box": [D] * 9 + [E] * 5 + [D] * 6 + [C, D, E],
}

# sha256 of the SimConfig part of cgs.data.pipeline.config_hash (json, sorted keys), computed
# on commit b689457: adding the early_exit switch to run_trial must not relabel any store.
SIM_HASHES = {
    "default": "546667e3218a4965",
    "paper": "bc81b239a6cd3718",
    "acronym": "c63efca8f18add56",
}


def grasps() -> np.ndarray:
    """(23, 4, 4) box grasps, object frame: 8 side grasps, 6 side grasps sliding off the top
    (empty once above it), 6 top-down grasps at depths from 2 cm in to 2 cm above the top, the
    palm inside the box, a side grasp centred on the box, one grasp 30 cm away."""
    a, _, c = BOX_HALF
    side, down = np.array([-1.0, 0, 0]), np.array([0, 0, -1.0])
    g = list(box_side_grasps(8, seed=3))
    g += [grasp_at(np.array([a - 0.01, 0, c + dz]), side, [0, 1.0, 0]) for dz in np.arange(6) / 100]
    g += [
        grasp_at(np.array([0, 0, c + dd]), down, [1.0, 0, 0])
        for dd in (-0.02, -0.005, 0, 0.005, 0.01, 0.02)
    ]
    g += [np.eye(4), grasp_at(np.zeros(3), side, [0, 1.0, 0])]
    g += [grasp_at(np.array([0.3, 0, 0]), side, [0, 1.0, 0])]
    return np.stack(g)


def _scene(case: str, preset: str):
    if case == "box":
        return box_object(), load_sim_config(preset)
    return box_object(mass=2.0, friction=0.1), load_sim_config(preset, closing_force=5.0)


@pytest.mark.parametrize("preset", ["paper", "acronym"])
@pytest.mark.parametrize("case", sorted(BEFORE))
def test_early_exit_gives_the_verdict_of_the_full_trial(case: str, preset: str) -> None:
    obj, cfg = _scene(case, preset)
    sm = build_model(obj, cfg, get_gripper("panda"))
    early = [run_trial(sm, T, cfg) for T in grasps()]
    full = [run_trial(sm, T, cfg, early_exit=False) for T in grasps()]
    verdicts = [Outcome(int(r["outcome"])) for r in early]
    assert verdicts == BEFORE[case]
    assert [Outcome(int(r["outcome"])) for r in full] == verdicts
    for e, f, o in zip(early, full, verdicts, strict=True):
        if o in (Outcome.EMPTY, Outcome.DROPPED):  # decided before the end: stopped there
            assert e["steps"] < f["steps"]
        else:  # ran to the end either way: the very same trial
            assert e == f or all((np.isnan(e[k]) and np.isnan(f[k])) or e[k] == f[k] for k in e)


def test_an_empty_grasp_stops_when_the_fingers_meet() -> None:
    cfg = load_sim_config("paper")
    sm = build_model(box_object(), cfg, get_gripper("panda"))
    far = grasps()[-1]
    early, full = run_trial(sm, far, cfg), run_trial(sm, far, cfg, early_exit=False)
    # the fingers travel 4 cm each at closing_speed before they meet
    assert early["steps"] == round(sm.travel / cfg.closing_speed / cfg.timestep)
    assert early["width_m"] < cfg.min_gap and full["width_m"] < cfg.min_gap


@pytest.mark.parametrize("name", sorted(SIM_HASHES))
def test_the_sim_config_hash_is_unchanged(name: str) -> None:
    cfg = SimConfig() if name == "default" else load_sim_config(name)
    d = dataclasses.asdict(cfg)
    digest = hashlib.sha256(json.dumps(d, sort_keys=True, default=str).encode()).hexdigest()[:16]
    assert digest == SIM_HASHES[name]
