"""No mesh kills the process: CoACD runs in a child process, its crashes and time-outs fall back
(logged, recorded, cached), broken meshes become objects or are refused with the reason, and
``generate`` over a folder of them stores the good ones and lists the refused ones.

The default tests stand CoACD in with the small decomposers of ``broken_mesh_decomposers`` (a
SIGSEGV, a hang, a bounding box) run in the real child; the ``slow`` ones run CoACD itself.
"""

from __future__ import annotations

import dataclasses
import json
import logging
from collections.abc import Callable
from pathlib import Path

import broken_mesh_decomposers as stand_in
import numpy as np
import pytest
import trimesh

import cgs.sim.decompose as native
from cgs.sim import Outcome, SimObject, evaluate_grasps, load_sim_config
from cgs.sim.objects import MIN_EXTENT_M, MeshRefusedError
from cgs.sim.scenes import box_side_grasps

CFG = load_sim_config("acronym")


def _ref(fn: Callable) -> str:
    return f"{fn.__module__}:{fn.__qualname__}"


def _raw(v: np.ndarray, f: np.ndarray) -> trimesh.Trimesh:
    return trimesh.Trimesh(np.asarray(v, float), np.asarray(f), process=False)


def _box(extents=(0.04, 0.05, 0.06), at=(0.0, 0.0, 0.0)) -> trimesh.Trimesh:
    b = trimesh.creation.box(extents)
    b.apply_translation(at)
    return _raw(b.vertices, b.faces)


def non_manifold_edges() -> trimesh.Trimesh:
    """A box with two fins on one of its edges: that edge has four faces."""
    b = _box()
    e = b.edges_unique[0]
    out = b.vertices[e].mean(0) * 1.6
    v = np.vstack([b.vertices, out, out + np.array([0.0, 0.0, 0.01])])
    n = len(b.vertices)
    fins = [[e[0], e[1], n], [e[1], e[0], n + 1]]
    return _raw(v, np.vstack([b.faces, fins]))


def flipped_faces() -> trimesh.Trimesh:
    b = _box()
    f = b.faces.copy()
    f[::2] = f[::2, ::-1]
    return _raw(b.vertices, f)


def duplicated_faces() -> trimesh.Trimesh:
    b = _box()
    return _raw(b.vertices, np.vstack([b.faces, b.faces, b.faces[:4, ::-1]]))


def zero_area_triangles() -> trimesh.Trimesh:
    """A box with repeated-index and collinear triangles added."""
    b = _box()
    n = len(b.vertices)
    mid = b.vertices[[0, 1]].mean(0)
    v = np.vstack([b.vertices, mid])
    bad = [[0, 0, 1], [2, 3, 3], [0, 1, n], [4, 4, 4]]
    return _raw(v, np.vstack([b.faces, bad]))


def open_shell() -> trimesh.Trimesh:
    """A tube open at both ends (a holed cup is worse than fill_holes can mend)."""
    c = trimesh.creation.cylinder(radius=0.03, height=0.08, sections=24)
    side = np.abs(c.face_normals[:, 2]) < 0.5
    return _raw(c.vertices, c.faces[side])


def triangle_soup() -> trimesh.Trimesh:
    """300 triangles sharing no vertex, in a 6 cm cube."""
    rng = np.random.default_rng(0)
    centres = rng.uniform(-0.03, 0.03, (300, 1, 3))
    v = (centres + rng.normal(0.0, 0.004, (300, 3, 3))).reshape(-1, 3)
    return _raw(v, np.arange(len(v)).reshape(-1, 3))


def self_intersecting() -> trimesh.Trimesh:
    """Two boxes through each other, one surface list."""
    a, b = _box((0.06, 0.02, 0.02)), _box((0.02, 0.02, 0.07))
    return _raw(
        np.vstack([a.vertices, b.vertices]), np.vstack([a.faces, b.faces + len(a.vertices)])
    )


def one_millimetre() -> trimesh.Trimesh:
    return _box((0.001, 0.001, 0.001))


def three_metres() -> trimesh.Trimesh:
    return _box((3.0, 0.5, 0.8))


def flat_sheet() -> trimesh.Trimesh:
    v = np.array([[0, 0, 0], [0.05, 0, 0], [0.05, 0.05, 0], [0, 0.05, 0]], float)
    return _raw(v, [[0, 1, 2], [0, 2, 3]])


def nan_vertices() -> trimesh.Trimesh:
    b = _box()
    v = b.vertices.copy()
    v[3] = np.nan
    return _raw(v, b.faces)


def all_degenerate() -> trimesh.Trimesh:
    b = _box()
    return _raw(b.vertices, np.repeat(np.arange(len(b.vertices))[:, None], 3, axis=1))


SIMULATED = [
    non_manifold_edges,
    flipped_faces,
    duplicated_faces,
    zero_area_triangles,
    open_shell,
    triangle_soup,
    self_intersecting,
]
"""Broken meshes that must become simulated objects."""

REFUSED = {
    one_millimetre: f"under {MIN_EXTENT_M * 1e3:g} mm along every axis",
    three_metres: "exceeds 2.0 m: too large for a Panda grasp",
    flat_sheet: "the mesh is flat",
    nan_vertices: "NaN or inf",
    all_degenerate: "faces has zero area",
}
"""Broken meshes that must be refused, and the reason the refusal gives."""


@pytest.fixture
def coacd_stand_in(monkeypatch: pytest.MonkeyPatch) -> Callable[[Callable], None]:
    """Replace what the child runs for CoACD (the child itself, its time limit and the fallback
    chain stay real)."""

    def use(fn: Callable) -> None:
        monkeypatch.setattr(native, "COACD_TARGET", _ref(fn))

    return use


def _simulates(obj: SimObject) -> None:
    """One shake-test trial on ``obj`` ends without going unstable."""
    res = evaluate_grasps(obj, box_side_grasps(1, seed=0), CFG, workers=1, progress=False)
    assert res.outcome[0] != Outcome.UNSTABLE


def test_a_crash_in_the_child_falls_back_with_one_line_per_method(
    tmp_path: Path, caplog: pytest.LogCaptureFixture, coacd_stand_in, monkeypatch
) -> None:
    coacd_stand_in(stand_in.segfault)
    caplog.set_level(logging.INFO, logger="cgs.sim.objects")
    mesh = _box()
    obj = SimObject.from_mesh(mesh, "chair", mass=0.05, cache_dir=tmp_path, source="chair.obj")
    lines = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert lines == [
        "decomposition of chair: coacd crashed (signal 11); using coacd-remesh",
        "decomposition of chair: coacd-remesh crashed (signal 11); using coacd-coarse",
        "decomposition of chair: coacd-coarse crashed (signal 11); using part-hulls",
    ]
    assert obj.decomposition_method == "part-hulls" and len(obj.parts) == 1
    np.testing.assert_allclose(np.ptp(obj.parts[0], axis=0), [0.04, 0.05, 0.06], atol=1e-9)
    _simulates(obj)

    # cached with its method: the next import neither crashes nor starts a child
    def no_child(*args, **kwargs):
        raise AssertionError("a child process started for a cached mesh")

    monkeypatch.setattr(native, "run_in_child", no_child)
    caplog.clear()
    again = SimObject.from_mesh(mesh, "chair", mass=0.05, cache_dir=tmp_path)
    assert again.decomposition_method == "part-hulls" and again.mesh_hash == obj.mesh_hash
    assert "cached part-hulls hulls (coacd crashed (signal 11); coacd-remesh" in caplog.text


def test_an_error_in_the_child_falls_back(tmp_path: Path, caplog, coacd_stand_in) -> None:
    coacd_stand_in(stand_in.python_error)
    caplog.set_level(logging.WARNING, logger="cgs.sim.objects")
    obj = SimObject.from_mesh(_box(), "b", mass=0.05, cache_dir=tmp_path)
    assert obj.decomposition_method == "part-hulls"
    assert (
        "decomposition of b: coacd failed (RuntimeError: no convex part found); using "
        "coacd-remesh" in caplog.text
    )


def test_a_computing_child_is_killed_at_its_cpu_time_limit(monkeypatch) -> None:
    # The limit counts CPU seconds, so a loaded machine (less CPU per wall second) does not cut
    # a decomposition short that an idle one lets finish. The backstop is moved out of the way
    # (a loaded test machine gives the child little CPU per wall second).
    monkeypatch.setattr(native, "WALL_BACKSTOP", 300.0)
    b = _box()
    with pytest.raises(native.ChildFailed, match=r"timed out after 1 CPU s$"):
        native.run_in_child(_ref(stand_in.spin), b.vertices, b.faces, {}, timeout_s=1.0)


def test_a_waiting_child_is_killed_at_the_wall_clock_backstop() -> None:
    b = _box()
    with pytest.raises(native.ChildFailed, match=r"timed out after 2 s wall-clock \(0.2 CPU s"):
        native.run_in_child(_ref(stand_in.hang), b.vertices, b.faces, {}, timeout_s=0.2)


def test_a_mesh_no_method_can_split_is_refused_not_fatal(
    tmp_path: Path, coacd_stand_in, monkeypatch
) -> None:
    coacd_stand_in(stand_in.segfault)
    monkeypatch.setattr(native, "PART_HULLS_TARGET", _ref(stand_in.segfault))
    with pytest.raises(
        MeshRefusedError, match=r"'chair' \(/data/chair.obj\).*no decomposition"
    ) as e:
        SimObject.from_mesh(
            _box(), "chair", mass=0.05, cache_dir=tmp_path, source="/data/chair.obj"
        )
    assert "part-hulls crashed (signal 11)" in e.value.reason
    assert isinstance(e.value, ValueError)
    assert not list(tmp_path.glob("*.npz"))  # nothing cached: the next run tries again


def test_the_time_limit_grows_with_the_mesh_and_is_checked() -> None:
    assert native.decomposition_timeout_s(2334) == native.DECOMPOSITION_TIMEOUT_S
    assert native.decomposition_timeout_s(500_000) == 5 * native.DECOMPOSITION_TIMEOUT_S
    with pytest.raises(ValueError, match="timeout_s"):
        SimObject.from_mesh(_box(), "b", mass=0.05, timeout_s=0.0)


@pytest.mark.parametrize("make", SIMULATED, ids=lambda f: f.__name__)
def test_broken_meshes_become_objects(make, tmp_path: Path, caplog, coacd_stand_in) -> None:
    coacd_stand_in(stand_in.bounding_box)
    caplog.set_level(logging.INFO, logger="cgs.sim.objects")
    obj = SimObject.from_mesh(make(), make.__name__, density=150.0, cache_dir=tmp_path)
    # CoACD (the stand-in) gave the hulls, remeshing only where the unremeshed ones do not fit
    assert obj.decomposition_method in ("coacd", "coacd-remesh")
    assert f"{make.__name__}: 1 convex hulls ({obj.decomposition_method} on" in caplog.text
    assert not [r for r in caplog.records if r.levelno >= logging.WARNING]  # no fallback
    assert 1e-4 <= obj.mass <= 20 and np.linalg.eigvalsh(obj.inertia).min() > 0


def test_part_hulls_of_a_triangle_soup_keep_its_volume() -> None:
    soup = triangle_soup()
    parts = native.part_hulls(soup.vertices, soup.faces, max_hulls=24, max_vertices=48)
    assert 2 <= len(parts) <= 24 and all(len(v) <= 48 for v, _ in parts)
    vol = sum(trimesh.Trimesh(v, f).volume for v, f in parts)
    assert 0.2 * soup.convex_hull.volume < vol <= 1.0001 * soup.convex_hull.volume


@pytest.mark.parametrize("make", list(REFUSED), ids=lambda f: f.__name__)
def test_unsimulable_meshes_are_refused_with_the_file_and_reason(make, tmp_path: Path) -> None:
    with pytest.raises(MeshRefusedError, match=REFUSED[make]) as e:
        SimObject.from_mesh(
            make(), make.__name__, cache_dir=tmp_path, source=f"/m/{make.__name__}.obj"
        )
    assert f"/m/{make.__name__}.obj" in str(e.value) and e.value.name == make.__name__
    assert not list(tmp_path.iterdir())  # refused before any decomposition


def test_simcheck_on_the_acronym_mug_survives_a_crashing_coacd(
    tmp_path: Path, acronym_dir: Path, hydra_ctx, coacd_stand_in
) -> None:
    """The ACRONYM import path (``cgs.simcheck``) goes through the child as well."""
    from hydra import compose

    from cgs.simcheck import run

    coacd_stand_in(stand_in.segfault)
    h5 = next((acronym_dir / "grasps").glob("*.h5"))
    cfg = compose(
        "simcheck",
        overrides=[
            f"acronym_h5={h5}",
            f"mesh_root={acronym_dir / 'meshes'}",
            "num_grasps=4",
            "workers=1",
            "progress=false",
            f"cache_dir={tmp_path}",
        ],
    )
    rep = run(cfg)
    assert rep["decomposition_method"] == "part-hulls" and rep["num_grasps"] == 4
    assert rep["tp"] + rep["tn"] + rep["fp"] + rep["fn"] == 4


def test_generate_over_a_folder_of_broken_meshes_lists_the_refused(
    tmp_path: Path, coacd_stand_in
) -> None:
    """Good and broken meshes in one folder: the good ones are stored (the wide one after its
    decomposer crashed), the others are skipped with their file and reason."""
    from cgs.data.config import GraspConfig, MeshDirObjectsConfig, SplitConfig
    from cgs.data.pipeline import generate
    from cgs.data.testing import tiny_config

    coacd_stand_in(stand_in.box_unless_wide)
    meshes = tmp_path / "meshes"
    meshes.mkdir()
    wide = _box((0.2, 0.05, 0.06))  # crashes the stand-in: stored from its part hulls
    for name, m in {
        "box": _box(),
        "wide": wide,
        "tiny": _box((0.003, 0.003, 0.003)),  # loaded (over 1 mm), refused by the simulator
        "huge": three_metres(),
        "flat": flat_sheet(),
    }.items():
        m.export(meshes / f"{name}.stl")
    base = tiny_config(tmp_path / "s.zarr", label="sim")
    cfg = dataclasses.replace(
        base,
        objects=MeshDirObjectsConfig(path=str(meshes)),
        grasps=GraspConfig(num_candidates=16, hard_negatives=0, collision_points=500),
        split=SplitConfig(val_fraction=0.0, test_fraction=0.0),
        stats=True,
    )
    summary = generate(cfg)
    assert summary["objects_total"] == 5 and summary["objects_stored"] == 2
    skipped = {s["name"]: s["reason"] for s in summary["skipped"]}
    assert set(skipped) == {"tiny", "huge", "flat"}
    assert "refused by the simulator" in skipped["tiny"] and "tiny.stl" in skipped["tiny"]
    assert "under 5 mm" in skipped["tiny"]
    assert "outside [0.001, 2.0] m" in skipped["huge"]  # refused by the loader
    stats = json.loads((tmp_path / "s.zarr" / "stats.json").read_text())
    assert {s["name"] for s in stats["skipped"]} == set(skipped)


# ----------------------------------------------------------------------------- CoACD itself


@pytest.mark.slow
@pytest.mark.parametrize("make", SIMULATED, ids=lambda f: f.__name__)
def test_broken_meshes_through_coacd(make, tmp_path: Path, caplog) -> None:
    caplog.set_level(logging.INFO, logger="cgs.sim.objects")
    obj = SimObject.from_mesh(
        make(), make.__name__, density=150.0, cache_dir=tmp_path, timeout_s=300.0
    )
    assert obj.decomposition_method in native.METHODS
    assert f"convex hulls ({obj.decomposition_method} on" in caplog.text
    _simulates(obj)


@pytest.mark.slow
def test_a_500k_triangle_mesh_becomes_an_object(tmp_path: Path, caplog) -> None:
    sphere = trimesh.creation.uv_sphere(radius=0.03, count=[500, 500])
    assert len(sphere.faces) >= 490_000
    caplog.set_level(logging.INFO, logger="cgs.sim.objects")
    # 300 s a method, not the 1500 s its size would get: a time-out is a fallback, not a failure
    obj = SimObject.from_mesh(
        sphere, "sphere_500k", density=150.0, cache_dir=tmp_path, timeout_s=300.0
    )
    assert obj.decomposition_method in native.METHODS
    assert all(len(h) <= 48 for h in obj.parts)
    _simulates(obj)
