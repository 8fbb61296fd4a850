"""Procedural families (``objects=procedural``): checked meshes, seeds, parameters, the set."""

from __future__ import annotations

import logging

import numpy as np
import pytest
import trimesh
from hydra import compose

from cgs.data.config import ProceduralObjectsConfig, to_generate_config
from cgs.data.objects import ObjectLoadError, make_object_set
from cgs.data.objects.procedural import (
    EXTENT_RANGE_M,
    FAMILIES,
    GROUPS,
    MAX_FACES,
    Params,
    ProceduralObjectSet,
    Shape,
    make_procedural,
)


def test_at_least_thirty_families_in_every_group() -> None:
    assert len(FAMILIES) >= 30
    assert all(len(g) >= 2 for g in GROUPS.values())
    assert sum(len(g) for g in GROUPS.values()) == len(FAMILIES)


@pytest.mark.parametrize("family", list(FAMILIES))
def test_family_is_a_checked_seeded_solid(family: str) -> None:
    a = make_procedural(family, 0)
    b = make_procedural(family, 0)
    c = make_procedural(family, 1)
    m = a.mesh
    assert m.is_watertight and m.is_volume and m.volume > 0
    lo, hi = EXTENT_RANGE_M
    assert lo <= m.extents.max() <= hi, m.extents
    assert len(m.faces) <= MAX_FACES
    assert np.allclose(m.bounds.mean(axis=0), 0, atol=1e-9)
    assert a.mass == pytest.approx(a.density * m.volume)
    assert a.source == "procedural" and a.meta["family"] == family
    # Same seed: the same mesh, bit for bit; another seed: another shape.
    assert np.array_equal(a.mesh.vertices, b.mesh.vertices)
    assert np.array_equal(a.mesh.faces, b.mesh.faces)
    assert a.meta["params"] == b.meta["params"]
    assert a.meta["params"] != c.meta["params"]
    assert a.mesh.vertices.shape != c.mesh.vertices.shape or not np.allclose(
        a.mesh.vertices, c.mesh.vertices
    )


def test_everyday_shapes_have_their_topology() -> None:
    """Each everyday object is one body (its parts overlap), a roll of tape has a through hole,
    a banana bends."""
    from cgs.data.objects.procedural import ADDED_FAMILIES

    for seed in range(3):
        for family in ADDED_FAMILIES:
            assert make_procedural(family, seed).mesh.body_count == 1, (family, seed)
        tape = make_procedural("tape_roll", seed).mesh
        assert tape.body_count == 1 and tape.euler_number == 0  # a torus: genus 1
        assert tape.volume < 0.9 * tape.convex_hull.volume  # the hole is empty
    banana = make_procedural("banana", 0, params={"bend_degrees": 100.0}).mesh
    straight = make_procedural("banana", 0, params={"bend_degrees": 0.0}).mesh
    assert banana.volume / banana.convex_hull.volume < straight.volume / straight.convex_hull.volume


def test_hollow_bodies_weigh_their_walls() -> None:
    cup = make_procedural("cup", 0)
    assert cup.meta["hollow"]
    hull = cup.mesh.convex_hull.volume
    # The walls are a small share of the cup's outer volume, and the mass is theirs only.
    assert cup.mesh.volume < 0.5 * hull
    assert cup.mass < 0.5 * cup.density * hull
    assert not make_procedural("rounded_box", 0).meta["hollow"]


def test_a_large_share_is_wider_than_the_open_hand() -> None:
    extents = np.array([make_procedural(f, 0).mesh.extents for f in FAMILIES])
    # Most objects are longer than the Panda's 80 mm opening; a share is wider in every
    # direction, graspable only at a part (a rim, a handle, a leg).
    assert np.mean(extents.max(axis=1) > 0.08) > 0.8
    assert np.mean(extents.min(axis=1) > 0.08) > 0.15


def test_pinned_parameters_are_used_and_checked() -> None:
    a = make_procedural("bottle", 0, params={"height": 0.2})
    assert a.meta["params"]["height"] == 0.2
    assert a.mesh.extents[2] == pytest.approx(0.2 + a.meta["params"]["cap_height"] * 0.4, abs=1e-6)
    # Pinning one parameter leaves the others as the seed drew them.
    b = make_procedural("bottle", 0)
    assert a.meta["params"]["radius"] == b.meta["params"]["radius"]
    with pytest.raises(ValueError, match=r"bottle\.height: expected a value in \[0\.12, 0\.34\]"):
        make_procedural("bottle", 0, params={"height": 2.0})
    with pytest.raises(ValueError, match=r"bottle: unknown parameters \['heigth'\]"):
        make_procedural("bottle", 0, params={"heigth": 0.2})
    with pytest.raises(ValueError, match=r"stool\.legs: expected an integer"):
        make_procedural("stool", 0, params={"legs": 3.5})
    with pytest.raises(ValueError, match="family: unknown procedural family 'sofa'; known"):
        make_procedural("sofa", 0)
    with pytest.raises(ValueError, match="density: expected >= 0"):
        make_procedural("cup", 0, density=-1.0)


def _broken_until(attempts: int) -> tuple[list[int], object]:
    calls: list[int] = []

    def family(p: Params) -> Shape:
        calls.append(1)
        size = p.uniform("size", 0.05, 0.1)
        mesh = trimesh.creation.box(extents=(size, size, size))
        if len(calls) <= attempts:
            mesh.update_faces(np.arange(len(mesh.faces) - 1))  # a hole: not watertight
        return Shape(mesh, 500.0)

    return calls, family


def test_a_broken_draw_is_redrawn_with_the_next_seed_and_logged(
    monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    calls, family = _broken_until(2)
    monkeypatch.setitem(FAMILIES, "leaky", family)
    with caplog.at_level(logging.WARNING):
        a = make_procedural("leaky", 7)
    assert a.meta["attempt"] == 2 and len(calls) == 3
    assert a.mesh.is_watertight
    assert "attempt 0 rejected (the mesh is not a watertight volume)" in caplog.text
    _, never = _broken_until(100)
    monkeypatch.setitem(FAMILIES, "leaky", never)
    with pytest.raises(ObjectLoadError, match="8 attempts failed the checks"):
        make_procedural("leaky", 7)


def test_object_set_cycles_or_draws_families_per_index() -> None:
    s = ProceduralObjectSet(count=5, seed=3, families=["cup", "table"])
    assert s.names() == ["cup_00000", "table_00001", "cup_00002", "table_00003", "cup_00004"]
    a = s.load(1)
    b = make_procedural("table", [3, 1], "table_00001")
    assert a.name == "table_00001" and np.array_equal(a.mesh.vertices, b.mesh.vertices)
    r1 = ProceduralObjectSet(count=40, seed=1, order="random").names()
    assert r1 == ProceduralObjectSet(count=40, seed=1, order="random").names()
    assert r1 != ProceduralObjectSet(count=40, seed=2, order="random").names()
    assert len({n.rsplit("_", 1)[0] for n in r1}) > 10
    with pytest.raises(ValueError, match=r"objects\.families: unknown"):
        ProceduralObjectSet(count=2, families=["sofa"])
    with pytest.raises(ValueError, match=r"objects\.order: expected one of"):
        ProceduralObjectSet(count=2, order="shuffled")
    with pytest.raises(IndexError):
        s.load(5)


@pytest.mark.usefixtures("hydra_ctx")
def test_objects_procedural_composes_into_the_generate_config() -> None:
    cfg = compose(
        "generate",
        overrides=[
            "objects=procedural",
            "objects.count=4",
            "objects.seed=2",
            "objects.families=[mug,hammer]",
            "out=unused",
        ],
    )
    gcfg = to_generate_config(cfg)
    assert isinstance(gcfg.objects, ProceduralObjectsConfig)
    objects = make_object_set(gcfg.objects)
    assert isinstance(objects, ProceduralObjectSet)
    assert objects.names() == ["mug_00000", "hammer_00001", "mug_00002", "hammer_00003"]
    assert objects.load(0).meta["family"] == "mug"
    with pytest.raises(ValueError, match=r"objects\.order"):
        ProceduralObjectsConfig(order="sorted")


def test_training_store_and_benchmark_set_agree_on_the_held_out_families() -> None:
    """No object of the default training store comes from a held-out family; the default
    benchmark set has every family, the held-out ones at least twice."""
    from collections import Counter
    from pathlib import Path

    from omegaconf import OmegaConf

    from cgs.data.objects.procedural import (
        ADDED_FAMILIES,
        FAMILIES,
        HELDOUT_FAMILIES,
        family_of,
    )

    conf = Path(__file__).resolve().parents[2] / "conf"
    train = OmegaConf.load(conf / "train_store" / "procedural100.yaml").objects
    everyday = OmegaConf.load(conf / "train_store" / "everyday120.yaml").objects
    bench = OmegaConf.load(conf / "benchmark_set" / "default.yaml").objects
    # The added families train through their own store; together the two hold every family
    # that is not held out, and none that is.
    assert sorted(everyday.families) == sorted(ADDED_FAMILIES)
    assert not set(train.families) & set(ADDED_FAMILIES)
    assert sorted([*train.families, *everyday.families]) == sorted(
        set(FAMILIES) - set(HELDOUT_FAMILIES)
    )
    seen = Counter(bench.families)
    assert set(seen) == set(FAMILIES) - set(ADDED_FAMILIES)
    assert bench.count == len(bench.families)
    assert all(seen[f] >= 2 for f in HELDOUT_FAMILIES) and bench.count >= 40
    assert train.seed != bench.seed  # other shapes of the seen families
    names = ProceduralObjectSet(count=len(bench.families), seed=1, families=list(bench.families))
    assert [family_of(n) for n in names.names()] == list(bench.families)
    assert family_of("box") == "box" and family_of("wine_glass_00003") == "wine_glass"
