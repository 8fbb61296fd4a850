"""The CONG Zarr store: :class:`CongStoreWriter` appends objects, :class:`CongStore` reads them.

The layout is documented in ``docs/dataset_format.md`` (format ``cgs-cong``, version
:data:`FORMAT_VERSION`). Ragged data are flat arrays plus offsets; every array is chunked and
Blosc/zstd compressed. Objects are appended one at a time and committed by rewriting the root
attributes (``counts``, ``next_object``) after their arrays are written; Zarr's local store
writes each file atomically, so after a crash the committed counts are the truth and longer
arrays are cut back to them when the writer reopens the store.

The reader never loads the store: it keeps only per-object offsets in memory (a few bytes per
object) and reads each example's rows on demand, with small LRU caches of decoded chunks.
"""

from __future__ import annotations

import json
import shutil
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import zarr
from zarr.codecs import BloscCodec

from cgs.data.config import SPLITS, StoreConfig
from cgs.data.record import ObjectRecord

__all__ = [
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "SPLIT_CODES",
    "CongStore",
    "CongStoreWriter",
    "StoreFormatError",
    "read_store_attrs",
]

FORMAT_NAME = "cgs-cong"
"""Value of the root attribute ``format``."""

FORMAT_VERSION = 1
"""Value of the root attribute ``format_version`` this code reads and writes (like LeRobot's
``CODEBASE_VERSION``). Bump it on any change of the layout and describe the change in
``docs/dataset_format.md``."""

SPLIT_CODES = {"train": 0, "val": 1, "test": 2}
"""``objects/split`` codes."""


class StoreFormatError(ValueError):
    """The path is not a CONG store this code can read; the message says what it is."""


@dataclass(frozen=True)
class _Spec:
    name: str
    row_shape: tuple[int, ...]
    dtype: str
    chunk_rows: str  # which StoreConfig field sets the chunk length


def _specs(num_points: int) -> list[_Spec]:
    nb = num_points // 8
    return [
        _Spec("objects/name", (), "str", "example_chunk"),
        _Spec("objects/source", (), "str", "example_chunk"),
        _Spec("objects/parts", (), "str", "example_chunk"),
        _Spec("objects/index", (), "int32", "example_chunk"),
        _Spec("objects/split", (), "int8", "example_chunk"),
        _Spec("objects/bbox_diagonal", (), "float32", "example_chunk"),
        _Spec("objects/grasp_offsets", (), "int64", "example_chunk"),
        _Spec("objects/view_offsets", (), "int64", "example_chunk"),
        _Spec("objects/example_offsets", (), "int64", "example_chunk"),
        _Spec("grasps/pose", (4, 4), "float32", "grasp_chunk"),
        _Spec("grasps/success", (), "bool", "grasp_chunk"),
        _Spec("grasps/outcome", (), "int8", "grasp_chunk"),
        _Spec("grasps/source", (), "int8", "grasp_chunk"),
        _Spec("views/points", (num_points, 3), "float32", "view_chunk"),
        _Spec("views/T_cam_obj", (4, 4), "float32", "view_chunk"),
        _Spec("views/object", (), "int32", "grasp_chunk"),
        _Spec("views/hits", (), "int32", "grasp_chunk"),
        _Spec("examples/view", (), "int32", "grasp_chunk"),
        _Spec("examples/query", (), "int32", "grasp_chunk"),
        _Spec("examples/radius", (), "float32", "grasp_chunk"),
        _Spec("examples/mask", (nb,), "uint8", "example_chunk"),
        _Spec("examples/grasp_offsets", (), "int64", "grasp_chunk"),
        _Spec("examples/grasps", (), "int32", "grasp_chunk"),
    ]


# Rows of each array as a function of the committed counts (offset arrays have one more).
def _rows(name: str, c: dict[str, int]) -> int:
    if name.endswith("_offsets"):
        base = {"objects": c["objects"], "examples": c["examples"]}[name.split("/")[0]]
        return base + 1
    group = name.split("/")[0]
    if name == "examples/grasps":
        return c["positives"]
    return {
        "objects": c["objects"],
        "grasps": c["grasps"],
        "views": c["views"],
        "examples": c["examples"],
    }[group]


def _describe(path: Path) -> str:
    """What a path that is not a readable CONG store is, for error messages."""
    if not path.exists():
        return "it does not exist"
    if path.is_file():
        return "it is a file, not a folder"
    if (path / ".zgroup").exists() or (path / ".zarray").exists():
        return "it is a Zarr v2 store (this format is Zarr v3)"
    meta = path / "zarr.json"
    if not meta.exists():
        return (
            f"it is a folder with no zarr.json (holds {sorted(p.name for p in path.iterdir())[:8]})"
        )
    try:
        attrs = json.loads(meta.read_text()).get("attributes", {})
    except ValueError:
        return "its zarr.json is not valid JSON"
    if "format" not in attrs:
        return (
            f"it is a Zarr v3 group without a 'format' attribute (attributes: {sorted(attrs)[:8]})"
        )
    return f"its format is {attrs.get('format')!r} version {attrs.get('format_version')!r}"


def read_store_attrs(path: str | Path) -> dict[str, Any]:
    """Root attributes of a CONG store; :class:`StoreFormatError` if it is not one this code reads."""
    p = Path(path)
    meta = p / "zarr.json"
    try:
        attrs = json.loads(meta.read_text()).get("attributes", {})
    except (OSError, ValueError):
        raise StoreFormatError(
            f"{p}: expected a CONG store ({FORMAT_NAME} v{FORMAT_VERSION}), but {_describe(p)}"
        ) from None
    fmt, ver = attrs.get("format"), attrs.get("format_version")
    if fmt != FORMAT_NAME:
        raise StoreFormatError(
            f"{p}: expected a CONG store ({FORMAT_NAME} v{FORMAT_VERSION}), but {_describe(p)}"
        )
    if ver != FORMAT_VERSION:
        how = (
            "regenerate it with this version of `python -m cgs.generate` (the generating config is in "
            "its root attribute 'config'), or read it with the cgs version named in 'code_version'"
        )
        raise StoreFormatError(
            f"{p}: CONG store of format version {ver!r} (written by cgs {attrs.get('code_version', '?')}); "
            f"this code reads version {FORMAT_VERSION}: {how}"
        )
    return dict(attrs)


class CongStoreWriter:
    """Append :class:`ObjectRecord` s to a CONG store, resumably.

    Args:
        path: store folder.
        num_points: points per cloud.
        store_cfg: chunking and compression.
        attrs: root attributes to record (config, config hash, code version, command, ...).
        overwrite: delete an existing store first; otherwise an existing store is resumed if its
            ``config_hash`` attribute matches ``attrs["config_hash"]``.
    """

    def __init__(
        self,
        path: str | Path,
        num_points: int,
        store_cfg: StoreConfig,
        attrs: dict[str, Any],
        overwrite: bool = False,
    ) -> None:
        self.path = Path(path)
        self.num_points = num_points
        self.cfg = store_cfg
        if overwrite and self.path.exists():
            shutil.rmtree(self.path)
        if (self.path / "zarr.json").exists():
            old = read_store_attrs(self.path)
            if old.get("config_hash") != attrs.get("config_hash"):
                raise ValueError(
                    f"{self.path}: existing store was generated with another config "
                    f"(hash {old.get('config_hash')}, now {attrs.get('config_hash')}); pass overwrite=true "
                    "or another out= path"
                )
            self.root = zarr.open_group(str(self.path), mode="a")
            self.counts: dict[str, int] = dict(old["counts"])
            self.next_object = int(old["next_object"])
            self._truncate()
        else:
            self.path.mkdir(parents=True, exist_ok=True)
            # "a", not "w": "w" would wipe shards already made by array jobs in this folder.
            self.root = zarr.open_group(str(self.path), mode="a")
            self.counts = {"objects": 0, "grasps": 0, "views": 0, "examples": 0, "positives": 0}
            self.next_object = 0
            comp = BloscCodec(cname="zstd", clevel=store_cfg.clevel, shuffle="shuffle")
            for s in _specs(num_points):
                chunk = getattr(store_cfg, s.chunk_rows)
                rows = _rows(s.name, self.counts)
                self.root.create_array(
                    s.name,
                    shape=(rows, *s.row_shape),
                    chunks=(chunk, *s.row_shape),
                    dtype=str if s.dtype == "str" else s.dtype,
                    compressors=None if s.dtype == "str" else comp,
                    fill_value="" if s.dtype == "str" else 0,
                )
            base = dict(attrs)
            base.update(
                format=FORMAT_NAME,
                format_version=FORMAT_VERSION,
                num_points=num_points,
                complete=False,
            )
            base.update(counts=self.counts, next_object=0)
            self.root.attrs.update(base)
        for p in self.path.rglob("*.partial"):  # leftovers of writes cut by a kill
            p.unlink(missing_ok=True)

    def _arr(self, name: str) -> Any:
        return self.root[name]

    def _truncate(self) -> None:
        for s in _specs(self.num_points):
            a = self._arr(s.name)
            rows = _rows(s.name, self.counts)
            if a.shape[0] != rows:
                a.resize((rows, *s.row_shape))

    def _append(self, name: str, values: np.ndarray) -> None:
        a = self._arr(name)
        n0 = a.shape[0]
        if len(values) == 0:
            return
        a.resize((n0 + len(values), *a.shape[1:]))
        a[n0:] = values

    def append(self, rec: ObjectRecord, split: str) -> None:
        """Write one object and commit it (atomic with respect to crashes)."""
        if split not in SPLIT_CODES:
            raise ValueError(f"split: expected one of {list(SPLIT_CODES)}, got {split!r}")
        if rec.index < self.next_object:
            raise ValueError(f"object {rec.index} ({rec.name}) is already in {self.path}")
        rec.validate(self.num_points)
        c = dict(self.counts)
        self._truncate()
        self._append("objects/name", np.array([rec.name], dtype=object).astype(str))
        self._append("objects/source", np.array([rec.source]).astype(str))
        self._append("objects/parts", np.array([rec.parts_json]).astype(str))
        self._append("objects/index", np.array([rec.index], np.int32))
        self._append("objects/split", np.array([SPLIT_CODES[split]], np.int8))
        self._append("objects/bbox_diagonal", np.array([rec.bbox_diagonal], np.float32))
        g, v, e, p = len(rec.grasp_pose), len(rec.view_points), rec.num_examples, len(rec.ex_grasps)
        if c["objects"] == 0:  # offsets arrays start with their leading 0
            for name in (
                "objects/grasp_offsets",
                "objects/view_offsets",
                "objects/example_offsets",
            ):
                self._arr(name)[0] = 0
        self._append("objects/grasp_offsets", np.array([c["grasps"] + g], np.int64))
        self._append("objects/view_offsets", np.array([c["views"] + v], np.int64))
        self._append("objects/example_offsets", np.array([c["examples"] + e], np.int64))
        self._append("grasps/pose", rec.grasp_pose.astype(np.float32))
        self._append("grasps/success", rec.grasp_success.astype(bool))
        self._append("grasps/outcome", rec.grasp_outcome.astype(np.int8))
        self._append("grasps/source", rec.grasp_source.astype(np.int8))
        self._append("views/points", rec.view_points.astype(np.float32))
        self._append("views/T_cam_obj", rec.view_T_cam_obj.astype(np.float32))
        self._append("views/object", np.full(v, c["objects"], np.int32))
        self._append("views/hits", rec.view_hits.astype(np.int32))
        self._append("examples/view", (rec.ex_view + c["views"]).astype(np.int32))
        self._append("examples/query", rec.ex_query.astype(np.int32))
        self._append("examples/radius", rec.ex_radius.astype(np.float32))
        self._append("examples/mask", rec.ex_mask.astype(np.uint8))
        if c["examples"] == 0:
            self._arr("examples/grasp_offsets")[0] = 0
        self._append(
            "examples/grasp_offsets", (rec.ex_grasp_offsets[1:] + c["positives"]).astype(np.int64)
        )
        self._append("examples/grasps", rec.ex_grasps.astype(np.int32))
        c = {
            "objects": c["objects"] + 1,
            "grasps": c["grasps"] + g,
            "views": c["views"] + v,
            "examples": c["examples"] + e,
            "positives": c["positives"] + p,
        }
        # The commit: one atomic rewrite of the root metadata.
        self.root.attrs.update({"counts": c, "next_object": rec.index + 1})
        self.counts, self.next_object = c, rec.index + 1

    def skip_to(self, next_object: int) -> None:
        """Record that objects before ``next_object`` are done (skipped ones included)."""
        if next_object > self.next_object:
            self.root.attrs.update({"next_object": next_object})
            self.next_object = next_object

    def finish(self, extra_attrs: dict[str, Any]) -> None:
        """Mark the store complete and record the summary."""
        self.root.attrs.update({**extra_attrs, "complete": True})


class _LRU:
    """A tiny LRU cache of decoded blocks."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.d: OrderedDict[Any, Any] = OrderedDict()

    def get(self, key: Any, make: Callable[[], Any]) -> Any:
        if key in self.d:
            self.d.move_to_end(key)
            return self.d[key]
        v = make()
        self.d[key] = v
        if len(self.d) > self.size:
            self.d.popitem(last=False)
        return v


class CongStore:
    """Read a CONG store without loading it.

    ``store[i]`` is example ``i`` of the chosen split (examples are target areas, ordered by
    object, then view, then FPS order), a dict of numpy values:

    - ``points`` (N, 3) float32: the view's cloud, camera frame.
    - ``target_mask`` (N,) bool: the target area.
    - ``grasps`` (G, 4, 4) float32: positive grasps on the area, camera frame (same as points).
    - ``object_id`` int: object row in the store; ``object_name`` str.
    - ``view_id`` int, ``query_index`` int, ``radius`` float (metres).
    - ``T_cam_obj`` (4, 4) float32: object pose in the camera frame.

    Args:
        path: store folder.
        split: "train", "val", "test" or "all".
        in_memory: read every array into memory first (small stores only).
        cache_blocks: decoded chunks kept per array (bounds memory).
        index_in_memory: hold the per-example index arrays (view, query, radius, grasp offsets:
            20 bytes per example, 0.29 GB at the paper's 14.4 M examples, shared by forked
            DataLoader workers) in memory; halves the reads per example. False keeps memory
            independent of the store size.

    Raises:
        StoreFormatError: the path is not a CONG store of this format version (the message says
            what it is), or its generation has not finished (``allow_incomplete`` lifts that).
    """

    def __init__(
        self,
        path: str | Path,
        split: str = "all",
        in_memory: bool = False,
        cache_blocks: int = 8,
        allow_incomplete: bool = False,
        index_in_memory: bool = False,
    ) -> None:
        self.path = Path(path)
        if split not in SPLITS:
            raise ValueError(f"split: expected one of {list(SPLITS)}, got {split!r}")
        self.attrs = read_store_attrs(self.path)
        if not self.attrs.get("complete") and not allow_incomplete:
            raise StoreFormatError(
                f"{self.path}: CONG store is incomplete (its generation was interrupted or is still "
                "running): run the same `python -m cgs.generate` command again to finish it"
            )
        self.split = split
        self.in_memory = in_memory
        self.num_points = int(self.attrs["num_points"])
        self.counts = dict(self.attrs["counts"])
        root: Any = zarr.open_group(str(self.path), mode="r")
        self._a: dict[str, Any] = {}
        for s in _specs(self.num_points):
            arr = root[s.name]
            rows = _rows(s.name, self.counts)
            self._a[s.name] = arr[:rows] if in_memory else arr
        # Per-object index arrays are tiny (O entries): keep them.
        self.object_names = [str(x) for x in root["objects/name"][: self.counts["objects"]]]
        self.object_split = np.asarray(root["objects/split"][: self.counts["objects"]])
        self.grasp_offsets = np.asarray(root["objects/grasp_offsets"][: self.counts["objects"] + 1])
        self.view_offsets = np.asarray(root["objects/view_offsets"][: self.counts["objects"] + 1])
        self.example_offsets = np.asarray(
            root["objects/example_offsets"][: self.counts["objects"] + 1]
        )
        if split == "all":
            objs = np.arange(self.counts["objects"])
        else:
            objs = np.flatnonzero(self.object_split == SPLIT_CODES[split])
        self.objects = objs
        lens = self.example_offsets[objs + 1] - self.example_offsets[objs]
        self._starts = self.example_offsets[objs]
        self._cum = np.concatenate([[0], np.cumsum(lens)]).astype(np.int64)
        self._block = 4096
        self._index: dict[str, np.ndarray] = {}
        if index_in_memory and not in_memory:
            for name in (
                "examples/view",
                "examples/grasp_offsets",
                "examples/query",
                "examples/radius",
            ):
                rows = _rows(name, self.counts)
                self._index[name] = np.asarray(self._a[name][:rows])
        self._blocks = {
            k: _LRU(cache_blocks)
            for k in (
                "examples/view",
                "examples/grasp_offsets",
                "examples/query",
                "examples/radius",
            )
        }
        self._obj_grasps = _LRU(cache_blocks)
        self._views = _LRU(cache_blocks)

    def __len__(self) -> int:
        return int(self._cum[-1])

    def __repr__(self) -> str:
        return f"CongStore({str(self.path)!r}, split={self.split!r}: {len(self)} examples on {len(self.objects)} objects)"

    def global_index(self, i: int) -> tuple[int, int]:
        """(example row, object row) of example ``i`` of the split."""
        n = len(self)
        if not -n <= i < n:
            raise IndexError(f"example index {i} out of range for {n} examples")
        i %= n
        k = int(np.searchsorted(self._cum, i, side="right") - 1)
        return int(self._starts[k] + i - self._cum[k]), int(self.objects[k])

    def _scalar(self, name: str, row: int) -> Any:
        if self.in_memory:
            return self._a[name][row]
        if name in self._index:
            return self._index[name][row]
        b = row // self._block
        block = self._blocks[name].get(
            b, lambda: np.asarray(self._a[name][b * self._block : (b + 1) * self._block])
        )
        return block[row - b * self._block]

    def object_grasps(self, obj: int) -> dict[str, np.ndarray]:
        """All grasps of object row ``obj``, object frame: ``pose`` (G, 4, 4), ``success``,
        ``outcome``, ``source`` (G,)."""

        def load() -> dict[str, np.ndarray]:
            a, b = int(self.grasp_offsets[obj]), int(self.grasp_offsets[obj + 1])
            return {
                k: np.asarray(self._a[f"grasps/{k}"][a:b])
                for k in ("pose", "success", "outcome", "source")
            }

        out: dict[str, np.ndarray] = self._obj_grasps.get(obj, load)
        return out

    def split_indices(self, split: str) -> np.ndarray:
        """Indices ``i`` of ``self[i]`` whose object is in ``split`` ("all": every index)."""
        if split not in SPLITS:
            raise ValueError(f"split: expected one of {list(SPLITS)}, got {split!r}")
        idx = []
        for k, obj in enumerate(self.objects):
            if split == "all" or self.object_split[obj] == SPLIT_CODES[split]:
                idx.append(np.arange(self._cum[k], self._cum[k + 1]))
        return np.concatenate(idx).astype(np.int64) if idx else np.zeros(0, np.int64)

    def to_object_frame(self, i: int, grasps: np.ndarray) -> np.ndarray:
        """Grasps given in the frame of ``self[i]["points"]`` (camera frame), as (G, 4, 4) in the
        object frame the simulator uses."""
        e, _ = self.global_index(int(i))
        _, T = self.view(int(self._scalar("examples/view", e)))
        g = np.asarray(grasps, np.float64).reshape(-1, 4, 4)
        return np.linalg.inv(T.astype(np.float64)) @ g

    def object_asset(self, obj: int) -> Any:
        """The :class:`cgs.data.objects.ObjectAsset` of object row ``obj``, rebuilt from the
        stored primitives (builtin) or reloaded through the generating object-set config."""
        from cgs.data.objects import ObjectAsset, Part, make_object_set, parts_to_mesh

        parts_json = str(self._a["objects/parts"][obj])
        name = self.object_names[obj]
        if parts_json:
            parts = [
                Part(d["kind"], tuple(d["size"]), tuple(d["pos"]), tuple(d["quat"]))
                for d in json.loads(parts_json)
            ]
            cfg = self.attrs["config"]["objects"]
            return ObjectAsset(
                name=name,
                source="builtin",
                mesh=parts_to_mesh(parts),
                parts=parts,
                density=float(cfg.get("density", 150.0)),
                friction=float(cfg.get("friction", 1.0)),
            )
        objects = make_object_set(self.attrs["config"]["objects"])
        return objects.load(int(self._a["objects/index"][obj]))

    def sim_object(self, obj: int, cache_dir: str | Path | None = None) -> Any:
        """A :class:`cgs.sim.SimObject` of object row ``obj`` (exact primitives for builtin
        objects, CoACD hulls cached under ``cache_dir`` (default ``<store>/cache``) otherwise)."""
        from cgs.data.grasps import _sim_object

        return _sim_object(
            self.object_asset(obj), Path(cache_dir) if cache_dir else self.path / "cache"
        )

    def view(self, v: int) -> tuple[np.ndarray, np.ndarray]:
        """(points (N, 3) camera frame, T_cam_obj (4, 4)) of view row ``v``."""
        return self._views.get(
            v,
            lambda: (
                np.asarray(self._a["views/points"][v]),
                np.asarray(self._a["views/T_cam_obj"][v]),
            ),
        )

    def __getitem__(self, i: int) -> dict[str, Any]:
        e, obj = self.global_index(int(i))
        v = int(self._scalar("examples/view", e))
        a, b = (
            int(self._scalar("examples/grasp_offsets", e)),
            int(self._scalar("examples/grasp_offsets", e + 1)),
        )
        local = np.asarray(self._a["examples/grasps"][a:b], np.int64)
        mask = np.unpackbits(
            np.asarray(self._a["examples/mask"][e]), count=self.num_points, bitorder="little"
        ).astype(bool)
        points, T = self.view(v)
        if obj in self._obj_grasps.d or self.in_memory:
            poses = self.object_grasps(obj)["pose"][local]
        else:  # one read of just these rows (the chunks holding them), not the whole object
            rows = int(self.grasp_offsets[obj]) + local
            poses = (
                np.asarray(self._a["grasps/pose"].oindex[rows])
                if len(rows)
                else np.zeros((0, 4, 4), np.float32)
            )
        return {
            "points": points,
            "target_mask": mask,
            "grasps": (T @ poses).astype(np.float32),
            "object_id": obj,
            "object_name": str(self.object_names[obj]),
            "view_id": v,
            "query_index": int(self._scalar("examples/query", e)),
            "radius": float(self._scalar("examples/radius", e)),
            "T_cam_obj": T,
        }
