"""The generation pipeline: resumable, deterministic, honest about bad input."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
import trimesh
import zarr

from cgs.data import CongStore
from cgs.data.config import AcronymObjectsConfig, GraspConfig, MeshDirObjectsConfig
from cgs.data.objects import write_acronym_h5
from cgs.data.pipeline import generate
from cgs.data.record import shard_paths
from cgs.data.store import read_all_arrays
from cgs.data.testing import tiny_config


class Stop(Exception):
    pass


def _same(a: Path, b: Path) -> None:
    x, y = read_all_arrays(a), read_all_arrays(b)
    assert x.keys() == y.keys()
    for k in x:
        assert np.array_equal(x[k], y[k]), k


def _cfg(path: Path, **kw):
    cfg = tiny_config(path, label="geometric", objects=4)
    return dataclasses.replace(cfg, **kw)


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("ref") / "ref.zarr"
    generate(_cfg(path))
    return path


def test_store_content_is_consistent(reference: Path) -> None:
    s = CongStore(reference)
    attrs = s.attrs
    assert (
        attrs["complete"] and attrs["label_method"] == "geometric" and attrs["code_version"] == ""
    )
    assert attrs["summary"]["objects_stored"] == 4 and attrs["config"]["render"]["views"] == 2
    assert len(s) == attrs["counts"]["examples"] > 0
    from cgs.geometry import on_target

    for i in range(0, len(s), 7):
        ex = s[i]
        assert len(ex["grasps"]) > 0
        assert np.asarray(on_target(ex["grasps"], ex["points"][ex["target_mask"]], d=0.02)).all()
    splits = {
        k: {s.object_names[o] for o in CongStore(reference, split=k).objects}
        for k in ("train", "val", "test")
    }
    assert (
        not (splits["train"] & splits["val"])
        and not (splits["train"] & splits["test"])
        and not (splits["val"] & splits["test"])
    )
    assert set().union(*splits.values()) == set(s.object_names)
    assert (reference / "stats.json").exists() is False  # tiny_config turns the report off


def test_interrupted_shards_and_a_corrupt_shard_resume_to_the_same_store(
    tmp_path: Path, reference: Path
) -> None:
    path = tmp_path / "s.zarr"
    cfg = _cfg(path, keep_shards=True)
    seen: list[int] = []

    def stop_after_two(i: int) -> None:
        seen.append(i)
        if len(seen) == 2:
            raise Stop

    with pytest.raises(Stop):
        generate(cfg, on_shard=stop_after_two)
    data, _, _ = shard_paths(path / "shards", seen[0])
    raw = data.read_bytes()
    data.write_bytes(raw[: len(raw) // 2])  # a truncated shard
    summary = generate(cfg)
    assert summary["corrupt_shards_regenerated"] == 1
    assert summary["shards_generated_this_run"] == 3  # 2 never made + 1 corrupt
    assert summary["objects_stored"] == 4
    _same(path, reference)


def test_interrupted_merge_resumes_without_duplicates(tmp_path: Path, reference: Path) -> None:
    path = tmp_path / "s.zarr"
    cfg = _cfg(path)

    def stop_at_merge(i: int) -> None:
        if i == 1:
            raise Stop

    with pytest.raises(Stop):
        generate(cfg, on_merge=stop_at_merge)
    # Half-written rows past the commit, as a kill during the next append would leave.
    g = zarr.open_group(str(path), mode="a")
    a = g["grasps/pose"]
    a.resize((a.shape[0] + 5, 4, 4))
    summary = generate(cfg)
    assert summary["shards_generated_this_run"] == 0
    _same(path, reference)
    assert not list((path / "shards").glob("*.npz"))  # merged shards removed


def test_rerun_of_a_complete_store_changes_nothing(tmp_path: Path, reference: Path) -> None:
    path = tmp_path / "s.zarr"
    generate(_cfg(path))
    summary = generate(_cfg(path))
    assert summary["shards_generated_this_run"] == 0 and summary["objects_stored"] == 4
    _same(path, reference)
    with pytest.raises(ValueError, match="another config"):
        generate(_cfg(path, seed=1))


def test_bad_meshes_are_skipped_with_reasons_and_counted(tmp_path: Path) -> None:
    meshes = tmp_path / "meshes"
    meshes.mkdir()
    trimesh.creation.box((0.04, 0.05, 0.06)).export(meshes / "good.stl")
    (meshes / "garbage.obj").write_text("this is not a mesh\n")
    tri = trimesh.Trimesh(
        vertices=[[0, 0, 0], [0.1, 0, 0], [0.2, 0, 0], [0.3, 0, 0]], faces=[[0, 1, 2], [1, 2, 3]]
    )
    tri.export(meshes / "flat.ply")
    cfg = dataclasses.replace(
        _cfg(tmp_path / "s.zarr"), objects=MeshDirObjectsConfig(path=str(meshes)), stats=True
    )
    summary = generate(cfg)
    assert (
        summary["objects_total"] == 3
        and summary["objects_stored"] == 1
        and summary["objects_skipped"] == 2
    )
    reasons = {s["name"]: s["reason"] for s in summary["skipped"]}
    assert set(reasons) == {"garbage", "flat"} and all(reasons.values())
    assert (tmp_path / "s.zarr" / "grasps_per_area.png").stat().st_size > 1000
    assert json.loads((tmp_path / "s.zarr" / "stats.json").read_text())["objects_skipped"] == 2
    # Skips are remembered: a rerun does not retry them and still reports them.
    again = generate(cfg)
    assert again["shards_generated_this_run"] == 0 and again["objects_skipped"] == 2


def test_acronym_labels_are_imported_not_simulated(tmp_path: Path) -> None:
    root = tmp_path / "acr"
    (root / "meshes").mkdir(parents=True)
    trimesh.creation.box((0.03, 0.05, 0.07)).export(root / "meshes" / "b.obj")
    rng = np.random.default_rng(0)
    g = np.tile(np.eye(4), (40, 1, 1))
    g[:, :3, 3] = np.array([0, 0, -0.089085]) + rng.normal(0, 0.003, (40, 3))  # centred on the box
    labels = np.arange(40) % 2
    write_acronym_h5(root / "grasps" / "B_b_1.h5", g, labels, "meshes/b.obj", scale=1.0)
    cfg = dataclasses.replace(
        _cfg(tmp_path / "s.zarr"),
        objects=AcronymObjectsConfig(root=str(root)),
        grasps=GraspConfig(hard_negatives=20),
        split=dataclasses.replace(_cfg(tmp_path).split, val_fraction=0.0, test_fraction=0.0),
    )
    generate(cfg)
    s = CongStore(tmp_path / "s.zarr")
    og = s.object_grasps(0)
    assert np.allclose(og["pose"][:40], g, atol=1e-6)
    assert og["success"][:40].tolist() == labels.astype(bool).tolist()
    assert (og["outcome"][:40] == -1).all() and (og["source"][:40] == 2).all()
    assert not og["success"][40:].any()  # hard negatives: perturbed positives that collide
    assert len(s) > 0


def test_acronym_sample_end_to_end(tmp_path: Path, acronym_dir: Path) -> None:
    cfg = dataclasses.replace(
        _cfg(tmp_path / "s.zarr"),
        objects=AcronymObjectsConfig(root=str(acronym_dir)),
        split=dataclasses.replace(_cfg(tmp_path).split, val_fraction=0.0, test_fraction=0.0),
    )
    summary = generate(cfg)
    assert summary["objects_stored"] == 1 and summary["positive_grasps"] == 1290
    s = CongStore(tmp_path / "s.zarr", split="train")
    assert len(s) > 10
    ex = s[0]
    assert ex["grasps"].shape[1:] == (4, 4) and ex["object_name"].startswith("Mug_")


@pytest.mark.slow
def test_two_workers_give_the_same_store_as_one(tmp_path: Path, reference: Path) -> None:
    generate(_cfg(tmp_path / "s.zarr", workers=2))
    _same(tmp_path / "s.zarr", reference)


def test_the_tiny_store_is_labelled_by_the_simulator(tiny_store: Path) -> None:
    s = CongStore(tiny_store)
    assert s.attrs["label_method"] == "sim"
    assert len(s) > 0 and {
        len(CongStore(tiny_store, split=k)) > 0 for k in ("train", "val", "test")
    } == {True}
    og = s.object_grasps(0)
    assert set(np.unique(og["outcome"])) <= {0, 1, 2, 3, 4}


def test_array_jobs_then_one_merge_give_the_same_store(tmp_path: Path, reference: Path) -> None:
    path = tmp_path / "s.zarr"
    for j in range(2):
        part = generate(_cfg(path, num_jobs=2, job_index=j, merge=False))
        assert part["objects_assigned"] == 2 and part["shards_generated_this_run"] == 2
    assert not (path / "zarr.json").exists()
    summary = generate(_cfg(path))
    assert summary["shards_generated_this_run"] == 0
    _same(path, reference)


@pytest.mark.slow
def test_cli_tiny_preset_builds_a_store(tmp_path: Path) -> None:
    import subprocess
    import sys

    out = tmp_path / "tiny.zarr"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "cgs.generate",
            "preset=tiny",
            f"out={out}",
            "progress=false",
            f"hydra.run.dir={tmp_path / 'h'}",
        ],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    assert "objects: 4 stored" in r.stdout
    s = CongStore(out)
    assert s.attrs["command"].startswith("python -m cgs.generate preset=tiny")
    assert s.attrs["code_version"].startswith("cgs ")
    assert (out / "grasps_per_area.png").exists() and (out / "stats.json").exists()


@pytest.mark.slow
def test_mesh_dir_objects_are_labelled_by_the_simulator_via_coacd(tmp_path: Path) -> None:
    meshes = tmp_path / "meshes"
    meshes.mkdir()
    trimesh.creation.box((40.0, 50.0, 60.0)).export(meshes / "box.stl")  # millimetres
    cfg = dataclasses.replace(
        tiny_config(tmp_path / "s.zarr", label="sim"),
        objects=MeshDirObjectsConfig(path=str(meshes), scale=0.001),
        split=dataclasses.replace(_cfg(tmp_path).split, val_fraction=0.0, test_fraction=0.0),
    )
    summary = generate(cfg)
    assert summary["objects_stored"] == 1 and summary["label_method"] == "sim"
    assert list((tmp_path / "s.zarr" / "cache").rglob("*"))  # the convex decomposition is cached
    s = CongStore(tmp_path / "s.zarr")
    assert s.object_grasps(0)["success"].any() and len(s) > 0
