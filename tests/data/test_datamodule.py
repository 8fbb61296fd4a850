"""CongDataModule: batch keys, shapes and frames for every model input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from hydra import compose
from hydra.utils import instantiate

from cgs.data import CongDataModule, CongStore
from cgs.data.config import to_generate_config
from cgs.geometry import on_target

B, N = 4, 1024


def _batch(store: Path, mode: str, **kw) -> dict[str, torch.Tensor]:
    dm = CongDataModule(path=str(store), mode=mode, batch_size=B, num_workers=0, **kw)
    dm.setup("fit")
    return next(iter(dm.train_dataloader()))


@pytest.mark.parametrize("mode", ["vcgs", "graspnet", "tai", "evaluator"])
def test_batch_shapes(geo_store: Path, mode: str) -> None:
    b = _batch(geo_store, mode)
    c = 1 if mode == "vcgs" else 0
    assert b["points"].shape == (B, N, 3) and b["points"].dtype == torch.float32
    assert b["features"].shape == (B, N, c) and b["features"].dtype == torch.float32
    assert b["grasps"].shape == (B, 4, 4) and b["grasps"].dtype == torch.float32
    assert b["object_id"].shape == (B,) and b["object_id"].dtype == torch.int64
    assert b["target_mask"].shape == (B, N)
    if mode == "evaluator":
        assert b["label"].shape == (B,) and b["label"].dtype == torch.float32
        assert set(b["label"].tolist()) <= {0.0, 1.0}
    if mode == "vcgs":
        assert torch.equal(b["features"][..., 0], b["target_mask"].float())
    if mode == "tai":
        assert b["target_mask"].all()
    # Centred clouds; the grasps share their frame.
    assert b["points"].mean(1).abs().max() < 1e-5


def test_grasps_lie_on_the_target_in_the_cloud_frame(geo_store: Path) -> None:
    torch.manual_seed(0)
    for mode in ("vcgs", "tai"):
        b = _batch(geo_store, mode)
        for k in range(B):
            pts = b["points"][k].numpy()[b["target_mask"][k].numpy()]
            assert bool(
                on_target(
                    b["grasps"][k : k + 1].numpy().astype(np.float64),
                    pts.astype(np.float64),
                    d=0.0201,
                )[0]
            )


def test_uncentred_batches_are_in_the_camera_frame(geo_store: Path) -> None:
    b = _batch(geo_store, "vcgs", center=False, shuffle=False)
    s = CongStore(geo_store, split="train")
    assert np.allclose(b["points"][0].numpy(), s[0]["points"])
    assert b["offset"].abs().max() == 0


def test_evaluator_mix_draws_every_kind(geo_store: Path) -> None:
    torch.manual_seed(0)
    dm = CongDataModule(
        path=str(geo_store), mode="evaluator", batch_size=64, num_workers=0, train_split="all"
    )
    dm.setup("fit")
    kinds, labels = [], []
    for i, b in enumerate(dm.train_dataloader()):
        kinds += b["kind"].tolist()
        labels += b["label"].tolist()
        if i == 3:
            break
    kinds_a, labels_a = np.array(kinds), np.array(labels)
    assert set(kinds_a.tolist()) == {0, 1, 2}
    assert (labels_a[kinds_a == 0] == 1).all() and (labels_a[kinds_a > 0] == 0).all()
    assert 0.15 < (kinds_a == 0).mean() < 0.45


def test_worker_processes_serve_the_same_shapes(geo_store: Path) -> None:
    dm = CongDataModule(
        path=str(geo_store), mode="vcgs", batch_size=B, num_workers=2, persistent_workers=False
    )
    dm.setup("fit")
    b = next(iter(dm.train_dataloader()))
    assert b["points"].shape == (B, N, 3)
    assert len(dm.val_dataloader()) >= 1


def test_splits_hold_different_objects(geo_store: Path) -> None:
    ids = {k: set(CongStore(geo_store, split=k).objects.tolist()) for k in ("train", "val", "test")}
    assert all(ids.values())
    assert (
        not (ids["train"] & ids["val"])
        and not (ids["train"] & ids["test"])
        and not (ids["val"] & ids["test"])
    )


def test_bad_config_values_are_refused(geo_store: Path) -> None:
    with pytest.raises(
        ValueError,
        match=r"data.mode: expected one of \['vcgs', 'graspnet', 'tai', 'evaluator'\], got 'pointnet'",
    ):
        CongDataModule(path=str(geo_store), mode="pointnet")
    with pytest.raises(ValueError, match=r"data\.batch_size: expected > 0"):
        CongDataModule(path=str(geo_store), batch_size=0)


def test_hydra_instantiates_the_datamodule(hydra_ctx, geo_store: Path) -> None:
    cfg = compose(
        "train", overrides=[f"data.path={geo_store}", "data.num_workers=0", "data.mode=tai"]
    )
    dm = instantiate(cfg.data)
    assert isinstance(dm, CongDataModule) and dm.cfg.mode == "tai" and dm.in_features == 0


def test_generate_config_composes_and_validates(hydra_ctx) -> None:
    cfg = to_generate_config(compose("generate", overrides=["preset=tiny", "out=/tmp/x"]))
    assert cfg.objects.kind == "builtin" and cfg.objects.count == 4 and cfg.render.views == 2
    assert cfg.cong.d == 0.02 and cfg.cong.radius_ref == "diagonal" and cfg.sim["name"] == "paper"
    acr = to_generate_config(
        compose("generate", overrides=["objects=acronym", "objects.root=/data/acr"])
    )
    assert acr.objects.kind == "acronym" and acr.objects.root == "/data/acr"
    with pytest.raises(ValueError, match=r"cong\.radius_ref"):
        to_generate_config(compose("generate", overrides=["cong.radius_ref=quarter"]))


def test_extra_stores_join_every_split_with_unique_object_ids(geo_store: Path) -> None:
    one = CongDataModule(path=str(geo_store), mode="vcgs", batch_size=B, num_workers=0)
    two = CongDataModule(
        path=str(geo_store),
        mode="vcgs",
        batch_size=B,
        num_workers=0,
        extra_paths=[str(geo_store)],
        shuffle=False,
    )
    for dm in (one, two):
        dm.setup("fit")
    n_obj = CongStore(geo_store).counts["objects"]
    train_one, train_two = one.datasets["train"], two.datasets["train"]
    assert len(train_two) == 2 * len(train_one)
    first = train_two[0]["object_id"].item()
    second = train_two[len(train_one)]["object_id"].item()
    assert second == first + n_obj  # the same object of the second store: offset past the first
    ids = {int(b["object_id"].max()) for b in two.train_dataloader()}
    assert max(ids) >= n_obj
    assert len(two.datasets["val"]) == 2 * len(one.datasets["val"])
    assert train_two[-1]["object_id"].item() == train_one[-1]["object_id"].item() + n_obj


def test_extra_paths_must_be_a_list_of_folders(geo_store: Path) -> None:
    with pytest.raises(ValueError, match=r"data\.extra_paths: expected a list of store folders"):
        CongDataModule(path=str(geo_store), extra_paths=str(geo_store))


def test_mesh_stores_hash_the_decomposition(hydra_ctx, monkeypatch) -> None:
    """Meshes are simulated as their hulls: a mesh_dir store's hash names the decomposition,
    so a store labelled on another one is not resumed as current; builtin stores (primitives,
    no decomposition) keep their hashes."""
    import cgs.sim.objects as objects_mod
    from cgs.data.pipeline import config_hash

    mesh = to_generate_config(compose("generate", overrides=["objects=mesh_dir"]))
    builtin = to_generate_config(compose("generate", overrides=["preset=tiny"]))
    before = config_hash(mesh), config_hash(builtin)
    monkeypatch.setattr(objects_mod, "MESH_DECOMPOSITION", "another")
    assert config_hash(mesh) != before[0]
    assert config_hash(builtin) == before[1]


def test_object_points_are_the_whole_surface_in_the_view_frame(geo_store: Path) -> None:
    """Each view's own points lie on the union the store returns (in the object frame), and
    the batch serves that union in the example's (centred camera) frame."""
    from scipy.spatial import cKDTree

    s = CongStore(geo_store)
    surface = s.object_points(0, 2048)
    assert surface.shape == (2048, 3) and surface.dtype == np.float32
    np.testing.assert_array_equal(surface, s.object_points(0, 2048))  # seeded by the row
    tree = cKDTree(surface)
    # Every view of object 0 (from different sides) lies on it, to within the points' spacing.
    for v in range(int(s.view_offsets[0]), int(s.view_offsets[1])):
        pts, T = s.view(v)
        obj_frame = (np.linalg.inv(T.astype(np.float64)) @ np.c_[pts, np.ones(len(pts))].T).T
        assert np.median(tree.query(obj_frame[:, :3])[0]) < 0.01
    b = _batch(geo_store, "vcgs", center=False, shuffle=False, object_points=512)
    assert b["object_points"].shape == (B, 512, 3)
    ex = CongStore(geo_store, split="train")[0]
    want = s.object_points(ex["object_id"], 512).astype(np.float64)
    T = ex["T_cam_obj"].astype(np.float64)
    np.testing.assert_allclose(
        b["object_points"][0].numpy(), want @ T[:3, :3].T + T[:3, 3], atol=1e-5
    )
    assert "object_points" not in _batch(geo_store, "vcgs")
    with pytest.raises(ValueError, match=r"data\.object_points: expected >= 0"):
        CongDataModule(path=str(geo_store), object_points=-1)
    with pytest.raises(ValueError, match="n: expected an integer >= 1"):
        s.object_points(0, 0)
