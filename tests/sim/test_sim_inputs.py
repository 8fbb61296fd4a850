"""Bad inputs raise clear errors before simulating; the config validates; the CoACD cache hits."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hydra import compose, initialize_config_module
from hydra.core.config_store import ConfigStore
from hydra.core.global_hydra import GlobalHydra
from omegaconf import OmegaConf

import cgs.sim.objects as objects_mod
from cgs.sim import Primitive, SimConfig, SimObject, evaluate_grasps, load_sim_config
from cgs.sim.config import register_configs
from cgs.sim.scenes import box_object, box_side_grasps

CFG = load_sim_config("acronym")


def test_nan_pose_is_rejected_with_the_argument_name() -> None:
    g = box_side_grasps(2)
    g[1, 0, 3] = np.nan
    with pytest.raises(ValueError, match="grasps_obj"):
        evaluate_grasps(box_object(), g, CFG, workers=1, progress=False)


def test_non_rigid_pose_is_rejected() -> None:
    g = box_side_grasps(2)
    g[0, :3, :3] *= 1.5
    with pytest.raises(ValueError, match=r"grasps_obj: expected rigid"):
        evaluate_grasps(box_object(), g, CFG, workers=1, progress=False)


def test_wrong_pose_shape_is_rejected() -> None:
    with pytest.raises(ValueError, match=r"grasps_obj: expected \(G, 4, 4\)"):
        evaluate_grasps(box_object(), np.zeros((3, 3, 4)), CFG, workers=1, progress=False)


def test_zero_mass_is_rejected() -> None:
    with pytest.raises(ValueError, match="mass must be a finite number in"):
        SimObject.from_primitives([Primitive("box", (0.01, 0.01, 0.01))], "b", mass=0.0)


def test_bad_primitive_is_rejected() -> None:
    with pytest.raises(ValueError, match=r"Primitive\.kind"):
        Primitive("cone", (0.01,))
    with pytest.raises(ValueError, match=r"expected 3 positive numbers"):
        Primitive("box", (0.01, 0.01))


def test_empty_mesh_is_rejected(tmp_path) -> None:
    with pytest.raises(ValueError, match="the mesh is empty"):
        SimObject.from_mesh(trimesh.Trimesh(), "empty", cache_dir=tmp_path)


def test_huge_mesh_is_rejected(tmp_path) -> None:
    big = trimesh.creation.box((300.0, 100.0, 100.0))  # millimetres passed as metres
    with pytest.raises(ValueError, match="exceeds"):
        SimObject.from_mesh(big, "big", cache_dir=tmp_path)


def _fake_coacd(monkeypatch) -> None:
    import coacd

    def fake(mesh, **kw):  # the mesh's convex hull as one part
        h = trimesh.Trimesh(np.asarray(mesh.vertices), np.asarray(mesh.indices)).convex_hull
        return [(np.asarray(h.vertices), np.asarray(h.faces))]

    monkeypatch.setattr(coacd, "run_coacd", fake)


def test_open_mesh_is_accepted_with_hdf5_mass_properties(tmp_path, monkeypatch) -> None:
    _fake_coacd(monkeypatch)
    box = trimesh.creation.box((0.04, 0.04, 0.04))
    open_box = trimesh.Trimesh(box.vertices, box.faces[:-2])
    assert not open_box.is_watertight
    obj = SimObject.from_mesh(open_box, "open", density=100.0, cache_dir=tmp_path)
    assert obj.mass == pytest.approx(100.0 * 0.04**3, rel=1e-6)  # holes filled: a solid box
    inertia = np.diag([1e-5, 2e-5, 2.5e-5])
    com = np.array([0.001, 0.0, 0.0])
    given = SimObject.from_mesh(
        open_box, "open", mass=0.05, com=com, inertia=inertia, cache_dir=tmp_path
    )
    assert given.mass == 0.05
    np.testing.assert_array_equal(given.com, com)
    np.testing.assert_array_equal(given.inertia, inertia)


def test_decomposition_is_cached_by_mesh_hash(tmp_path, monkeypatch) -> None:
    import coacd

    calls = []

    def fake_coacd(mesh, **kw):  # two halves of the box, as CoACD would return parts
        calls.append(kw)
        v = np.asarray(mesh.vertices)
        lo, hi = v.min(0), v.max(0)
        mid = (lo + hi) / 2
        a = trimesh.creation.box(bounds=[lo, [mid[0], hi[1], hi[2]]])
        b = trimesh.creation.box(bounds=[[mid[0], lo[1], lo[2]], hi])
        return [(a.vertices, a.faces), (b.vertices, b.faces)]

    monkeypatch.setattr(coacd, "run_coacd", fake_coacd)
    mesh = trimesh.creation.box((0.04, 0.06, 0.1))
    o1 = SimObject.from_mesh(mesh, "box", mass=0.05, cache_dir=tmp_path)
    assert len(calls) == 1 and len(o1.parts) == 2
    assert (tmp_path / f"{o1.mesh_hash}.npz").is_file()

    def must_not_run(*a, **k):
        raise AssertionError("CoACD ran again on a cached mesh")

    monkeypatch.setattr(coacd, "run_coacd", must_not_run)
    o2 = SimObject.from_mesh(mesh.copy(), "box again", mass=0.05, cache_dir=tmp_path)
    assert o2.mesh_hash == o1.mesh_hash
    for p, q in zip(o1.parts, o2.parts, strict=True):
        np.testing.assert_array_equal(p, q)
    # other decomposition options are another cache entry
    monkeypatch.setattr(coacd, "run_coacd", fake_coacd)
    o3 = SimObject.from_mesh(mesh, "box", mass=0.05, cache_dir=tmp_path, threshold=0.1)
    assert o3.mesh_hash != o1.mesh_hash and len(calls) == 2
    # the mesh object simulates
    g = box_side_grasps(1, seed=0)
    res = evaluate_grasps(o1, g, CFG, workers=1, progress=False)
    assert res.outcome[0] == 0


def test_unknown_coacd_option_is_rejected(tmp_path) -> None:
    with pytest.raises(ValueError, match="unknown CoACD options"):
        SimObject.from_mesh(
            trimesh.creation.box((0.04, 0.04, 0.04)), "b", cache_dir=tmp_path, thresh=0.1
        )


def test_real_coacd_on_a_box(tmp_path) -> None:
    mesh = trimesh.creation.box((0.04, 0.06, 0.1))
    obj = SimObject.from_mesh(
        mesh, "box", mass=0.05, cache_dir=tmp_path, resolution=500, preprocess_resolution=20
    )
    assert len(obj.parts) >= 1
    assert objects_mod.default_cache_dir().name == "coacd"


def test_config_validation_messages() -> None:
    with pytest.raises(ValueError, match=r"SimConfig.timestep: expected a finite number > 0"):
        load_sim_config("paper", timestep=0.0)
    with pytest.raises(ValueError, match=r"SimConfig.condim"):
        load_sim_config("paper", condim=2)
    with pytest.raises(ValueError, match=r"unknown keys \['closing_sped'\]"):
        load_sim_config("paper", closing_sped=0.1)
    with pytest.raises(ValueError, match="unknown preset 'nope'"):
        load_sim_config("nope")
    with pytest.raises(ValueError, match=r"ShakePhase\.kind"):
        load_sim_config("paper", shake=[{"kind": "wobble"}])
    with pytest.raises(ValueError, match="max_steps"):
        load_sim_config("paper", max_steps=10)


def test_presets_differ_as_the_issue_says() -> None:
    paper, acronym = load_sim_config("paper"), load_sim_config("acronym")
    assert paper.gravity > 0 and acronym.gravity == 0
    assert acronym.criterion == "both_fingers"
    lin, ang = acronym.shake
    assert lin.kind == "linear" and lin.axis == [0.0, 0.0, 1.0]  # along the approach axis
    assert ang.kind == "angular" and ang.axis == [1.0, 0.0, 0.0]  # parallel to the finger joints
    assert [p.kind for p in paper.shake] == ["linear", "angular"]


def test_hydra_type_checks_the_presets() -> None:
    register_configs(ConfigStore.instance())
    GlobalHydra.instance().clear()
    with initialize_config_module("cgs.conf", version_base="1.3"):
        for preset in ("paper", "acronym"):
            cfg = compose("simcheck", overrides=[f"sim={preset}"])
            sim = OmegaConf.to_object(cfg.sim)
            assert isinstance(sim, SimConfig) and sim.name == preset
            assert sim == load_sim_config(preset)
        with pytest.raises(Exception, match="closing_sped"):
            compose("simcheck", overrides=["sim.closing_sped=1"])
        with pytest.raises(Exception, match="timestep"):
            compose("simcheck", overrides=["sim.timestep=fast"])
    GlobalHydra.instance().clear()


def _table_mesh(size: float, top: float) -> trimesh.Trimesh:
    """A 6 mm-topped table as one mesh of five closed parts (the legs run into the top)."""
    parts = [trimesh.creation.box(extents=(size, 0.6 * size, top))]
    parts[0].apply_translation((0.0, 0.0, 0.5 * size + top / 2))
    for sx in (-1, 1):
        for sy in (-1, 1):
            leg = trimesh.creation.cylinder(radius=0.75 * top, height=0.5 * size, sections=32)
            leg.apply_translation((sx * 0.4 * size, sy * 0.25 * size, 0.25 * size))
            parts.append(leg)
    return trimesh.util.concatenate(parts)


def test_thin_parts_keep_their_thickness_in_the_hulls(tmp_path) -> None:
    """A watertight mesh is split without CoACD's remeshing, which thickened a 6 mm table top
    to 8.8 mm (0.6 m table) and 10.6 mm (1 m); a vertical ray through the top's middle enters and
    leaves the hulls 6 mm apart."""
    size, top = 0.6, 0.006
    mesh = _table_mesh(size, top)
    obj = SimObject.from_mesh(mesh, "table", mass=0.1, cache_dir=tmp_path)
    union = trimesh.util.concatenate([trimesh.Trimesh(h).convex_hull for h in obj.parts])
    loc, _, _ = union.ray.intersects_location(
        np.array([[0.05, 0.03, 2.0]]), np.array([[0.0, 0.0, -1.0]]), multiple_hits=True
    )
    z = loc[np.abs(loc[:, 2] - (0.5 * size + top / 2)) < 0.02, 2]
    assert len(z) >= 2
    assert abs((z.max() - z.min()) - top) < 0.0005, z


def _holed(mesh: trimesh.Trimesh, centers: np.ndarray, radius: float) -> trimesh.Trimesh:
    """``mesh`` with the faces within ``radius`` of ``centers`` removed: not watertight, and the
    holes are too large for ``trimesh.repair.fill_holes`` (raw ShapeNetSem meshes look so)."""
    keep = np.ones(len(mesh.faces), bool)
    for c in np.atleast_2d(centers):
        keep &= np.linalg.norm(mesh.triangles_center - c, axis=1) > radius
    holed = trimesh.Trimesh(mesh.vertices, mesh.faces[keep], process=False)
    filled = holed.copy()
    trimesh.repair.fill_holes(filled)
    assert not holed.is_watertight and not filled.is_watertight
    return holed


def test_a_mesh_with_holes_is_split_without_remeshing_when_its_hulls_fit(
    tmp_path, caplog, acronym_dir
) -> None:
    """The ACRONYM mug with five 6 mm holes: CoACD without its remeshing gives hulls within
    2 mm of the surface (95th percentiles 1.3 / 1.2 mm) in 10 s, against 140 s with the
    remeshing (experiments/sim_calibration/holed_mesh.py)."""
    from cgs.data.objects.acronym import load_acronym

    h5 = next((acronym_dir / "grasps").glob("*.h5"))
    mug = load_acronym(h5, acronym_dir / "meshes")["mesh"]
    holed = _holed(mug, mug.sample(5, seed=1), 0.006)
    caplog.set_level("INFO", logger="cgs.sim.objects")
    obj = SimObject.from_mesh(holed, "holed_mug", mass=0.013, cache_dir=tmp_path)
    assert "fit it without remeshing" in caplog.text
    out, miss = objects_mod.surface_fit(holed, obj.parts)
    assert out <= objects_mod.FIT_TOLERANCE_M and miss <= objects_mod.FIT_TOLERANCE_M
    assert list(tmp_path.glob("*.fit.json"))  # the check is cached beside the hulls


def test_a_mesh_whose_unremeshed_hulls_do_not_fit_is_remeshed(tmp_path, caplog) -> None:
    """A box with a patch of faces missing: CoACD without remeshing puts hulls 18 mm outside
    it, so the check sends it through the remeshing."""
    box = trimesh.creation.box((0.04, 0.06, 0.1)).subdivide().subdivide()
    near = np.argsort(np.linalg.norm(box.triangles_center - [0.02, 0.0, 0.0], axis=1))[:5]
    holed = _holed(box, box.triangles_center[near], 1e-9)
    caplog.set_level("INFO", logger="cgs.sim.objects")
    SimObject.from_mesh(holed, "holed_box", mass=0.05, cache_dir=tmp_path, preprocess_resolution=20)
    assert "do not fit it" in caplog.text and "remeshing (CoACD preprocessing)" in caplog.text
