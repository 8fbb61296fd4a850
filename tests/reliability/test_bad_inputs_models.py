"""Bad inputs to the learned samplers, checkpoints and ``cgs.GraspSampler``: each ends in a clear
error of the expected class whose message names the argument (issue 7 item 5, issue 8)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch

import cgs
from cgs.models import CheckpointError, GraspCVAEModule, GraspEvaluatorModule, load_model
from small_models import SMALL_LAYOUT as SMALL


def _save(path: Path, model: torch.nn.Module, **hp_changes: Any) -> Path:
    hp = dict(model.hparams) | hp_changes
    torch.save({"state_dict": model.state_dict(), "hyper_parameters": hp}, path)
    return path


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("bad_ckpt")
    torch.manual_seed(0)
    vcgs = GraspCVAEModule(**SMALL, hidden=32, attention_dim=16)
    ev = GraspEvaluatorModule(**SMALL, hidden=32, local_dim=16)
    paper = GraspCVAEModule(**SMALL, arch="paper")
    out = {
        "vcgs": _save(root / "vcgs.ckpt", vcgs),
        "evaluator": _save(root / "evaluator.ckpt", ev),
        "future": _save(root / "future.ckpt", vcgs, format_version=99),
        "diffusion": _save(root / "diffusion.ckpt", vcgs, input_mode="diffusion"),
        "mismatch": _save(root / "mismatch.ckpt", paper, arch="fast"),
    }
    torch.save(vcgs.state_dict(), root / "bare.ckpt")
    out["bare"] = root / "bare.ckpt"
    (root / "garbage.ckpt").write_bytes(b"\x00garbage, not a checkpoint" * 40)
    out["garbage"] = root / "garbage.ckpt"
    (root / "empty.ckpt").write_bytes(b"")
    out["empty"] = root / "empty.ckpt"
    out["missing"] = root / "missing.ckpt"
    return out


@pytest.fixture(scope="module")
def sampler(files: dict[str, Path]) -> cgs.GraspSampler:
    return cgs.GraspSampler.from_checkpoint(files["vcgs"], evaluator=files["evaluator"])


def _cloud(n: int = 200) -> np.ndarray:
    rng = np.random.default_rng(0)
    p = rng.normal(size=(n, 3))
    return 0.05 * p / np.linalg.norm(p, axis=1, keepdims=True) + [0.0, 0.0, 0.7]


PTS = _cloud()
MASK = PTS[:, 2] > 0.72

CKPT_CASES: dict[str, tuple[Callable[[dict[str, Path]], Any], type, str]] = {
    "missing file": (
        lambda f: cgs.GraspSampler.from_checkpoint(f["missing"]),
        FileNotFoundError,
        "checkpoint",
    ),
    "garbage file": (
        lambda f: cgs.GraspSampler.from_checkpoint(f["garbage"]),
        CheckpointError,
        "checkpoint",
    ),
    "empty file": (
        lambda f: cgs.GraspSampler.from_checkpoint(f["empty"]),
        CheckpointError,
        "checkpoint",
    ),
    "evaluator as sampler": (
        lambda f: cgs.GraspSampler.from_checkpoint(f["evaluator"]),
        CheckpointError,
        "expected a model of kind",
    ),
    "sampler as evaluator": (
        lambda f: cgs.GraspSampler.from_checkpoint(f["vcgs"], evaluator=f["vcgs"]),
        CheckpointError,
        "got a vcgs sampler",
    ),
    "newer format version": (lambda f: load_model(f["future"]), CheckpointError, "format_version"),
    "unknown model kind": (lambda f: load_model(f["diffusion"]), CheckpointError, "input_mode"),
    "bare state dict": (lambda f: load_model(f["bare"]), CheckpointError, "hyper_parameters"),
    "weights of another arch": (
        lambda f: load_model(f["mismatch"]),
        CheckpointError,
        "weights do not fit",
    ),
    "load_model missing": (lambda f: load_model(f["missing"]), FileNotFoundError, "checkpoint"),
}


@pytest.mark.parametrize("case", sorted(CKPT_CASES))
def test_bad_checkpoints(case: str, files: dict[str, Path]) -> None:
    call, error, message = CKPT_CASES[case]
    with pytest.raises(error, match=message):
        call(files)


SAMPLE_CASES: dict[str, tuple[dict[str, Any], str]] = {
    "all-False target mask": ({"target_mask": np.zeros(len(PTS), bool)}, "target_mask"),
    "empty target mask": ({"target_mask": np.zeros(0, bool)}, "target_mask"),
    "wrong-length target mask": ({"target_mask": MASK[:-1]}, "target_mask"),
    "2-D target mask": ({"target_mask": MASK[:, None]}, "target_mask"),
    "non-binary target mask": ({"target_mask": MASK.astype(int) * 2}, "target_mask"),
    "NaN points": ({"points": np.where(np.arange(len(PTS))[:, None] == 3, np.nan, PTS)}, "points"),
    "inf points": ({"points": np.where(np.arange(len(PTS))[:, None] == 5, np.inf, PTS)}, "points"),
    "fewer than 64 points": ({"points": PTS[:63], "target_mask": MASK[:63]}, "points"),
    "millimetre cloud": ({"points": PTS * 1000}, "points"),
    "(N, 2) points": ({"points": PTS[:, :2]}, "points"),
    "1-D points": ({"points": PTS[:, 0]}, "points"),
    "string points": ({"points": "cloud.ply"}, "points"),
    "n = 0": ({"n": 0}, "n"),
    "n negative": ({"n": -3}, "n"),
    "n = 2.5": ({"n": 2.5}, "n"),
    "n as a string": ({"n": "10"}, "n"),
    "n = True": ({"n": True}, "n"),
    "seed negative": ({"seed": -1}, "seed"),
    "seed = 1.5": ({"seed": 1.5}, "seed"),
}


@pytest.mark.parametrize("case", sorted(SAMPLE_CASES))
def test_bad_sample_inputs(case: str, sampler: cgs.GraspSampler) -> None:
    change, name = SAMPLE_CASES[case]
    kwargs = {"points": PTS, "target_mask": MASK, "n": 5, "seed": 0} | change
    with pytest.raises(ValueError, match=rf"^{name}: expected"):
        sampler.sample(**kwargs)


OTHER_CASES: dict[str, tuple[Callable[[], Any], str]] = {
    "unknown pretrained name": (lambda: cgs.GraspSampler.from_pretrained("diffusion"), "name"),
    "unknown arch": (lambda: GraspCVAEModule(arch="transformer"), "arch"),
    "evaluator unknown arch": (lambda: GraspEvaluatorModule(arch="mlp"), "arch"),
    "zero on-target distance": (
        lambda: cgs.GraspSampler(GraspCVAEModule(**SMALL, hidden=16, attention_dim=8), d=0.0),
        "d",
    ),
    "negative top(k)": (
        lambda: cgs.Grasps(np.eye(4)[None], np.zeros(1), np.zeros((1, 3)), np.ones(1, bool)).top(
            -1
        ),
        "k",
    ),
    "Grasps with mismatched scores": (
        lambda: cgs.Grasps(np.eye(4)[None], np.zeros(2), np.zeros((1, 3)), np.ones(1, bool)),
        "scores",
    ),
}


@pytest.mark.parametrize("case", sorted(OTHER_CASES))
def test_other_bad_inputs(case: str) -> None:
    call, name = OTHER_CASES[case]
    with pytest.raises(ValueError, match=rf"^{name}: expected"):
        call()


def test_good_call_still_works(sampler: cgs.GraspSampler) -> None:
    """The table's baseline call (so each case fails for its own reason only)."""
    g = sampler.sample(PTS, MASK, n=5, seed=0)
    assert len(g) == 5 and g.poses.dtype == np.float64
