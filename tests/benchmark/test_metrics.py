"""Benchmark statistics: Wilson and bootstrap intervals, grasp matching, area-size bins."""

from __future__ import annotations

import numpy as np
import pytest

from cgs.evaluation.metrics import bootstrap_interval, match_grasps, share_bin, wilson_interval


def test_wilson_interval_known_values() -> None:
    lo, hi = wilson_interval(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.2775, abs=1e-4)
    lo, hi = wilson_interval(5, 10)
    assert (lo, hi) == (pytest.approx(0.2366, abs=1e-4), pytest.approx(0.7634, abs=1e-4))
    assert np.isnan(wilson_interval(0, 0)[0])
    with pytest.raises(ValueError, match="successes, n"):
        wilson_interval(3, 2)


def test_bootstrap_interval_holds_the_pooled_ratio_and_narrows_with_more_targets() -> None:
    rng = np.random.default_rng(0)
    num = rng.integers(0, 11, 40)
    lo, hi = bootstrap_interval(num, np.full(40, 10))
    assert lo < num.sum() / 400 < hi
    lo2, hi2 = bootstrap_interval(np.tile(num, 10), np.full(400, 10))
    assert hi2 - lo2 < hi - lo
    assert bootstrap_interval([1, 1], [1, 1]) == (1.0, 1.0)
    with pytest.raises(ValueError, match="num, den"):
        bootstrap_interval([1, 2], [1])


def _rz(deg: float, t=(0.0, 0.0, 0.0)) -> np.ndarray:
    a = np.deg2rad(deg)
    T = np.eye(4)
    T[:2, :2] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]
    T[:3, 3] = t
    return T


def test_match_grasps_distance_angle_and_finger_symmetry() -> None:
    pos = np.stack([_rz(0), _rz(0, (0.5, 0, 0))])
    sampled = np.stack(
        [
            _rz(25, (0.01, 0, 0)),  # 1 cm, 25 deg: matches the first
            _rz(180, (0, 0.01, 0)),  # the first turned a half turn: the same grasp
            _rz(40),  # 40 deg off: no
            _rz(0, (0.0, 0.03, 0)),  # 3 cm off: no
        ]
    )
    near, covered = match_grasps(sampled, pos, d=0.02, deg=30)
    assert near.tolist() == [True, True, False, False]
    assert covered.tolist() == [True, False]
    near, covered = match_grasps(np.zeros((0, 4, 4)), pos)
    assert near.shape == (0,) and not covered.any()


def test_share_bins() -> None:
    assert [share_bin(x) for x in (0.0, 0.099, 0.1, 0.3, 0.59, 0.6, 1.0)] == [
        "<10%",
        "<10%",
        "10-30%",
        "30-60%",
        "30-60%",
        ">=60%",
        ">=60%",
    ]
    with pytest.raises(ValueError, match="share"):
        share_bin(1.5)


def test_snapped_counts_pool_the_rows_and_stay_strict_json() -> None:
    import json

    from cgs.evaluation.protocol import _snapped

    rows = [
        {"executed": 10, "successes": 6, "executed_snapped": 4, "successes_snapped": 1},
        {"executed": 10, "successes": 8, "executed_snapped": 0, "successes_snapped": 0},
    ]
    s = _snapped(rows)
    assert s["top"] == {
        "executed": 20,
        "snapped": 4,
        "success_snapped": 0.25,
        "success_not_snapped": 13 / 16,
    }
    # No random-k grasps were executed: no rate, and None rather than NaN in the file.
    assert s["random"]["success_snapped"] is None and s["random"]["success_not_snapped"] is None
    json.dumps(s, allow_nan=False)
