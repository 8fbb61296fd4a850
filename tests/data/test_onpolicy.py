"""On-policy evaluator data: sampler grasps on a store's views, shake-tested, then served."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cgs.data.onpolicy import ONPOLICY_FILE, label_sampler_grasps, load_onpolicy


@pytest.fixture(scope="module")
def onpolicy(tiny_store: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("onpolicy")
    return label_sampler_grasps(
        tiny_store,
        out,
        ("vcgs",),
        examples_per_object=1,
        grasps_per_example=4,
        workers=1,
        progress=False,
    )


def test_labels_every_object_in_its_frame(onpolicy: Path, tiny_store: Path) -> None:
    from cgs.data.store import CongStore

    store = CongStore(tiny_store)
    grasps = load_onpolicy(onpolicy)
    assert grasps.samplers == ["vcgs"]
    n_obj = store.counts["objects"]
    assert len(grasps) == 4 * n_obj
    for obj in range(n_obj):
        idx = grasps.of_object(obj)
        assert len(idx) == 4
        # Each grasp was sampled on a view of its own object.
        ex = grasps.arrays["example"][idx]
        assert ((ex >= store.example_offsets[obj]) & (ex < store.example_offsets[obj + 1])).all()
    assert set(np.unique(grasps.arrays["outcome"])) <= {0, 1, 2, 3, 4}
    assert (grasps.arrays["success"] == (grasps.arrays["outcome"] == 0)).all()
    rot = grasps.arrays["pose"][:, :3, :3].astype(np.float64)
    assert np.allclose(rot @ rot.transpose(0, 2, 1), np.eye(3), atol=1e-4)


def test_resumes_and_refuses_other_settings(onpolicy: Path, tiny_store: Path) -> None:
    before = load_onpolicy(onpolicy).arrays["pose"]
    (onpolicy.parent / ONPOLICY_FILE).unlink()
    again = label_sampler_grasps(
        tiny_store,
        onpolicy.parent,
        ("vcgs",),
        examples_per_object=1,
        grasps_per_example=4,
        workers=1,
        progress=False,
    )  # every shard is there: nothing is sampled or simulated again
    assert np.array_equal(load_onpolicy(again).arrays["pose"], before)
    with pytest.raises(ValueError, match="other settings"):
        label_sampler_grasps(tiny_store, onpolicy.parent, ("vcgs",), grasps_per_example=5)


def test_evaluator_batches_serve_the_sampler_grasps(onpolicy: Path, tiny_store: Path) -> None:
    from cgs.data.datamodule import CongDataset

    ds = CongDataset(
        str(tiny_store),
        "all",
        "evaluator",
        evaluator_mix=(0, 0, 0, 1),
        grasps_per_example=8,
        onpolicy_path=str(onpolicy),
    )
    grasps = load_onpolicy(onpolicy)
    item = ds[0]
    assert (item["kind"] == 3).all()
    obj = int(item["object_id"])
    own = grasps.arrays["success"][grasps.of_object(obj)]
    assert set(item["label"].numpy().tolist()) <= set(own.astype(np.float32).tolist())


def test_bad_settings_are_named(tiny_store: Path, tmp_path: Path) -> None:
    from cgs.data.config import DataConfig

    with pytest.raises(ValueError, match="onpolicy_path is not set"):
        DataConfig(path=str(tiny_store), mode="evaluator", evaluator_mix=[0.3, 0.3, 0.2, 0.2])
    with pytest.raises(FileNotFoundError, match=r"python -m cgs\.data\.onpolicy"):
        load_onpolicy(tmp_path)
    with pytest.raises(ValueError, match="grasps_per_example"):
        label_sampler_grasps(tiny_store, tmp_path / "x", grasps_per_example=0)


def test_an_object_without_examples_gives_an_empty_shard(
    tiny_store: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # A stored object can have no example at all (every area of its views was empty):
    # procedural250-v1's object 150 stopped the labelling there once.
    import cgs.data.onpolicy as onpolicy

    pick = onpolicy._pick_examples

    def none_for_object_0(store, obj, k, rng):  # type: ignore[no-untyped-def]
        return np.zeros(0, np.int64) if obj == 0 else pick(store, obj, k, rng)

    monkeypatch.setattr(onpolicy, "_pick_examples", none_for_object_0)
    path = label_sampler_grasps(
        tiny_store,
        tmp_path / "x",
        ("vcgs",),
        examples_per_object=1,
        grasps_per_example=3,
        workers=1,
        progress=False,
    )
    grasps = load_onpolicy(path)
    assert len(grasps.of_object(0)) == 0
    assert len(grasps.of_object(1)) == 3
    assert grasps.arrays["sampler"].dtype == np.int8 and grasps.arrays["object"].dtype == np.int64


def test_snapped_grasps_are_those_the_shipped_sampler_scores(
    onpolicy: Path, tiny_store: Path, tmp_path: Path
) -> None:
    import json

    from cgs.data.store import CongStore
    from cgs.sampling.api import GraspSampler
    from cgs.sampling.snap import snap_grasps

    raw = load_onpolicy(onpolicy).arrays
    out = label_sampler_grasps(
        tiny_store,
        tmp_path / "snapped",
        ("vcgs",),
        examples_per_object=1,
        grasps_per_example=4,
        workers=1,
        progress=False,
        snap=True,
    )
    assert json.loads((out.parent / "meta.json").read_text())["snap"] is True
    assert "snap" not in json.loads((onpolicy.parent / "meta.json").read_text())
    snapped = load_onpolicy(out).arrays
    # Same areas and raw grasps (same seeds), each snapped in the camera frame.
    np.testing.assert_array_equal(snapped["example"], raw["example"])
    store = CongStore(tiny_store)
    ex = store[int(raw["example"][0])]
    T = ex["T_cam_obj"].astype(np.float64)
    raw_cam = T @ raw["pose"][:4].astype(np.float64)
    want = np.linalg.inv(T) @ snap_grasps(raw_cam, ex["points"].astype(np.float64)).poses
    np.testing.assert_allclose(snapped["pose"][:4], want, atol=2e-4)
    assert not np.allclose(snapped["pose"], raw["pose"], atol=1e-4)  # some grasps moved
    assert GraspSampler.from_pretrained("vcgs", evaluator=False).snap


def test_a_subset_of_objects_is_evenly_spaced_and_recorded(
    tiny_store: Path, tmp_path: Path
) -> None:
    import json

    from cgs.data.onpolicy import object_rows

    assert object_rows(10, None).tolist() == list(range(10))
    assert object_rows(10, 3).tolist() == [0, 4, 9]  # first, middle and last row: every split
    assert object_rows(3, 7).tolist() == [0, 1, 2]
    for bad in (0, -1, 2.5, True):
        with pytest.raises(ValueError, match="objects"):
            object_rows(10, bad)  # type: ignore[arg-type]
    out = label_sampler_grasps(
        tiny_store,
        tmp_path,
        ("vcgs",),
        examples_per_object=1,
        grasps_per_example=2,
        workers=1,
        progress=False,
        objects=1,
    )
    grasps = load_onpolicy(out)
    assert set(grasps.arrays["object"].tolist()) == {0}
    assert json.loads((tmp_path / "meta.json").read_text())["objects"] == 1
    assert sorted(p.name for p in (tmp_path / "shards").iterdir()) == ["object_00000.npz"]


def test_hulls_are_decomposed_in_parallel_once(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import dataclasses

    import cgs.sim.decompose as decompose
    from cgs.data.config import ProceduralObjectsConfig
    from cgs.data.onpolicy import prefetch_hulls
    from cgs.data.pipeline import generate
    from cgs.data.store import CongStore
    from cgs.data.testing import tiny_config

    cfg = tiny_config(tmp_path / "meshes.zarr", label="geometric", views=1)
    families = ["pebble", "screwdriver", "wrench", "hammer"]
    cfg = dataclasses.replace(
        cfg, objects=ProceduralObjectsConfig(count=4, seed=5, families=families)
    )
    generate(cfg)
    rows = list(range(CongStore(cfg.out).counts["objects"]))  # objects with no positive: skipped
    assert len(rows) >= 2
    calls: list[str] = []
    real = decompose.run_in_child

    def counted(*args, **kwargs):  # type: ignore[no-untyped-def]
        calls.append(str(args[0]))
        return real(*args, **kwargs)

    monkeypatch.setattr(decompose, "run_in_child", counted)
    assert prefetch_hulls(cfg.out, rows, workers=2, progress=False) == len(rows)
    assert len(calls) >= len(rows)  # one CoACD child per mesh at least
    cached = sorted(p.name for p in (Path(cfg.out) / "cache").iterdir())
    assert cached, "no hulls were cached"
    calls.clear()
    assert prefetch_hulls(cfg.out, rows, workers=2, progress=False) == len(rows)
    CongStore(cfg.out).sim_object(1)
    assert calls == []  # every later use loads the cache
    with pytest.raises(ValueError, match="workers"):
        prefetch_hulls(cfg.out, [0], workers=0)


def test_builtin_objects_need_no_hulls(tiny_store: Path) -> None:
    from cgs.data.onpolicy import prefetch_hulls

    assert prefetch_hulls(tiny_store, [0, 1, 2], workers=2, progress=False) == 0


def test_only_the_objects_of_the_given_splits(tiny_store: Path, tmp_path: Path) -> None:
    import json

    from cgs.data.store import SPLIT_CODES, CongStore

    store = CongStore(tiny_store)
    split = next(s for s, c in SPLIT_CODES.items() if (store.object_split == c).any())
    want = np.flatnonzero(store.object_split == SPLIT_CODES[split]).tolist()
    kwargs = dict(examples_per_object=1, grasps_per_example=2, workers=1, progress=False)
    out = label_sampler_grasps(tiny_store, tmp_path, ("vcgs",), splits=(split,), **kwargs)
    assert sorted(set(load_onpolicy(out).arrays["object"].tolist())) == want
    assert json.loads((tmp_path / "meta.json").read_text())["splits"] == [split]
    for bad in ("val", (), ("validation",)):
        with pytest.raises(ValueError, match="splits"):
            label_sampler_grasps(tiny_store, tmp_path / "bad", ("vcgs",), splits=bad, **kwargs)
    # objects=1 keeps row 0 alone; a split it is not in leaves nothing to label.
    other = next(s for s, c in SPLIT_CODES.items() if c != store.object_split[0])
    with pytest.raises(ValueError, match="no object"):
        label_sampler_grasps(
            tiny_store, tmp_path / "none", ("vcgs",), objects=1, splits=(other,), **kwargs
        )


def test_ranked_grasps_are_the_shipped_pipelines_best_on_the_area(
    onpolicy: Path, tiny_store: Path, tmp_path: Path
) -> None:
    import json

    from cgs.data.store import CongStore
    from cgs.sampling.api import GraspSampler

    out = label_sampler_grasps(
        tiny_store,
        tmp_path / "ranked",
        ("vcgs",),
        examples_per_object=2,
        grasps_per_example=3,
        workers=1,
        progress=False,
        ranked=(20, 30),
    )
    meta = json.loads((out.parent / "meta.json").read_text())
    assert meta["ranked"] == [20, 30] and set(meta["ranking_sha256"]) == {"evaluator", "reranker"}
    got = load_onpolicy(out).arrays
    store = CongStore(tiny_store)
    # The first area of object 0 at budget 20: the shipped sampler's 3 best kept grasps, in
    # order, with the seed the labelling drew for it.
    rng = np.random.default_rng([0, 0])
    from cgs.data.onpolicy import _pick_examples

    e = int(_pick_examples(store, 0, 2, rng)[0])
    assert int(got["example"][0]) == e
    ex = store[e]
    g = GraspSampler.from_pretrained("vcgs").sample(
        ex["points"],
        ex["target_mask"],
        n=20,
        seed=int(rng.integers(2**31)),
        plane=store.view_plane(int(ex["view_id"])),
        viewpoint=np.zeros(3),
    )
    want = np.linalg.inv(ex["T_cam_obj"].astype(np.float64)) @ g.kept().top(3).poses
    np.testing.assert_allclose(got["pose"][: len(want)], want, atol=2e-4)
    for bad in (0, (), (10, -1), True, "100", 2.5):
        with pytest.raises(ValueError, match="ranked"):
            label_sampler_grasps(tiny_store, tmp_path / "bad", ("vcgs",), ranked=bad)
    # A checkpoint samples in place of the shipped weights, the rest as shipped: the shipped
    # file itself under another name gives the same grasps.
    from cgs.sampling.api import pretrained_path

    copy = tmp_path / "mine.ckpt"
    copy.write_bytes(pretrained_path("vcgs").read_bytes())
    again = label_sampler_grasps(
        tiny_store,
        tmp_path / "ranked_ckpt",
        (str(copy),),
        examples_per_object=2,
        grasps_per_example=3,
        workers=1,
        progress=False,
        ranked=(20, 30),
    )
    np.testing.assert_array_equal(load_onpolicy(again).arrays["pose"], got["pose"])


def test_merged_folders_serve_every_part_with_its_sampler_named(
    onpolicy: Path, tiny_store: Path, tmp_path: Path
) -> None:
    import json

    from cgs.data.onpolicy import main, merge_onpolicy

    ranked = label_sampler_grasps(
        tiny_store,
        tmp_path / "ranked",
        ("vcgs", "graspnet"),
        examples_per_object=1,
        grasps_per_example=2,
        workers=1,
        progress=False,
        ranked=10,
    )
    main(["merge", str(tmp_path / "both"), str(onpolicy.parent), str(ranked.parent)])
    both = load_onpolicy(tmp_path / "both")
    a, b = load_onpolicy(onpolicy), load_onpolicy(ranked)
    assert both.samplers == ["vcgs", "vcgs+ranked", "graspnet+ranked"]
    assert len(both) == len(a) + len(b)
    np.testing.assert_array_equal(both.arrays["sampler"][len(a) :], b.arrays["sampler"] + 1)
    np.testing.assert_array_equal(both.arrays["pose"][: len(a)], a.arrays["pose"])
    parts = json.loads((tmp_path / "both" / "meta.json").read_text())["parts"]
    assert [bool(p.get("ranked")) for p in parts] == [False, True]
    with pytest.raises(ValueError, match="at least two"):
        merge_onpolicy(tmp_path / "one", [onpolicy.parent])
    other = tmp_path / "other"
    other.mkdir()
    (other / "meta.json").write_text(json.dumps({"store_hash": "elsewhere"}))
    np.savez(other / ONPOLICY_FILE, **dict(np.load(onpolicy)))
    with pytest.raises(ValueError, match="one store"):
        merge_onpolicy(tmp_path / "x", [onpolicy.parent, other])
