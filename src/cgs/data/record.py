"""One object's worth of generated data (:class:`ObjectRecord`) and its shard file on disk.

A shard is the unit of work and of resumption: ``shards/{index:06d}.npz`` holds the arrays and
``shards/{index:06d}.json`` (written last, atomically) holds its SHA-256, the config hash and
the counts. A shard without a valid manifest, with another config hash, a wrong checksum or
arrays that fail :meth:`ObjectRecord.validate` is treated as absent and regenerated. An object
that cannot be used gets ``shards/{index:06d}.skip.json`` with the reason instead.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "ObjectRecord",
    "ShardError",
    "read_shard",
    "shard_paths",
    "write_json_atomic",
    "write_shard",
]


class ShardError(RuntimeError):
    """A shard file is missing, foreign or corrupt; the message says which and why."""


@dataclass
class ObjectRecord:
    """Everything generated for one object; indices are local to the object.

    Attributes:
        index: position of the object in its object set.
        name: object name.
        source: object-set kind.
        bbox_diagonal: metres.
        grasp_pose: (G, 4, 4) float32 grasp poses, object frame.
        grasp_success: (G,) bool.
        grasp_outcome: (G,) int8 ``cgs.sim.Outcome`` codes (-1: imported label).
        grasp_source: (G,) int8 ``cgs.data.grasps.SOURCE_*``.
        view_points: (V, N, 3) float32 clouds, camera frame of each view.
        view_T_cam_obj: (V, 4, 4) float32 object pose in each camera frame.
        view_hits: (V,) int32 ray hits before downsampling.
        ex_view: (E,) int32 local view of each example (target area).
        ex_query: (E,) int32 index of the query point in the view's cloud.
        ex_radius: (E,) float32 area radius, metres.
        ex_mask: (E, N // 8) uint8 area membership, ``np.packbits(..., bitorder="little")``.
        ex_grasp_offsets: (E + 1,) int64 offsets into ``ex_grasps``.
        ex_grasps: (P,) int32 local indices of the positive grasps on each area.
        parts_json: JSON list of the simulator primitives (builtin objects), else "".
        view_plane: (V, 4) float32 table plane ``[a, b, c, d]`` of each view, camera frame
            (NaN rows: free views), or None for an object with no tabletop view
            (:mod:`cgs.data.tabletop`).
        stats: timings and counters (not stored in the Zarr arrays).
    """

    index: int
    name: str
    source: str
    bbox_diagonal: float
    grasp_pose: np.ndarray
    grasp_success: np.ndarray
    grasp_outcome: np.ndarray
    grasp_source: np.ndarray
    view_points: np.ndarray
    view_T_cam_obj: np.ndarray
    view_hits: np.ndarray
    ex_view: np.ndarray
    ex_query: np.ndarray
    ex_radius: np.ndarray
    ex_mask: np.ndarray
    ex_grasp_offsets: np.ndarray
    ex_grasps: np.ndarray
    parts_json: str = ""
    view_plane: np.ndarray | None = None
    stats: dict[str, Any] = field(default_factory=dict)

    ARRAYS = (
        "grasp_pose",
        "grasp_success",
        "grasp_outcome",
        "grasp_source",
        "view_points",
        "view_T_cam_obj",
        "view_hits",
        "ex_view",
        "ex_query",
        "ex_radius",
        "ex_mask",
        "ex_grasp_offsets",
        "ex_grasps",
    )
    OPTIONAL_ARRAYS = ("view_plane",)

    @property
    def num_examples(self) -> int:
        """Target areas kept."""
        return len(self.ex_view)

    def validate(self, num_points: int | None = None) -> None:
        """Raise :class:`ShardError` unless the arrays are mutually consistent."""
        g, v, e = len(self.grasp_pose), len(self.view_points), len(self.ex_view)
        n = self.view_points.shape[1] if self.view_points.ndim == 3 else -1
        checks = [
            (self.grasp_pose.shape == (g, 4, 4), "grasp_pose (G, 4, 4)"),
            (
                self.grasp_success.shape == (g,) and self.grasp_outcome.shape == (g,),
                "grasp labels (G,)",
            ),
            (self.grasp_source.shape == (g,), "grasp_source (G,)"),
            (
                self.view_points.ndim == 3 and self.view_points.shape[2] == 3,
                "view_points (V, N, 3)",
            ),
            (num_points is None or n == num_points, f"view_points with N = {num_points}"),
            (
                self.view_T_cam_obj.shape == (v, 4, 4) and self.view_hits.shape == (v,),
                "view arrays (V, ...)",
            ),
            (self.ex_query.shape == (e,) and self.ex_radius.shape == (e,), "example arrays (E,)"),
            (self.ex_mask.shape == (e, max(n, 0) // 8), "ex_mask (E, N // 8)"),
            (self.ex_grasp_offsets.shape == (e + 1,), "ex_grasp_offsets (E + 1,)"),
            (
                e == 0
                or (
                    self.ex_grasp_offsets[0] == 0
                    and self.ex_grasp_offsets[-1] == len(self.ex_grasps)
                ),
                "offsets span ex_grasps",
            ),
            (bool(np.all(np.diff(self.ex_grasp_offsets) >= 0)), "non-decreasing offsets"),
            (
                e == 0 or (int(self.ex_view.min()) >= 0 and int(self.ex_view.max()) < v),
                "ex_view in [0, V)",
            ),
            (
                len(self.ex_grasps) == 0
                or (int(self.ex_grasps.min()) >= 0 and int(self.ex_grasps.max()) < g),
                "ex_grasps in [0, G)",
            ),
            (e == 0 or bool(self.grasp_success[self.ex_grasps].all()), "ex_grasps are positives"),
            (
                self.view_plane is None or self.view_plane.shape == (v, 4),
                "view_plane (V, 4)",
            ),
            (
                bool(np.isfinite(self.view_points).all())
                and bool(np.isfinite(self.grasp_pose).all()),
                "finite values",
            ),
        ]
        bad = [what for ok, what in checks if not ok]
        if bad:
            raise ShardError(
                f"object record {self.index} ({self.name}): inconsistent arrays, expected {bad}"
            )


def shard_paths(shard_dir: Path, index: int) -> tuple[Path, Path, Path]:
    """(data .npz, manifest .json, skip .skip.json) paths of object ``index``."""
    stem = shard_dir / f"{index:06d}"
    return stem.with_suffix(".npz"), stem.with_suffix(".json"), Path(f"{stem}.skip.json")


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def write_json_atomic(path: Path, obj: Any) -> None:
    """Write JSON to ``path`` via a temporary file and a rename (never half-written)."""
    tmp = path.with_name(path.name + ".tmp")
    with tmp.open("w") as f:
        json.dump(obj, f, indent=1, default=str)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def write_shard(shard_dir: Path, rec: ObjectRecord, config_hash: str) -> Path:
    """Write ``rec`` as a shard: the .npz first, then its manifest (the commit)."""
    shard_dir.mkdir(parents=True, exist_ok=True)
    data, manifest, skip = shard_paths(shard_dir, rec.index)
    tmp = data.with_name(data.stem + ".tmp.npz")
    with tmp.open("wb") as f:
        optional = {k: getattr(rec, k) for k in ObjectRecord.OPTIONAL_ARRAYS}
        arrays = {k: getattr(rec, k) for k in ObjectRecord.ARRAYS}
        np.savez(f, **arrays, **{k: a for k, a in optional.items() if a is not None})
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, data)
    meta = {
        "index": rec.index,
        "name": rec.name,
        "source": rec.source,
        "bbox_diagonal": rec.bbox_diagonal,
        "parts_json": rec.parts_json,
        "config_hash": config_hash,
        "sha256": _sha256(data),
        "stats": rec.stats,
    }
    write_json_atomic(manifest, meta)
    skip.unlink(missing_ok=True)
    return data


def read_shard(
    shard_dir: Path, index: int, config_hash: str, num_points: int | None = None
) -> ObjectRecord:
    """Load and verify the shard of object ``index``; raise :class:`ShardError` saying why not."""
    data, manifest, _ = shard_paths(shard_dir, index)
    if not manifest.is_file() or not data.is_file():
        raise ShardError(f"shard {index}: missing ({data.name} or {manifest.name} absent)")
    try:
        meta = json.loads(manifest.read_text())
    except (OSError, ValueError) as e:
        raise ShardError(f"shard {index}: unreadable manifest {manifest}: {e}") from None
    if meta.get("config_hash") != config_hash:
        raise ShardError(
            f"shard {index}: made with config {meta.get('config_hash')}, expected {config_hash}"
        )
    if meta.get("sha256") != _sha256(data):
        raise ShardError(f"shard {index}: checksum mismatch in {data} (corrupt or truncated)")
    try:
        with np.load(data) as z:
            arrays = {k: z[k] for k in ObjectRecord.ARRAYS}
            arrays |= {k: z[k] for k in ObjectRecord.OPTIONAL_ARRAYS if k in z.files}
    except Exception as e:  # a broken zip raises several kinds
        raise ShardError(f"shard {index}: cannot read {data}: {type(e).__name__}: {e}") from None
    names = {f.name for f in fields(ObjectRecord)}
    rec = ObjectRecord(
        **{k: meta[k] for k in ("index", "name", "source", "bbox_diagonal")},
        **arrays,
        parts_json=str(meta.get("parts_json", "")),
        stats=meta.get("stats", {}),
    )
    assert set(ObjectRecord.ARRAYS) <= names
    rec.validate(num_points)
    return rec
