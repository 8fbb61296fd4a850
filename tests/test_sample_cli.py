"""``python -m cgs.sample``: from a saved depth image (or a cloud file) to a pose list."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh
from hydra import compose

from cgs.geometry import check_rigid, on_target
from cgs.io import depth_to_cloud, read_depth, read_image_mask, read_intrinsics
from cgs.io.synthetic import render_tabletop, save_view
from cgs.sample import OUTPUTS, run
from cgs.sampling.scene import collision_aware_order, gripper_box_corners
from cgs.scene.config import SampleConfig
from cgs.scene.writers import format_summary


@pytest.fixture(scope="module")
def camera_files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """A 4 x 6 x 8 cm box on a table, seen by a 320x240 depth camera: the saved files."""
    view = render_tabletop(trimesh.creation.box([0.04, 0.06, 0.08]), yaw=0.3)
    paths = save_view(view, tmp_path_factory.mktemp("camera"))
    return dict(zip(("depth", "mask", "intrinsics", "pose"), paths, strict=True))


def _run(overrides: list[str]) -> dict:
    return run(compose("sample", overrides=overrides))


@pytest.mark.usefixtures("hydra_ctx")
def test_depth_image_to_pose_list(camera_files: dict[str, Path], tmp_path: Path) -> None:
    f = camera_files
    # The target: the sphere around the point seen at the box's top-centre pixel.
    depth, intr = read_depth(f["depth"]), read_intrinsics(f["intrinsics"])
    mask = read_image_mask(f["mask"], depth.shape, "object_mask")
    v, u = np.argwhere(mask).mean(axis=0).round().astype(int)
    summary = _run(
        [
            f"input={f['depth']}",
            f"camera.intrinsics={f['intrinsics']}",
            f"camera.pose={f['pose']}",
            "plane=ransac",
            "target=pixel",
            f"target.pixel=[{u},{v}]",
            "target.radius=0.03",
            "n=300",
            f"out={tmp_path}",
        ]
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(OUTPUTS)  # no temporaries left
    z = np.load(tmp_path / "grasps.npz")
    doc = json.loads((tmp_path / "grasps.json").read_text())
    poses, scores = z["poses"], z["scores"]
    assert poses.shape == (300, 4, 4)
    check_rigid(poses, "poses")
    collides = z["collides_plane"] | z["collides_points"]
    assert np.array_equal(collision_aware_order(scores, collides), np.arange(300))  # best first
    assert [g["rank"] for g in doc["grasps"]] == list(range(300))
    np.testing.assert_allclose([g["pose"] for g in doc["grasps"]], poses)
    np.testing.assert_allclose(doc["grasps"][0]["position"], poses[0, :3, 3])
    p = [
        np.nan if g["rerank_probability"] is None else g["rerank_probability"]
        for g in doc["grasps"]
    ]
    np.testing.assert_allclose(p, z["rerank_probability"])  # NaN (null): not re-ranked
    # The shipped vcgs re-ranks its best grasps on the area, and cgs.sample keeps the re-ranker's
    # probability through its rounds: those grasps rank by 1 + it.
    re = np.isfinite(z["rerank_probability"])
    assert re.any()
    np.testing.assert_allclose(scores[re], 1.0 + z["rerank_probability"][re])
    # The snap's flag comes through cgs.sample's rounds too: the shipped vcgs snaps.
    assert [g["snapped"] for g in doc["grasps"]] == z["snapped"].tolist()
    assert 0 < summary["snapped"] == int(z["snapped"].sum()) <= 300

    # The flags are what they say: recompute on-target from the inputs.
    pts, pixels = depth_to_cloud(depth, intr)
    centre = pts[np.argmin(np.abs(pixels - (v * depth.shape[1] + u)))]
    target = pts[np.linalg.norm(pts - centre, axis=1) <= 0.03]
    on = np.asarray(on_target(poses, target, d=0.02))
    assert summary["target_points"] <= len(target)
    assert np.all(z["on_target"] <= on)  # flagged on target => within 2 cm of a target point
    assert np.array_equal(z["kept"], z["on_target"] & ~z["collides_plane"] & ~z["collides_points"])
    assert summary["kept"] == int(z["kept"].sum()) > 0
    assert summary["colliding_plane"] == int(z["collides_plane"].sum())

    # The fitted table is the world's z = 0 plane: its normal is the world's up, in the camera.
    T_base_cam = np.asarray(json.loads(f["pose"].read_text())["T_base_cam"])
    up_cam = T_base_cam[:3, :3].T @ [0.0, 0.0, 1.0]
    assert np.degrees(np.arccos(np.clip(np.dot(summary["plane"][:3], up_cam), -1, 1))) < 2.0
    # In the robot base frame, no kept grasp reaches below the table top.
    np.testing.assert_allclose(z["poses_base"], T_base_cam @ poses, atol=1e-12)
    kept_base = z["poses_base"][z["kept"]]
    corners = gripper_box_corners("panda").reshape(-1, 3)
    lowest = (np.einsum("gij,cj->gci", kept_base[:, :3, :3], corners) + kept_base[:, None, :3, 3])[
        ..., 2
    ]
    assert lowest.min() > -0.001
    # panda_hand poses are the grasps turned +90 deg about their approach axis.
    np.testing.assert_allclose(z["poses_panda_hand"][:, :3, 2], poses[:, :3, 2])
    np.testing.assert_allclose(z["poses_panda_hand"][:, :3, 1], -poses[:, :3, 0], atol=1e-12)


@pytest.mark.usefixtures("hydra_ctx")
def test_cloud_file_with_a_sphere_target_and_the_robotiq(tmp_path: Path) -> None:
    box = trimesh.creation.box([0.04, 0.06, 0.08])
    pts = np.asarray(box.sample(2000, seed=0)) + np.array([0.0, 0.0, 0.5])
    trimesh.PointCloud(pts).export(tmp_path / "box.ply")
    out = tmp_path / "out"
    summary = _run(
        [
            f"input={tmp_path / 'box.ply'}",
            "target=sphere",
            "target.center=[0.0,0.0,0.54]",
            "target.radius=0.02",
            "sampler=antipodal",
            "gripper=robotiq_2f85",
            "n=100",
            "glb=false",
            "html=false",
            f"out={out}",
        ]
    )
    assert summary["gripper"] == "robotiq_2f85" and summary["plane"] is None
    assert sorted(p.name for p in out.iterdir()) == ["grasps.json", "grasps.npz", "grasps.png"]
    z = np.load(out / "grasps.npz")
    assert "poses_panda_hand" not in z.files  # only for the Panda
    on = np.asarray(
        on_target(
            z["poses"],
            pts[np.linalg.norm(pts - [0, 0, 0.54], axis=1) <= 0.02],
            0.02,
            "robotiq_2f85",
        )
    )
    assert np.array_equal(on, z["on_target"]) and on.any()


@pytest.mark.usefixtures("hydra_ctx")
def test_a_trained_checkpoint_is_a_model(
    camera_files: dict[str, Path], untrained_checkpoints: dict[str, Path], tmp_path: Path
) -> None:
    f = camera_files
    summary = _run(
        [
            f"input={f['depth']}",
            f"camera.intrinsics={f['intrinsics']}",
            f"object_mask={f['mask']}",
            "sampler=model",
            f"sampler.checkpoint={untrained_checkpoints['vcgs']}",
            f"sampler.evaluator={untrained_checkpoints['evaluator']}",
            "n=8",
            "max_rounds=1",
            "png=false",
            "glb=false",
            "html=false",
            f"out={tmp_path}",
        ]
    )
    assert summary["sampler"].startswith("vcgs:") and summary["sampled"] == 8
    with pytest.raises(ValueError, match="the checkpoint was trained for 'panda'"):
        _run(
            [
                f"input={f['depth']}",
                f"camera.intrinsics={f['intrinsics']}",
                "sampler=model",
                f"sampler.checkpoint={untrained_checkpoints['vcgs']}",
                "gripper=robotiq_2f85",
                f"out={tmp_path / 'other'}",
            ]
        )
    z = np.load(tmp_path / "grasps.npz")
    check_rigid(z["poses"], "poses")
    assert np.all((z["scores"] >= 0) & (z["scores"] <= 1))  # evaluator probabilities


@pytest.mark.usefixtures("hydra_ctx")
def test_a_failed_run_leaves_the_last_outputs_alone(
    camera_files: dict[str, Path], tmp_path: Path
) -> None:
    f = camera_files
    base = [f"input={f['depth']}", f"camera.intrinsics={f['intrinsics']}", f"out={tmp_path}"]
    _run([*base, "n=20", "png=false", "glb=false", "html=false"])
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    with pytest.raises(ValueError, match="contains no point"):
        _run([*base, "target=sphere", "target.center=[5.0,5.0,5.0]", "target.radius=0.02"])
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before


@pytest.mark.slow
def test_the_command_line_from_another_folder(
    camera_files: dict[str, Path], tmp_path: Path
) -> None:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    src = str(Path(__file__).resolve().parents[1] / "src")
    env["PYTHONPATH"] = src  # this checkout's cgs, not another installed one
    for name in ("depth", "intrinsics"):
        (tmp_path / camera_files[name].name).write_bytes(camera_files[name].read_bytes())
    cmd = [
        sys.executable,
        "-m",
        "cgs.sample",
        "input=depth.png",
        "camera.intrinsics=intrinsics.json",
        "plane=ransac",
        "n=50",
        "out=result",
    ]
    res = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "kept" in res.stdout and "support plane fitted" in res.stdout
    assert sorted(p.name for p in (tmp_path / "result").iterdir()) == sorted(OUTPUTS)
    # Hydra leaves nothing behind: no runs/ folder, no .hydra/, no sample.log.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["depth.png", "intrinsics.json", "result"]
    bad = subprocess.run(
        [*cmd[:3], "input=missing.png", "camera.intrinsics=intrinsics.json"],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert bad.returncode != 0 and "missing.png: no such file" in bad.stderr


def test_python_use_without_hydra(tmp_path: Path) -> None:
    from cgs.scene.config import SampleConfig, TargetConfig

    box = trimesh.creation.box([0.04, 0.06, 0.08])
    np.save(tmp_path / "box.npy", np.asarray(box.sample(1500, seed=1)) + np.array([0.0, 0.0, 0.5]))
    cfg = SampleConfig(
        input=str(tmp_path / "box.npy"),
        sampler="antipodal_free",
        target=TargetConfig(kind="box", min=[-0.05, -0.05, 0.52], max=[0.05, 0.05, 0.56]),
        n=40,
        max_rounds=1,
        png=False,
        glb=False,
        html=False,
        out=str(tmp_path / "out"),
    )
    summary = run(cfg)
    assert summary["sampler"] == "antipodal_free" and summary["sampled"] == 40
    assert len(json.loads((tmp_path / "out" / "grasps.json").read_text())["grasps"]) == 40


def test_a_sampler_returning_poses_and_scores_plugs_in(tmp_path: Path) -> None:
    """Samplers that return ``poses``/``scores`` (the cgs.GraspSampler form) work unchanged."""
    from dataclasses import dataclass

    from cgs.sampling import AntipodalSampler
    from cgs.scene.config import SampleConfig

    @dataclass
    class Poses:
        poses: np.ndarray
        scores: np.ndarray

    class PoseSampler:
        def __init__(self) -> None:
            self.inner = AntipodalSampler()

        def sample(self, points, target_mask=None, n=100, seed=0) -> Poses:
            res = self.inner.sample(points, target_mask, n, seed)
            return Poses(res.grasps, res.scores)

    box = trimesh.creation.box([0.04, 0.06, 0.08])
    np.save(tmp_path / "box.npy", np.asarray(box.sample(1500, seed=2)) + np.array([0.0, 0.0, 0.5]))
    common = {
        "input": str(tmp_path / "box.npy"),
        "n": 30,
        "png": False,
        "glb": False,
        "html": False,
    }
    a = run(SampleConfig(sampler=PoseSampler(), out=str(tmp_path / "a"), **common))
    b = run(SampleConfig(sampler="antipodal", out=str(tmp_path / "b"), **common))
    assert a["sampler"] == "PoseSampler" and a["kept"] == b["kept"]
    np.testing.assert_array_equal(
        np.load(tmp_path / "a" / "grasps.npz")["poses"],
        np.load(tmp_path / "b" / "grasps.npz")["poses"],
    )


def _box_cloud(tmp_path: Path, seed: int = 3) -> Path:
    """The surface of a 4 x 6 x 8 cm box 0.5 m in front of the origin (an object-only cloud)."""
    box = trimesh.creation.box([0.04, 0.06, 0.08])
    path = tmp_path / "box.npy"
    np.save(path, np.asarray(box.sample(1500, seed=seed)) + np.array([0.0, 0.0, 0.5]))
    return path


@pytest.mark.usefixtures("hydra_ctx")
def test_the_defaults_are_the_shipped_vcgs_and_plane_auto(
    camera_files: dict[str, Path], tmp_path: Path
) -> None:
    cfg = compose("sample", overrides=[f"input={camera_files['depth']}"])
    assert cfg.sampler.name == "vcgs" and cfg.sampler._target_.endswith("LearnedSampler")
    assert (cfg.plane, cfg.n, cfg.top_k, cfg.max_rounds) == ("auto", 100, 10, 5)
    depth = read_depth(camera_files["depth"])
    mask = read_image_mask(camera_files["mask"], depth.shape, "object_mask")
    rows, cols = np.nonzero(mask)
    u, v = int(np.median(cols)), int(np.percentile(rows, 25))  # the box's upper part
    s = _run(
        [
            f"input={camera_files['depth']}",
            f"camera.intrinsics={camera_files['intrinsics']}",
            "target=pixel",
            f"target.pixel=[{u},{v}]",
            "target.radius=0.03",
            "glb=false",
            "html=false",
            f"out={tmp_path}",
        ]
    )
    assert s["sampler"] == "vcgs" and s["plane_mode"] == "auto"
    assert s["plane_note"].startswith("fitted") and s["plane_note"].endswith("under the object")
    T_base_cam = np.asarray(json.loads(camera_files["pose"].read_text())["T_base_cam"])
    up_cam = T_base_cam[:3, :3].T @ [0.0, 0.0, 1.0]
    assert np.degrees(np.arccos(np.clip(np.dot(s["plane"][:3], up_cam), -1, 1))) < 2.0
    assert s["kept"] >= 5 and s["sampled"] == 100 * (2 ** s["rounds"] - 1)
    z = np.load(tmp_path / "grasps.npz")
    collides = z["collides_plane"] | z["collides_points"]
    assert np.array_equal(collision_aware_order(z["scores"], collides), np.arange(s["sampled"]))
    assert "support plane fitted" in format_summary(s)


def test_plane_auto_finds_no_support_plane_in_an_object_cloud(tmp_path: Path) -> None:
    s = run(
        SampleConfig(
            input=str(_box_cloud(tmp_path)),
            sampler="antipodal",
            n=20,
            png=False,
            glb=False,
            html=False,
            out=str(tmp_path / "out"),
        )
    )
    # The box's faces are planes holding > 10 % of the points, but none reaches beyond it.
    assert s["plane"] is None and s["plane_mode"] == "auto"
    assert s["plane_note"].startswith("none: no support plane under the object")
    assert "it is part of the object" in s["plane_note"]
    assert s["object_points"] == s["input_points"] == 1500


def test_rounds_go_on_until_top_k_are_kept_and_say_why_grasps_were_dropped(
    tmp_path: Path,
) -> None:
    common = {
        "input": str(_box_cloud(tmp_path)),
        "sampler": "antipodal",
        "n": 10,
        "cloud_collisions": False,  # target=all, no plane: every grasp is kept
        "png": False,
        "glb": False,
        "html": False,
    }
    many = run(SampleConfig(top_k=1000, max_rounds=3, out=str(tmp_path / "many"), **common))
    assert (many["rounds"], many["sampled"]) == (3, 10 + 20 + 40)  # each round twice the last
    d = many["dropped"]
    assert d["off_target"] + d["plane"] + d["points"] == many["sampled"] - many["kept"]
    text = format_summary(many)
    assert "fewer than top_k=1000 kept after 3 rounds (max_rounds=3)" in text
    assert "in 3 rounds (10, 20, 40)" in text
    assert f"dropped {d['off_target']} off the target" in text
    one = run(SampleConfig(top_k=1, max_rounds=3, out=str(tmp_path / "one"), **common))
    assert (one["rounds"], one["sampled"]) == (1, 10) and one["kept"] >= 1
    # Round 1 is the single run's round: the same grasps, whatever comes after.
    first = {tuple(p.round(9).ravel()) for p in np.load(tmp_path / "one" / "grasps.npz")["poses"]}
    every = {tuple(p.round(9).ravel()) for p in np.load(tmp_path / "many" / "grasps.npz")["poses"]}
    assert first <= every and len(every) == 70


def test_out_with_the_users_own_files_is_refused_before_sampling(tmp_path: Path) -> None:
    calls: list[int] = []

    class Counting:
        def __init__(self) -> None:
            from cgs.sampling import AntipodalSampler

            self.inner = AntipodalSampler()

        def sample(self, points, target_mask=None, n=100, seed=0):
            calls.append(seed)
            return self.inner.sample(points, target_mask, n, seed)

    def cfg(out: Path, **over: object) -> SampleConfig:
        return SampleConfig(
            input=str(_box_cloud(tmp_path)),
            sampler=Counting(),
            n=10,
            max_rounds=1,
            glb=False,
            html=False,
            out=str(out),
            **over,
        )

    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "grasps.json").write_text('{"my": "notes"}')
    (mine / "grasps.png").write_bytes(b"my picture")
    with pytest.raises(
        ValueError,
        match=r"out .*mine: already holds \['grasps\.json', 'grasps\.png'\], which this command "
        r"did not write; choose another out=",
    ):
        run(cfg(mine))
    assert calls == []  # refused before any sampling
    assert (mine / "grasps.png").read_bytes() == b"my picture"
    assert sorted(p.name for p in mine.iterdir()) == ["grasps.json", "grasps.png"]

    # A folder of other names is fine; a rerun into this command's own folder replaces its files.
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("keep me")
    run(cfg(other, png=False))
    run(cfg(other, png=False, seed=1))
    assert sorted(p.name for p in other.iterdir()) == ["grasps.json", "grasps.npz", "notes.txt"]
    assert json.loads((other / "grasps.json").read_text())["written_by"] == "cgs.sample"
    # ... but not a grasps.png put there since, which that run did not write.
    (other / "grasps.png").write_bytes(b"drawn by hand")
    with pytest.raises(ValueError, match=r"already holds \['grasps\.png'\]"):
        run(cfg(other))
    assert (other / "grasps.png").read_bytes() == b"drawn by hand"


def test_the_camera_is_a_depth_images_origin_or_the_given_viewpoint() -> None:
    """A learned sampler gets the camera: a depth input's origin, a cloud's ``viewpoint``
    (none by default); a viewpoint that is not 3 finite numbers is refused, naming it."""
    from types import SimpleNamespace

    from cgs.scene.flags import viewpoint

    cloud = SampleConfig(input="x.ply", sampler="vcgs")
    given = SampleConfig(input="x.ply", sampler="vcgs", viewpoint=[0.1, 0.0, -0.5])
    depth_prep = SimpleNamespace(scene=SimpleNamespace(kind="depth"))
    cloud_prep = SimpleNamespace(scene=SimpleNamespace(kind="cloud"))
    np.testing.assert_array_equal(viewpoint(cloud, depth_prep), np.zeros(3))
    assert viewpoint(cloud, cloud_prep) is None
    np.testing.assert_array_equal(viewpoint(given, cloud_prep), [0.1, 0.0, -0.5])
    for bad in ([0.0, 0.0], [0.0, float("nan"), 1.0]):
        with pytest.raises(ValueError, match="viewpoint: expected"):
            SampleConfig(input="x.ply", sampler="vcgs", viewpoint=bad)


@pytest.mark.parametrize("name", ["vcgs", "graspnet", "graspnet_tai"])
def test_the_python_shortcut_gets_the_shipped_settings(name: str) -> None:
    """sampler="vcgs" in Python builds the sampler that sampler=vcgs composes on the command
    line: the snap, the occlusion cost, the refinement rounds, the re-ranker and the prior's
    temperature as shipped, not the class's bare defaults."""
    from omegaconf import OmegaConf

    import cgs.conf
    from cgs.evaluation.samplers import LearnedSampler
    from cgs.scene.samplers import _as_node

    conf = OmegaConf.load(Path(cgs.conf.__file__).parent / "sampler" / f"{name}.yaml")
    node = _as_node(name)
    assert node == OmegaConf.to_container(conf)
    from hydra.utils import instantiate

    s = instantiate(node)
    assert isinstance(s, LearnedSampler)
    for key in ("snap", "rerank", "refine_rounds", "occlusion_depth", "latent_scale"):
        assert getattr(s, key) == conf[key], key
    assert s.snap and s.rerank and s.occlusion_depth > 0
