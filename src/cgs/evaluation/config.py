"""Typed schema of the benchmark protocol (``conf/benchmark/*.yaml``, paper Tables II and III).

The trainer and logger groups name Lightning classes with ``_target_``; their constructors are
the schema, and the config test instantiates them. Layer schemas live beside their layers
(:mod:`cgs.sim.config`, :mod:`cgs.data.config`).
"""

from __future__ import annotations

from dataclasses import dataclass

from hydra.core.config_store import ConfigStore

__all__ = ["MODES", "PICKS", "PROTOCOLS", "VIEWS", "BenchmarkConfig", "register_configs"]

MODES = ("constrained", "unconstrained")
"""``mode=``: constrained ranks only the grasps on the target area (the sampler is given the
area); unconstrained gives every sampler the whole cloud as its target and ranks every grasp."""

VIEWS = ("all", "free", "tabletop")
"""``benchmark.views``: which views of the set are scored: every one, the free ones (the object
alone, seen from any direction) or the tabletop ones (the object on a table, seen from above;
their table plane goes to the sampler, and an executed grasp that reaches below it fails)."""

PICKS = ("keyed", "spread")
"""``benchmark.pick``: how ``num_areas`` of a split's areas are chosen when it has more.
``keyed`` (the default): by a hash of each area's key
(:func:`cgs.evaluation.targets.area_key`), every object's first area before any second one, so
that a store rebuilt with an area more or less elsewhere gets the same targets everywhere else;
``spread``: evenly over the store's order (the rows measured before 2026-12-25), which one area
more or less shifts for every target after it."""

PROTOCOLS = ("table2", "table3")
"""``benchmark.protocol``: Table II (``budget`` grasps per target, the ``top_k`` best executed)
or Table III (the real-robot protocol: ``round_size`` at a time, the best on-target one executed,
until a success or ``max_sampled``)."""


@dataclass
class BenchmarkConfig:
    """The constrained-sampling benchmark protocol.

    Attributes:
        protocol: "table2" or "table3" (see :data:`PROTOCOLS`).
        split: which object split of the store to evaluate ("test" holds out objects).
        num_areas: at most this many target areas, chosen by ``pick``; by default every area
            of the split is used.
        pick: how ``num_areas`` areas are chosen from more: ``keyed`` (by a hash of each
            area's object, view and area index, so a rebuilt store gets the same targets) or
            ``spread`` (evenly over the store's order, the rows measured before 2026-12-25;
            :data:`PICKS`).
        top_k: Table II: grasps executed per target, the sampler's best by score (paper: 10).
        random_k: Table II: also execute this many kept grasps drawn at random (no ranking),
            so that the sampler's own success is reported beside the ranked top-k (0: off).
        on_target_d: a grasp is on the target if its center point is within this many metres of
            a target point (paper: 0.02).
        match_d: coverage / precision: a sampled grasp matches a ground-truth positive when
            their center points are within this many metres ...
        match_deg: ... and their rotations within this many degrees (the parallel-jaw symmetry,
            a half turn about the approach axis, counts as the same grasp).
        round_size: Table III: grasps sampled per round (paper: 10).
        max_sampled: Table III: give up on a target after this many sampled grasps (paper: 50).
        bootstrap: resamples of the targets for the 95 % intervals.
        workers: processes for the shake test.
        views: "all", "free" or "tabletop" (see :data:`VIEWS`).
    """

    protocol: str = "table2"
    split: str = "test"
    num_areas: int = 100000
    pick: str = "keyed"
    top_k: int = 10
    random_k: int = 10
    on_target_d: float = 0.02
    match_d: float = 0.02
    match_deg: float = 30.0
    round_size: int = 10
    max_sampled: int = 50
    bootstrap: int = 2000
    workers: int = 2
    views: str = "all"

    def __post_init__(self) -> None:
        if self.protocol not in PROTOCOLS:
            raise ValueError(
                f"benchmark.protocol: expected one of {list(PROTOCOLS)}, got {self.protocol!r}"
            )
        if self.pick not in PICKS:
            raise ValueError(f"benchmark.pick: expected one of {list(PICKS)}, got {self.pick!r}")
        if self.views not in VIEWS:
            raise ValueError(f"benchmark.views: expected one of {list(VIEWS)}, got {self.views!r}")
        if self.split not in ("train", "val", "test", "all"):
            raise ValueError(f"benchmark.split: expected train|val|test|all, got {self.split!r}")
        for name in ("num_areas", "top_k", "workers", "round_size", "max_sampled", "bootstrap"):
            if getattr(self, name) < 1:
                raise ValueError(f"benchmark.{name}: expected >= 1, got {getattr(self, name)}")
        if self.random_k < 0:
            raise ValueError(f"benchmark.random_k: expected >= 0, got {self.random_k}")
        if self.max_sampled < self.round_size:
            raise ValueError(
                f"benchmark.max_sampled: expected >= round_size = {self.round_size}, got "
                f"{self.max_sampled}"
            )
        for name in ("on_target_d", "match_d"):
            if not 0 <= getattr(self, name) < float("inf"):
                raise ValueError(
                    f"benchmark.{name}: expected a finite distance >= 0 m, got {getattr(self, name)}"
                )
        if not 0 <= self.match_deg <= 180:
            raise ValueError(f"benchmark.match_deg: expected 0..180 degrees, got {self.match_deg}")


def register_configs(cs: ConfigStore) -> None:
    """Store the schemas of this module in ``cs``."""
    cs.store(group="benchmark", name="benchmark_schema", node=BenchmarkConfig)
