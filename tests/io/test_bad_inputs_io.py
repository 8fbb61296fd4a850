"""Bad input, table-driven: every case raises a ValueError naming the input and saying what was
expected, and a failed ``cgs.sample`` run writes nothing."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from cgs import GraspSampler
from cgs.io import (
    Intrinsics,
    TargetSpec,
    depth_to_cloud,
    read_cloud,
    read_depth,
    read_image_mask,
    read_intrinsics,
    target_mask,
)
from cgs.sample import run
from cgs.scene.config import CameraConfig, SampleConfig, TargetConfig

Case = Callable[[Path, dict[str, Path]], object]


def _cloud(tmp: Path, name: str = "c.npy", scale: float = 1.0, n: int = 300) -> Path:
    pts = np.random.default_rng(0).uniform(-0.04, 0.04, (n, 3)) + np.array([0.0, 0.0, 0.5])
    np.save(tmp / name, pts * scale)
    return tmp / name


def _write(tmp: Path, name: str, data: bytes | str) -> Path:
    p = tmp / name
    p.write_bytes(data if isinstance(data, bytes) else data.encode())
    return p


def _intr(tmp: Path, **k: float) -> Path:
    p = tmp / "k.json"
    p.write_text(json.dumps(k))
    return p


def _sample(tmp: Path, files: dict[str, Path], **over: object) -> dict:
    cfg = {
        "input": str(files["depth"]),
        "camera": CameraConfig(intrinsics=str(files["intrinsics"])),
        "out": str(tmp / "out"),
        "sampler": {"_target_": "cgs.sampling.AntipodalSampler", "gripper": "panda"},
        "n": 20,
        "png": False,
        "glb": False,
        "html": False,
        **over,
    }
    return run(SampleConfig(**cfg))


def _pcd_with_nan(tmp: Path) -> Path:
    from pypcd4 import PointCloud

    pts = np.random.default_rng(0).uniform(0, 0.05, (50, 3)).astype(np.float32)
    pts[3] = np.nan
    PointCloud.from_xyz_points(pts).save(tmp / "nan.pcd")
    return tmp / "nan.pcd"


def _depth_png(tmp: Path, arr: np.ndarray, name: str = "d.png") -> Path:
    Image.fromarray(arr).save(tmp / name)
    return tmp / name


CASES: list[tuple[str, Case, str]] = [
    # --- point-cloud files
    ("missing file", lambda t, f: read_cloud(t / "nope.ply"), r"input .*nope\.ply: no such file"),
    ("empty file", lambda t, f: read_cloud(_write(t, "e.ply", b"")), r"e\.ply: the file is empty"),
    (
        "unreadable ply",
        lambda t, f: read_cloud(_write(t, "bad.ply", "ply\nthis is not a ply body\n")),
        r"bad\.ply: could not be read as \.ply",
    ),
    (
        "unreadable pcd",
        lambda t, f: read_cloud(_write(t, "bad.pcd", "VERSION 0.7\nFIELDS x y\ngarbage")),
        r"bad\.pcd: could not be read as \.pcd",
    ),
    (
        "unknown ending",
        lambda t, f: read_cloud(_write(t, "c.xyz", "0 0 0\n")),
        r"c\.xyz: expected a point cloud ending in \.ply, \.pcd, \.npy, \.npz",
    ),
    (
        "wrong array shape",
        lambda t, f: read_cloud(_save(t, "c2.npy", np.zeros((10, 2)))),
        r"c2\.npy: expected an \(N, 3\) or organised \(H, W, 3\) array, got \(10, 2\)",
    ),
    (
        "npz without a points array",
        lambda t, f: read_cloud(_savez(t, a=np.zeros((5, 3)), b=np.zeros((5, 3)))),
        r"expected an array named one of \['points'",
    ),
    (
        "cloud in millimetres",
        lambda t, f: read_cloud(_cloud(t, "mm.npy", scale=1000.0)),
        r"mm\.npy: expected metres .* millimetres\? Scale it by 0\.001",
    ),
    (
        "NaN in an unorganised cloud",
        lambda t, f: read_cloud(_pcd_with_nan(t)),
        r"nan\.pcd: expected finite values, got 1 points",
    ),
    (
        "too few points",
        lambda t, f: read_cloud(_cloud(t, "few.npy", n=5), min_points=64),
        r"few\.npy: expected at least 64 points, got 5",
    ),
    # --- depth images and intrinsics
    (
        "8-bit depth png",
        lambda t, f: read_depth(_depth_png(t, np.full((4, 4), 100, np.uint8))),
        r"d\.png: expected a single-channel 16-bit PNG .* got mode 'L'",
    ),
    (
        "depth png without any return",
        lambda t, f: read_depth(_depth_png(t, np.zeros((4, 4), np.uint16))),
        r"d\.png: no pixel has a valid depth",
    ),
    (
        "float depth in millimetres",
        lambda t, f: read_depth(_save(t, "mm_depth.npy", np.full((4, 4), 550.0))),
        r"mm_depth\.npy: expected depth in metres .* millimetres\? Set depth_scale=0\.001",
    ),
    (
        "intrinsics for another image size",
        lambda t, f: read_intrinsics(
            _intr(t, fx=600, fy=600, cx=640, cy=360, width=1280, height=720)
        ).check_image((240, 320), "input d.png"),
        r"input d\.png: the intrinsics are for a 1280x720 image, got a 320x240 image",
    ),
    (
        "principal point outside the image",
        lambda t, f: depth_to_cloud(
            np.ones((240, 320)), Intrinsics(600, 600, 640, 360), name="input d.png"
        ),
        r"input d\.png: the intrinsics do not match the image: principal point \(cx, cy\) = \(640, 360\) lies outside the 320x240 image",
    ),
    (
        "intrinsics file without fx or K",
        lambda t, f: read_intrinsics(_intr(t, focal=600)),
        r"intrinsics .*k\.json: expected keys fx, fy, cx, cy or a camera matrix K",
    ),
    (
        "negative focal length",
        lambda t, f: Intrinsics(-600, 600, 160, 120),
        r"intrinsics fx: expected a focal length > 0",
    ),
    (
        "object mask of another size",
        lambda t, f: read_image_mask(
            _depth_png(t, np.ones((10, 10), np.uint8), "m.png"), (240, 320), "object_mask"
        ),
        r"object_mask .*m\.png: expected an image mask of the depth image's size \(240, 320\) \(H, W\), got \(10, 10\)",
    ),
    (
        "empty object mask",
        lambda t, f: read_image_mask(
            _depth_png(t, np.zeros((240, 320), np.uint8), "m0.png"), (240, 320), "object_mask"
        ),
        r"object_mask .*m0\.png: the mask is empty",
    ),
    # --- targets
    (
        "sphere off the cloud",
        lambda t, f: target_mask(
            np.load(_cloud(t)), TargetSpec("sphere", center=(0.0, 0.0, 500.0), radius=0.03)
        ),
        r"target sphere \(center \[0\.0, 0\.0, 500\.0\] m, radius 0\.03 m\): contains no point of the cloud; the nearest point is",
    ),
    (
        "inverted box",
        lambda t, f: TargetSpec("box", min=(0.1, 0.0, 0.0), max=(0.0, 0.1, 0.1)),
        r"target\.min, target\.max: expected min < max on every axis",
    ),
    (
        "empty index list",
        lambda t, f: target_mask(np.load(_cloud(t)), TargetSpec("indices", indices=())),
        r"target indices: expected at least one point index, got none",
    ),
    (
        "empty per-point target mask",
        lambda t, f: target_mask(
            np.load(_cloud(t)), TargetSpec("mask", file=str(_save(t, "z.npy", np.zeros(300, bool))))
        ),
        r"target mask .*z\.npy: the mask is empty",
    ),
    (
        "indices out of range",
        lambda t, f: target_mask(np.load(_cloud(t)), TargetSpec("indices", indices=(0, 300))),
        r"target indices: expected indices in \[0, 300\) of the 300 input points, got 1 out of range \(e\.g\. 300\)",
    ),
    (
        "per-point mask of another length",
        lambda t, f: target_mask(
            np.load(_cloud(t)), TargetSpec("mask", file=str(_save(t, "tm.npy", np.ones(7, bool))))
        ),
        r"target mask .*tm\.npy: expected one flag per input point \(300,\), got \(7,\)",
    ),
    (
        "pixel target on a point cloud",
        lambda t, f: target_mask(
            np.load(_cloud(t)), TargetSpec("pixel", pixel=(3, 4), radius=0.02)
        ),
        r"target\.pixel: a pixel target needs a depth-image input",
    ),
    # --- whole runs of cgs.sample (nothing may be written)
    (
        "depth image without intrinsics",
        lambda t, f: _sample(t, f, camera=CameraConfig()),
        r"input .*depth\.png: a depth image needs intrinsics: camera\.intrinsics=FILE",
    ),
    (
        "pixel outside the image",
        lambda t, f: _sample(t, f, target=TargetConfig(kind="pixel", pixel=[400, 10], radius=0.02)),
        r"target\.pixel: expected \[u, v\] inside the 320x240 image",
    ),
    (
        "target on the table, off the object",
        lambda t, f: _sample(
            t, f, plane="ransac", target=TargetConfig(kind="pixel", pixel=[20, 230], radius=0.02)
        ),
        r"target \(sphere of radius 0\.02 m at pixel \[20, 230\]\): its \d+ points are all off the object \(on or below the support plane\)",
    ),
    (
        "too few object points",
        lambda t, f: _sample(t, f, object_mask=str(f["mask"]), min_points=100000),
        r"object cloud of input .*depth\.png: expected at least 100000 points",
    ),
    (
        "sampler without a class",
        lambda t, f: _sample(t, f, sampler={"name": "vcgs_large"}),
        r"sampler: expected a conf/sampler option \(vcgs, graspnet, graspnet_tai, antipodal, antipodal_free, model\)",
    ),
    (
        "unknown sampler name",
        lambda t, f: _sample(t, f, sampler="vcgs_large"),
        r"sampler: expected one of \['vcgs', 'graspnet', 'graspnet_tai', 'antipodal', 'antipodal_free'\] or a checkpoint path \(\.ckpt\), got 'vcgs_large'",
    ),
    (
        "missing checkpoint",
        lambda t, f: _sample(
            t,
            f,
            sampler={"_target_": "cgs.sampling.ModelSampler", "checkpoint": str(t / "none.ckpt")},
        ),
        r"sampler\.checkpoint .*none\.ckpt: no such checkpoint file",
    ),
    (
        "no support plane in the cloud",
        lambda t, f: _sample(t, f, input=str(_sphere_cloud(t)), plane="ransac"),
        r"plane fit: no support plane found: the best plane holds",
    ),
    (
        "mismatched intrinsics in a run",
        lambda t, f: _sample(
            t,
            f,
            camera=CameraConfig(
                intrinsics=str(_intr(t, fx=320, fy=320, cx=160, cy=120, width=640, height=480))
            ),
        ),
        r"input .*depth\.png: the intrinsics are for a 640x480 image, got a 320x240 image",
    ),
    # --- found on the new surfaces (issue "Robust and ready", 5)
    (
        "depth in metres stored as uint16",
        lambda t, f: read_depth(_metres_uint16(t, f)),
        r"m_uint16\.png: expected depth in metres \(no camera sees under 5 cm\), got a median "
        r"depth of 1 mm .* depth in metres stored as integers\?",
    ),
    (
        "depth in metres stored as uint16, in a run with plane=ransac",
        lambda t, f: _sample(t, f, input=str(_metres_uint16(t, f)), plane="ransac"),
        r"m_uint16\.png: expected depth in metres .* depth in metres stored as integers\?",
    ),
    (
        "depth all within a few mm",
        lambda t, f: read_depth(_save(t, "sheet.npy", np.full((20, 20), 0.6))),
        r"sheet\.npy: expected the depths of a scene, got 400 valid pixels all within 0 mm",
    ),
    (
        "intrinsics of a 640x480 image without a size, on a 320x240 image",
        lambda t, f: _sample(
            t, f, camera=CameraConfig(intrinsics=str(_intr(t, fx=615, fy=615, cx=320, cy=240)))
        ),
        r"input .*depth\.png: the intrinsics do not match the image: principal point \(cx, cy\) "
        r"= \(320, 240\) lies outside the 320x240 image \(intrinsics of another resolution\?\)",
    ),
    (
        "intrinsics stating only a width of another size",
        lambda t, f: _sample(
            t,
            f,
            camera=CameraConfig(
                intrinsics=str(_intr(t, fx=320, fy=320, cx=160, cy=120, width=640))
            ),
        ),
        r"input .*depth\.png: the intrinsics are for a 640x\? image, got a 320x240 image",
    ),
    (
        "shipped vcgs with another gripper",
        lambda t, f: _sample(t, f, sampler="vcgs", gripper="robotiq_2f85"),
        r"gripper: the checkpoint was trained for 'panda' \(sampler vcgs\), got "
        r"gripper='robotiq_2f85'",
    ),
    (
        "negative seed",
        lambda t, f: _sample(t, f, seed=-1),
        r"seed: expected an integer >= 0, got -1",
    ),
    (
        "out is an existing file",
        lambda t, f: _sample(t, f, out=str(_write(t, "taken.txt", "mine"))),
        r"out .*taken\.txt: expected a folder for the outputs, got a file",
    ),
    (
        "text file as a checkpoint through sampler=model",
        lambda t, f: _sample(
            t,
            f,
            sampler={
                "_target_": "cgs.sampling.ModelSampler",
                "checkpoint": str(_write(t, "notes.ckpt", "a\nb\nc\n")),
            },
        ),
        r"checkpoint .*notes\.ckpt: expected a cgs model checkpoint \(a PyTorch file\), got 6 "
        r"bytes that torch\.load cannot read \(IndexError",
    ),
    (
        "text file as a checkpoint through GraspSampler.from_checkpoint",
        lambda t, f: GraspSampler.from_checkpoint(_write(t, "words.ckpt", "hello world\n")),
        r"checkpoint .*words\.ckpt: expected a cgs model checkpoint \(a PyTorch file\)",
    ),
    (
        "a 35 m cloud in metres",
        lambda t, f: read_cloud(
            _save(t, "room.npy", np.random.default_rng(0).uniform(-10, 10, (300, 3)))
        ),
        r"room\.npy: expected a camera's scene under 10 m across, got a cloud 3\d\.\d m across "
        r"\(metres, by its size: a room or a lidar sweep\?\); crop it",
    ),
    (
        "plane coefficients with a zero normal (no numpy reprs)",
        lambda t, f: _sample(t, f, plane="given", plane_coefficients=[0, 0, 0, 1]),
        r"plane_coefficients: expected 4 finite numbers \[a, b, c, d\] with a non-zero normal "
        r"\(a, b, c\), got \[0\.0, 0\.0, 0\.0, 1\.0\]$",
    ),
    (
        "NaN principal point given as numpy (no numpy reprs)",
        lambda t, f: Intrinsics(600.0, 600.0, np.float64("nan"), 120.0),
        r"intrinsics cx: expected a finite number, got nan$",
    ),
]


def _metres_uint16(tmp: Path, files: dict[str, Path]) -> Path:
    """The box view's depth in metres, stored as a 16-bit PNG: every pixel 0 or 1."""
    metres = np.round(read_depth(files["depth"])).astype(np.uint16)
    assert set(np.unique(metres)) == {0, 1}
    return _depth_png(tmp, metres, "m_uint16.png")


def _save(tmp: Path, name: str, arr: np.ndarray) -> Path:
    np.save(tmp / name, arr)
    return tmp / name


def _savez(tmp: Path, **arrays: np.ndarray) -> Path:
    np.savez(tmp / "multi.npz", **arrays)
    return tmp / "multi.npz"


def _sphere_cloud(tmp: Path) -> Path:
    rng = np.random.default_rng(0)
    d = rng.normal(size=(2000, 3))
    np.save(tmp / "ball.npy", 0.2 * d / np.linalg.norm(d, axis=1, keepdims=True) + [0, 0, 0.5])
    return tmp / "ball.npy"


@pytest.mark.parametrize(("label", "case", "message"), CASES, ids=[c[0] for c in CASES])
def test_bad_input_raises_a_clear_error(
    label: str, case: Case, message: str, tmp_path: Path, box_files: dict[str, Path]
) -> None:
    with pytest.raises(ValueError, match=message):
        case(tmp_path, box_files)
    out = tmp_path / "out"
    assert not out.exists() or not any(out.iterdir()), (
        f"{label}: a failed run wrote {list(out.iterdir())}"
    )
