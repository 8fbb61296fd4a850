"""MuJoCo shake test: the project's ground truth for grasp success.

A free-floating Panda hand (boxes from :func:`cgs.geometry.get_gripper`) is placed at each grasp
pose around a free object, closes its fingers slowly on a force cap, then gravity and the shake
motions of a :class:`SimConfig` preset (``conf/sim/``) follow; each trial ends with an
:class:`Outcome`. Depends on :mod:`cgs.geometry` only.

Example::

    from cgs.sim import Primitive, SimObject, evaluate_grasps, load_sim_config
    obj = SimObject.from_primitives([Primitive("box", (0.02, 0.02, 0.05))], "box", mass=0.1)
    res = evaluate_grasps(obj, grasps_obj, load_sim_config("paper"), seed=0, workers=2)
    res.outcome, res.summary()
"""

from cgs.sim.config import ShakePhase, SimConfig, list_presets, load_sim_config
from cgs.sim.episode import Outcome
from cgs.sim.evaluate import ShakeResult, evaluate_grasps
from cgs.sim.objects import Primitive, SimObject, decompose_mesh, default_cache_dir

__all__ = [
    "Outcome",
    "Primitive",
    "ShakePhase",
    "ShakeResult",
    "SimConfig",
    "SimObject",
    "decompose_mesh",
    "default_cache_dir",
    "evaluate_grasps",
    "list_presets",
    "load_sim_config",
]
