"""The re-ranker: the evaluator's score and the grasp's geometry against the observed cloud,
weighed by a logistic model fitted on shake-tested grasps of the samplers themselves.

The evaluator scores a grasp from the points around it, without knowing where the camera was or
how much of the object lies between the fingers. Of the grasps the shipped samplers keep on a
tuning set, a ranking by the evaluator's score with colliding grasps last executes grasps that
hold 63 % of the time, while 80 % would be possible with the same grasps
(``experiments/grasp_quality/``). A few numbers per grasp, each cheap to measure on the cloud,
explain part of the rest:

- ``score_logit``: the evaluator's score as a logit;
- ``occluded_2cm``, ``occluded_5cm``, ``occluded_10cm``: the share of the open gripper's volume in
  the unseen space up to 2, 5 and 10 cm behind the observed surface (the camera must be known:
  :meth:`cgs.sampling.scene.SeenSurface.occluded_counts`);
- ``points_between`` (log 1 + count) and ``few_between`` (fewer than 3): observed points in the
  closing region, the space the fingers sweep;
- ``width_between``: their extent along the closing axis, over the hand's opening;
- ``off_centre``: how far their mean lies from the centre between the fingers, over half the
  opening (the hand pushes an off-centre object while closing);
- ``reach_between``: how far towards the palm they reach, over the finger length;
- ``near_5mm``, ``near_10mm``: log 1 + the observed points within 5 and 10 mm of the open
  gripper's boxes (clearance);
- ``view_cos``: the cosine between the approach axis and the camera's line of sight to the grasp
  center (camera known);
- ``collides``: the collision flag (observed points or the plane).

Two models share the file: one for a known camera, one without the camera's features.
:func:`fit_reranker` fits either; ``experiments/grasp_quality/reranker.py`` fits the shipped
ones (``cgs/pretrained/reranker.json``, card ``reranker.md``) and reports their gain with the
objects held out in turn.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cgs.geometry import GripperSpec, get_gripper
from cgs.sampling.scene import (
    SeenSurface,
    box_bounds,
    closing_region,
    grasp_frame_chunks,
    gripper_volume_points,
    inside_boxes,
)

__all__ = [
    "CAMERA_FEATURES",
    "FEATURES",
    "RerankModel",
    "Reranker",
    "fit_reranker",
    "grasp_features",
]

FEATURES = (
    "score_logit",
    "occluded_2cm",
    "occluded_5cm",
    "occluded_10cm",
    "points_between",
    "few_between",
    "width_between",
    "off_centre",
    "reach_between",
    "near_5mm",
    "near_10mm",
    "view_cos",
    "collides",
)
"""Every feature :func:`grasp_features` measures, in its column order."""

CAMERA_FEATURES = ("occluded_2cm", "occluded_5cm", "occluded_10cm", "view_cos")
"""The features that need the camera's position (0 without it)."""

OCCLUSION_DEPTHS = (0.02, 0.05, 0.1)
"""Metres behind the observed surface of the three ``occluded_*`` features."""

NEAR_MARGINS = (0.005, 0.01)
"""Clearances of the two ``near_*`` features, metres."""

SCORE_CLIP = 1e-4
"""Scores are clipped to [SCORE_CLIP, 1 - SCORE_CLIP] before the logit."""


def grasp_features(
    grasps: np.ndarray,
    scores: np.ndarray,
    observed: np.ndarray,
    collides: np.ndarray,
    viewpoint: np.ndarray | SeenSurface | None = None,
    gripper: str | GripperSpec = "panda",
) -> np.ndarray:
    """(G, len(FEATURES)) float64 features of each grasp (see the module's docstring).

    Args:
        grasps: (G, 4, 4) poses, the cloud's frame.
        scores: (G,) the evaluator's success probabilities.
        observed: (M, 3) the observed points (the object's cloud, or the scene's without its
            plane), same frame.
        collides: (G,) bool collision flags.
        viewpoint: the camera's position (3,), or a :class:`SeenSurface` of ``observed``, or
            None: the camera's features are 0.
        gripper: gripper name or spec.
    """
    g = np.asarray(grasps, np.float64)
    n = len(g)
    s = np.asarray(scores, np.float64)
    obs = np.asarray(observed, np.float64).reshape(-1, 3)
    c = np.asarray(collides, bool)
    if g.ndim != 3 or g.shape[1:] != (4, 4):
        raise ValueError(f"grasps: expected (G, 4, 4) poses, got {g.shape}")
    if s.shape != (n,) or c.shape != (n,):
        raise ValueError(f"scores, collides: expected ({n},) each, got {s.shape} and {c.shape}")
    spec = get_gripper(gripper)
    out = np.zeros((n, len(FEATURES)))
    col = {name: k for k, name in enumerate(FEATURES)}
    p = np.clip(s, SCORE_CLIP, 1 - SCORE_CLIP)
    out[:, col["score_logit"]] = np.log(p / (1 - p))
    out[:, col["collides"]] = c
    if not n:
        return out
    inner, half_y, z0, z1 = closing_region(spec)  # inner: the open finger's inner face
    lo, hi = box_bounds(spec)
    between = np.zeros(n)
    width = np.zeros(n)
    off = np.ones(n)
    reach = np.zeros(n)
    near = np.zeros((n, len(NEAR_MARGINS)))
    if len(obs):
        for a, x, y, z in grasp_frame_chunks(g, obs, lo, hi, max(NEAR_MARGINS)):
            b = slice(a, a + len(x))
            reg = (np.abs(x) < inner) & (np.abs(y) < half_y) & (z > z0) & (z < z1)
            cnt = reg.sum(axis=1)
            between[b] = cnt
            has = cnt > 0
            xs = np.where(reg, x, np.nan)
            with np.errstate(invalid="ignore"):
                xmin = np.nanmin(np.where(has[:, None], xs, 0.0), axis=1)
                xmax = np.nanmax(np.where(has[:, None], xs, 0.0), axis=1)
                xmean = np.nansum(np.where(reg, x, 0.0), axis=1) / np.maximum(cnt, 1)
                zmin = np.min(np.where(reg, z, z1), axis=1)
            width[b] = np.where(has, xmax - xmin, 0.0) / spec.max_opening
            off[b] = np.where(has, np.abs(xmean) / inner, 1.0)
            reach[b] = np.where(has, (z1 - zmin) / (z1 - z0), 0.0)
            for k, mg in enumerate(NEAR_MARGINS):
                near[b, k] = inside_boxes(x, y, z, lo - mg, hi + mg).sum(axis=1)
    out[:, col["points_between"]] = np.log1p(between)
    out[:, col["few_between"]] = between < 3
    out[:, col["width_between"]] = width
    out[:, col["off_centre"]] = off
    out[:, col["reach_between"]] = reach
    out[:, col["near_5mm"]] = np.log1p(near[:, 0])
    out[:, col["near_10mm"]] = np.log1p(near[:, 1])
    if viewpoint is not None and len(obs):
        seen = viewpoint if isinstance(viewpoint, SeenSurface) else SeenSurface(obs, viewpoint)
        counts = seen.occluded_counts(g, spec, OCCLUSION_DEPTHS)
        share = counts / len(gripper_volume_points(spec))
        for k, name in enumerate(("occluded_2cm", "occluded_5cm", "occluded_10cm")):
            out[:, col[name]] = share[:, k]
        centers = g[:, :3, :3] @ np.asarray(spec.center_point, np.float64) + g[:, :3, 3]
        ray = centers - seen.eye
        ray /= np.maximum(np.linalg.norm(ray, axis=1, keepdims=True), 1e-12)
        out[:, col["view_cos"]] = np.einsum("gi,gi->g", g[:, :3, 2], ray)
    return out


@dataclass
class RerankModel:
    """A logistic model over some of :data:`FEATURES`: ``bias + weights . (x - mean) / scale``."""

    features: list[str]
    mean: list[float]
    scale: list[float]
    weights: list[float]
    bias: float

    def __post_init__(self) -> None:
        k = len(self.features)
        unknown = [f for f in self.features if f not in FEATURES]
        if unknown:
            raise ValueError(f"features: unknown {unknown}; known: {list(FEATURES)}")
        for name in ("mean", "scale", "weights"):
            if len(getattr(self, name)) != k:
                raise ValueError(
                    f"{name}: expected {k} numbers (one per feature), got {len(getattr(self, name))}"
                )
        if not all(math.isfinite(v) for v in [*self.mean, *self.scale, *self.weights, self.bias]):
            raise ValueError("re-ranker: expected finite coefficients, got NaN/inf")
        if min(self.scale) <= 0:
            raise ValueError(f"scale: expected numbers > 0, got {self.scale}")

    def logits(self, features: np.ndarray) -> np.ndarray:
        """(G,) log-odds of success from (G, len(FEATURES)) :func:`grasp_features`."""
        cols = [FEATURES.index(f) for f in self.features]
        x = (np.asarray(features, np.float64)[:, cols] - np.asarray(self.mean)) / np.asarray(
            self.scale
        )
        return x @ np.asarray(self.weights) + self.bias


@dataclass
class Reranker:
    """The two models (``camera``: the camera is known; ``no_camera``) and where they came from.

    :meth:`probabilities` picks the model by whether the camera is known.
    """

    camera: RerankModel
    no_camera: RerankModel
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        bad = [f for f in self.no_camera.features if f in CAMERA_FEATURES]
        if bad:
            raise ValueError(f"no_camera: expected no camera features, got {bad}")

    def probabilities(self, features: np.ndarray, camera: bool) -> np.ndarray:
        """(G,) success probabilities of grasps with these :func:`grasp_features`."""
        z = (self.camera if camera else self.no_camera).logits(features)
        return 1.0 / (1.0 + np.exp(-np.clip(z, -50, 50)))

    def to_dict(self) -> dict[str, Any]:
        return {
            "version": 1,
            "camera": vars(self.camera),
            "no_camera": vars(self.no_camera),
            "meta": self.meta,
        }

    def save(self, path: str | Path) -> None:
        Path(path).write_text(json.dumps(self.to_dict(), indent=1) + "\n")

    @classmethod
    def load(cls, path: str | Path) -> Reranker:
        """Read a re-ranker written by :meth:`save`.

        Raises:
            FileNotFoundError: no such file.
            ValueError: not a re-ranker file (names the file and what is wrong).
        """
        p = Path(path)
        try:
            d = json.loads(p.read_text())
            if d.get("version") != 1:
                raise ValueError(f"expected version 1, got {d.get('version')!r}")
            return cls(RerankModel(**d["camera"]), RerankModel(**d["no_camera"]), d.get("meta", {}))
        except FileNotFoundError:
            raise
        except (ValueError, KeyError, TypeError, AttributeError) as e:
            raise ValueError(f"{p}: not a re-ranker file ({e})") from None


def fit_reranker(
    features: np.ndarray, success: np.ndarray, names: tuple[str, ...] = FEATURES, l2: float = 1e-3
) -> RerankModel:
    """A logistic model of ``success`` over the columns ``names`` of ``features``
    ((G, len(FEATURES)) :func:`grasp_features`), fitted by L-BFGS on standardised features with
    an L2 penalty ``l2`` on the weights (deterministic)."""
    import torch

    x = np.asarray(features, np.float64)[:, [FEATURES.index(f) for f in names]]
    y = np.asarray(success, np.float64)
    if len(x) != len(y) or len(y) < 2 or y.min() == y.max():
        raise ValueError(
            f"success: expected at least one success and one failure over {len(x)} grasps, "
            f"got {int(y.sum())} successes of {len(y)}"
        )
    mean = x.mean(axis=0)
    scale = x.std(axis=0)
    scale[scale < 1e-6] = 1.0
    xt = torch.tensor((x - mean) / scale)
    yt = torch.tensor(y)
    w = torch.zeros(x.shape[1], dtype=torch.float64, requires_grad=True)
    b = torch.zeros((), dtype=torch.float64, requires_grad=True)
    opt = torch.optim.LBFGS([w, b], max_iter=500, line_search_fn="strong_wolfe")

    def loss() -> torch.Tensor:
        opt.zero_grad()
        value = torch.nn.functional.binary_cross_entropy_with_logits(xt @ w + b, yt)
        value = value + l2 * (w * w).sum()
        value.backward()
        return value

    opt.step(loss)
    return RerankModel(
        list(names),
        mean.tolist(),
        scale.tolist(),
        w.detach().numpy().tolist(),
        float(b.detach()),
    )
