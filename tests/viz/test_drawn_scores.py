"""What cgs.sample's pictures are coloured by: the re-ranker's probability where it ranked them."""

from __future__ import annotations

import numpy as np

from cgs.sampling.api import Grasps
from cgs.scene.writers import drawn_scores


def _grasps(rerank: np.ndarray | None) -> Grasps:
    n = 4
    return Grasps(
        np.tile(np.eye(4), (n, 1, 1)),
        np.array([0.9, 0.8, 0.3, 0.1]),
        np.zeros((n, 3)),
        np.ones(n, bool),
        rerank_probability=rerank,
    )


def test_reranked_grasps_are_coloured_by_the_rerankers_probability() -> None:
    g = _grasps(np.array([0.7, 0.6, np.nan, np.nan]))
    colour, label = drawn_scores(g, np.array([0, 1]))
    np.testing.assert_array_equal(colour, [0.7, 0.6])
    assert "re-ranker" in label
    # One drawn grasp without a re-ranker probability: all fall back to the evaluator's score.
    colour, label = drawn_scores(g, np.array([0, 2]))
    np.testing.assert_array_equal(colour, [0.9, 0.3])
    assert label == "grasp score"


def test_without_a_reranker_the_score_colours_them() -> None:
    colour, label = drawn_scores(_grasps(None), np.arange(4))
    np.testing.assert_array_equal(colour, [0.9, 0.8, 0.3, 0.1])
    assert label == "grasp score"
    assert drawn_scores(_grasps(None), np.zeros(0, np.int64))[0].shape == (0,)
