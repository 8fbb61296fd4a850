"""Grasps for a real camera's cloud: ``python -m cgs.sample input=PATH [target=...] [sampler=...]``.

Composes the scene layer (:mod:`cgs.scene`): check ``out`` and load the sampler (the shipped
``vcgs`` ranked by the shipped evaluator unless ``sampler=`` says otherwise) -> read the input
and cut the object out above the support plane (:func:`cgs.scene.select.prepare`) -> sample in
rounds until ``top_k`` grasps are kept, flag and rank them (:func:`cgs.scene.flags.sample_rounds`)
-> write ``grasps.npz``, ``grasps.json``, ``grasps.png``, ``grasps.glb`` and ``grasps.html`` to
``out``, all at once or none. Poses are in the input's frame (``T_input_grasp``, the cgs grasp
frame of :mod:`cgs.geometry.conventions`); with ``camera.pose`` also in the robot base frame.
"""

from __future__ import annotations

import logging
import time
from datetime import datetime
from pathlib import Path
from typing import Any

import hydra
from omegaconf import DictConfig, OmegaConf

from cgs.io import write_all
from cgs.io.robot import read_pose
from cgs.scene.config import SampleConfig
from cgs.scene.flags import sample_rounds
from cgs.scene.samplers import resolve_sampler
from cgs.scene.select import prepare
from cgs.scene.writers import OUTPUTS, check_out, format_summary, summarize, writers
from cgs.schemas import register_all

__all__ = ["OUTPUTS", "main", "run"]

log = logging.getLogger("cgs.sample")


def run(cfg: Any) -> dict[str, Any]:
    """Sample grasps for ``cfg`` (a :class:`SampleConfig`, its fields as a dict, or a composed
    Hydra config) and write the outputs; returns the summary (also in ``grasps.json``)."""
    if isinstance(cfg, DictConfig):
        cfg = OmegaConf.to_object(cfg)
    elif isinstance(cfg, dict):
        cfg = SampleConfig(**cfg)
    assert isinstance(cfg, SampleConfig)
    out = Path(cfg.out or ".")
    check_out(out)
    spec = cfg.target.to_spec()
    sampler = resolve_sampler(cfg.sampler, cfg.gripper)
    T_base_cam = read_pose(cfg.camera.pose) if cfg.camera.pose else None

    t0 = time.perf_counter()
    prep = prepare(cfg, spec)
    t1 = time.perf_counter()
    sampled = sample_rounds(cfg, prep, sampler)
    t2 = time.perf_counter()
    summary = summarize(cfg, spec.describe(), sampler, prep, sampled)
    summary.update(prepare_s=round(t1 - t0, 4), sample_s=round(t2 - t1, 4))
    files = writers(cfg, out, prep, sampled, T_base_cam, summary)
    summary["outputs"] = [str(p) for p in files]
    if summary["kept"] < cfg.top_k:
        log.warning(format_summary(summary).split("\n")[1].strip())
    write_all(files)
    summary["write_s"] = round(time.perf_counter() - t2, 4)
    return summary


@hydra.main(config_path="pkg://cgs.conf", config_name="sample", version_base="1.3")
def main(cfg: DictConfig) -> None:
    """Hydra entry point: paths are relative to where the command was run; without ``out`` the
    outputs go to ``runs/sample/<date_time>`` (Hydra itself writes no folder: ``conf/sample.yaml``)."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    if not cfg.get("out"):
        hc = HydraConfig.get()
        if hc.mode == RunMode.MULTIRUN:
            cfg.out = hc.runtime.output_dir
        else:
            cfg.out = str(Path("runs/sample") / datetime.now().strftime("%Y-%m-%d_%H-%M-%S"))
    print(format_summary(run(cfg)))


if __name__ == "__main__":
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    register_all()
    main()
