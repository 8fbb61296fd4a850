"""Writing a CONG store: safe output folders and :class:`CongStoreWriter`.

A store is written only into a new or empty folder, a store of its own config (resumed) or a
folder of shards made by array jobs; removing one removes only the entries a store is made of.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import zarr
from zarr.codecs import BloscCodec, Crc32cCodec

from cgs.data.config import StoreConfig
from cgs.data.record import ObjectRecord
from cgs.data.store.layout import (
    _CHUNK_KEYS,
    _GROUPS,
    _PARTIAL_FILE,
    FORMAT_NAME,
    FORMAT_VERSION,
    OPTIONAL_ARRAYS,
    SPLIT_CODES,
    STORE_ENTRIES,
    _rows,
    _specs,
    array_names,
    describe_folder,
    is_store,
    optional_arrays,
    read_store_attrs,
)

__all__ = [
    "SHARDS_MARKER",
    "CongStoreWriter",
    "prepare_out_folder",
    "remove_partial_files",
    "remove_store",
]


def remove_store(path: str | Path) -> None:
    """Delete a CONG store, and nothing else.

    Only the entries a store is made of (:data:`STORE_ENTRIES`) are removed, then the folder
    if it is empty. Refused for the working folder or any folder above it.

    Raises:
        ValueError: ``path`` is not a CONG store, is the working folder or one of its parents,
            or holds files a store does not (they are listed; nothing is removed).
    """
    p = Path(path).resolve()
    cwd = Path.cwd().resolve()
    if p == cwd or p in cwd.parents:
        raise ValueError(
            f"out: refusing to remove {p}: it is the working folder or a folder above it"
        )
    if not is_store(p):
        raise ValueError(
            f"out: refusing to remove {p}: it is not a CONG store ({describe_folder(p)})"
        )
    foreign = sorted(e.name for e in p.iterdir() if e.name not in STORE_ENTRIES)
    if foreign:
        raise ValueError(
            f"out: refusing to remove the CONG store {p}: it also holds {foreign[:8]}, which a "
            "store does not; move them away first"
        )
    for name in STORE_ENTRIES:
        e = p / name
        if e.is_dir() and not e.is_symlink():
            shutil.rmtree(e)
        elif e.exists() or e.is_symlink():
            e.unlink()
    p.rmdir()


SHARDS_MARKER = "shards/FORMAT"
"""Written beside the shards by every run (array jobs, ``merge=false``, make nothing else): it
marks a folder of shards as ours."""


def _is_own_folder(p: Path) -> bool:
    """A store, or a folder of shards made by array jobs of ``python -m cgs.generate``."""
    if is_store(p):
        return True
    entries = list(p.iterdir())
    if not {e.name for e in entries} <= set(STORE_ENTRIES):
        return False
    if all(e.is_dir() and not any(e.iterdir()) for e in entries):
        return True  # another array job has just made its empty folders: nothing to lose
    if not (p / SHARDS_MARKER).is_file():
        return False
    try:
        return json.loads((p / SHARDS_MARKER).read_text()).get("format") == FORMAT_NAME
    except (OSError, ValueError, AttributeError):
        return False


def prepare_out_folder(path: str | Path, overwrite: bool = False) -> Path:
    """Make sure ``path`` is safe to write a store into, before any work starts.

    Accepted: a folder that does not exist yet (it is created), an empty folder, a CONG store
    (resumed) or a folder of shards made by array jobs. ``overwrite`` removes only a CONG store
    (:func:`remove_store`), never another folder.

    Raises:
        ValueError: ``path`` is a file, a folder holding anything else (what was found is
            listed), not writable, or ``overwrite`` was asked for a folder that is not a store.
    """
    p = Path(path).resolve()  # messages name the real folder, not "x/.."
    if p.exists() and not p.is_dir():
        raise ValueError(f"out: expected a folder for the CONG store, got a file: {p}")
    if p.is_dir() and any(p.iterdir()):
        found = sorted(e.name for e in p.iterdir())
        if overwrite:
            if not is_store(p) and not _is_own_folder(p):
                raise ValueError(
                    f"out: overwrite=true removes only a CONG store, but {p} is not one: it holds "
                    f"{found[:8]}{' ...' if len(found) > 8 else ''} (no zarr.json with format "
                    f"{FORMAT_NAME!r}); nothing was removed"
                )
            if is_store(p):
                remove_store(p)
            else:
                _remove_shards_folder(p)
        elif not _is_own_folder(p):
            raise ValueError(
                f"out: expected an empty folder or a CONG store made by `python -m cgs.generate`, "
                f"got {p}: {describe_folder(p)}; choose another out= or empty the folder"
            )
    try:
        p.mkdir(parents=True, exist_ok=True)
        probe = p / f".write-test.{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as e:
        raise ValueError(f"out: cannot write the CONG store to {p}: {e.strerror or e}") from None
    return p


def _remove_shards_folder(p: Path) -> None:
    """Remove a folder of array-job shards (only entries a store folder holds)."""
    resolved, cwd = p.resolve(), Path.cwd().resolve()
    if resolved == cwd or resolved in cwd.parents:
        raise ValueError(
            f"out: refusing to remove {resolved}: it is the working folder or a folder above it"
        )
    for name in STORE_ENTRIES:
        e = p / name
        if e.is_dir() and not e.is_symlink():
            shutil.rmtree(e)
        elif e.exists() or e.is_symlink():
            e.unlink()
    p.rmdir()


def remove_partial_files(path: Path) -> None:
    """Delete the temporary files of writes a kill cut short, in the store's own folders only."""
    names = array_names(OPTIONAL_ARRAYS)
    folders = [path] + [path / n for n in names] + [path / g for g in _GROUPS]
    for folder in folders:
        if folder.is_dir():
            for entry in folder.iterdir():
                if entry.is_file() and _PARTIAL_FILE.search(entry.name):
                    entry.unlink(missing_ok=True)


class CongStoreWriter:
    """Append :class:`ObjectRecord` s to a CONG store, resumably.

    Args:
        path: store folder.
        num_points: points per cloud.
        store_cfg: chunking and compression.
        attrs: root attributes to record (config, config hash, code version, command, ...).
        overwrite: delete an existing store first; otherwise an existing store is resumed if its
            ``config_hash`` attribute matches ``attrs["config_hash"]``.
        optional: the optional arrays (:data:`OPTIONAL_ARRAYS`) a new store holds, e.g.
            ``("views/plane",)`` for a store with tabletop views; a resumed store keeps its own.
    """

    def __init__(
        self,
        path: str | Path,
        num_points: int,
        store_cfg: StoreConfig,
        attrs: dict[str, Any],
        overwrite: bool = False,
        optional: tuple[str, ...] = (),
    ) -> None:
        self.path = Path(path)
        self.optional = optional_arrays({"optional_arrays": list(optional)})
        self.num_points = num_points
        self.cfg = store_cfg
        if overwrite and self.path.exists():
            prepare_out_folder(self.path, overwrite=True)
        if (self.path / "zarr.json").exists():
            old = read_store_attrs(self.path)
            if old.get("config_hash") != attrs.get("config_hash"):
                raise ValueError(
                    f"{self.path}: existing store was generated with another config "
                    f"(hash {old.get('config_hash')}, now {attrs.get('config_hash')}); pass overwrite=true "
                    "or another out= path"
                )
            self.root = zarr.open_group(str(self.path), mode="a")
            self.optional = optional_arrays(old)
            self.counts: dict[str, int] = dict(old["counts"])
            self.next_object = int(old["next_object"])
            if self.counts["objects"] == 0:  # nothing committed: arrays may be half made
                self._create_arrays()
            self._truncate()
        else:
            self.path.mkdir(parents=True, exist_ok=True)
            self.counts = {"objects": 0, "grasps": 0, "views": 0, "examples": 0, "positives": 0}
            self.next_object = 0
            base = dict(attrs)
            base.update(
                format=FORMAT_NAME,
                format_version=FORMAT_VERSION,
                num_points=num_points,
                complete=False,
            )
            base.update(counts=self.counts, next_object=0)
            if self.optional:  # absent otherwise: stores without them keep their attributes
                base.update(optional_arrays=list(self.optional))
            # The marker first, in one write: a kill from here on leaves a store of ours, which
            # the next run resumes (its arrays are made again while nothing is committed).
            # "a", not "w": "w" would wipe shards already made by array jobs in this folder.
            self.root = zarr.open_group(str(self.path), mode="a", attributes=base)
            self._create_arrays()
        remove_partial_files(self.path)

    def _create_arrays(self) -> None:
        """Create every array empty (replacing any there: only while nothing is committed)."""
        comp = BloscCodec(cname="zstd", clevel=self.cfg.clevel, shuffle="shuffle")
        for s in _specs(self.num_points, self.optional):
            self.root.create_array(
                s.name,
                shape=(_rows(s.name, self.counts), *s.row_shape),
                chunks=(getattr(self.cfg, s.chunk_rows), *s.row_shape),
                dtype=str if s.dtype == "str" else s.dtype,
                compressors=[Crc32cCodec()] if s.dtype == "str" else [comp, Crc32cCodec()],
                fill_value="" if s.dtype == "str" else 0,
                chunk_key_encoding=_CHUNK_KEYS,
                config={"write_empty_chunks": True},
                overwrite=True,
            )
        for s in _specs(
            self.num_points, self.optional
        ):  # the leading 0 of every offsets array, so even a
            if s.name.endswith("_offsets"):  # store of no object holds every chunk it must
                self._arr(s.name)[0] = 0

    def _arr(self, name: str) -> Any:
        # Every chunk is written, even all-zero ones: a missing chunk file is then damage.
        with zarr.config.set({"array.write_empty_chunks": True}):
            return self.root[name]

    def _truncate(self) -> None:
        for s in _specs(self.num_points, self.optional):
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

    @staticmethod
    def _planes(rec: ObjectRecord) -> np.ndarray:
        """(V, 4) float32 table planes of the record's views (NaN rows: free views)."""
        if rec.view_plane is None:
            return np.full((len(rec.view_points), 4), np.nan, np.float32)
        return rec.view_plane.astype(np.float32)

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
        if "views/plane" in self.optional:
            self._append("views/plane", self._planes(rec))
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

    def rewrite(self, row: int, rec: ObjectRecord, split: str, starts: dict[str, int]) -> None:
        """Write committed object row ``row`` again, in place (repairs a damaged store).

        Args:
            row: the object's row.
            rec: its regenerated record (deterministic: same lengths as the stored one).
            split: its split name.
            starts: first row of the object in ``"grasps"``, ``"views"``, ``"examples"`` and
                ``"positives"`` (``examples/grasps``).
        """
        rec.validate(self.num_points)
        g, v, e = len(rec.grasp_pose), len(rec.view_points), rec.num_examples
        G, V, E, P = (starts[k] for k in ("grasps", "views", "examples", "positives"))

        def put(name: str, at: int, values: Any) -> None:
            values = np.asarray(values)
            if len(values):
                self._arr(name)[at : at + len(values)] = values

        put("objects/name", row, np.array([rec.name]).astype(str))
        put("objects/source", row, np.array([rec.source]).astype(str))
        put("objects/parts", row, np.array([rec.parts_json]).astype(str))
        put("objects/index", row, np.array([rec.index], np.int32))
        put("objects/split", row, np.array([SPLIT_CODES[split]], np.int8))
        put("objects/bbox_diagonal", row, np.array([rec.bbox_diagonal], np.float32))
        put("objects/grasp_offsets", row, np.array([G, G + g], np.int64))
        put("objects/view_offsets", row, np.array([V, V + v], np.int64))
        put("objects/example_offsets", row, np.array([E, E + e], np.int64))
        put("grasps/pose", G, rec.grasp_pose.astype(np.float32))
        put("grasps/success", G, rec.grasp_success.astype(bool))
        put("grasps/outcome", G, rec.grasp_outcome.astype(np.int8))
        put("grasps/source", G, rec.grasp_source.astype(np.int8))
        put("views/points", V, rec.view_points.astype(np.float32))
        put("views/T_cam_obj", V, rec.view_T_cam_obj.astype(np.float32))
        put("views/object", V, np.full(v, row, np.int32))
        put("views/hits", V, rec.view_hits.astype(np.int32))
        if "views/plane" in self.optional:
            put("views/plane", V, self._planes(rec))
        put("examples/view", E, (rec.ex_view + V).astype(np.int32))
        put("examples/query", E, rec.ex_query.astype(np.int32))
        put("examples/radius", E, rec.ex_radius.astype(np.float32))
        put("examples/mask", E, rec.ex_mask.astype(np.uint8))
        put("examples/grasp_offsets", E, (rec.ex_grasp_offsets + P).astype(np.int64))
        put("examples/grasps", P, rec.ex_grasps.astype(np.int32))

    def skip_to(self, next_object: int) -> None:
        """Record that objects before ``next_object`` are done (skipped ones included)."""
        if next_object > self.next_object:
            self.root.attrs.update({"next_object": next_object})
            self.next_object = next_object

    def finish(self, extra_attrs: dict[str, Any]) -> None:
        """Mark the store complete and record the summary."""
        self.root.attrs.update({**extra_attrs, "complete": True})
