"""Label caches: a store rebuilt from its exported labels is the same store, without simulating."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import cgs.data.pipeline as pipeline
from cgs.data import CongStore
from cgs.data.labelcache import LabelCache, export_labels, labels_key, main
from cgs.data.pipeline import config_hash, generate
from cgs.data.testing import tiny_config


def _arrays(path: Path) -> dict[str, np.ndarray]:
    s = CongStore(path)
    out: dict[str, np.ndarray] = {}
    for i in range(len(s.object_names)):
        for k, v in s.object_grasps(i).items():
            out[f"{i}/{k}"] = v
    for i in range(len(s)):
        ex = s[i]
        out[f"ex{i}/grasps"] = np.asarray(ex["grasps"])
        out[f"ex{i}/mask"] = np.asarray(ex["target_mask"])
    return out


def _no_sim(*args, **kwargs):
    raise AssertionError("label_grasps ran: the cache should have served these grasps")


def test_a_store_rebuilt_from_its_labels_is_the_same_store(
    tiny_store: Path, tmp_path: Path, monkeypatch
) -> None:
    cache_file = tmp_path / "labels.npz"
    cache = export_labels(tiny_store, cache_file)
    assert len(cache) == len(CongStore(tiny_store).object_names) == 3
    assert cache_file.stat().st_size < 20_000  # labels and hashes only, no poses

    cfg = tiny_config(tmp_path / "rebuilt.zarr")
    cfg = dataclasses.replace(cfg, label=dataclasses.replace(cfg.label, cache=str(cache_file)))
    assert config_hash(cfg) == config_hash(tiny_config(tiny_store))  # the cache is not data
    monkeypatch.setattr(pipeline, "label_grasps", _no_sim)
    summary = generate(cfg)
    assert summary["grasps_labelled_from_cache"] == summary["grasps"] > 0
    a, b = _arrays(tiny_store), _arrays(tmp_path / "rebuilt.zarr")
    assert a.keys() == b.keys()
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


def test_objects_missing_from_the_cache_or_with_other_grasps_are_simulated(
    tiny_store: Path, tmp_path: Path, monkeypatch
) -> None:
    full = export_labels(tiny_store, tmp_path / "all.npz")
    names = sorted(full.entries)
    part = LabelCache(full.key, {names[0]: full.entries[names[0]]})
    e = full.entries[names[1]]  # labels that belong to other poses: not used
    part.entries[names[1]] = dataclasses.replace(e, cand_digest="0" * 24)
    part.save(tmp_path / "part.npz")

    calls: list[int] = []
    real = pipeline.label_grasps

    def counting(asset, poses, *args, **kwargs):
        calls.append(len(poses))
        return real(asset, poses, *args, **kwargs)

    monkeypatch.setattr(pipeline, "label_grasps", counting)
    cfg = tiny_config(tmp_path / "grown.zarr")
    cfg = dataclasses.replace(
        cfg, label=dataclasses.replace(cfg.label, cache=str(tmp_path / "part.npz"))
    )
    summary = generate(cfg)
    n0 = len(full.entries[names[0]].success)
    assert summary["grasps_labelled_from_cache"] == n0
    assert len(calls) == 4  # candidates and hard negatives of the two objects not served
    a, b = _arrays(tiny_store), _arrays(tmp_path / "grown.zarr")
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


def test_a_cache_of_another_recipe_or_a_broken_file_is_refused(
    tiny_store: Path, tmp_path: Path
) -> None:
    f = tmp_path / "labels.npz"
    cache = export_labels(tiny_store, f)
    other = tiny_config(tmp_path / "x.zarr")
    other = dataclasses.replace(other, label=dataclasses.replace(other.label, seed=7))
    assert labels_key(other) != cache.key
    with pytest.raises(ValueError, match=r"labels\.npz: its labels come from another"):
        LabelCache.load(f, expected_key=labels_key(other))
    # A bigger store of the same recipe (more objects) takes the same labels.
    bigger = dataclasses.replace(
        other,
        label=dataclasses.replace(other.label, seed=0),
        objects=dataclasses.replace(other.objects, count=9),
    )
    assert labels_key(bigger) == cache.key
    # More sampling rounds find other candidates, not other labels: the same cache serves
    # (its entries are checked against each object's candidates).
    rounds = dataclasses.replace(bigger, grasps=dataclasses.replace(bigger.grasps, max_rounds=400))
    assert labels_key(rounds) == cache.key
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    with pytest.raises(ValueError, match=r"bad\.npz: not a cgs label cache"):
        LabelCache.load(bad)
    with pytest.raises(FileNotFoundError, match=r"label.cache 'nowhere.npz': no such file"):
        LabelCache.load("nowhere.npz")


def test_export_merges_into_an_existing_cache(tiny_store: Path, tmp_path: Path, capsys) -> None:
    f = tmp_path / "labels.npz"
    full = export_labels(tiny_store, f)
    one = sorted(full.entries)[0]
    LabelCache(full.key, {one: full.entries[one]}).save(f)
    main([str(tiny_store), str(f)])
    assert "labels of 3 objects" in capsys.readouterr().out
    assert sorted(LabelCache.load(f).entries) == sorted(full.entries)


def test_objects_skipped_after_labelling_keep_their_labels(tiny_store: Path, tmp_path: Path):
    """A skip (nothing held, nothing left on a table) writes its labels into its skip file, and
    the export takes them, so a rebuild does not simulate the object again."""
    import json
    import shutil

    from cgs.data.grasps import SOURCE_CANDIDATE, SOURCE_PERTURBED, LabelledGrasps
    from cgs.data.record import shard_paths
    from cgs.data.store import read_store_attrs

    rng = np.random.default_rng(0)
    poses = np.tile(np.eye(4, dtype=np.float32), (5, 1, 1))
    poses[:, :3, 3] = rng.normal(size=(5, 3))
    src = np.array([SOURCE_CANDIDATE] * 3 + [SOURCE_PERTURBED] * 2, np.int8)
    grasps = LabelledGrasps(poses, np.zeros(5, bool), np.array([1, 3, 2, 2, 1], np.int8), src)
    err = pipeline._labelled_skip("plate_00009", "render: no point left", grasps)
    assert err.reason == "render: no point left" and err.labels["n_cand"] == 3

    store = tmp_path / "store.zarr"
    shutil.copytree(tiny_store, store)
    _, _, skip = shard_paths(store / "shards", 99)
    chash = read_store_attrs(store)["config_hash"]
    doc = {"index": 99, "name": err.name, "reason": err.reason, "config_hash": chash}
    skip.write_text(json.dumps({**doc, "labels": err.labels}))
    cache = export_labels(store, tmp_path / "labels.npz")
    assert len(cache) == 4
    ok, outcome = cache.candidates("plate_00009", poses[:3])
    assert not ok.any() and outcome.tolist() == [1, 3, 2]
    assert cache.perturbed("plate_00009", poses[3:])[1].tolist() == [2, 1]
    assert cache.candidates("plate_00009", poses[:3] + 1e-3) is None  # other poses: simulate


def test_export_takes_the_unmerged_shards_of_a_build_in_progress(tiny_store: Path, tmp_path):
    """A build merges its objects into the store only at the end: a killed or running build's
    labels wait in its shards, and the export reads them there."""
    import shutil

    from cgs.data.record import write_shard
    from cgs.data.store import read_store_attrs
    from cgs.data.testing import synthetic_record

    store = tmp_path / "store.zarr"
    shutil.copytree(tiny_store, store)
    attrs = read_store_attrs(store)
    rec = synthetic_record(50, np.random.default_rng(0), grasps=40, num_points=attrs["num_points"])
    write_shard(store / "shards", rec, attrs["config_hash"])
    (store / "shards" / "000051.npz").write_bytes(b"half written")  # ignored, not fatal
    cache = export_labels(store, tmp_path / "labels.npz")
    assert len(cache) == 4
    ok, outcome = cache.candidates(rec.name, rec.grasp_pose)
    np.testing.assert_array_equal(ok, rec.grasp_success)
    np.testing.assert_array_equal(outcome, rec.grasp_outcome)


@pytest.mark.parametrize(
    "store", ["procedural650", "procedural650_v2", "procedural650_v3", "everyday120"]
)
def test_the_shipped_caches_serve_their_store_configs(store: str) -> None:
    """Each procedural training store's config names a shipped cache of its own recipe (so a
    first build simulates nothing), and v3's cache holds 400 candidates where v1's has fewer."""
    from hydra import compose, initialize_config_module

    from cgs.data.labelcache import resolve_cache_path
    from cgs.schemas import register_all
    from cgs.train import store_config

    register_all()
    with initialize_config_module("cgs.conf", version_base="1.3"):
        cfg = store_config(compose("train", overrides=[f"train_store={store}"]).store)
    cache = LabelCache.load(resolve_cache_path(cfg.label.cache), expected_key=labels_key(cfg))
    assert len(cache) == cfg.objects.count
    if store == "procedural650_v3":
        v1 = LabelCache.load(resolve_cache_path("procedural-seed100-v1.npz"))
        short = [n for n, e in v1.entries.items() if 0 < e.n_cand < 400]
        assert len(short) > 50
        assert sum(cache.entries[n].n_cand >= 400 for n in short) > len(short) // 2
