"""Bad inputs at the door of the geometry, sampling, data and benchmark layers.

Table-driven: one case per bad input. Each case asserts the error class and that the message
names the argument (the text before the colon is the argument's name). The file-system cases
also assert that nothing outside the store changed: every file under the test's folder is
fingerprinted (path, size, content hash) before and after.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import zarr
from hydra.errors import MissingConfigException
from omegaconf import OmegaConf

from cgs.benchmark import check_run_args
from cgs.data import CongStore, CongStoreWriter, StoreFormatError
from cgs.data.config import (
    CongConfig,
    GraspConfig,
    LabelConfig,
    RenderConfig,
    SplitConfig,
    StoreConfig,
    to_generate_config,
)
from cgs.data.cong import target_areas
from cgs.data.grasps import gripper_collides, perturb_grasps
from cgs.data.pipeline import generate
from cgs.data.split import assign_splits
from cgs.data.store import remove_store
from cgs.data.testing import synthetic_record, tiny_config
from cgs.data.verify import main as verify_main
from cgs.evaluation.config import BenchmarkConfig
from cgs.geometry import (
    ball_neighbourhood,
    ball_query,
    center_points,
    check_cloud,
    check_rigid,
    control_points,
    euler_to_matrix,
    farthest_point_sampling,
    get_gripper,
    matrix_to_pose7,
    matrix_to_quaternion,
    normalize_quaternion,
    on_target,
    pose7_to_matrix,
    quaternion_to_matrix,
    random_quaternions,
    rt_to_matrix,
)
from cgs.sampling.antipodal import AntipodalSampler
from cgs.sampling.base import SampleResult

RNG = np.random.default_rng(0)
CLOUD = RNG.uniform(-0.05, 0.05, (256, 3)) + np.array([0.0, 0.0, 0.5])  # a 10 cm object 0.5 m away
MASK = np.zeros(256, bool)
MASK[:40] = True
POSE = np.tile(np.eye(4), (5, 1, 1))
POSE[:, :3, 3] = RNG.uniform(-0.05, 0.05, (5, 3))


def _with(a: np.ndarray, index: Any, value: float) -> np.ndarray:
    b = np.array(a, dtype=np.float64, copy=True)
    b[index] = value
    return b


def _scaled_pose(s: float) -> np.ndarray:
    p = POSE.copy()
    p[:, :3, :3] *= s
    return p


def _reflected_rot() -> np.ndarray:
    return np.diag([1.0, 1.0, -1.0])


def _sheared_pose() -> np.ndarray:
    p = POSE.copy()
    p[:, 0, 1] = 0.3
    return p


def _sample(**kw: Any) -> Callable[[], Any]:
    args = {"points": CLOUD, "target_mask": MASK, "num": 10, "seed": 0} | kw
    return lambda: AntipodalSampler().sample(**args)


def _bench_args(**kw: Any) -> Callable[[], Any]:
    cfg = OmegaConf.create({"store": "/tmp/some.zarr", "budget": 100, "seed": 0} | kw)
    return lambda: check_run_args(cfg)


def _generate_config(**kw: Any) -> Callable[[], Any]:
    return lambda: dataclasses.replace(tiny_config("/tmp/unused.zarr"), **kw)


def _to_generate(d: dict[str, Any]) -> Callable[[], Any]:
    base = {"out": "/tmp/unused.zarr", "objects": {"kind": "builtin", "count": 3}}
    return lambda: to_generate_config(base | d)


# (callable, error class, regex the message must match: it starts with the argument's name)
CASES = [
    # --- geometry: poses, rotations, quaternions -------------------------------------------
    pytest.param(
        lambda: pose7_to_matrix(np.array([1, 0, 0, 0, np.nan, 0, 0.0])),
        ValueError,
        r"^pose: expected finite",
        id="pose7-nan-translation",
    ),
    pytest.param(
        lambda: pose7_to_matrix(np.array([1, 0, 0, 0, 0, np.inf, 0.0])),
        ValueError,
        r"^pose: expected finite",
        id="pose7-inf-translation",
    ),
    pytest.param(
        lambda: pose7_to_matrix(np.array([np.nan, 0, 0, 0, 0, 0, 0.0])),
        ValueError,
        r"^pose: expected finite",
        id="pose7-nan-quaternion",
    ),
    pytest.param(
        lambda: pose7_to_matrix(np.zeros(7)),
        ValueError,
        r"^pose \(its quaternion part\): expected non-zero",
        id="pose7-zero-quaternion",
    ),
    pytest.param(
        lambda: pose7_to_matrix(np.zeros(6)), ValueError, r"^pose: expected shape", id="pose7-shape"
    ),
    pytest.param(
        lambda: euler_to_matrix(np.array([0.1, np.nan, 0.0])),
        ValueError,
        r"^angles: expected finite",
        id="euler-nan",
    ),
    pytest.param(
        lambda: euler_to_matrix(np.array([np.inf, 0.0, 0.0])),
        ValueError,
        r"^angles: expected finite",
        id="euler-inf",
    ),
    pytest.param(
        lambda: euler_to_matrix(np.zeros(4)),
        ValueError,
        r"^angles: expected shape",
        id="euler-shape",
    ),
    pytest.param(
        lambda: rt_to_matrix(np.eye(3), np.array([0, np.nan, 0.0])),
        ValueError,
        r"^trans: expected finite",
        id="rt-nan-trans",
    ),
    pytest.param(
        lambda: rt_to_matrix(_with(np.eye(3), (0, 0), np.inf), np.zeros(3)),
        ValueError,
        r"^rot: expected finite",
        id="rt-inf-rot",
    ),
    pytest.param(
        lambda: rt_to_matrix(1000 * np.eye(3), np.zeros(3)),
        ValueError,
        r"^rot: expected .*rotation",
        id="rt-scaled-rot",
    ),
    pytest.param(
        lambda: rt_to_matrix(_reflected_rot(), np.zeros(3)),
        ValueError,
        r"^rot: expected .*det \+1",
        id="rt-reflection",
    ),
    pytest.param(
        lambda: rt_to_matrix(np.eye(3), np.zeros(2)),
        ValueError,
        r"^trans: expected shape",
        id="rt-trans-shape",
    ),
    pytest.param(
        lambda: matrix_to_quaternion(np.zeros((3, 3))),
        ValueError,
        r"^m: expected .*rotation",
        id="m2q-zero-matrix",
    ),
    pytest.param(
        lambda: matrix_to_quaternion(1000 * np.eye(3)),
        ValueError,
        r"^m: expected .*rotation",
        id="m2q-scaled",
    ),
    pytest.param(
        lambda: matrix_to_quaternion(_with(np.eye(3), (1, 1), np.nan)),
        ValueError,
        r"^m: expected finite",
        id="m2q-nan",
    ),
    pytest.param(
        lambda: matrix_to_quaternion(np.zeros((3, 4))),
        ValueError,
        r"^m: expected shape",
        id="m2q-shape",
    ),
    pytest.param(
        lambda: matrix_to_pose7(_scaled_pose(0.001)),
        ValueError,
        r"^mat: expected .*rigid",
        id="m2pose7-scaled",
    ),
    pytest.param(
        lambda: matrix_to_pose7(_with(POSE, (0, 0, 3), np.nan)),
        ValueError,
        r"^mat: expected finite",
        id="m2pose7-nan",
    ),
    pytest.param(
        lambda: quaternion_to_matrix(np.zeros(4)),
        ValueError,
        r"^q: expected non-zero",
        id="q2m-zero",
    ),
    pytest.param(
        lambda: quaternion_to_matrix(np.array([np.nan, 0, 0, 0.0])),
        ValueError,
        r"^q: expected finite",
        id="q2m-nan",
    ),
    pytest.param(
        lambda: normalize_quaternion(np.zeros(3)),
        ValueError,
        r"^q: expected shape",
        id="normalize-shape",
    ),
    pytest.param(
        lambda: normalize_quaternion("wxyz"),
        TypeError,
        r"^q: expected a numpy array",
        id="normalize-type",
    ),
    pytest.param(
        lambda: random_quaternions(-1),
        ValueError,
        r"^n: expected a whole number",
        id="random-q-negative",
    ),
    pytest.param(
        lambda: random_quaternions(2.5),
        ValueError,
        r"^n: expected a whole number",
        id="random-q-fraction",
    ),
    pytest.param(
        lambda: check_rigid(_scaled_pose(2.0)),
        ValueError,
        r"^poses: expected rigid",
        id="check-rigid-scaled",
    ),
    # --- geometry: gripper points and target areas -----------------------------------------
    pytest.param(
        lambda: center_points(_scaled_pose(1000.0)),
        ValueError,
        r"^poses: expected .*rigid",
        id="center-points-rot-x1000",
    ),
    pytest.param(
        lambda: center_points(_with(POSE, (1, 0, 3), np.nan)),
        ValueError,
        r"^poses: expected finite",
        id="center-points-nan",
    ),
    pytest.param(
        lambda: center_points(np.zeros((5, 3, 4))),
        ValueError,
        r"^poses: expected shape",
        id="center-points-shape",
    ),
    pytest.param(
        lambda: control_points(_sheared_pose()),
        ValueError,
        r"^poses: expected .*rigid",
        id="control-points-sheared",
    ),
    pytest.param(
        lambda: center_points(POSE, "robotiq"),
        ValueError,
        r"^gripper: unknown name 'robotiq'.*panda",
        id="center-points-unknown-gripper",
    ),
    pytest.param(
        lambda: get_gripper("robotiq"),
        ValueError,
        r"^gripper: unknown name",
        id="get-gripper-unknown",
    ),
    pytest.param(
        lambda: on_target(POSE, CLOUD[:10], d=float("nan")),
        ValueError,
        r"^d: expected a finite number",
        id="on-target-d-nan",
    ),
    pytest.param(
        lambda: on_target(POSE, CLOUD[:10], d=float("inf")),
        ValueError,
        r"^d: expected a finite number",
        id="on-target-d-inf",
    ),
    pytest.param(
        lambda: on_target(POSE, CLOUD[:10], d=-0.01),
        ValueError,
        r"^d: expected a number >= 0",
        id="on-target-d-negative",
    ),
    pytest.param(
        lambda: on_target(POSE, CLOUD[:10], d="2cm"),
        ValueError,
        r"^d: expected a finite number",
        id="on-target-d-string",
    ),
    pytest.param(
        lambda: on_target(POSE, _with(CLOUD[:10], (0, 0), np.nan)),
        ValueError,
        r"^target_points: expected finite",
        id="on-target-points-nan",
    ),
    pytest.param(
        lambda: on_target(POSE, CLOUD[:10, :2]),
        ValueError,
        r"^target_points: expected shape",
        id="on-target-points-shape",
    ),
    pytest.param(
        lambda: on_target(_scaled_pose(1000.0), CLOUD[:10]),
        ValueError,
        r"^poses: expected .*rigid",
        id="on-target-poses-scaled",
    ),
    pytest.param(
        lambda: ball_query(CLOUD[None], CLOUD[None, :4], float("nan"), 8),
        ValueError,
        r"^radius: expected a finite number",
        id="ball-query-radius-nan",
    ),
    pytest.param(
        lambda: ball_query(CLOUD[None], CLOUD[None, :4], 0.0, 8),
        ValueError,
        r"^radius: expected a number > 0",
        id="ball-query-radius-zero",
    ),
    pytest.param(
        lambda: ball_query(CLOUD[None], CLOUD[None, :4], 0.02, 2.5),
        ValueError,
        r"^nsample: expected a whole number",
        id="ball-query-nsample-fraction",
    ),
    pytest.param(
        lambda: ball_query(CLOUD[None], CLOUD[None, :4], 0.02, 0),
        ValueError,
        r"^nsample: expected a whole number >= 1",
        id="ball-query-nsample-zero",
    ),
    pytest.param(
        lambda: ball_query(_with(CLOUD, (3, 1), np.nan)[None], CLOUD[None, :4], 0.02, 8),
        ValueError,
        r"^points: expected finite",
        id="ball-query-points-nan",
    ),
    pytest.param(
        lambda: ball_query(CLOUD, CLOUD[:4], 0.02, 8),
        ValueError,
        r"^points, centers: expected \(B, N, 3\)",
        id="ball-query-unbatched",
    ),
    pytest.param(
        lambda: ball_neighbourhood(CLOUD, CLOUD[0], float("nan")),
        ValueError,
        r"^radius: expected a finite number",
        id="ball-neighbourhood-radius-nan",
    ),
    pytest.param(
        lambda: ball_neighbourhood(CLOUD, CLOUD[0], -1.0),
        ValueError,
        r"^radius: expected a number >= 0",
        id="ball-neighbourhood-radius-negative",
    ),
    pytest.param(
        lambda: farthest_point_sampling(CLOUD, 2.5),
        ValueError,
        r"^k: expected a whole number",
        id="fps-k-fraction",
    ),
    pytest.param(
        lambda: farthest_point_sampling(CLOUD, 0),
        ValueError,
        r"^k: expected a whole number >= 1",
        id="fps-k-zero",
    ),
    pytest.param(
        lambda: farthest_point_sampling(CLOUD, 1000),
        ValueError,
        r"^k: expected 1 <= k <= N = 256",
        id="fps-k-too-many",
    ),
    pytest.param(
        lambda: farthest_point_sampling(_with(CLOUD, (0, 0), np.inf), 4),
        ValueError,
        r"^points: expected finite",
        id="fps-points-inf",
    ),
    pytest.param(
        lambda: check_cloud(CLOUD * 1000),
        ValueError,
        r"^points: expected metres.*millimetres",
        id="check-cloud-mm",
    ),
    # --- sampling ------------------------------------------------------------------------------
    pytest.param(
        _sample(points=CLOUD * 1000),
        ValueError,
        r"^points: expected metres",
        id="antipodal-cloud-in-mm",
    ),
    pytest.param(
        _sample(points=_with(CLOUD, (5, 2), np.nan)),
        ValueError,
        r"^points: expected finite",
        id="antipodal-cloud-nan",
    ),
    pytest.param(
        _sample(points=CLOUD[:, :2]),
        ValueError,
        r"^points: expected shape",
        id="antipodal-cloud-shape",
    ),
    pytest.param(
        _sample(points=CLOUD[:2]),
        ValueError,
        r"^points: expected at least 3 points",
        id="antipodal-cloud-too-small",
    ),
    pytest.param(
        _sample(target_mask=np.zeros(256, bool)),
        ValueError,
        r"^target_mask: expected at least one True",
        id="antipodal-empty-target",
    ),
    pytest.param(
        _sample(target_mask=MASK[:100]),
        ValueError,
        r"^target_mask: expected shape \(256,\)",
        id="antipodal-mask-length",
    ),
    pytest.param(
        _sample(target_mask=np.full(256, 0.5)),
        ValueError,
        r"^target_mask: expected bool",
        id="antipodal-mask-not-binary",
    ),
    pytest.param(
        _sample(num=2.5), ValueError, r"^num: expected a whole number", id="antipodal-num-fraction"
    ),
    pytest.param(
        _sample(num=-10),
        ValueError,
        r"^num: expected a whole number >= 1",
        id="antipodal-num-negative",
    ),
    pytest.param(
        _sample(num=0), ValueError, r"^num: expected a whole number >= 1", id="antipodal-num-zero"
    ),
    pytest.param(
        _sample(num="abc"), ValueError, r"^num: expected a whole number", id="antipodal-num-string"
    ),
    pytest.param(
        _sample(num=True), ValueError, r"^num: expected a whole number", id="antipodal-num-bool"
    ),
    pytest.param(
        _sample(seed=-1),
        ValueError,
        r"^seed: expected a whole number >= 0",
        id="antipodal-seed-negative",
    ),
    pytest.param(
        _sample(seed=0.5),
        ValueError,
        r"^seed: expected a whole number",
        id="antipodal-seed-fraction",
    ),
    pytest.param(
        lambda: AntipodalSampler(tube_radius=float("nan")),
        ValueError,
        r"^tube_radius: expected a finite number",
        id="antipodal-tube-nan",
    ),
    pytest.param(
        lambda: AntipodalSampler(tube_radius=0),
        ValueError,
        r"^tube_radius: expected a number > 0",
        id="antipodal-tube-zero",
    ),
    pytest.param(
        lambda: AntipodalSampler(normal_k=2.5),
        ValueError,
        r"^normal_k: expected a whole number",
        id="antipodal-normal-k-fraction",
    ),
    pytest.param(
        lambda: AntipodalSampler(depth_range=(0.01, -0.01)),
        ValueError,
        r"^depth_range: expected \(min, max\) with min <= max",
        id="antipodal-depth-range-order",
    ),
    pytest.param(
        lambda: AntipodalSampler(depth_range=(float("nan"), 0.0)),
        ValueError,
        r"^depth_range\[0\]: expected a finite",
        id="antipodal-depth-range-nan",
    ),
    pytest.param(
        lambda: AntipodalSampler(gripper="robotiq"),
        ValueError,
        r"^gripper: unknown name",
        id="antipodal-unknown-gripper",
    ),
    pytest.param(
        lambda: SampleResult(_with(POSE, (0, 0, 3), np.nan), np.zeros(5)),
        ValueError,
        r"^grasps: expected finite",
        id="result-nan-grasps",
    ),
    pytest.param(
        lambda: SampleResult(POSE, np.full(5, np.nan)),
        ValueError,
        r"^scores: expected numbers",
        id="result-nan-scores",
    ),
    pytest.param(
        lambda: SampleResult(POSE, np.zeros(4)),
        ValueError,
        r"^scores: expected \(5,\)",
        id="result-scores-length",
    ),
    pytest.param(
        lambda: SampleResult(POSE, np.zeros(5)).top(-1),
        ValueError,
        r"^k: expected a whole number >= 0",
        id="result-top-negative",
    ),
    pytest.param(
        lambda: SampleResult(POSE, np.zeros(5)).select(np.ones(4, bool)),
        ValueError,
        r"^mask: expected \(5,\) bool",
        id="result-select-mask",
    ),
    # --- benchmark protocol ---------------------------------------------------------------------
    pytest.param(
        _bench_args(budget=2.5),
        ValueError,
        r"^budget: expected a whole number",
        id="bench-budget-2.5",
    ),
    pytest.param(
        _bench_args(budget="abc"),
        ValueError,
        r"^budget: expected a whole number",
        id="bench-budget-abc",
    ),
    pytest.param(
        _bench_args(budget=0),
        ValueError,
        r"^budget: expected a whole number >= 1",
        id="bench-budget-zero",
    ),
    pytest.param(
        _bench_args(budget=-5),
        ValueError,
        r"^budget: expected a whole number >= 1",
        id="bench-budget-negative",
    ),
    pytest.param(
        _bench_args(seed=-1),
        ValueError,
        r"^seed: expected a whole number >= 0",
        id="bench-seed-negative",
    ),
    pytest.param(
        _bench_args(seed=1.5),
        ValueError,
        r"^seed: expected a whole number",
        id="bench-seed-fraction",
    ),
    pytest.param(
        _bench_args(store="???"), ValueError, r"^store: expected the path", id="bench-store-missing"
    ),
    pytest.param(
        lambda: BenchmarkConfig(on_target_d=float("nan")),
        ValueError,
        r"^benchmark.on_target_d: expected a finite",
        id="bench-on-target-d-nan",
    ),
    pytest.param(
        lambda: BenchmarkConfig(split="holdout"),
        ValueError,
        r"^benchmark.split: expected",
        id="bench-split-unknown",
    ),
    pytest.param(
        lambda: BenchmarkConfig(top_k=0),
        ValueError,
        r"^benchmark.top_k: expected >= 1",
        id="bench-top-k-zero",
    ),
    pytest.param(
        lambda: BenchmarkConfig(pick="random"),
        ValueError,
        r"^benchmark.pick: expected one of \[.keyed., .spread.\], got .random.",
        id="bench-pick-unknown",
    ),
    # --- generation config ----------------------------------------------------------------------
    pytest.param(
        _generate_config(seed=-1),
        ValueError,
        r"^generate.seed: expected >= 0",
        id="generate-seed-negative",
    ),
    pytest.param(
        _generate_config(workers=0),
        ValueError,
        r"^generate.workers: expected > 0",
        id="generate-workers-zero",
    ),
    pytest.param(
        _generate_config(job_index=2, num_jobs=2),
        ValueError,
        r"^generate.job_index: expected",
        id="generate-job-index",
    ),
    pytest.param(
        _generate_config(out=""),
        ValueError,
        r"^out: expected a store path",
        id="generate-out-empty",
    ),
    pytest.param(
        lambda: LabelConfig(seed=-1),
        ValueError,
        r"^label.seed: expected >= 0",
        id="label-seed-negative",
    ),
    pytest.param(
        lambda: LabelConfig(method="flex"),
        ValueError,
        r"^label.method: expected one of",
        id="label-method-unknown",
    ),
    pytest.param(
        lambda: SplitConfig(seed=-3),
        ValueError,
        r"^split.seed: expected >= 0",
        id="split-seed-negative",
    ),
    pytest.param(
        lambda: SplitConfig(val_fraction=0.6, test_fraction=0.5),
        ValueError,
        r"^split: expected val_fraction \+ test_fraction < 1",
        id="split-fractions",
    ),
    pytest.param(
        lambda: RenderConfig(num_points=1004),
        ValueError,
        r"^render.num_points: expected a multiple of 8",
        id="render-num-points",
    ),
    pytest.param(
        lambda: RenderConfig(views=0),
        ValueError,
        r"^render.views: expected > 0",
        id="render-views-zero",
    ),
    pytest.param(
        lambda: CongConfig(d=float("nan")), ValueError, r"^cong.d: expected >= 0", id="cong-d-nan"
    ),
    pytest.param(
        lambda: CongConfig(radius_ref="radius"),
        ValueError,
        r"^cong.radius_ref: expected one of",
        id="cong-radius-ref",
    ),
    pytest.param(
        lambda: GraspConfig(depth_range=[0.1, 0.05]),
        ValueError,
        r"^grasps.depth_range: expected",
        id="grasps-depth-range",
    ),
    pytest.param(
        lambda: StoreConfig(clevel=0),
        ValueError,
        r"^store.clevel: expected 1..9",
        id="store-clevel",
    ),
    pytest.param(
        _to_generate({"objects": {"kind": "builtin", "count": 3, "seed": -1}}),
        ValueError,
        r"^objects.seed: expected >= 0",
        id="objects-seed-negative",
    ),
    pytest.param(
        _to_generate({"objects": {"kind": "shapenet"}}),
        ValueError,
        r"^objects.kind: expected one of",
        id="objects-kind-unknown",
    ),
    pytest.param(
        _to_generate({"objects": None}),
        ValueError,
        r"^objects: expected an object set",
        id="objects-missing",
    ),
    pytest.param(
        _to_generate({"workerz": 2}),
        ValueError,
        r"^generate config: unknown keys \['workerz'\]",
        id="generate-unknown-key",
    ),
    # --- data: pipeline stages ----------------------------------------------------------------
    pytest.param(
        lambda: target_areas(CLOUD * 1000, CLOUD[:5], 8, 0.1, 0.02, RNG),
        ValueError,
        r"^points: expected metres",
        id="cong-points-in-mm",
    ),
    pytest.param(
        lambda: target_areas(CLOUD, _with(CLOUD[:5], (0, 0), np.nan), 8, 0.1, 0.02, RNG),
        ValueError,
        r"^grasp_centres: expected finite",
        id="cong-centres-nan",
    ),
    pytest.param(
        lambda: target_areas(CLOUD, CLOUD[:5], 2.5, 0.1, 0.02, RNG),
        ValueError,
        r"^num_queries: expected a whole number",
        id="cong-num-queries-fraction",
    ),
    pytest.param(
        lambda: target_areas(CLOUD, CLOUD[:5], 8, float("nan"), 0.02, RNG),
        ValueError,
        r"^radius_max: expected a finite number",
        id="cong-radius-max-nan",
    ),
    pytest.param(
        lambda: target_areas(CLOUD, CLOUD[:5], 8, 0.1, float("nan"), RNG),
        ValueError,
        r"^d: expected a finite number",
        id="cong-d-nan-call",
    ),
    pytest.param(
        lambda: gripper_collides(_scaled_pose(1000.0), CLOUD),
        ValueError,
        r"^poses: expected rigid",
        id="collides-poses-scaled",
    ),
    pytest.param(
        lambda: gripper_collides(POSE, CLOUD * 1000),
        ValueError,
        r"^surface: expected metres",
        id="collides-surface-in-mm",
    ),
    pytest.param(
        lambda: perturb_grasps(POSE, -1, GraspConfig(), RNG),
        ValueError,
        r"^n: expected a whole number >= 0",
        id="perturb-n-negative",
    ),
    pytest.param(
        lambda: perturb_grasps(POSE, 2.5, GraspConfig(), RNG),
        ValueError,
        r"^n: expected a whole number",
        id="perturb-n-fraction",
    ),
    pytest.param(
        lambda: perturb_grasps(_sheared_pose(), 3, GraspConfig(), RNG),
        ValueError,
        r"^poses: expected rigid",
        id="perturb-poses-sheared",
    ),
    # --- data: splits, writer, reader -----------------------------------------------------------
    pytest.param(
        lambda: assign_splits(["a", "a"], SplitConfig()),
        ValueError,
        r"^names: expected unique",
        id="splits-duplicate-names",
    ),
    pytest.param(
        lambda: CongStore("/nonexistent/cong.zarr"),
        StoreFormatError,
        r"does not exist",
        id="reader-missing-path",
    ),
]


@pytest.mark.parametrize(("call", "error", "match"), CASES)
def test_bad_input_is_refused_naming_the_argument(
    call: Callable[[], Any], error: type[Exception], match: str
) -> None:
    with pytest.raises(error, match=match):
        call()


# ------------------------------------------------------------------------------ file system


def _fingerprint(root: Path) -> dict[str, tuple[int, str]]:
    out = {}
    for p in sorted(root.rglob("*")):
        if p.is_file():
            out[str(p.relative_to(root))] = (
                p.stat().st_size,
                hashlib.sha1(p.read_bytes()).hexdigest(),
            )
        elif p.is_dir():
            out[str(p.relative_to(root)) + "/"] = (0, "")
    return out


def _user_folder(root: Path) -> Path:
    d = root / "mine"
    (d / "notes").mkdir(parents=True)
    (d / "thesis.tex").write_text("my work")
    (d / "stats.json").write_text('{"mine": true}')
    (d / "notes" / "draft.abc123.partial").write_text("keep me")
    return d


def _small_store(path: Path, finish: bool = True) -> Path:
    w = CongStoreWriter(path, 1024, StoreConfig(), {"config_hash": "x"})
    rng = np.random.default_rng(0)
    w.append(
        synthetic_record(0, rng, views=1, areas_per_view=2, grasps=10, positives_per_area=2),
        "train",
    )
    if finish:
        w.finish({"summary": {}})
    return path


def _gen(out: Path | str, overwrite: bool = False) -> Any:
    return generate(dataclasses.replace(tiny_config(out, label="geometric"), overwrite=overwrite))


def _old_version_store(root: Path) -> None:
    meta = _small_store(root / "old.zarr") / "zarr.json"
    d = json.loads(meta.read_text())
    d["attributes"]["format_version"] = 1
    meta.write_text(json.dumps(d))


def _store_with_user_file(root: Path) -> None:
    (_small_store(root / "s.zarr") / "my_results.csv").write_text("1,2,3")


def _other_zarr_group(root: Path) -> None:
    zarr.open_group(str(root / "other.zarr"), mode="w").attrs["format"] = "lerobot"


def _foreign_shards(root: Path) -> None:
    (root / "out" / "shards").mkdir(parents=True)
    (root / "out" / "shards" / "000000.npz").write_text("someone else's shard")


def _in(sub: str, call: Callable[[Path], Any]) -> Callable[[Path], Any]:
    """Run ``call`` from the working folder ``root / sub``."""

    def run(root: Path) -> Any:
        os.chdir(root / sub)
        return call(root)

    return run


# (lay out the folder, the call that must fail, error class, regex naming the argument)
FS_CASES = [
    pytest.param(
        _user_folder,
        lambda r: _gen(r / "mine"),
        ValueError,
        r"^out: expected an empty folder or a CONG store.*thesis.tex",
        id="fs-user-folder",
    ),
    pytest.param(
        _user_folder,
        lambda r: _gen(r / "mine", overwrite=True),
        ValueError,
        r"^out: overwrite=true removes only a CONG store.*thesis.tex",
        id="fs-user-folder-overwrite",
    ),
    pytest.param(
        _user_folder,
        _in("mine", lambda r: _gen(".", overwrite=True)),
        ValueError,
        r"^out: overwrite=true removes only a CONG store",
        id="fs-cwd-overwrite",
    ),
    pytest.param(
        _user_folder,
        _in("mine/notes", lambda r: _gen(r / "mine", overwrite=True)),
        ValueError,
        r"^out: overwrite=true removes only a CONG store",
        id="fs-parent-of-cwd-overwrite",
    ),
    pytest.param(
        _user_folder,
        _in("mine/notes", lambda r: _gen("..")),
        ValueError,
        r"^out: expected an empty folder or a CONG store",
        id="fs-parent-of-cwd",
    ),
    pytest.param(
        lambda r: _small_store(r / "s.zarr"),
        _in("s.zarr", lambda r: _gen(".", overwrite=True)),
        ValueError,
        r"^out: refusing to remove .*working folder",
        id="fs-cwd-is-a-store-overwrite",
    ),
    pytest.param(
        lambda r: (r / "data.zarr").write_text("x"),
        lambda r: _gen(r / "data.zarr"),
        ValueError,
        r"^out: expected a folder .*got a file",
        id="fs-out-is-a-file",
    ),
    pytest.param(
        _store_with_user_file,
        lambda r: _gen(r / "s.zarr", overwrite=True),
        ValueError,
        r"^out: refusing to remove the CONG store .*my_results.csv",
        id="fs-store-with-user-file-overwrite",
    ),
    pytest.param(
        _other_zarr_group,
        lambda r: _gen(r / "other.zarr", overwrite=True),
        ValueError,
        r"^out: overwrite=true removes only a CONG store",
        id="fs-other-zarr-group-overwrite",
    ),
    pytest.param(
        _other_zarr_group,
        lambda r: _gen(r / "other.zarr"),
        ValueError,
        r"^out: expected an empty folder or a CONG store.*'lerobot'",
        id="fs-other-zarr-group",
    ),
    pytest.param(
        _old_version_store,
        lambda r: _gen(r / "old.zarr"),
        StoreFormatError,
        r"format version 1.*regenerate",
        id="fs-old-version-store",
    ),
    pytest.param(
        lambda r: _small_store(r / "s.zarr"),
        lambda r: _gen(r / "s.zarr"),
        ValueError,
        r"generated with another config",
        id="fs-store-of-another-config",
    ),
    pytest.param(
        _foreign_shards,
        lambda r: _gen(r / "out", overwrite=True),
        ValueError,
        r"^out: overwrite=true removes only a CONG store",
        id="fs-foreign-shards-folder",
    ),
    pytest.param(
        _user_folder,
        lambda r: remove_store(r / "mine"),
        ValueError,
        r"^out: refusing to remove .*not a CONG store",
        id="fs-remove-store-user-folder",
    ),
    pytest.param(
        lambda r: _small_store(r / "s.zarr"),
        _in("s.zarr", lambda r: remove_store(".")),
        ValueError,
        r"^out: refusing to remove .*working folder",
        id="fs-remove-store-cwd",
    ),
    pytest.param(
        lambda r: _small_store(r / "s.zarr"),
        lambda r: CongStore(r / "s.zarr", split="holdout"),
        ValueError,
        r"^split: expected one of",
        id="fs-reader-split-unknown",
    ),
    pytest.param(
        lambda r: _small_store(r / "s.zarr", finish=False),
        lambda r: CongStore(r / "s.zarr"),
        StoreFormatError,
        r"incomplete.*run the same",
        id="fs-reader-incomplete",
    ),
]


@pytest.mark.parametrize(("setup", "call", "error", "match"), FS_CASES)
def test_bad_output_folder_is_refused_and_nothing_changes(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    setup: Callable[[Path], Any],
    call: Callable[[Path], Any],
    error: type[Exception],
    match: str,
) -> None:
    monkeypatch.chdir(tmp_path)
    setup(tmp_path)
    before = _fingerprint(tmp_path)
    with pytest.raises(error, match=match):
        call(tmp_path)
    assert _fingerprint(tmp_path) == before


def test_verify_cli_refuses_a_user_folder(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    _user_folder(tmp_path)
    before = _fingerprint(tmp_path)
    assert verify_main([str(tmp_path / "mine"), "--no-progress"]) == 2
    assert "expected a CONG store" in capsys.readouterr().err
    assert _fingerprint(tmp_path) == before


def test_overwrite_removes_a_store_and_only_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    _user_folder(tmp_path)
    _small_store(tmp_path / "mine" / "s.zarr")
    before = {k: v for k, v in _fingerprint(tmp_path).items() if "s.zarr" not in k}
    summary = _gen(tmp_path / "mine" / "s.zarr", overwrite=True)
    assert summary["objects_stored"] == 3
    after = {k: v for k, v in _fingerprint(tmp_path).items() if "s.zarr" not in k}
    assert after == before


def test_an_empty_folder_and_a_new_one_are_accepted(tmp_path: Path) -> None:
    (tmp_path / "empty").mkdir()
    assert _gen(tmp_path / "empty")["objects_stored"] == 3
    assert _gen(tmp_path / "new" / "sub")["objects_stored"] == 3


def test_a_mesh_in_millimetres_is_skipped_with_the_reason(tmp_path: Path) -> None:
    import trimesh

    from cgs.data.config import MeshDirObjectsConfig

    (tmp_path / "meshes").mkdir()
    trimesh.creation.box((60.0, 40.0, 100.0)).export(tmp_path / "meshes" / "box_mm.stl")
    cfg = dataclasses.replace(
        tiny_config(tmp_path / "s.zarr", label="geometric"),
        objects=MeshDirObjectsConfig(path=str(tmp_path / "meshes")),
    )
    summary = generate(cfg)
    assert summary["objects_stored"] == 0
    (skip,) = summary["skipped"]
    assert "wrong scale" in skip["reason"] and "100 m" in skip["reason"]
    assert len(CongStore(tmp_path / "s.zarr")) == 0  # a store of no object is whole, and empty


def _no_test_split_store(path: Path) -> Path:
    w = CongStoreWriter(path, 1024, StoreConfig(), {"config_hash": "x"})
    rng = np.random.default_rng(0)
    for i in range(2):
        rec = synthetic_record(i, rng, views=1, areas_per_view=2, grasps=10, positives_per_area=2)
        w.append(rec, "train")
    w.finish({"summary": {}})
    return path


@pytest.mark.parametrize(
    ("overrides", "error", "match"),
    [
        pytest.param(
            ["sampler=robotiq_magic"],
            MissingConfigException,
            r"(?s)Could not find 'sampler/robotiq_magic'.*Available options in 'sampler'.*antipodal",
            id="bench-unknown-sampler",
        ),
        pytest.param(
            ["budget=2.5"],
            ValueError,
            r"^budget: expected a whole number",
            id="bench-cli-budget-2.5",
        ),
        pytest.param(
            ["budget=abc"],
            ValueError,
            r"^budget: expected a whole number, got the string 'abc'",
            id="bench-cli-budget-abc",
        ),
        pytest.param(
            ["seed=-1"],
            ValueError,
            r"^seed: expected a whole number >= 0",
            id="bench-cli-seed-negative",
        ),
        pytest.param(
            [],
            ValueError,
            r"^benchmark.split: expected a split with target areas.*'test'",
            id="bench-store-without-test-split",
        ),
        pytest.param(
            ["out=USER"],
            ValueError,
            r"^out: .* already holds \['metrics.json'\], which are not a benchmark's",
            id="bench-out-holds-user-metrics",
        ),
    ],
)
def test_benchmark_refuses_before_any_work(
    hydra_ctx: None, tmp_path: Path, overrides: list[str], error: type[Exception], match: str
) -> None:
    from hydra import compose

    from cgs.benchmark import run

    store = _no_test_split_store(tmp_path / "s.zarr")
    (tmp_path / "user").mkdir()
    (tmp_path / "user" / "metrics.json").write_text('{"accuracy": 0.9}')
    overrides = [o.replace("USER", str(tmp_path / "user")) for o in overrides]
    before = _fingerprint(tmp_path)
    with pytest.raises(error, match=match):
        cfg = compose(
            "benchmark", overrides=[f"store={store}", f"out={tmp_path / 'o'}", *overrides]
        )
        run(cfg)
    assert _fingerprint(tmp_path) == before  # nothing written: no run folder, no metrics


def test_an_unwritable_out_is_refused_naming_it(tmp_path: Path) -> None:
    (tmp_path / "file.txt").write_text("x")
    before = _fingerprint(tmp_path)
    with pytest.raises(ValueError, match=r"^out: cannot write the CONG store to"):
        _gen(tmp_path / "file.txt" / "store")
    assert _fingerprint(tmp_path) == before
