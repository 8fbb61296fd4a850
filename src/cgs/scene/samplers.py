"""The sampler ``sampler=`` names, loaded and checked against the gripper before any work."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from cgs.evaluation.samplers import LEARNED, prepare_sampler
from cgs.geometry import get_gripper
from cgs.sampling import Sampler

__all__ = ["SHIPPED_SAMPLERS", "check_trained_gripper", "resolve_sampler", "trained_gripper"]

GEOMETRIC = ("antipodal", "antipodal_free")
"""Samplers that need no weights and work with any gripper."""

SHIPPED_SAMPLERS = (*LEARNED, *GEOMETRIC)
"""Names the Python shortcut ``SampleConfig(sampler="vcgs")`` takes (as ``sampler=`` does)."""


def resolve_sampler(node: Any, gripper: str = "panda") -> Sampler:
    """The sampler ``sampler=`` names, loaded: the one place that turns the config into one.

    Args:
        node: a ``conf/sampler`` node (``_target_`` plus arguments: ``vcgs``, ``graspnet``,
            ``graspnet_tai``, ``antipodal``, ``antipodal_free``, ``model`` with
            ``checkpoint`` and ``evaluator``); or a name of :data:`SHIPPED_SAMPLERS` or a
            ``.ckpt`` path; or a sampler already built (anything with ``sample``).
        gripper: given to samplers that take one (the geometric ones); a learned sampler must
            have been trained for it (:func:`check_trained_gripper`).

    Raises:
        ValueError: an unknown name, a node without ``_target_``, a missing checkpoint file,
            or weights trained for another gripper.
        FileNotFoundError, cgs.models.CheckpointError: missing or unreadable weights.
    """
    if hasattr(node, "sample"):
        sampler = node
    else:
        sampler = _instantiate(_as_node(node), gripper)
    sampler = prepare_sampler(sampler)  # loads lazily built weights now, before any work
    check_trained_gripper(sampler, gripper)
    return sampler


def shipped_node(name: str) -> dict[str, Any]:
    """The ``conf/sampler/<name>.yaml`` node of a learned sampler (snap, ranking, refinement,
    re-ranker and prior temperature as shipped): the Python shortcut ``sampler="vcgs"`` gets
    the settings the command line's ``sampler=vcgs`` gets."""
    import cgs.conf

    path = Path(cgs.conf.__file__).parent / "sampler" / f"{name}.yaml"
    node = OmegaConf.to_container(OmegaConf.load(path), resolve=True)
    assert isinstance(node, dict)
    return {str(k): v for k, v in node.items()}


def _as_node(node: Any) -> dict[str, Any]:
    if isinstance(node, str | Path):  # the Python shortcut: a shipped name or a checkpoint path
        name = str(node)
        if name in GEOMETRIC:
            return {"_target_": "cgs.sampling.AntipodalSampler", "use_target": name == "antipodal"}
        if name in LEARNED:  # the shipped settings: what sampler=<name> composes
            return shipped_node(name)
        if name.endswith(".ckpt"):
            return {"_target_": "cgs.sampling.ModelSampler", "checkpoint": name}
        raise ValueError(
            f"sampler: expected one of {list(SHIPPED_SAMPLERS)} or a checkpoint path (.ckpt), "
            f"got {name!r}"
        )
    d = OmegaConf.to_container(node, resolve=True) if isinstance(node, DictConfig) else dict(node)
    assert isinstance(d, dict)
    return {str(k): v for k, v in d.items()}


def _instantiate(d: dict[str, Any], gripper: str) -> Any:
    from hydra.errors import InstantiationException
    from hydra.utils import instantiate

    target = str(d.get("_target_", ""))
    if not target:
        raise ValueError(
            f"sampler: expected a conf/sampler option ({', '.join(SHIPPED_SAMPLERS)}, model), "
            f"got {d}"
        )
    for key in ("checkpoint", "evaluator"):
        path = d.get(key)
        if path is not None and not Path(str(path)).is_file():
            raise ValueError(f"sampler.{key} {path}: no such checkpoint file")
    if "gripper" in d or target.endswith("AntipodalSampler"):
        d["gripper"] = gripper
    try:
        return instantiate(d)
    except InstantiationException as err:
        # Hydra wraps the class's own error (a CheckpointError naming the file, say) in its
        # repr: raise that error itself.
        if isinstance(err.__cause__, ValueError | FileNotFoundError):
            raise err.__cause__ from None
        raise


def trained_gripper(sampler: Any) -> str | None:
    """The gripper a learned sampler's weights were trained for; None for the geometric ones."""
    if type(sampler).__name__ == "AntipodalSampler":
        return None
    found = getattr(sampler, "gripper", None)  # ModelSampler, LearnedSampler, GraspSampler
    if found is None or getattr(sampler, "mode", None) == "antipodal":
        return None
    return str(found)


def check_trained_gripper(sampler: Any, gripper: str) -> None:
    """A learned sampler's grasps are for the gripper it was trained with: flags need that one."""
    trained = trained_gripper(sampler)
    if trained is not None and get_gripper(trained).name != get_gripper(gripper).name:
        name = getattr(sampler, "name", type(sampler).__name__)
        raise ValueError(
            f"gripper: the checkpoint was trained for {trained!r} (sampler {name}), got "
            f"gripper={gripper!r}; set gripper={trained} (its grasps, flags and pictures are "
            "for that gripper), or use sampler=antipodal with another gripper"
        )
