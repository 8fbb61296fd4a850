"""Tabletop views: the object on a table seen from above, the table removed, positives above it."""

from __future__ import annotations

import dataclasses
import logging
from pathlib import Path

import numpy as np
import pytest
import torch
import trimesh
from omegaconf import OmegaConf

from cgs.data import CongStore
from cgs.data.config import RenderConfig
from cgs.data.datamodule import CongDataset
from cgs.data.objects.procedural import ProceduralObjectSet
from cgs.data.pipeline import config_hash, generate
from cgs.data.record import read_shard, write_shard
from cgs.data.tabletop import crosses_plane, resting_rotation, stable_poses
from cgs.data.testing import synthetic_record, tiny_config
from cgs.data.verify import verify_store

CONF = Path(__file__).resolve().parents[2] / "src" / "cgs" / "conf"
FREE, TABLE = 1, 2  # views per object of the tabletop store


def test_default_store_hashes_are_unchanged() -> None:
    """The built-in stores' hashes, computed before tabletop views existed: a new field that
    is off must not change them (the cached stores would be regenerated)."""
    from cgs.train import store_config

    train = store_config(OmegaConf.load(CONF / "train_store" / "builtin48.yaml"))
    bench = store_config(OmegaConf.load(CONF / "benchmark_set" / "builtin14.yaml"))
    assert config_hash(train) == "a2ca5ad8ac556271"
    assert config_hash(bench) == "cd8797dc37a7fe36"
    assert config_hash(tiny_config("x", label="geometric")) == "3a100021434a07e9"
    assert config_hash(tiny_config("x")) == "c90c0e0238fce11a"
    on = dataclasses.replace(train, render=dataclasses.replace(train.render, tabletop_views=4))
    assert config_hash(on) != config_hash(train)
    far = dataclasses.replace(on, render=dataclasses.replace(on.render, table_size=1.0))
    assert config_hash(far) != config_hash(on)


def test_stores_made_before_canonical_poses_keep_their_hash() -> None:
    """The stores built before ``render.stable_poses`` pin ``trimesh`` and keep the hash of
    their caches (and their tabletop views); a new store gets canonical poses, another hash."""
    from cgs.train import store_config

    train = store_config(OmegaConf.load(CONF / "train_store" / "procedural650.yaml"))
    assert train.render.stable_poses == "trimesh"
    assert train.render.flat_on_table == "skip"
    assert config_hash(train) == "1f298fed5211fc42"  # the cached procedural650-v1's
    canonical = dataclasses.replace(
        train, render=dataclasses.replace(train.render, stable_poses="canonical")
    )
    assert config_hash(canonical) != config_hash(train)


@pytest.mark.parametrize(
    ("kw", "field"),
    [
        ({"tabletop_views": -1}, "render.tabletop_views"),
        ({"tabletop_distance": [1.0, 0.4]}, "render.tabletop_distance"),
        ({"tabletop_distance": [0.0, 0.4]}, "render.tabletop_distance"),
        ({"tabletop_elevation_deg": [20.0, 90.0]}, "render.tabletop_elevation_deg"),
        ({"tabletop_elevation_deg": [50.0]}, "render.tabletop_elevation_deg"),
        ({"table_size": 0.0}, "render.table_size"),
        ({"table_removal": 0.0}, "render.table_removal"),
        ({"stable_poses": "pybullet"}, "render.stable_poses"),
        ({"flat_on_table": "drop"}, "render.flat_on_table"),
    ],
)
def test_bad_tabletop_settings_name_the_field(kw: dict, field: str) -> None:
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        RenderConfig(**kw)


@pytest.fixture(scope="module")
def table_store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """3 builtin objects (box, cylinder, mug), 1 free + 2 tabletop views each, geometric labels."""
    cfg = tiny_config(tmp_path_factory.mktemp("table") / "t.zarr", label="geometric", views=FREE)
    cfg = dataclasses.replace(cfg, render=dataclasses.replace(cfg.render, tabletop_views=TABLE))
    generate(cfg)
    return Path(cfg.out)


def _tabletop_views(store: CongStore) -> list[int]:
    return [v for v in range(store.counts["views"]) if store.view_plane(v) is not None]


def test_free_views_come_first_and_have_no_plane(table_store: Path) -> None:
    s = CongStore(table_store)
    assert s.optional == ("views/plane",)
    per_obj = FREE + TABLE
    assert s.counts["views"] == 3 * per_obj
    assert _tabletop_views(s) == [v for v in range(3 * per_obj) if v % per_obj >= FREE]
    assert s.view_valid(0) is None
    assert s.attrs["summary"]["tabletop_views"] == 3 * TABLE
    assert 0 < s.attrs["summary"]["tabletop_positives_removed_share"] < 1


def test_tabletop_clouds_hold_no_table_point(table_store: Path) -> None:
    s = CongStore(table_store)
    removal = s.attrs["config"]["render"]["table_removal"]
    for v in _tabletop_views(s):
        points, _ = s.view(v)
        plane = s.view_plane(v)
        assert plane is not None
        assert np.linalg.norm(plane[:3]) == pytest.approx(1.0, abs=1e-5)
        height = points @ plane[:3] + plane[3]
        assert height.min() >= removal - 1e-5  # none below the table, none on it


def test_camera_is_in_the_distance_and_elevation_ranges(table_store: Path) -> None:
    s = CongStore(table_store)
    r = s.attrs["config"]["render"]
    for v in _tabletop_views(s):
        _, T = s.view(v)
        plane = s.view_plane(v)
        assert plane is not None
        obj = int(np.searchsorted(s.view_offsets, v, side="right") - 1)
        mesh = s.object_asset(obj).mesh
        heights = (mesh.vertices @ T[:3, :3].T + T[:3, 3]) @ plane[:3] + plane[3]
        assert heights.min() == pytest.approx(0.0, abs=1e-4)  # resting on the table
        # The optical axis (+z) looks down at the middle of the object's height.
        sin_el = -float(plane[2])
        elevation = np.degrees(np.arcsin(sin_el))
        distance = (plane[3] - heights.max() / 2) / sin_el
        assert (
            r["tabletop_elevation_deg"][0] - 1e-3
            <= elevation
            <= r["tabletop_elevation_deg"][1] + 1e-3
        )
        assert r["tabletop_distance"][0] - 1e-4 <= distance <= r["tabletop_distance"][1] + 1e-4


def test_tabletop_positives_stay_above_the_table(table_store: Path) -> None:
    s = CongStore(table_store)
    tabletop, crossing_in_table = 0, 0
    for i in range(len(s)):
        ex = s[i]
        plane = s.view_plane(ex["view_id"])
        if plane is None:
            continue
        tabletop += 1
        assert len(ex["grasps"]) > 0
        assert not crosses_plane(ex["grasps"], plane, s.gripper).any()
        valid = s.view_valid(ex["view_id"])
        g = s.object_grasps(ex["object_id"])
        crossing_in_table += int((g["success"] & ~valid).sum())
    assert tabletop > 0
    assert crossing_in_table > 0  # the object's table has positives that cross: they were cut


@pytest.mark.parametrize("mode", ["graspnet", "evaluator"])
def test_served_positives_of_tabletop_views_stay_above_the_table(
    table_store: Path, mode: str
) -> None:
    ds = CongDataset(str(table_store), "all", mode, center=False, grasps_per_example=64)
    s = ds.store
    torch.manual_seed(0)
    checked = 0
    for i in range(len(ds)):
        ex = s[i]
        plane = s.view_plane(ex["view_id"])
        if plane is None:
            continue
        item = ds[i]
        g = item["grasps"].numpy()
        good = np.ones(len(g), bool) if mode == "graspnet" else item["label"].numpy() > 0
        assert not crosses_plane(g[good], plane, s.gripper).any()
        checked += int(good.sum())
    assert checked > 0


def test_stable_pose_fallback_logs(monkeypatch: pytest.MonkeyPatch, caplog) -> None:
    box = trimesh.creation.box([0.02, 0.05, 0.08])

    def none(mesh: trimesh.Trimesh, *a: object, **k: object) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros((0, 4, 4)), np.zeros(0)

    monkeypatch.setattr(trimesh.poses, "compute_stable_poses", none)
    with caplog.at_level(logging.WARNING, logger="cgs.data.tabletop"):
        poses, probs = stable_poses(box, "flat_box")
    assert "flat_box" in caplog.text and "no stable pose" in caplog.text
    assert poses.shape == (1, 4, 4) and probs.tolist() == [1.0]
    z = box.vertices @ poses[0, :3, :3].T + poses[0, :3, 3]
    assert z[:, 2].min() == pytest.approx(0.0, abs=1e-9)
    assert z[:, 2].max() == pytest.approx(0.02, abs=1e-9)  # lowest energy: on its largest face

    def boom(mesh: trimesh.Trimesh, *a: object, **k: object) -> tuple[np.ndarray, np.ndarray]:
        raise ValueError("qhull failed")

    monkeypatch.setattr(trimesh.poses, "compute_stable_poses", boom)
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="cgs.data.tabletop"):
        poses, _ = stable_poses(box, "bad_box")
    assert "bad_box" in caplog.text and "qhull failed" in caplog.text
    assert len(poses) == 1


def test_stable_poses_rest_on_the_table() -> None:
    box = trimesh.creation.box([0.02, 0.05, 0.08])
    poses, probs = stable_poses(box)
    assert len(poses) == 6 and probs.sum() == pytest.approx(1.0)
    for T in poses:
        v = box.vertices @ T[:3, :3].T + T[:3, 3]
        assert v[:, 2].min() == pytest.approx(0.0, abs=1e-9)
        assert np.abs(v[:, :2].max(axis=0) + v[:, :2].min(axis=0)).max() < 1e-9


def test_a_store_without_planes_reads_as_free_views(geo_store: Path) -> None:
    """Stores made before tabletop views (no ``views/plane``, no ``optional_arrays``)."""
    s = CongStore(geo_store)
    assert s.optional == () and "optional_arrays" not in s.attrs
    assert not (geo_store / "views" / "plane").exists()
    assert all(s.view_plane(v) is None and s.view_valid(v) is None for v in range(3))
    ds = CongDataset(str(geo_store), "all", "evaluator", grasps_per_example=8)
    assert ds[0]["label"].shape == (8,)


def test_shards_keep_the_planes(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    rec = synthetic_record(0, rng, views=3, areas_per_view=2, grasps=20, positives_per_area=2)
    write_shard(tmp_path, rec, "h")
    assert read_shard(tmp_path, 0, "h").view_plane is None
    rec.view_plane = np.array([[np.nan] * 4, [0, 0, -1, 0.5], [0, -1, 0, 0.3]], np.float32)
    write_shard(tmp_path, rec, "h")
    back = read_shard(tmp_path, 0, "h").view_plane
    assert back is not None and np.array_equal(back, rec.view_plane, equal_nan=True)


def test_verify_checks_the_plane_array(table_store: Path, tmp_path: Path) -> None:
    import shutil

    assert verify_store(table_store, progress=False).ok
    copy = tmp_path / "c.zarr"
    shutil.copytree(table_store, copy)
    (copy / "views" / "plane" / "c.0.0").unlink()
    rep = verify_store(copy, progress=False)
    assert not rep.ok and {p.array for p in rep.problems} == {"views/plane"}


@pytest.fixture()
def flat_cylinder(monkeypatch: pytest.MonkeyPatch) -> None:
    """The tiny store's cylinder leaves no point on any tabletop view (as a flat plate does)."""
    from cgs.data import pipeline
    from cgs.data.tabletop import TabletopViewError

    real = pipeline.render_tabletop_views

    def render(mesh, cfg, rng, name):
        if name.startswith("cylinder"):
            raise TabletopViewError(f"render: no point of {name} is left on a tabletop view")
        return real(mesh, cfg, rng, name)

    monkeypatch.setattr(pipeline, "render_tabletop_views", render)


def _flat_store(out: Path, flat_on_table: str) -> CongStore:
    gen = tiny_config(out, label="geometric", views=FREE)
    render = dataclasses.replace(gen.render, tabletop_views=1, flat_on_table=flat_on_table)
    generate(dataclasses.replace(gen, render=render))
    return CongStore(out)


def test_a_plate_flat_on_the_table_leaves_no_tabletop_point() -> None:
    """A plate thinner than render.table_removal leaves no point on any tabletop view: the
    renderer says so (TabletopViewError) with the threshold."""
    from cgs.data.tabletop import TabletopViewError, render_tabletop_views

    plate = trimesh.creation.box([0.12, 0.09, 0.004])
    cfg = RenderConfig(views=1, tabletop_views=1, width=96, height=72, num_points=64)
    with pytest.raises(TabletopViewError, match=r"no point of plate .*table_removal = 0.01 m"):
        render_tabletop_views(plate, cfg, np.random.default_rng(0), "plate")


def test_an_object_flat_on_the_table_keeps_its_free_views(
    tmp_path: Path, flat_cylinder: None, caplog: pytest.LogCaptureFixture
) -> None:
    """The default: the flat object is stored with its free views alone (no plane), logged and
    named in the summary; the other objects keep their tabletop views."""
    with caplog.at_level(logging.WARNING, logger="cgs.data.pipeline"):
        s = _flat_store(tmp_path / "t.zarr", "free_views")
    assert s.counts["objects"] == 3
    (flat,) = [o for o, n in enumerate(s.object_names) if n.startswith("cylinder")]
    views = range(int(s.view_offsets[flat]), int(s.view_offsets[flat + 1]))
    assert len(views) == FREE and all(s.view_plane(v) is None for v in views)
    assert s.attrs["summary"]["objects_without_tabletop_views"] == [s.object_names[flat]]
    assert s.attrs["summary"]["tabletop_views"] == 2  # the box's and the mug's
    assert "keeps its 1 free views alone" in caplog.text
    assert verify_store(tmp_path / "t.zarr", progress=False).ok


def test_stores_that_skipped_flat_objects_still_can(tmp_path: Path, flat_cylinder: None) -> None:
    """``render.flat_on_table=skip``: the flat object is skipped with the renderer's reason, as
    stores made before 2026-12-25 did (their configs pin it and keep their hash)."""
    s = _flat_store(tmp_path / "t.zarr", "skip")
    assert s.counts["objects"] == 2 and not any(n.startswith("cylinder") for n in s.object_names)
    (skip,) = s.attrs["summary"]["skipped"]
    assert "no point of cylinder" in skip["reason"]
    base = tiny_config("x", label="geometric")
    table = dataclasses.replace(base.render, tabletop_views=1)
    hashes = {
        f: config_hash(
            dataclasses.replace(base, render=dataclasses.replace(table, flat_on_table=f))
        )
        for f in ("skip", "free_views")
    }
    assert hashes["skip"] != hashes["free_views"]  # the shipped stores' pins: 1f298fed above


def _jitter(mesh: trimesh.Trimesh, rng: np.random.Generator) -> trimesh.Trimesh:
    """The same surface with last-bit noise on every vertex and the vertices and faces in
    another order: what another machine's arithmetic or a threaded mesh boolean gives."""
    perm_v, perm_f = rng.permutation(len(mesh.vertices)), rng.permutation(len(mesh.faces))
    vertices = mesh.vertices * (1 + rng.normal(0.0, 2e-16, mesh.vertices.shape))
    return trimesh.Trimesh(vertices[perm_v], np.argsort(perm_v)[mesh.faces[perm_f]], process=False)


@pytest.mark.parametrize("family", ["spatula", "vase", "bent_plate", "wrench", "jar"])
def test_canonical_poses_do_not_depend_on_last_bits_or_order(family: str) -> None:
    """Tied poses (a revolved vase's sides, a spatula's mirror pairs), each pose's turn about
    the table's normal and a mirror-symmetric object's marginal faces were decided by noise
    (a rebuilt default set differed in three objects' tabletop views): canonical poses are
    the same for a jittered, reordered copy of the mesh."""
    mesh = ProceduralObjectSet(1, 1000, [family]).load(0).mesh
    poses, probs = stable_poses(mesh, family)
    assert probs.sum() == pytest.approx(1.0) and (np.diff(probs) <= 1e-7).all()
    rng = np.random.default_rng(0)
    for _ in range(2):
        poses2, probs2 = stable_poses(_jitter(mesh, rng), family)
        assert poses2.shape == poses.shape
        np.testing.assert_allclose(probs2, probs, atol=1e-9)
        np.testing.assert_allclose(poses2, poses, atol=1e-6)


def test_resting_rotation_turns_the_face_down_by_the_smallest_rotation() -> None:
    rng = np.random.default_rng(1)
    for d in [*rng.normal(size=(20, 3)), np.array([0.0, 0.0, -1.0]), np.array([0.0, 0.0, 1.0])]:
        R = resting_rotation(d)[:3, :3]
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        np.testing.assert_allclose(R @ (d / np.linalg.norm(d)), [0.0, 0.0, -1.0], atol=1e-12)
        axis = np.cross(d, [0.0, 0.0, -1.0])
        if np.linalg.norm(axis) > 1e-9:  # the turn is about d x down: that axis stays put
            np.testing.assert_allclose(R @ axis, axis, atol=1e-12)


def test_tabletop_share_draws_that_share_of_training_examples(table_store: Path) -> None:
    """``data.tabletop_share``: the training loader draws the asked share of its examples from
    tabletop views (with replacement, an epoch still ``len`` examples); val is untouched."""
    from cgs.data.datamodule import CongDataModule

    ds = CongDataset(str(table_store), "all", "vcgs")
    table = ds.on_tabletop()
    views = [ds.store[i]["view_id"] for i in range(len(ds))]
    assert table.tolist() == [ds.store.view_plane(v) is not None for v in views]
    assert 0 < table.sum() < len(ds)
    for share in (0.2, 0.8):
        dm = CongDataModule(
            str(table_store), mode="vcgs", num_workers=0, train_split="all", tabletop_share=share
        )
        dm.setup("fit")
        loader = dm.train_dataloader()
        torch.manual_seed(0)
        drawn = np.concatenate([list(loader.sampler) for _ in range(40)])
        assert len(drawn) == 40 * len(ds)
        assert table[drawn].mean() == pytest.approx(share, abs=0.03)
        assert dm.val_dataloader().sampler.__class__.__name__ == "SequentialSampler"


@pytest.mark.parametrize("share", [0.0, 1.0, -0.5, True, "half"])
def test_bad_tabletop_share_is_named(share: object) -> None:
    from cgs.data.config import DataConfig

    with pytest.raises(ValueError, match=r"data\.tabletop_share"):
        DataConfig(path="x", tabletop_share=share)  # type: ignore[arg-type]


def test_tabletop_share_on_a_store_without_tabletop_views_says_so(
    tmp_path: Path, table_store: Path
) -> None:
    """A store without tabletop views alone is refused by name; beside a tabletop store
    (``data.extra_paths``) the share holds over the union."""
    from cgs.data.datamodule import CongDataModule

    out = tmp_path / "free.zarr"
    generate(tiny_config(out, label="geometric", views=FREE))
    kw = {"mode": "vcgs", "num_workers": 0, "train_split": "all", "tabletop_share": 0.5}
    dm = CongDataModule(str(out), **kw)
    dm.setup("fit")
    with pytest.raises(ValueError, match=r"data\.tabletop_share: 0\.5 .* no tabletop examples"):
        dm.train_dataloader()
    dm = CongDataModule(str(out), extra_paths=[str(table_store)], **kw)
    dm.setup("fit")
    union = dm.datasets["all"]
    table = union.on_tabletop()
    assert len(table) == len(union) and not table[: len(union.parts[0])].any()
    torch.manual_seed(0)
    drawn = np.concatenate([list(dm.train_dataloader().sampler) for _ in range(20)])
    assert table[drawn].mean() == pytest.approx(0.5, abs=0.04)
