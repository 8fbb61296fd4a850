"""Check a whole CONG store, and repair one in place: ``python -m cgs.data.verify PATH``.

Every chunk a store must hold is known from its committed counts and chunk lengths, and every
chunk carries a CRC-32C checksum (format version 2), so :func:`verify_store` finds missing,
empty, truncated and garbled chunks by listing each array's folder and decoding every chunk
(with a progress bar), then checks that the offsets agree with the counts. The report names the
arrays, the chunks and the objects whose data they hold; the command exits 1 when the store is
damaged, 2 when the path is not a readable CONG store.

:func:`repair_store` is what ``python -m cgs.generate`` runs on a damaged store: it regenerates
exactly the objects the broken chunks hold (each object's data are deterministic given the
config and its index) and writes them back into their rows.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from collections import defaultdict
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import zarr
from tqdm.auto import tqdm

from cgs.data.record import ObjectRecord
from cgs.data.store import (
    OPTIONAL_ARRAYS,
    REPAIR_PENDING,
    ChunkProblem,
    CongStoreWriter,
    StoreCorruptError,
    StoreFormatError,
    _rows,
    array_names,
    missing_chunks,
    objects_of_rows,
    optional_arrays,
    read_store_attrs,
)

__all__ = [
    "VerifyReport",
    "main",
    "merge_problems",
    "pending_repair",
    "repair_store",
    "scan_chunks",
    "verify_store",
]

_OBJECT_OFFSETS = {
    "grasps": "objects/grasp_offsets",
    "views": "objects/view_offsets",
    "examples": "objects/example_offsets",
}


@dataclass
class VerifyReport:
    """What :func:`verify_store` found.

    Attributes:
        path: the store.
        counts: its committed row counts.
        complete: whether its generation finished.
        problems: broken chunks.
        inconsistencies: offsets or indices that disagree with the counts (one line each).
        objects: object rows the broken chunks hold (None: not known, their offsets are broken).
        names: object names by row (those readable).
        chunks_checked: chunks decoded.
    """

    path: Path
    counts: dict[str, int]
    complete: bool
    problems: list[ChunkProblem] = field(default_factory=list)
    inconsistencies: list[str] = field(default_factory=list)
    objects: list[int] | None = None
    names: list[str] = field(default_factory=list)
    chunks_checked: int = 0

    @property
    def ok(self) -> bool:
        """No broken chunk and no inconsistency."""
        return not self.problems and not self.inconsistencies

    def format(self) -> str:
        """A human-readable report."""
        c = self.counts
        head = (
            f"CONG store {self.path}: {c['objects']} objects, {c['views']} views, "
            f"{c['examples']} examples, {c['grasps']} grasps; {self.chunks_checked} chunks checked"
            + ("" if self.complete else " (generation not finished)")
        )
        if self.ok:
            return head + "\nOK: every chunk is present and passes its checksum"
        lines = [head, f"DAMAGED: {len(self.problems)} broken chunks"]
        for p in self.problems[:20]:
            lines.append(
                f"  {p.array} chunk {p.chunk} (rows {p.rows[0]}..{p.rows[1] - 1}): {p.kind}"
                + (f": {p.detail[:120]}" if p.detail else "")
            )
        if len(self.problems) > 20:
            lines.append(f"  ... and {len(self.problems) - 20} more")
        lines += [f"  inconsistent: {s}" for s in self.inconsistencies]
        if self.objects is None:
            lines.append("  affected objects: unknown (their offsets are unreadable)")
        elif self.problems:
            shown = [
                f"{k} ({self.names[k]})" if k < len(self.names) else str(k)
                for k in self.objects[:20]
            ]
            lines.append(f"  affected objects ({len(self.objects)}): {', '.join(shown)}")
        lines.append(
            "Fix: run the `python -m cgs.generate` command that made the store again (its "
            "root attribute 'command'); it regenerates exactly the affected objects"
        )
        return "\n".join(lines)


def scan_chunks(
    path: str | Path,
    counts: dict[str, int],
    progress: bool = True,
    arrays: Sequence[str] | None = None,
    block: int = 64,
) -> tuple[list[ChunkProblem], int]:
    """Find every missing, empty, truncated or garbled chunk of a store.

    Args:
        path: the store.
        counts: its committed row counts.
        progress: show a progress bar over the chunks.
        arrays: only these arrays (default: all).
        block: chunks decoded per read (a failing block is retried chunk by chunk).

    Returns:
        (problems, chunks decoded).
    """
    path = Path(path)
    optional = optional_arrays(read_store_attrs(path))
    names = list(arrays) if arrays is not None else array_names(optional)
    problems = [p for p in missing_chunks(path, counts, optional) if p.array in names]
    skip = {(p.array, p.chunk) for p in problems}
    if any(p.chunk < 0 for p in problems):  # an array without metadata cannot be opened
        names = [n for n in names if (n, -1) not in skip]
    root: Any = zarr.open_group(str(path), mode="r")
    plan = []
    for name in names:
        arr = root[name]
        ch, rows = int(arr.chunks[0]), _rows(name, counts)
        plan.append((name, arr, ch, rows, -(-rows // ch)))
    checked = 0
    bar = tqdm(total=sum(p[4] for p in plan), desc="verify", unit="chunk", disable=not progress)
    for name, arr, ch, rows, n in plan:
        for c0 in range(0, n, block):
            c1 = min(c0 + block, n)
            todo = [c for c in range(c0, c1) if (name, c) not in skip]
            try:
                if len(todo) == c1 - c0:
                    arr[c0 * ch : min(c1 * ch, rows)]
                else:
                    raise ValueError("block holds a missing chunk")
            except Exception:
                for c in todo:
                    try:
                        arr[c * ch : min((c + 1) * ch, rows)]
                    except Exception as err:  # the codecs raise ValueError, RuntimeError, ...
                        span = (c * ch, min((c + 1) * ch, rows))
                        detail = f"{type(err).__name__}: {err}"
                        problems.append(ChunkProblem(name, c, span, "corrupt", detail))
            checked += len(todo)
            bar.update(c1 - c0)
    bar.close()
    order = {n: i for i, n in enumerate(array_names(OPTIONAL_ARRAYS))}
    problems.sort(key=lambda p: (order.get(p.array, 99), p.chunk))
    return problems, checked


def _read_holes(arr: Any, n: int, broken: set[int]) -> tuple[np.ndarray, np.ndarray]:
    """The first ``n`` entries of a 1-D integer array and a mask of the readable ones (entries
    in ``broken`` chunks, or in chunks that fail to decode, are not)."""
    ch = int(arr.chunks[0])
    vals = np.zeros(n, np.int64)
    ok = np.ones(n, bool)
    for c in range(-(-n // ch)):
        a, b = c * ch, min((c + 1) * ch, n)
        if c in broken:
            ok[a:b] = False
            continue
        try:
            vals[a:b] = np.asarray(arr[a:b])
        except Exception:  # broken since the scan
            ok[a:b] = False
    return vals, ok


def _affected(
    problems: list[ChunkProblem],
    offsets: dict[str, np.ndarray],
    positive_offsets: np.ndarray | None,
    num_objects: int,
) -> list[int] | None:
    out: set[int] = set()
    for p in problems:
        offs = offsets if offsets else {"grasps": np.zeros(num_objects + 1, np.int64)}
        if not offsets and not p.array.startswith("objects/"):
            return None
        ks = objects_of_rows(p.array, p.rows[0], p.rows[1], offs, positive_offsets)
        if ks is None:
            return None
        out |= {int(k) for k in ks}
    return sorted(out)


def verify_store(path: str | Path, progress: bool = True) -> VerifyReport:
    """Decode every chunk of a store and check its offsets; see the module docstring.

    Raises:
        StoreFormatError: ``path`` is not a CONG store of this format version.
    """
    path = Path(path)
    attrs = read_store_attrs(path)
    counts = {k: int(v) for k, v in attrs["counts"].items()}
    problems, checked = scan_chunks(path, counts, progress)
    problems = merge_problems(problems, pending_repair(attrs))
    rep = VerifyReport(path, counts, bool(attrs.get("complete")), problems, chunks_checked=checked)
    if any(p.chunk < 0 for p in problems):
        rep.objects = None
        return rep
    root: Any = zarr.open_group(str(path), mode="r")
    broken: dict[str, set[int]] = defaultdict(set)
    for p in problems:
        broken[p.array].add(p.chunk)
    o = counts["objects"]
    offsets: dict[str, np.ndarray] = {}
    for group, name in _OBJECT_OFFSETS.items():
        vals, ok = _read_holes(root[name], o + 1, broken[name])
        if ok.all():
            offsets[group] = vals
            if vals[0] != 0 or vals[-1] != counts[group] or (np.diff(vals) < 0).any():
                rep.inconsistencies.append(
                    f"{name}: expected 0 .. {counts[group]} non-decreasing, got "
                    f"{int(vals[0])} .. {int(vals[-1])}"
                )
    pos, pos_ok = _read_holes(root["examples/grasp_offsets"], counts["examples"] + 1, set())
    positive_offsets = pos if pos_ok.all() else None
    if positive_offsets is not None and (
        pos[-1] != counts["positives"] or (np.diff(pos) < 0).any()
    ):
        rep.inconsistencies.append(
            f"examples/grasp_offsets: expected 0 .. {counts['positives']} non-decreasing, got "
            f"{int(pos[0])} .. {int(pos[-1])}"
        )
    if not broken["objects/name"]:
        rep.names = [str(x) for x in root["objects/name"][:o]]
    rep.objects = _affected(problems, offsets if len(offsets) == 3 else {}, positive_offsets, o)
    return rep


_LENGTHS: dict[str, Callable[[ObjectRecord], int]] = {
    "grasps": lambda r: len(r.grasp_pose),
    "views": lambda r: len(r.view_points),
    "examples": lambda r: r.num_examples,
}


def repair_store(
    writer: CongStoreWriter,
    problems: list[ChunkProblem],
    record_of: Callable[[int], ObjectRecord],
    split_of: Callable[[str], str],
) -> list[int]:
    """Regenerate exactly the objects the broken chunks hold and write them back in place.

    Offsets held by broken chunks are rebuilt from the regenerated objects' lengths, counted
    back from the committed totals (the commit's counts are the truth).

    Args:
        writer: the store, open for writing.
        problems: from :func:`scan_chunks` (and :func:`pending_repair`).
        record_of: regenerates the record of an object row.
        split_of: the split of an object name.

    Returns:
        The object rows rewritten.

    Raises:
        StoreCorruptError: an array's metadata is gone (the store cannot be repaired in place),
            or a regenerated object's lengths differ from the stored ones (nothing is changed).
    """
    _refuse_lost_metadata(writer.path, problems)
    root: Any = writer.root
    counts = writer.counts
    broken: dict[str, set[int]] = defaultdict(set)
    for p in problems:
        broken[p.array].add(p.chunk)
    records: dict[int, ObjectRecord] = {}

    def rec(k: int) -> ObjectRecord:
        if k not in records:
            records[k] = record_of(k)
        return records[k]

    only_count = {"grasps": np.zeros(counts["objects"] + 1, np.int64)}
    affected = _rows_of([p for p in problems if p.array.startswith("objects/")], only_count)
    offsets = _rebuild_object_offsets(root, counts, broken, rec)
    data = [p for p in problems if p.array.split("/")[0] in ("grasps", "views", "examples")]
    affected |= _rows_of([p for p in data if p.array != "examples/grasps"], offsets)
    pos, holders = _rebuild_positive_offsets(root, counts, broken, offsets["examples"], rec)
    affected |= holders
    affected |= _rows_of([p for p in data if p.array == "examples/grasps"], offsets, pos)
    plan = [(k, rec(k), _starts(writer.path, k, rec(k), offsets, pos)) for k in sorted(affected)]
    # Recorded first: a repair cut short is redone from the same problems by the next run, and
    # the reader refuses the store until then (rewritten chunks may hold zeros meanwhile).
    root.attrs.update({REPAIR_PENDING: [dataclasses.asdict(p) for p in problems]})
    for p in problems:  # dropped first: a partial write must not read a broken chunk back
        ndim = len(root[p.array].shape)
        chunk = ".".join(["c", str(p.chunk), *["0"] * (ndim - 1)])
        (writer.path / p.array / chunk).unlink(missing_ok=True)
    for k, r, starts in plan:
        writer.rewrite(k, r, split_of(r.name), starts)
    root.attrs.update({REPAIR_PENDING: []})
    return sorted(affected)


def _refuse_lost_metadata(path: Path, problems: list[ChunkProblem]) -> None:
    bad = sorted({p.array for p in problems if p.chunk < 0})
    if bad:
        raise StoreCorruptError(
            f"{path}: CONG store has lost the metadata of arrays {bad}; it cannot be repaired "
            "in place: generate it again with overwrite=true",
            path,
            problems,
            None,
        )


def _rows_of(
    problems: list[ChunkProblem],
    offsets: dict[str, np.ndarray],
    positive_offsets: np.ndarray | None = None,
) -> set[int]:
    """Object rows whose data the broken chunks hold (the offsets needed are known)."""
    out: set[int] = set()
    for p in problems:
        ks = objects_of_rows(p.array, p.rows[0], p.rows[1], offsets, positive_offsets)
        assert ks is not None  # the caller passes the offsets each array needs
        out |= {int(k) for k in ks}
    return out


def _rebuild_object_offsets(
    root: Any,
    counts: dict[str, int],
    broken: dict[str, set[int]],
    rec: Callable[[int], ObjectRecord],
) -> dict[str, np.ndarray]:
    """``objects/*_offsets`` with the entries of broken chunks rebuilt from the lengths of the
    regenerated objects, counted back from the committed total."""
    o = counts["objects"]
    out = {}
    for group, name in _OBJECT_OFFSETS.items():
        vals, ok = _read_holes(root[name], o + 1, broken[name])
        vals[o], ok[o] = counts[group], True
        for j in range(o - 1, -1, -1):  # entry j is the start of object j, held by the chunk
            if not ok[j]:
                vals[j] = vals[j + 1] - _LENGTHS[group](rec(j))
        out[group] = vals
    return out


def _rebuild_positive_offsets(
    root: Any,
    counts: dict[str, int],
    broken: dict[str, set[int]],
    example_offsets: np.ndarray,
    rec: Callable[[int], ObjectRecord],
) -> tuple[np.ndarray, set[int]]:
    """``examples/grasp_offsets`` rebuilt the same way, and the objects whose entries it held."""
    e = counts["examples"]
    pos, ok = _read_holes(root["examples/grasp_offsets"], e + 1, broken["examples/grasp_offsets"])
    pos[e], ok[e] = counts["positives"], True
    holders: set[int] = set()
    for x in np.flatnonzero(~ok)[::-1]:
        k = int(np.searchsorted(example_offsets, x, side="right")) - 1
        local = int(x - example_offsets[k])
        lists = rec(k).ex_grasp_offsets
        pos[x] = pos[x + 1] - int(lists[local + 1] - lists[local])
        holders.add(k)
    return pos, holders


def _starts(
    path: Path, k: int, r: ObjectRecord, offsets: dict[str, np.ndarray], pos: np.ndarray
) -> dict[str, int]:
    """First rows of object ``k`` in each group; its regenerated lengths must fit its rows."""
    starts = {g: int(offsets[g][k]) for g in offsets}
    starts["positives"] = int(pos[starts["examples"]])
    stored = {g: int(offsets[g][k + 1] - offsets[g][k]) for g in offsets}
    made = {g: _LENGTHS[g](r) for g in _LENGTHS}
    p_made = int(r.ex_grasp_offsets[-1]) if r.num_examples else 0
    p_stored = int(pos[starts["examples"] + stored["examples"]] - starts["positives"])
    if made != stored or p_made != p_stored:
        raise StoreCorruptError(
            f"{path}: object row {k} ({r.name}) regenerated with other lengths ({made}, "
            f"{p_made} positives) than stored ({stored}, {p_stored}): the store was not made by "
            "this code and config; generate it again with overwrite=true (nothing was changed)",
            path,
            [],
            [k],
        )
    return starts


def pending_repair(attrs: dict[str, Any]) -> list[ChunkProblem]:
    """The problems of a repair that was cut short (from the root attribute)."""
    return [
        ChunkProblem(
            d["array"],
            int(d["chunk"]),
            (int(d["rows"][0]), int(d["rows"][1])),
            d["kind"],
            d.get("detail", ""),
        )
        for d in attrs.get(REPAIR_PENDING) or []
    ]


def merge_problems(*lists: list[ChunkProblem]) -> list[ChunkProblem]:
    """Problems of several scans, one per chunk, in layout order."""
    seen: dict[tuple[str, int], ChunkProblem] = {}
    for problems in lists:
        for p in problems:
            seen.setdefault((p.array, p.chunk), p)
    order = {n: i for i, n in enumerate(array_names(OPTIONAL_ARRAYS))}
    return sorted(seen.values(), key=lambda p: (order.get(p.array, 99), p.chunk))


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m cgs.data.verify PATH [--no-progress]``: 0 intact, 1 damaged, 2 not a store."""
    ap = argparse.ArgumentParser(
        prog="python -m cgs.data.verify",
        description="Check every chunk of a CONG store (presence, CRC-32C checksum, offsets).",
    )
    ap.add_argument("path", help="the store folder")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)
    try:
        rep = verify_store(args.path, progress=not args.no_progress)
    except StoreFormatError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(rep.format())
    return 0 if rep.ok else 1


if __name__ == "__main__":
    sys.exit(main())
