"""Reading a CONG store without loading it: :class:`CongStore`."""

from __future__ import annotations

import json
import warnings
from collections import OrderedDict
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import zarr

from cgs.data.config import SPLITS
from cgs.data.store.layout import (
    _GROUPS,
    REPAIR_PENDING,
    SPLIT_CODES,
    ChunkProblem,
    StoreCorruptError,
    StoreFormatError,
    _rows,
    _specs,
    chunk_problem_error,
    missing_chunks,
    objects_of_rows,
    optional_arrays,
    read_store_attrs,
)

__all__ = ["CongStore", "read_all_arrays"]


def read_all_arrays(path: str | Path) -> dict[str, np.ndarray]:
    """Every array of the store at ``path``, whole, keyed ``group/name`` (``grasps/pose``):
    for comparing two builds of a store array by array, not for training (it loads it all)."""
    with warnings.catch_warnings():  # the store's own files (stats.json, ...) beside the groups
        warnings.filterwarnings("ignore", message="Object at .* is not recognized")
        root = zarr.open_group(str(path), mode="r")
        out: dict[str, np.ndarray] = {}
        for group in _GROUPS:
            node = root[group]
            if not isinstance(node, zarr.Group):
                raise StoreFormatError(f"{path}: expected a group {group!r}, found an array")
            out.update({f"{group}/{name}": np.asarray(arr[:]) for name, arr in node.arrays()})
        return out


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

    On a tabletop view (:meth:`view_plane` is not None) ``grasps`` holds only the positives
    that stay above the table; :meth:`view_valid` says which grasps of the object's table do.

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
        if self.attrs.get(REPAIR_PENDING):
            raise StoreFormatError(
                f"{self.path}: CONG store is being repaired (a repair by `python -m cgs.generate` "
                "was interrupted): run the same `python -m cgs.generate` command again to finish it"
            )
        self.split = split
        self.in_memory = in_memory
        self.num_points = int(self.attrs["num_points"])
        self.counts = dict(self.attrs["counts"])
        self.optional = optional_arrays(self.attrs)
        self.gripper = str(self.attrs.get("gripper", "panda"))
        self._chunk: dict[str, int] = {}
        self.object_names: list[str] = []
        self._offsets: dict[str, np.ndarray] = {}
        self._pos_offsets: np.ndarray | None = None
        missing = missing_chunks(self.path, self.counts, self.optional)
        o = self.counts["objects"]
        root: Any = zarr.open_group(str(self.path), mode="r")
        if missing:
            raise self._damage(missing, root)
        arrays = {s.name: root[s.name] for s in _specs(self.num_points, self.optional)}
        self._chunk = {k: int(a.chunks[0]) for k, a in arrays.items()}
        self._a: dict[str, Any] = arrays
        # Per-object index arrays are tiny (O entries): keep them.
        self.grasp_offsets = np.asarray(self._read("objects/grasp_offsets", 0, o + 1))
        self.view_offsets = np.asarray(self._read("objects/view_offsets", 0, o + 1))
        self.example_offsets = np.asarray(self._read("objects/example_offsets", 0, o + 1))
        self._offsets = {
            "grasps": self.grasp_offsets,
            "views": self.view_offsets,
            "examples": self.example_offsets,
        }
        self.object_names = [str(x) for x in self._read("objects/name", 0, o)]
        # Table planes are 16 bytes per view (4.6 MB at paper scale): kept, like the offsets.
        self._planes = (
            np.asarray(self._read("views/plane", 0, self.counts["views"]), np.float32)
            if "views/plane" in self.optional
            else None
        )
        self.object_split = np.asarray(self._read("objects/split", 0, o))
        if in_memory:
            for s in _specs(self.num_points, self.optional):
                self._a[s.name] = self._read(s.name, 0, _rows(s.name, self.counts))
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
                self._index[name] = np.asarray(self._read(name, 0, _rows(name, self.counts)))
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
        self._valid = _LRU(cache_blocks)
        self._surfaces: dict[tuple[int, int], np.ndarray] = {}

    def __len__(self) -> int:
        return int(self._cum[-1])

    def __repr__(self) -> str:
        return f"CongStore({str(self.path)!r}, split={self.split!r}: {len(self)} examples on {len(self.objects)} objects)"

    def _damage(self, problems: list[ChunkProblem], root: Any = None) -> StoreCorruptError:
        """The error for broken chunks, naming the objects they hold where that is known."""
        if root is not None:  # at open: read what can be read of the offsets and names
            o = self.counts["objects"]
            try:
                self._offsets = {
                    g: np.asarray(root[f"objects/{g[:-1]}_offsets"][: o + 1])
                    for g in ("grasps", "views", "examples")
                }
                self.object_names = [str(x) for x in root["objects/name"][:o]]
            except Exception:  # among the broken chunks
                pass
            self._a = self._a if hasattr(self, "_a") else {}
            if "examples/grasp_offsets" not in self._a:
                try:
                    self._a["examples/grasp_offsets"] = root["examples/grasp_offsets"]
                except Exception:
                    pass
        objs: set[int] | None = set()
        for p in problems:
            assert objs is not None
            if not self._offsets and not p.array.startswith("objects/"):
                objs = None
                break
            offsets = self._offsets or {"grasps": np.zeros(self.counts["objects"] + 1)}
            pos = self._pos_offsets
            if p.array == "examples/grasps" and pos is None and self._offsets:
                try:
                    pos = np.asarray(
                        self._a["examples/grasp_offsets"][: self.counts["examples"] + 1]
                    )
                    self._pos_offsets = pos
                except Exception:  # its own chunks may be broken too
                    pos = None
            ks = objects_of_rows(p.array, p.rows[0], p.rows[1], offsets, pos)
            if ks is None:
                objs = None
                break
            objs |= {int(k) for k in ks}
        return chunk_problem_error(
            self.path, problems, None if objs is None else sorted(objs), self.object_names
        )

    def _read(self, name: str, a: int, b: int | None = None, rows: Any = None) -> Any:
        """Rows ``a:b`` (or row ``a`` when ``b`` is None, or the listed ``rows``) of array
        ``name``; a chunk that fails to decode raises :class:`StoreCorruptError`."""
        arr = self._a[name]
        try:
            if rows is not None:
                return arr.oindex[rows]
            return arr[a] if b is None else arr[a:b]
        except Exception as err:  # the codecs raise ValueError, RuntimeError, ...
            ch = self._chunk.get(name, 1)
            lo = int(np.min(rows)) if rows is not None else a
            hi = (int(np.max(rows)) if rows is not None else (a if b is None else b - 1)) + 1
            c0, c1 = lo // ch, max(hi - 1, lo) // ch
            problems = []
            for c in range(c0, c1 + 1):  # which of the chunks read is broken
                try:
                    arr[c * ch : (c + 1) * ch]
                except Exception as e:
                    detail = f"{type(e).__name__}: {e}"
                    problems.append(
                        ChunkProblem(name, c, (c * ch, (c + 1) * ch), "corrupt", detail)
                    )
            if not problems:  # not a chunk: report the error as it came
                raise
            raise self._damage(problems) from err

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
            b, lambda: np.asarray(self._read(name, b * self._block, (b + 1) * self._block))
        )
        return block[row - b * self._block]

    def object_grasps(self, obj: int) -> dict[str, np.ndarray]:
        """All grasps of object row ``obj``, object frame: ``pose`` (G, 4, 4), ``success``,
        ``outcome``, ``source`` (G,)."""

        def load() -> dict[str, np.ndarray]:
            a, b = int(self.grasp_offsets[obj]), int(self.grasp_offsets[obj + 1])
            return {
                k: np.asarray(self._read(f"grasps/{k}", a, b))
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

        parts_json = str(self._read("objects/parts", obj))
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
        return objects.load(int(self._read("objects/index", obj)))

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
                np.asarray(self._read("views/points", v)),
                np.asarray(self._read("views/T_cam_obj", v)),
            ),
        )

    def object_points(self, obj: int, n: int = 1024) -> np.ndarray:
        """(n, 3) float32 points of object row ``obj``'s whole surface as the store saw it, in
        the object frame: the union of all its views (each taken back through its
        ``T_cam_obj``), ``n`` of them drawn without replacement by a generator seeded with the
        row (the same points on every call). The unseen side of one view is seen by others,
        so a gripper that holds none of these points misses the object on every side that
        any view saw (the CVAE's ``model.collision_weight`` penalty).

        Raises:
            ValueError: ``n`` is not an integer >= 1, or the object has no view points.
        """
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise ValueError(f"n: expected an integer >= 1, got {n!r}")
        key = (int(obj), int(n))
        if key not in self._surfaces:
            parts = []
            for v in range(int(self.view_offsets[obj]), int(self.view_offsets[obj + 1])):
                points, T = self.view(v)
                inv = np.linalg.inv(T.astype(np.float64))
                parts.append(points.astype(np.float64) @ inv[:3, :3].T + inv[:3, 3])
            if not parts:
                raise ValueError(f"object row {obj} of {self.path} has no view points")
            union = np.concatenate(parts)
            pick = np.random.default_rng(int(obj)).choice(len(union), n, replace=len(union) < n)
            self._surfaces[key] = union[pick].astype(np.float32)
        return self._surfaces[key]

    def view_plane(self, v: int) -> np.ndarray | None:
        """(4,) float32 table plane ``[a, b, c, d]`` of view row ``v``, camera frame, unit
        normal up (:mod:`cgs.data.tabletop`); None for a free view and for every view of a
        store without tabletop views (no ``views/plane`` array: stores made before it)."""
        if self._planes is None:
            return None
        plane = self._planes[v]
        return plane if bool(np.isfinite(plane).all()) else None

    def example_on_tabletop(self) -> np.ndarray:
        """(len(self),) bool: example ``i`` of the split is on a tabletop view (its view has a
        table plane); all False for a store without tabletop views."""
        if self._planes is None:
            return np.zeros(len(self), bool)
        table: np.ndarray = np.asarray(np.isfinite(self._planes).all(axis=1), bool)
        rows = np.concatenate(
            [
                np.arange(a, b)
                for a, b in zip(self._starts, self._starts + np.diff(self._cum), strict=True)
            ]
            or [np.zeros(0, np.int64)]
        )
        if "examples/view" in self._index:
            views = self._index["examples/view"]
        else:
            views = np.asarray(self._read("examples/view", 0, self.counts["examples"]))
        return np.asarray(table[views[rows]], bool)

    def view_valid(self, v: int) -> np.ndarray | None:
        """(G,) bool over the grasps of view row ``v``'s object (:meth:`object_grasps` order):
        False where the open gripper reaches below the view's table plane, so the grasp is no
        positive of that view (a success label there is served as 0); None for a free view."""
        plane = self.view_plane(v)
        if plane is None:
            return None

        def load() -> np.ndarray:
            from cgs.data.tabletop import crosses_plane

            obj = int(np.searchsorted(self.view_offsets, v, side="right") - 1)
            _, T = self.view(v)
            poses = T.astype(np.float64) @ self.object_grasps(obj)["pose"].astype(np.float64)
            return ~crosses_plane(poses, plane, self.gripper)

        out: np.ndarray = self._valid.get(v, load)
        return out

    def __getitem__(self, i: int) -> dict[str, Any]:
        e, obj = self.global_index(int(i))
        v = int(self._scalar("examples/view", e))
        a, b = (
            int(self._scalar("examples/grasp_offsets", e)),
            int(self._scalar("examples/grasp_offsets", e + 1)),
        )
        local = np.asarray(self._read("examples/grasps", a, b), np.int64)
        mask = np.unpackbits(
            np.asarray(self._read("examples/mask", e)), count=self.num_points, bitorder="little"
        ).astype(bool)
        points, T = self.view(v)
        if obj in self._obj_grasps.d or self.in_memory:
            poses = self.object_grasps(obj)["pose"][local]
        else:  # one read of just these rows (the chunks holding them), not the whole object
            rows = int(self.grasp_offsets[obj]) + local
            poses = (
                np.asarray(self._read("grasps/pose", 0, rows=rows))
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
