"""``cgs.GraspSampler``: sample scored grasps on a point cloud in one call.

.. code-block:: python

    import cgs

    sampler = cgs.GraspSampler.from_pretrained("vcgs")          # scored by the shipped evaluator
    grasps = sampler.sample(points_cam, target_mask, n=100)      # (N, 3) metres, any frame
    grasps.poses          # (100, 4, 4) float64, T_cam_grasp, same frame as points_cam
    best = grasps.kept().top(10)                                 # on the target area, best first

The cloud may come from a real camera 0.3-1.5 m away and hold any number of points from 64 up:
the sampler centres it, resamples it to the N points the network was trained on, and returns
poses in the input frame. Grasp frame: :mod:`cgs.geometry.conventions`.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import torch
from scipy.spatial import cKDTree

from cgs.geometry import center_points, check_cloud
from cgs.sampling.scene import (
    Plane,
    SeenSurface,
    as_plane,
    check_margin,
    collision_aware_order,
    gripper_collisions,
)

__all__ = ["MIN_POINTS", "PRETRAINED", "GraspSampler", "Grasps", "pretrained_path"]

MIN_POINTS = 64
"""Fewest cloud points :meth:`GraspSampler.sample` accepts."""

PRETRAINED: dict[str, str] = {
    "vcgs": "vcgs.ckpt",
    "graspnet": "graspnet.ckpt",
    "graspnet_tai": "graspnet_tai.ckpt",
    "evaluator": "evaluator.ckpt",
}
"""Shipped checkpoints in ``cgs/pretrained/`` (each with a model card ``<name>.md`` beside it)."""

SHIPPED_REFINE = 5
"""Refinement steps of the shipped learned samplers (:meth:`GraspSampler.from_pretrained`): on
the default benchmark set they lift vcgs's top-10 success at budget 100 from 53 to 81 %
(``experiments/table2/``)."""

SHIPPED_REFINE_ROUNDS = 5
"""Refinement rounds of the shipped learned samplers: while fewer than 10 grasps on the area are
free, the next ``refine_top`` are refined too (picked on the tuning set at budget 1000:
``experiments/grasp_quality/tune_rounds/``)."""

SHIPPED_OCCLUSION = {"depth": 0.05, "weight": 8.0}
"""The shipped samplers' occlusion cost, used when :meth:`GraspSampler.sample` is given the
camera (``viewpoint``): the unseen space up to ``depth`` metres behind the observed surface is
taken as occupied, and a grasp's share of its gripper's volume there costs ``weight`` times
that share. Picked on the tuning set (``experiments/grasp_quality/``)."""

SHIPPED_SNAP = {"margin": 0.003}
"""The shipped learned samplers' snap (:mod:`cgs.sampling.snap`): each raw grasp moves to the
nearest of 35 small shifts along its closing and approach axes whose open gripper, grown by
``margin`` metres, holds no observed point and closes on at least 3 (picked on the validation
objects of the default training store: ``experiments/grasp_quality/snap/``)."""

SHIPPED_LATENT_SCALE = {"vcgs": 0.75, "graspnet": 1.0, "graspnet_tai": 1.0}
"""The shipped learned samplers' prior temperature (``GraspSampler(latent_scale=...)``), picked
on the tuning set at budget 100 (``experiments/grasp_quality/latent/``): a cooler prior where it
raised the success of a random 10 of the kept grasps without lowering the top 10's by more than
a point; 1 (the prior the networks were trained against) elsewhere."""

SHIPPED_RERANK_TOP = 20
"""Grasps the shipped re-ranker re-orders: the best 20 on the target area of the ranking
before it (re-ordering more of them gained less on the tuning pool: ``experiments/grasp_quality/``)."""

RERANKER_FILE = "reranker.json"
"""The shipped re-ranker in ``cgs/pretrained/`` (card ``reranker.md``)."""

SAMPLERS = ("vcgs", "graspnet", "graspnet_tai", "antipodal")
"""Names :meth:`GraspSampler.from_pretrained` accepts."""


def pretrained_file(filename: str) -> Path:
    """Path of a shipped file in ``cgs/pretrained/`` (FileNotFoundError when it is missing)."""
    path = Path(str(resources.files("cgs") / "pretrained" / filename))
    if not path.is_file():
        raise FileNotFoundError(
            f"pretrained file {filename!r}: not at {path}; reinstall cgs with its shipped files "
            "(cgs/pretrained/README.md says how each is made)"
        )
    return path


def pretrained_path(name: str) -> Path:
    """Path of the shipped checkpoint ``name`` (a key of :data:`PRETRAINED`).

    Raises:
        ValueError: unknown name (the valid ones are listed).
        FileNotFoundError: the package was installed without its weights.
    """
    if name not in PRETRAINED:
        raise ValueError(f"name: expected one of {sorted(PRETRAINED)}, got {name!r}")
    path = Path(str(resources.files("cgs") / "pretrained" / PRETRAINED[name]))
    if not path.is_file():
        raise FileNotFoundError(
            f"pretrained {name!r}: no weights at {path}; rebuild them with `make pretrained`"
        )
    return path


@dataclass
class Grasps:
    """Grasps on one cloud, in the frame of the cloud they were sampled on.

    Attributes:
        poses: (n, 4, 4) float64 poses of the grasp frame (``T_frame_grasp``).
        scores: (n,) float64, higher is better (the evaluator's success probability, or the
            antipodal sampler's heuristic score).
        centers: (n, 3) float64 center grasp points (between the finger pads), same frame.
        on_target: (n,) bool, center within ``d`` of a target point.
        collides_points: (n,) bool, the open gripper encloses observed points (all False when
            the sampler was built with ``collision_check=False``).
        collides_plane: (n,) bool, the open gripper reaches below the support plane (all False
            without a plane).
        points_in_gripper: (n,) int64, observed points inside the open gripper's boxes.
        refined: refinement steps applied (0: the sampler's own grasps).
        occluded_share: (n,) float64, the share of the open gripper's volume in the unseen
            space just behind the observed surface (all 0 unless a ``viewpoint`` was given and
            the sampler's ``occlusion_depth`` is above 0).
        occlusion_weight: the ranking's cost per unit of ``occluded_share``
            (:attr:`ranking_scores`).
        rerank_probability: (n,) float64, the re-ranker's probability that the grasp holds,
            for the ``rerank_top`` best grasps on the target area; NaN for the others and
            without a re-ranker (:mod:`cgs.sampling.rerank`).
        snapped: (n,) bool, the snap moved the raw grasp to a free pose before it was scored
            (:mod:`cgs.sampling.snap`; all False when the sampler does not snap).
    """

    poses: np.ndarray
    scores: np.ndarray
    centers: np.ndarray
    on_target: np.ndarray
    collides_points: np.ndarray | None = None
    collides_plane: np.ndarray | None = None
    points_in_gripper: np.ndarray | None = None
    refined: int = 0
    occluded_share: np.ndarray | None = None
    occlusion_weight: float = 0.0
    rerank_probability: np.ndarray | None = None
    snapped: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = len(self.poses)
        if self.snapped is None:
            self.snapped = np.zeros(n, bool)
        if self.occluded_share is None:
            self.occluded_share = np.zeros(n)
        if self.rerank_probability is None:
            self.rerank_probability = np.full(n, np.nan)
        if self.collides_points is None:
            self.collides_points = np.zeros(n, bool)
        if self.collides_plane is None:
            self.collides_plane = np.zeros(n, bool)
        if self.points_in_gripper is None:
            self.points_in_gripper = np.zeros(n, np.int64)
        if self.poses.shape != (n, 4, 4):
            raise ValueError(f"poses: expected shape (n, 4, 4), got {self.poses.shape}")
        for name, shape in (
            ("scores", (n,)),
            ("centers", (n, 3)),
            ("on_target", (n,)),
            ("collides_points", (n,)),
            ("collides_plane", (n,)),
            ("points_in_gripper", (n,)),
            ("occluded_share", (n,)),
            ("rerank_probability", (n,)),
            ("snapped", (n,)),
        ):
            if getattr(self, name).shape != shape:
                raise ValueError(f"{name}: expected shape {shape}, got {getattr(self, name).shape}")

    def __len__(self) -> int:
        return len(self.poses)

    @property
    def collides(self) -> np.ndarray:
        """(n,) bool, colliding with the observed points or the support plane."""
        assert self.collides_points is not None and self.collides_plane is not None
        return self.collides_points | self.collides_plane

    @property
    def ranking_scores(self) -> np.ndarray:
        """(n,) what the grasps are ranked by within the free and the colliding ones: the score
        less ``occlusion_weight`` times ``occluded_share``; a re-ranked grasp scores 1 plus
        its ``rerank_probability`` instead, so the re-ranked ones (the best on the target
        area) come first, in the re-ranker's order (every other score is at most 1)."""
        assert self.occluded_share is not None and self.rerank_probability is not None
        base = self.scores - self.occlusion_weight * self.occluded_share
        p = self.rerank_probability
        return np.where(np.isfinite(p), 1.0 + p, base)

    def _take(self, idx: np.ndarray) -> Grasps:
        assert self.collides_points is not None and self.collides_plane is not None
        assert self.points_in_gripper is not None and self.occluded_share is not None
        assert self.rerank_probability is not None and self.snapped is not None
        return Grasps(
            self.poses[idx],
            self.scores[idx],
            self.centers[idx],
            self.on_target[idx],
            self.collides_points[idx],
            self.collides_plane[idx],
            self.points_in_gripper[idx],
            self.refined,
            self.occluded_share[idx],
            self.occlusion_weight,
            self.rerank_probability[idx],
            self.snapped[idx],
        )

    def order(self) -> np.ndarray:
        """Indices best first: free grasps before colliding ones, by :attr:`ranking_scores`
        within each (:func:`cgs.sampling.scene.collision_aware_order`)."""
        return collision_aware_order(self.ranking_scores, self.collides)

    def top(self, k: int) -> Grasps:
        """The ``k`` best grasps, best first: every free grasp before any colliding one, by
        :attr:`ranking_scores` within each (fewer when there are fewer)."""
        if isinstance(k, bool) or not isinstance(k, numbers.Integral) or k < 0:
            raise ValueError(f"k: expected an integer >= 0, got {k!r}")
        return self._take(self.order()[: int(k)])

    def kept(self) -> Grasps:
        """The grasps on the target area, order kept."""
        return self._take(np.flatnonzero(self.on_target))

    def free(self) -> Grasps:
        """The grasps colliding with nothing observed, order kept."""
        return self._take(np.flatnonzero(~self.collides))

    @property
    def problem(self) -> str | None:
        """Why these grasps cannot be executed as they are, or None: no grasp on the target
        area, or none there that is free of collisions."""
        on = self.on_target
        if not on.any():
            return f"none of the {len(self)} grasps is on the target area"
        if not (on & ~self.collides).any():
            return (
                f"no free grasp on the target area: all {int(on.sum())} on-target grasps "
                f"collide ({int((on & self.collides_points).sum())} enclose observed points, "
                f"{int((on & self.collides_plane).sum())} reach below the plane)"
            )
        return None


def _check_n(n: Any) -> int:
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 1:
        raise ValueError(f"n: expected an integer >= 1 (grasps to return), got {n!r}")
    return int(n)


def _check_seed(seed: Any) -> int:
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"seed: expected an integer >= 0, got {seed!r}")
    return int(seed)


def _check_mask(target_mask: Any, n_points: int) -> np.ndarray:
    if target_mask is None:
        return np.ones(n_points, bool)
    arr = np.asarray(target_mask)
    if arr.shape != (n_points,):
        raise ValueError(
            f"target_mask: expected shape ({n_points},) (one flag per point), got {arr.shape}"
        )
    if arr.dtype != bool:
        if not np.issubdtype(arr.dtype, np.number) or not np.isin(arr, (0, 1)).all():
            raise ValueError(
                f"target_mask: expected bool (or 0/1) flags, got dtype {arr.dtype} with other values"
            )
        arr = arr.astype(bool)
    if not arr.any():
        raise ValueError(
            "target_mask: expected at least one target point, got none (all False); pass "
            "None for the whole object"
        )
    return arr


class GraspSampler:
    """A grasp sampler (VCGS, GraspNet, GraspNet-TaI or antipodal) plus an optional evaluator.

    Build it with :meth:`from_pretrained` or :meth:`from_checkpoint`.

    Args:
        sampler: a :class:`~cgs.models.GraspCVAEModule` or an
            :class:`~cgs.sampling.AntipodalSampler`.
        evaluator: a :class:`~cgs.models.GraspEvaluatorModule` ranking the grasps, or None
            (CVAE grasps then score 0; antipodal grasps keep their heuristic score).
        d: a grasp is on the target area when its center is within ``d`` of a target point,
            metres (the paper's 2 cm).
        collision_check: flag grasps whose open gripper encloses observed points (the cloud
            given to :meth:`sample`, or its ``obstacles``) or reaches below a given support
            plane, and rank them after every free grasp (:meth:`Grasps.top`). On by default;
            False gives the paper's ranking by the evaluator's score alone.
        collision_margin: clearance in metres the gripper boxes are grown by (>= 0).
        collision_min_points: observed points inside the gripper that make a collision (>= 1;
            more tolerates depth noise).
        refine: refinement steps :meth:`sample` takes when its ``refine`` is None (>= 0; the
            shipped samplers: 5, with an evaluator; 0 without one).
        refine_top: at most this many grasps are refined per round: the best-scored ones on the
            target area (grasps off it are left as sampled), so that refinement costs the same
            at any ``n``.
        refine_rounds: while fewer than ``refine_min_free`` grasps on the target area are free
            of collisions after a round, the next ``refine_top`` best-scored ones on it are
            refined too, for at most this many rounds (1: the best ``refine_top`` only).
        refine_min_free: free grasps on the target area that end the rounds.
        occlusion_depth: with a ``viewpoint`` given to :meth:`sample`, the unseen space up to
            this many metres behind the observed surface is taken as occupied: each grasp's
            share of its open gripper's volume there (``Grasps.occluded_share``,
            :func:`cgs.sampling.scene.occluded_points`) costs ``occlusion_weight`` times that
            share in the ranking and in refinement; 0 turns the check off.
        occlusion_weight: that cost per unit of share (>= 0).
        occlusion_in_refinement: refinement climbs the score less that cost too (True), or
            the score alone, the cost acting in the ranking only (False).
        reranker: a :class:`~cgs.sampling.rerank.Reranker` (or the path of its file) that
            re-orders the ``rerank_top`` best grasps on the target area by its
            probability that they hold (the evaluator's score and the grasp's geometry against
            the cloud, :mod:`cgs.sampling.rerank`), or None (needs an evaluator; no effect with
            ``collision_check`` off, the paper's ranking).
        rerank_top: how many of the best grasps on the target area the re-ranker re-orders.
        snap: move each of a CVAE's raw grasps, before it is scored, to the nearest small shift
            along its closing and approach axes that is free of the observed points and the
            plane and closes on the points (:func:`cgs.sampling.snap.snap_grasps`); needs
            ``collision_check`` (off with it: the paper's protocol). The antipodal sampler's
            grasps are free by construction and are not moved.
        snap_margin: the snap's clearance, metres (>= 0).
        latent_scale: a CVAE's prior temperature: its latents are drawn from
            N(0, latent_scale^2 I) (> 0; 1 is the prior the network was trained against,
            below 1 trades diversity for grasps nearer the decoder's well-trained centre).
            The shipped samplers use :data:`SHIPPED_LATENT_SCALE`.
    """

    def __init__(
        self,
        sampler: Any,
        evaluator: Any = None,
        d: float = 0.02,
        collision_check: bool = True,
        collision_margin: float = 0.0,
        collision_min_points: int = 1,
        refine: int = 0,
        refine_top: int = 100,
        refine_rounds: int = 1,
        refine_min_free: int = 10,
        occlusion_depth: float = 0.0,
        occlusion_weight: float = 0.0,
        occlusion_in_refinement: bool = True,
        reranker: Any = None,
        rerank_top: int = SHIPPED_RERANK_TOP,
        snap: bool = False,
        snap_margin: float = SHIPPED_SNAP["margin"],
        latent_scale: float = 1.0,
    ) -> None:
        from cgs.models import GraspCVAEModule, GraspEvaluatorModule
        from cgs.models.components.cvae import check_latent_scale
        from cgs.sampling.antipodal import AntipodalSampler
        from cgs.sampling.rerank import Reranker

        if not isinstance(sampler, GraspCVAEModule | AntipodalSampler):
            raise ValueError(
                f"sampler: expected a GraspCVAEModule or an AntipodalSampler, got "
                f"{type(sampler).__name__}"
            )
        if evaluator is not None and not isinstance(evaluator, GraspEvaluatorModule):
            raise ValueError(
                f"evaluator: expected a GraspEvaluatorModule or None, got {type(evaluator).__name__}"
            )
        if not d > 0:
            raise ValueError(f"d: expected a distance > 0 in metres, got {d!r}")
        if isinstance(collision_min_points, bool) or not isinstance(
            collision_min_points, numbers.Integral
        ):
            raise ValueError(
                f"collision_min_points: expected an integer >= 1, got {collision_min_points!r}"
            )
        if collision_min_points < 1:
            raise ValueError(
                f"collision_min_points: expected an integer >= 1, got {collision_min_points}"
            )
        self.sampler = sampler
        self.evaluator = evaluator
        self.d = float(d)
        self.collision_check = bool(collision_check)
        self.collision_margin = check_margin(collision_margin)
        self.collision_min_points = int(collision_min_points)
        if not isinstance(snap, bool | np.bool_):
            raise ValueError(f"snap: expected True or False, got {snap!r}")
        self.snap = bool(snap)
        self.snap_margin = check_margin(snap_margin, "snap_margin")
        self.latent_scale = check_latent_scale(latent_scale)
        self.refine = _check_refine(refine, evaluator is not None)
        if isinstance(refine_top, bool) or not isinstance(refine_top, numbers.Integral):
            raise ValueError(f"refine_top: expected an integer >= 1, got {refine_top!r}")
        if refine_top < 1:
            raise ValueError(f"refine_top: expected an integer >= 1, got {refine_top}")
        self.refine_top = int(refine_top)
        for name, value in (("refine_rounds", refine_rounds), ("refine_min_free", refine_min_free)):
            if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 1:
                raise ValueError(f"{name}: expected an integer >= 1, got {value!r}")
        self.refine_rounds = int(refine_rounds)
        self.refine_min_free = int(refine_min_free)
        self.occlusion_depth = check_margin(occlusion_depth, "occlusion_depth")
        self.occlusion_weight = check_margin(occlusion_weight, "occlusion_weight", "a weight >= 0")
        self.occlusion_in_refinement = bool(occlusion_in_refinement)
        if isinstance(reranker, str | Path):
            reranker = Reranker.load(reranker)
        if reranker is not None and not isinstance(reranker, Reranker):
            raise ValueError(
                f"reranker: expected a Reranker, the path of its file or None, got "
                f"{type(reranker).__name__}"
            )
        if reranker is not None and evaluator is None:
            raise ValueError(
                "reranker: it weighs the evaluator's score, and the sampler has no evaluator; "
                "build it with an evaluator or pass reranker=None"
            )
        if isinstance(rerank_top, bool) or not isinstance(rerank_top, numbers.Integral):
            raise ValueError(f"rerank_top: expected an integer >= 1, got {rerank_top!r}")
        if rerank_top < 1:
            raise ValueError(f"rerank_top: expected an integer >= 1, got {rerank_top}")
        self.reranker = reranker
        self.rerank_top = int(rerank_top)
        if isinstance(sampler, GraspCVAEModule):
            sampler.eval()
            self.mode = sampler.input_mode
            self.num_points = int(sampler.hparams.get("num_points", 1024))
        else:
            self.mode = "antipodal"
            self.num_points = 0
        if evaluator is not None:
            evaluator.eval()
        hp = getattr(sampler, "hparams", None)
        self.gripper = str(hp.get("gripper", "panda")) if hp is not None else sampler.spec.name

    @property
    def uses_target(self) -> bool:
        """Whether the sampler itself sees the target area (VCGS, TaI, antipodal)."""
        return self.mode != "graspnet"

    @classmethod
    def from_pretrained(
        cls,
        name: str = "vcgs",
        evaluator: bool = True,
        weights: str | Path | None = None,
        **options: Any,
    ) -> GraspSampler:
        """A shipped sampler: ``"vcgs"``, ``"graspnet"``, ``"graspnet_tai"`` or ``"antipodal"``.

        Args:
            name: which sampler.
            evaluator: rank the learned samplers' grasps with the shipped evaluator (the
                antipodal sampler keeps its own geometric score).
            weights: a checkpoint of the same kind of network (``python -m cgs.train
                model=vcgs init_weights=...`` on your objects, say) sampling in place of the
                shipped weights, with everything else as shipped (evaluator, snap, refinement,
                re-ranker, the prior's temperature); None: the shipped weights.
            options: ``d``, ``collision_check``, ``collision_margin``,
                ``collision_min_points``, ``refine`` (default :data:`SHIPPED_REFINE` with the
                evaluator), ``refine_top``, ``occlusion_depth`` and ``occlusion_weight``
                (defaults :data:`SHIPPED_OCCLUSION`; they act only when :meth:`sample` is
                given the camera), ``reranker`` (default: the shipped one,
                :data:`RERANKER_FILE`, with the evaluator; None turns it off),
                ``rerank_top``, ``snap`` (default True), ``snap_margin`` (default
                :data:`SHIPPED_SNAP`) and ``latent_scale`` (default
                :data:`SHIPPED_LATENT_SCALE`; see the class).
        """
        from cgs.models import load_model
        from cgs.sampling.antipodal import AntipodalSampler

        if name not in SAMPLERS:
            raise ValueError(f"name: expected one of {list(SAMPLERS)}, got {name!r}")
        if name == "antipodal":
            if weights is not None:
                raise ValueError("weights: the antipodal sampler has no network weights")
            return cls(AntipodalSampler(), **options)
        kind = "tai" if name == "graspnet_tai" else name
        model = load_model(
            pretrained_path(name) if weights is None else weights,
            expected=[kind],
        )
        ev = load_model(pretrained_path("evaluator"), expected=["evaluator"]) if evaluator else None
        options.setdefault("refine", SHIPPED_REFINE if ev is not None else 0)
        options.setdefault("refine_rounds", SHIPPED_REFINE_ROUNDS)
        options.setdefault("occlusion_depth", SHIPPED_OCCLUSION["depth"])
        options.setdefault("occlusion_weight", SHIPPED_OCCLUSION["weight"])
        options.setdefault("snap", True)
        options.setdefault("latent_scale", SHIPPED_LATENT_SCALE[name])
        if ev is not None and "reranker" not in options:
            options["reranker"] = pretrained_file(RERANKER_FILE)
        return cls(model, ev, **options)

    @classmethod
    def from_checkpoint(
        cls, path: str | Path, evaluator: str | Path | None = None, d: float = 0.02, **options: Any
    ) -> GraspSampler:
        """A sampler from a CVAE checkpoint written by ``python -m cgs.train``.

        Args:
            path: checkpoint of a vcgs, graspnet or graspnet_tai model.
            evaluator: checkpoint of an evaluator ranking the grasps, or None.
            d: on-target distance, metres.
            options: ``collision_check``, ``collision_margin``, ``collision_min_points``,
                ``refine``, ``refine_top`` (no refinement unless asked), ``occlusion_*``,
                ``reranker`` (none unless given: the shipped one weighs the shipped
                evaluator's scores), ``rerank_top``, ``snap`` (off unless asked),
                ``snap_margin`` and ``latent_scale`` (1 unless asked: the prior itself).

        Raises:
            FileNotFoundError, cgs.models.CheckpointError: missing, garbage or wrong-kind files.
        """
        from cgs.models import load_model

        model = load_model(path, expected=["vcgs", "graspnet", "tai"])
        ev = load_model(evaluator, expected=["evaluator"]) if evaluator is not None else None
        return cls(model, ev, d, **options)

    def _network_cloud(
        self, points: np.ndarray, mask: np.ndarray, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        """The cloud resampled to the network's N points (mask carried along)."""
        n = self.num_points
        if self.mode == "tai":
            idx = np.flatnonzero(mask)
            pick = rng.choice(idx, size=n, replace=len(idx) < n)
            return points[pick], np.ones(n, bool)
        pick = rng.choice(len(points), size=n, replace=len(points) < n)
        return points[pick], mask[pick]

    def _snap(
        self, g: torch.Tensor, obstacles: np.ndarray, plane: Plane | None, centroid: np.ndarray
    ) -> tuple[torch.Tensor, np.ndarray]:
        """The grasps ``g`` (network frame: the input frame minus ``centroid``) snapped, and
        which of them moved."""
        from cgs.sampling.snap import snap_grasps

        local_plane = None
        if plane is not None:  # n . (p + c) + d = n . p + (d + n . c)
            local_plane = Plane(plane.normal, float(plane.offset + plane.normal @ centroid))
        res = snap_grasps(
            g.double().numpy(), obstacles, local_plane, self.gripper, margin=self.snap_margin
        )
        return torch.from_numpy(res.poses.astype(np.float32)), res.moved

    def sample(
        self,
        points: Any,
        target_mask: Any = None,
        n: int = 100,
        seed: int = 0,
        *,
        plane: Any = None,
        obstacles: Any = None,
        refine: int | None = None,
        viewpoint: Any = None,
    ) -> Grasps:
        """Sample exactly ``n`` grasps on a cloud, flagged and ready to rank.

        Args:
            points: (N, 3) float32/float64 cloud in metres, any frame (camera, object, world),
                N >= 64.
            target_mask: (N,) bool, True on the target area; None means the whole object.
            n: grasps to return (an integer >= 1).
            seed: seed of the sampler's randomness (an integer >= 0); same inputs and seed give
                the same grasps.
            plane: the support plane the object stands on (a
                :class:`~cgs.sampling.scene.Plane` or ``[a, b, c, d]`` with the normal towards
                the object), or None: grasps reaching below it are flagged.
            obstacles: (M, 3) observed points the open gripper must not enclose, same frame;
                None uses ``points`` (the object's own observed surface).
            refine: steps of evaluator-guided refinement (an integer >= 0; needs an
                evaluator; None: the sampler's ``refine``, 5 for the shipped ones): the
                ``refine_top`` best-scored grasps on the target area move up the evaluator's
                score with their centers kept within ``d`` of it, a step into collision refused
                and colliding grasps searching free space
                (:func:`cgs.sampling.refine.refine_grasps`).
            viewpoint: (3,) the position of the camera that saw ``obstacles`` (or ``points``),
                same frame: ``(0, 0, 0)`` for a cloud in the camera frame. With it, grasps
                reaching into the unseen space just behind the observed surface rank lower
                and refinement moves them out of it (``occlusion_depth``,
                ``occlusion_weight``), and the re-ranker uses its camera model. None: not
                known, no such cost.

        Returns:
            :class:`Grasps` in the frame of ``points``, in sampling order, with on-target and
            collision flags; :meth:`Grasps.top` ranks free grasps first. With a re-ranker (and
            ``collision_check`` on), the ``rerank_top`` best grasps on the target area carry
            its ``rerank_probability`` and rank first, in its order.

        Raises:
            ValueError: a bad cloud (shape, fewer than 64 points, NaN/inf, a scale far off
                metres such as millimetres), a mask of the wrong length or without a target
                point, a non-integer or non-positive ``n``, a negative ``seed``, a negative or
                non-integer ``refine`` (or ``refine`` without an evaluator), a plane that is
                not finite or not unit, obstacles that are not (M, 3) finite points, a
                viewpoint that is not 3 finite numbers.
        """
        pts = check_cloud(points, "points", min_points=MIN_POINTS)
        mask = _check_mask(target_mask, len(pts))
        n = _check_n(n)
        seed = _check_seed(seed)
        steps = self.refine if refine is None else _check_refine(refine, self.evaluator is not None)
        support = as_plane(plane)
        obs = pts if obstacles is None else _check_obstacles(obstacles)
        eye: Any = _check_viewpoint(viewpoint)
        if eye is not None and self.occlusion_depth > 0 and self.collision_check:
            eye = SeenSurface(obs, eye)  # built once: refinement asks about it every step
        rng = np.random.default_rng(seed)
        snapped = np.zeros(n, bool)
        centroid = pts.mean(axis=0)
        local = pts - centroid  # the network frame: the input frame translated to the centroid
        with torch.inference_mode():
            if self.mode == "antipodal":
                res = self.sampler.sample(local, mask, n, seed=seed)
                g = torch.from_numpy(res.grasps.astype(np.float32))
                scores = res.scores.astype(np.float64)
            else:
                net_pts, net_mask = self._network_cloud(local, mask, rng)
                x = torch.from_numpy(net_pts.astype(np.float32))
                feats = None
                if self.mode == "vcgs":
                    feats = torch.from_numpy(net_mask.astype(np.float32))[:, None]
                gen = torch.Generator().manual_seed(seed)
                g = self.sampler.sample(x, feats, n, generator=gen, latent_scale=self.latent_scale)
                if self.snap and self.collision_check:
                    g, snapped = self._snap(g, obs - centroid, support, centroid)
                scores = np.zeros(n)
            ev_pts = None
            if self.evaluator is not None:
                ev_n = int(self.evaluator.hparams.get("num_points", 1024))
                pick = rng.choice(len(local), size=ev_n, replace=len(local) < ev_n)
                ev_pts = torch.from_numpy(local[pick].astype(np.float32))
                scores = self.evaluator.score(ev_pts, g).double().numpy()
        if self.mode == "antipodal":
            poses = res.grasps.astype(np.float64)
        else:
            poses = g.double().numpy()
        poses[:, :3, 3] += centroid
        if steps and len(pts[mask]):
            from cgs.sampling.refine import refine_grasps

            assert ev_pts is not None
            # Refine the refine_top best-scored grasps on the area (colliding ones included:
            # refinement moves them into free space), so the cost is bounded at any n; grasps
            # off the area are left as sampled (refinement keeps an area's grasps on it, it
            # does not bring others onto it).
            c0 = np.asarray(center_points(poses, self.gripper), np.float64)
            d0, _ = cKDTree(pts[mask]).query(c0, k=1, distance_upper_bound=self.d * 1.0001)
            on0 = np.flatnonzero(d0 <= self.d)
            ranked = on0[np.argsort(-np.asarray(scores)[on0], kind="stable")]
            poses, scores = poses.copy(), np.asarray(scores, np.float64).copy()
            # Rounds: while fewer than refine_min_free grasps on the area are free, the next
            # refine_top best-scored ones are refined too (refine_rounds at most): a large
            # budget on a tabletop view, where most raw grasps reach through the table, gets
            # as many free grasps as a small one whose grasps were all refined.
            for r in range(self.refine_rounds):
                sel = ranked[r * self.refine_top : (r + 1) * self.refine_top]
                if not len(sel):
                    break
                if r and self.collision_check:
                    free = ~self.collisions(poses[on0], obs, support).any
                    if int(free.sum()) >= self.refine_min_free:
                        break
                out = refine_grasps(
                    self.evaluator,
                    ev_pts.numpy() + centroid.astype(np.float32),
                    poses[sel],
                    pts[mask],
                    steps=steps,
                    d=self.d,
                    obstacles=obs if self.collision_check else None,
                    plane=support,
                    gripper=self.gripper,
                    margin=self.collision_margin,
                    min_points=self.collision_min_points,
                    seed=seed + r,
                    viewpoint=eye if self.occlusion_in_refinement else None,
                    occlusion_depth=self.occlusion_depth,
                    occlusion_weight=self.occlusion_weight,
                )
                poses[sel], scores[sel] = out.poses, out.scores
        centers = np.asarray(center_points(poses, self.gripper), np.float64)
        dist, _ = cKDTree(pts[mask]).query(centers, k=1, distance_upper_bound=self.d * 1.0001)
        on_t = dist <= self.d
        flags = self.collisions(poses, obs, support, eye)
        rerank = None
        if self.reranker is not None and self.collision_check and on_t.any():
            from cgs.sampling.rerank import grasp_features

            # the rerank_top best on the area by the ranking before it (free ones first)
            scores = np.asarray(scores, np.float64)
            before = scores - self.occlusion_weight * flags.occluded_share
            order = collision_aware_order(before, flags.any)
            head = order[on_t[order]][: self.rerank_top]
            feats = grasp_features(
                poses[head], scores[head], obs, flags.any[head], eye, self.gripper
            )
            rerank = np.full(len(poses), np.nan)
            rerank[head] = self.reranker.probabilities(feats, camera=eye is not None)
        return Grasps(
            poses,
            scores,
            centers,
            on_t,
            flags.cloud,
            flags.plane,
            flags.cloud_points,
            refined=steps,
            occluded_share=flags.occluded_share,
            occlusion_weight=self.occlusion_weight,
            rerank_probability=rerank,
            snapped=snapped,
        )

    def collisions(
        self,
        poses: np.ndarray,
        obstacles: np.ndarray,
        plane: Plane | None,
        viewpoint: np.ndarray | SeenSurface | None = None,
    ) -> Any:
        """The :class:`~cgs.sampling.scene.CollisionFlags` of ``poses`` with this sampler's
        gripper and settings (all False when ``collision_check`` is off)."""
        if not self.collision_check:
            obstacles, plane, viewpoint = np.zeros((0, 3)), None, None
        return gripper_collisions(
            poses,
            obstacles,
            plane,
            self.gripper,
            self.collision_margin,
            self.collision_min_points,
            viewpoint,
            self.occlusion_depth,
        )


def _check_refine(refine: Any, has_evaluator: bool) -> int:
    if isinstance(refine, bool) or not isinstance(refine, numbers.Integral) or refine < 0:
        raise ValueError(f"refine: expected an integer >= 0 (refinement steps), got {refine!r}")
    if refine and not has_evaluator:
        raise ValueError(
            f"refine: {refine} steps need an evaluator to climb (the sampler has none); "
            "build it with an evaluator or pass refine=0"
        )
    return int(refine)


def _check_viewpoint(viewpoint: Any) -> np.ndarray | None:
    if viewpoint is None:
        return None
    try:
        eye = np.asarray(viewpoint, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"viewpoint: expected 3 finite numbers, got {viewpoint!r}") from None
    if eye.shape != (3,) or not np.isfinite(eye).all():
        raise ValueError(f"viewpoint: expected 3 finite numbers, got {viewpoint!r}")
    return eye


def _check_obstacles(obstacles: Any) -> np.ndarray:
    obs = np.asarray(obstacles, dtype=np.float64)
    if obs.ndim != 2 or obs.shape[1] != 3:
        raise ValueError(f"obstacles: expected (M, 3) points, got shape {obs.shape}")
    if not np.isfinite(obs).all():
        raise ValueError("obstacles: expected finite points, got NaN/inf")
    return obs
