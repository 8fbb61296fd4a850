"""Object sets: builtin families, ACRONYM import, mesh folders, bad input."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pytest
import trimesh

from cgs.data.config import AcronymObjectsConfig, BuiltinObjectsConfig, MeshDirObjectsConfig
from cgs.data.objects import (
    FAMILIES,
    AcronymObjectSet,
    BuiltinObjectSet,
    MeshDirObjectSet,
    ObjectLoadError,
    make_builtin,
    make_object_set,
    parts_to_primitives,
    read_acronym_h5,
    write_acronym_h5,
)
from cgs.geometry import get_gripper


def test_at_least_ten_families() -> None:
    assert len(FAMILIES) >= 10


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_family_gives_watertight_mesh_and_exact_primitives(family: str) -> None:
    for seed in range(3):
        a = make_builtin(family, seed)
        assert a.mesh.is_watertight and a.mesh.volume > 0
        assert np.allclose(a.mesh.bounds.mean(axis=0), 0, atol=1e-9)
        ext = a.mesh.extents
        assert 0.01 < ext.min() and ext.max() < 0.3, ext
        # The primitives' union is the mesh: its volume is between the largest part's and the sum.
        vols = [p.mesh().volume for p in a.parts]
        assert max(vols) - 1e-9 <= a.mesh.volume <= sum(vols) + 1e-9
        prims = parts_to_primitives(a.parts)
        assert [p.kind for p in prims] == [p.kind for p in a.parts]


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_family_fits_the_panda_somewhere(family: str) -> None:
    # Some chord through the solid, along some axis, is narrower than the open gripper.
    a = make_builtin(family, 0)
    opening = get_gripper("panda").max_opening
    pts, _ = trimesh.sample.sample_surface(a.mesh, 500, seed=0)
    d = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
    assert (d[d > 0.005] < opening - 0.005).any()
    assert min(a.mesh.extents) < opening or family in ("torus", "bowl", "mug", "cone")


def test_builtin_set_is_seeded_and_reproducible() -> None:
    s1 = BuiltinObjectSet(count=6, seed=3)
    s2 = BuiltinObjectSet(count=6, seed=3)
    s3 = BuiltinObjectSet(count=6, seed=4)
    assert s1.names() == s2.names()
    for i in range(6):
        a, b, c = s1.load(i), s2.load(i), s3.load(i)
        assert a.parts == b.parts
        assert np.array_equal(a.mesh.vertices, b.mesh.vertices)
        assert a.parts != c.parts
    assert len({n.split("_")[0] for n in s1.names()}) == 6


def test_registry_builds_every_kind_and_rejects_unknown(tmp_path: Path) -> None:
    assert isinstance(make_object_set(BuiltinObjectsConfig(count=2)), BuiltinObjectSet)
    trimesh.creation.box((0.05, 0.05, 0.05)).export(tmp_path / "a.stl")
    assert isinstance(make_object_set(MeshDirObjectsConfig(path=str(tmp_path))), MeshDirObjectSet)
    with pytest.raises(
        ValueError,
        match=r"objects.kind: expected one of \['acronym', 'builtin', 'mesh_dir', 'procedural'\]",
    ):
        make_object_set({"kind": "shapenet"})
    with pytest.raises(ValueError, match="unknown builtin family 'teapot'"):
        make_builtin("teapot", 0)


def test_acronym_sample(acronym_dir: Path) -> None:
    s = make_object_set(AcronymObjectsConfig(root=str(acronym_dir)))
    assert len(s) == 1
    a = s.load(0)
    assert a.grasps.shape == (2000, 4, 4) and a.labels.shape == (2000,)
    assert abs(a.labels.mean() - 0.645) < 1e-9  # 64.5 % held after FleX shaking (README)
    assert 0.05 < a.mesh.extents.max() < 0.15  # a mug, scaled to metres
    assert a.mass == pytest.approx(0.0130879738)
    # Imported grasps are in the mesh frame: their center points lie near the mug.
    centres = a.grasps[:, :3, 3] + a.grasps[:, :3, 2] * 0.089085
    lo, hi = a.mesh.bounds
    inside = np.all((centres > lo - 0.02) & (centres < hi + 0.02), axis=1)
    assert inside.mean() > 0.95


def _tiny_acronym(root: Path, n_grasps: int = 20) -> Path:
    mesh = trimesh.creation.box((40.0, 60.0, 80.0))  # in "mm", scale 0.001
    (root / "meshes" / "Box").mkdir(parents=True)
    mesh.export(root / "meshes" / "Box" / "box.obj")
    rng = np.random.default_rng(0)
    g = np.tile(np.eye(4), (n_grasps, 1, 1))
    g[:, :3, 3] = rng.normal(0, 0.01, (n_grasps, 3)) - [0, 0, 0.09]
    labels = np.arange(n_grasps) % 2
    return write_acronym_h5(
        root / "grasps" / "Box_box_0.001.h5",
        g,
        labels,
        "meshes/Box/box.obj",
        scale=0.001,
        mass=0.05,
    )


def test_acronym_importer_on_a_file_written_here(tmp_path: Path) -> None:
    _tiny_acronym(tmp_path)
    s = AcronymObjectSet(tmp_path)
    a = s.load(0)
    assert np.allclose(a.mesh.extents, [0.04, 0.06, 0.08])
    assert a.labels.tolist() == [False, True] * 10
    assert a.grasps.dtype == np.float64 and a.mass == pytest.approx(0.05)
    d = read_acronym_h5(s.files[0])
    assert d["mesh_file"] == "meshes/Box/box.obj" and d["gripper"] == "panda"


def test_acronym_bad_files_have_reasons(tmp_path: Path) -> None:
    _tiny_acronym(tmp_path)
    (tmp_path / "grasps" / "broken.h5").write_bytes(b"not hdf5")
    write_acronym_h5(tmp_path / "grasps" / "nomesh.h5", np.eye(4)[None], [1], "meshes/none.obj")
    s = AcronymObjectSet(tmp_path)
    by_name = dict(zip(s.names(), range(len(s)), strict=True))
    with pytest.raises(ObjectLoadError, match="cannot open ACRONYM file"):
        s.load(by_name["broken"])
    with pytest.raises(ObjectLoadError, match="does not exist"):
        s.load(by_name["nomesh"])


def test_mesh_dir_loads_formats_and_rejects_bad_meshes(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    box = trimesh.creation.box((30.0, 40.0, 50.0))
    box.export(tmp_path / "a_box.stl")
    trimesh.creation.icosphere(radius=20.0).export(tmp_path / "b_sphere.ply")
    trimesh.creation.cylinder(radius=15.0, height=60.0).export(tmp_path / "c_cyl.glb")
    sub = tmp_path / "sub"
    sub.mkdir()
    trimesh.creation.capsule(height=40.0, radius=10.0).export(sub / "d_capsule.obj")
    (tmp_path / "e_broken.obj").write_text("v 0 0 0\nf 1 1 1\n")
    flat = trimesh.Trimesh(
        vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], faces=[[0, 1, 2], [1, 3, 2]]
    )
    flat.export(tmp_path / "f_huge.stl")
    s = MeshDirObjectSet(tmp_path, scale=0.001)
    assert s.names() == ["a_box", "b_sphere", "c_cyl", "e_broken", "f_huge", "sub__d_capsule"]
    assert np.allclose(s.load(0).mesh.extents, [0.03, 0.04, 0.05])
    assert s.load(1).mesh.is_watertight and s.load(2).mesh.extents.max() == pytest.approx(
        0.06, abs=1e-6
    )
    assert s.load(5).mesh.extents.max() == pytest.approx(0.06, abs=1e-3)
    with pytest.raises(ObjectLoadError, match=r"degenerate|no triangle|cannot load"):
        s.load(3)
    # A 1 m flat sheet at scale 1: fine size-wise at 0.001, but zero-thickness sheets are usable;
    # at scale 10 it is 10 m: rejected as a unit mistake.
    with pytest.raises(ObjectLoadError, match="wrong scale"):
        MeshDirObjectSet(tmp_path, scale=10.0).load(4)
    with pytest.raises(FileNotFoundError, match="expected a folder of meshes"):
        MeshDirObjectSet(tmp_path / "nope")
    logging.getLogger().info("done")
