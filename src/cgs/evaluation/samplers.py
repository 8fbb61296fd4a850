"""Samplers as the benchmark sees them: a name, a door check, and ``sample`` -> SampleResult.

Three forms plug in: the :class:`~cgs.sampling.Sampler` protocol (the antipodal baselines,
:class:`~cgs.sampling.ModelSampler`), :class:`cgs.GraspSampler` (``poses`` and ``scores``), and
:class:`~cgs.sampling.oracle.OracleSampler`, which needs the target's ground-truth positives.
The learned samplers (``conf/sampler/vcgs.yaml`` and its siblings) are
:class:`LearnedSampler` nodes: light to build, loaded by :meth:`LearnedSampler.load`, which the
benchmark calls before any other work so that missing weights stop it at once.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from cgs.sampling.base import SampleResult

__all__ = ["LEARNED", "LearnedSampler", "as_result", "prepare_sampler"]

LEARNED = ("vcgs", "graspnet", "graspnet_tai")
"""Learned sampler names with shipped weights (:func:`cgs.sampling.api.pretrained_path`)."""


class LearnedSampler:
    """A trained CVAE ranked by a trained evaluator, through :class:`cgs.GraspSampler`.

    Args:
        name: "vcgs", "graspnet" or "graspnet_tai".
        checkpoint: a CVAE checkpoint of that kind; None takes the shipped weights
            (``GraspSampler.from_pretrained(name)``).
        evaluator: an evaluator checkpoint; None takes the shipped evaluator when
            ``checkpoint`` is None too, else leaves the grasps unranked (score 0).
        collision_check: rank grasps whose open gripper encloses the target's observed
            points last (the shipped ranking, :class:`cgs.GraspSampler`); False is the paper's
            ranking by the evaluator alone.
        refine: evaluator-guided refinement steps (``GraspSampler(refine=...)``; the shipped
            samplers take :data:`cgs.sampling.api.SHIPPED_REFINE` = 5). They need an evaluator:
            a checkpoint given without one samples unrefined (its effective ``refine`` is 0,
            and the job is named so).
        occlusion_depth: metres of unseen space behind the observed surface taken as
            occupied when the camera is known (the benchmark gives it: clouds are in its
            frame); 0 turns the occlusion cost off (``GraspSampler(occlusion_depth=...)``).
        occlusion_weight: the cost of a grasp's share of its gripper's volume in that space,
            subtracted from its score (``GraspSampler(occlusion_weight=...)``).
        occlusion_in_refinement: refinement climbs the score less that cost too (True), or
            the score alone (False: the cost acts in the ranking only).
        refine_rounds: refinement rounds while fewer than 10 grasps on the target area are free
            (``GraspSampler(refine_rounds=...)``).
        rerank: the shipped re-ranker re-orders the best grasps on the target area
            (:mod:`cgs.sampling.rerank`; it was fitted on the shipped evaluator's scores, so
            refit it for an evaluator of your own); False: the ranking before it. It needs an
            evaluator and ``collision_check``.
        snap: each raw grasp moves to the nearest small shift that is free of the observed
            points and closes on them before it is scored (``GraspSampler(snap=...)``,
            :mod:`cgs.sampling.snap`; the shipped samplers' configs turn it on). It needs
            ``collision_check``.
        latent_scale: the CVAE's prior temperature (``GraspSampler(latent_scale=...)``): its
            latents are drawn from N(0, latent_scale^2 I); 1 is the prior itself.

    Nothing is read until :meth:`load` (or the first :meth:`sample`).
    """

    def __init__(
        self,
        name: str,
        checkpoint: str | None = None,
        evaluator: str | None = None,
        collision_check: bool = True,
        refine: int = 5,
        occlusion_depth: float = 0.0,
        occlusion_weight: float = 0.0,
        occlusion_in_refinement: bool = True,
        rerank: bool = False,
        refine_rounds: int = 1,
        snap: bool = False,
        latent_scale: float = 1.0,
    ) -> None:
        from cgs.models.components.cvae import check_latent_scale
        from cgs.sampling.scene import check_margin

        if name not in LEARNED:
            raise ValueError(f"sampler.name: expected one of {list(LEARNED)}, got {name!r}")
        if isinstance(refine, bool) or not isinstance(refine, int) or refine < 0:
            raise ValueError(f"sampler.refine: expected an integer >= 0, got {refine!r}")
        self.name = name
        self.checkpoint = checkpoint
        self.evaluator = evaluator
        self.collision_check = bool(collision_check)
        self.refine = int(refine)
        self.occlusion_depth = check_margin(occlusion_depth, "sampler.occlusion_depth")
        self.occlusion_weight = check_margin(
            occlusion_weight, "sampler.occlusion_weight", "a weight >= 0"
        )
        self.occlusion_in_refinement = bool(occlusion_in_refinement)
        self.rerank = bool(rerank)
        self.snap = bool(snap)
        self.latent_scale = check_latent_scale(latent_scale, "sampler.latent_scale")
        if (
            isinstance(refine_rounds, bool)
            or not isinstance(refine_rounds, int)
            or refine_rounds < 1
        ):
            raise ValueError(
                f"sampler.refine_rounds: expected an integer >= 1, got {refine_rounds!r}"
            )
        self.refine_rounds = int(refine_rounds)
        self.uses_target = name != "graspnet"
        self._sampler: Any = None

    def load(self) -> LearnedSampler:
        """Load the weights now.

        Raises:
            FileNotFoundError: the shipped weights (or a given checkpoint) are missing; the
                message names the file.
            cgs.models.CheckpointError: a file that is not a checkpoint of this kind.
        """
        if self._sampler is not None:
            return self
        from cgs.sampling.api import GraspSampler, pretrained_path

        if self.checkpoint is None:
            for what in (self.name, "evaluator"):
                try:
                    pretrained_path(what)
                except FileNotFoundError as err:
                    raise FileNotFoundError(
                        f"sampler={self.name}: the shipped weights are missing ({err}); "
                        f"or benchmark your own: sampler={self.name} "
                        "sampler.checkpoint=CVAE.ckpt sampler.evaluator=EVAL.ckpt"
                    ) from None
            self._sampler = GraspSampler.from_pretrained(
                self.name,
                collision_check=self.collision_check,
                refine=self.refine,
                occlusion_depth=self.occlusion_depth,
                occlusion_weight=self.occlusion_weight,
                occlusion_in_refinement=self.occlusion_in_refinement,
                reranker=self._reranker(),
                refine_rounds=self.refine_rounds,
                snap=self.snap,
                latent_scale=self.latent_scale,
            )
        else:
            for key, path in (("checkpoint", self.checkpoint), ("evaluator", self.evaluator)):
                if path is not None and not Path(path).expanduser().is_file():
                    raise FileNotFoundError(f"sampler.{key}: no checkpoint file at {path}")
            self._sampler = GraspSampler.from_checkpoint(
                Path(self.checkpoint).expanduser(),
                evaluator=Path(self.evaluator).expanduser() if self.evaluator else None,
                collision_check=self.collision_check,
                refine=self.refine if self.evaluator else 0,
                occlusion_depth=self.occlusion_depth,
                occlusion_weight=self.occlusion_weight,
                occlusion_in_refinement=self.occlusion_in_refinement,
                reranker=self._reranker(),
                refine_rounds=self.refine_rounds,
                snap=self.snap,
                latent_scale=self.latent_scale,
            )
            self.refine = self._sampler.refine
            self.rerank = self._sampler.reranker is not None
        expected = {"vcgs": "vcgs", "graspnet": "graspnet", "graspnet_tai": "tai"}[self.name]
        if self._sampler.mode != expected:
            raise ValueError(
                f"sampler.checkpoint: expected a {expected} checkpoint for sampler={self.name}, "
                f"got a {self._sampler.mode} one ({self.checkpoint})"
            )
        return self

    def _reranker(self) -> Path | None:
        """The shipped re-ranker's file when this sampler re-ranks (it needs an evaluator and
        the collision-aware ranking), else None."""
        from cgs.sampling.api import RERANKER_FILE, pretrained_file

        has_evaluator = self.checkpoint is None or bool(self.evaluator)
        if self.rerank and self.collision_check and has_evaluator:
            return pretrained_file(RERANKER_FILE)
        return None

    def weights(self) -> dict[str, str]:
        """sha256 of each weights file this sampler reads (a benchmark job's key holds them, so
        a finished job is rerun, not skipped, once the weights change)."""
        import hashlib

        from cgs.sampling.api import pretrained_path

        files = (
            {"cvae": pretrained_path(self.name), "evaluator": pretrained_path("evaluator")}
            if self.checkpoint is None
            else {"cvae": Path(self.checkpoint).expanduser()}
            | ({"evaluator": Path(self.evaluator).expanduser()} if self.evaluator else {})
        )
        reranker = self._reranker()
        if reranker is not None:
            files["reranker"] = reranker
        return {k: hashlib.sha256(Path(f).read_bytes()).hexdigest()[:16] for k, f in files.items()}

    @property
    def gripper(self) -> str:
        """The gripper the weights were trained for (loads them)."""
        return str(self.load()._sampler.gripper)

    def sample(
        self,
        points: np.ndarray,
        target_mask: np.ndarray,
        num: int,
        seed: int = 0,
        plane: Any = None,
        obstacles: Any = None,
        viewpoint: Any = None,
    ) -> SampleResult:
        """``num`` grasps in the cloud's frame, scored by the evaluator (see :class:`Sampler`);
        ``plane``, ``obstacles`` (the scene) and ``viewpoint`` (the camera) go to
        :meth:`cgs.GraspSampler.sample`. The scores are what it ranks by
        (``Grasps.ranking_scores``: less the occlusion cost when the camera is given)."""
        g = self.load()._sampler.sample(
            points,
            target_mask,
            n=int(num),
            seed=int(seed),
            plane=plane,
            obstacles=obstacles,
            viewpoint=viewpoint,
        )
        return SampleResult(g.poses, g.ranking_scores, g.collides, g.rerank_probability, g.snapped)


def prepare_sampler(sampler: Any) -> Any:
    """Load a lazily built sampler now (the door check of its weights); return it."""
    load = getattr(sampler, "load", None)
    if callable(load):
        load()
    if not callable(getattr(sampler, "sample", None)):
        raise ValueError(
            f"sampler: expected an object with a sample(points, target_mask, num, seed) method, "
            f"got {type(sampler).__name__}"
        )
    return sampler


def as_result(res: Any) -> SampleResult:
    """A :class:`SampleResult` from either result form (``grasps`` or ``poses``, ``scores``)."""
    if isinstance(res, SampleResult):
        return res
    poses = getattr(res, "poses", None)
    if poses is None:
        raise ValueError(
            f"sampler: expected a result with grasps or poses, got {type(res).__name__}"
        )
    collides = getattr(res, "collides", None)
    rerank = getattr(res, "rerank_probability", None)
    snapped = getattr(res, "snapped", None)
    return SampleResult(
        np.asarray(poses, np.float64),
        np.asarray(res.scores, np.float64),
        None if collides is None else np.asarray(collides, bool),
        None if rerank is None else np.asarray(rerank, np.float64),
        None if snapped is None else np.asarray(snapped, bool),
    )
