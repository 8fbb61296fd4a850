"""What the CONG store's writer and reader agree on (``docs/dataset_format.md``).

The format name and version, the arrays with their row shapes, dtypes and chunking, how many
rows each holds for the committed ``counts``, the root attributes, and the checks that find a
missing or broken chunk and name the objects it holds.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "OPTIONAL_ARRAYS",
    "REPAIR_PENDING",
    "SPLIT_CODES",
    "STORE_ENTRIES",
    "ChunkProblem",
    "StoreCorruptError",
    "StoreFormatError",
    "array_names",
    "chunk_problem_error",
    "describe_folder",
    "is_store",
    "missing_chunks",
    "objects_of_rows",
    "optional_arrays",
    "read_store_attrs",
]

FORMAT_NAME = "cgs-cong"
"""Value of the root attribute ``format``."""

FORMAT_VERSION = 2
"""Value of the root attribute ``format_version`` this code reads and writes (like LeRobot's
``CODEBASE_VERSION``). Bump it on any change of the layout and describe the change in
``docs/dataset_format.md``. Version 2 added the CRC-32C checksum of every chunk, flat chunk
keys (``c.<i>.0``) and writes every chunk, so missing ones can be told from empty ones."""

STORE_ENTRIES = (
    "zarr.json",
    "objects",
    "grasps",
    "views",
    "examples",
    "shards",
    "cache",
    "object_stats.jsonl",
    "stats.json",
    "grasps_per_area.png",
)
"""Everything ``python -m cgs.generate`` puts in a store folder; nothing else is ever removed."""

_GROUPS = ("objects", "grasps", "views", "examples")
_CHUNK_KEYS: Any = {"name": "default", "separator": "."}
_CHUNK_FILE = re.compile(r"^c(\.\d+)+$")
# Zarr's local store writes ``<stem>.<uuid4 hex>.partial`` and renames it; a kill leaves it.
_PARTIAL_FILE = re.compile(r"\.[0-9a-f]{32}\.partial$")

REPAIR_PENDING = "repair_pending"
"""Root attribute: the broken chunks of a repair in progress (empty or absent: none)."""

SPLIT_CODES = {"train": 0, "val": 1, "test": 2}
"""``objects/split`` codes."""

OPTIONAL_ARRAYS = ("views/plane",)
"""Arrays only some stores hold, named by their root attribute ``optional_arrays``:
``views/plane`` (the table plane of each view, stores with tabletop views). A store without
the attribute (every store made before it existed) holds none of them."""


class StoreFormatError(ValueError):
    """The path is not a CONG store this code can read; the message says what it is."""


@dataclass(frozen=True)
class ChunkProblem:
    """A chunk of a store array that is missing or fails to decode.

    Attributes:
        array: array name, e.g. ``"views/points"``.
        chunk: chunk index along the first axis.
        rows: (start, stop) rows of the array the chunk holds.
        kind: "missing" or "corrupt" (fails its checksum or does not decode).
        detail: the decoder's message for a corrupt chunk.
    """

    array: str
    chunk: int
    rows: tuple[int, int]
    kind: str
    detail: str = ""


class StoreCorruptError(StoreFormatError):
    """A chunk of a CONG store is missing, truncated or garbled.

    Attributes:
        store: the store folder.
        problems: the broken chunks found.
        objects: object rows whose data the broken chunks hold (None: unknown).
    """

    def __init__(
        self, message: str, store: Path, problems: list[ChunkProblem], objects: list[int] | None
    ) -> None:
        super().__init__(message)
        self.store = store
        self.problems = problems
        self.objects = objects


def chunk_problem_error(
    store: Path,
    problems: list[ChunkProblem],
    objects: list[int] | None,
    names: list[str] | None,
) -> StoreCorruptError:
    """A :class:`StoreCorruptError` whose message names the store, the arrays and the objects."""
    first = problems[0]
    what = (
        f"chunk {first.chunk} of array {first.array!r} (rows {first.rows[0]}..{first.rows[1] - 1})"
    )
    what += f" is {first.kind}" + (f" ({first.detail})" if first.detail else "")
    if len(problems) > 1:
        more = sorted({p.array for p in problems})
        what += f"; {len(problems)} broken chunks in all, in {more}"
    if objects is None:
        objs = "objects: unknown (their offsets are unreadable)"
    else:
        shown = [f"{k} ({names[k]})" if names and k < len(names) else str(k) for k in objects[:6]]
        objs = f"object rows {', '.join(shown)}" + (
            f" and {len(objects) - 6} more" if len(objects) > 6 else ""
        )
    return StoreCorruptError(
        f"{store}: CONG store is damaged: {what}; it holds data of {objs}. Run "
        f"`python -m cgs.data.verify {store}` for a full report; running the `python -m "
        "cgs.generate` command that made it again regenerates exactly those objects",
        store,
        problems,
        objects,
    )


@dataclass(frozen=True)
class _Spec:
    name: str
    row_shape: tuple[int, ...]
    dtype: str
    chunk_rows: str  # which StoreConfig field sets the chunk length


def optional_arrays(attrs: dict[str, Any]) -> tuple[str, ...]:
    """The optional arrays (:data:`OPTIONAL_ARRAYS`) a store with root attributes ``attrs``
    holds; an unknown name raises :class:`StoreFormatError`."""
    names = tuple(attrs.get("optional_arrays") or ())
    unknown = [n for n in names if n not in OPTIONAL_ARRAYS]
    if unknown:
        raise StoreFormatError(
            f"root attribute optional_arrays: expected names among {list(OPTIONAL_ARRAYS)}, got "
            f"{unknown} (a store written by a newer cgs: read it with the version named in "
            "'code_version')"
        )
    return names


def _specs(num_points: int, optional: tuple[str, ...] = ()) -> list[_Spec]:
    """The arrays of a store: those every store holds, then the ``optional`` ones it holds."""
    nb = num_points // 8
    extra = [_Spec("views/plane", (4,), "float32", "view_chunk")]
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
    ] + [s for s in extra if s.name in optional]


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


def array_names(optional: tuple[str, ...] = ()) -> list[str]:
    """Names of the arrays of a CONG store holding the ``optional`` arrays, in layout order."""
    return [s.name for s in _specs(8, optional)]


def _chunk_len(path: Path, name: str) -> int:
    """Chunk length along the first axis, from the array's metadata."""
    meta = json.loads((path / name / "zarr.json").read_text())
    return int(meta["chunk_grid"]["configuration"]["chunk_shape"][0])


def missing_chunks(
    path: str | Path, counts: dict[str, int], optional: tuple[str, ...] | None = None
) -> list[ChunkProblem]:
    """Chunks a store with these committed ``counts`` must hold but does not (one folder
    listing per array, names only: cheap enough to run on every open). An empty or cut chunk
    file fails its checksum when it is read.

    Args:
        path: the store.
        counts: its committed row counts.
        optional: the optional arrays it holds (default: those its root attributes name).

    Returns:
        One :class:`ChunkProblem` per missing chunk file (or missing array: chunk -1).
    """
    path = Path(path)
    if optional is None:
        optional = optional_arrays(read_store_attrs(path))
    out: list[ChunkProblem] = []
    for name in array_names(optional):
        rows = _rows(name, counts)
        try:
            ch = _chunk_len(path, name)
        except (OSError, ValueError, KeyError) as e:
            out.append(ChunkProblem(name, -1, (0, rows), "missing", f"array metadata: {e}"))
            continue
        with os.scandir(path / name) as it:  # names only: no stat per chunk file
            present = {int(e.name.split(".")[1]) for e in it if _CHUNK_FILE.match(e.name)}
        for c in range(-(-rows // ch)):
            if c not in present:
                out.append(ChunkProblem(name, c, (c * ch, min((c + 1) * ch, rows)), "missing"))
    return out


def _spans(offsets: np.ndarray, a: int, b: int) -> np.ndarray:
    """Rows ``k`` whose span ``offsets[k]:offsets[k + 1]`` meets rows ``a:b``."""
    if b <= a:
        return np.zeros(0, np.int64)
    lo = int(np.searchsorted(offsets, a, side="right")) - 1
    hi = int(np.searchsorted(offsets, b - 1, side="right")) - 1
    ks = np.arange(max(lo, 0), min(hi, len(offsets) - 2) + 1)
    return ks[offsets[ks + 1] > offsets[ks]]


def objects_of_rows(
    name: str,
    a: int,
    b: int,
    offsets: dict[str, np.ndarray],
    positive_offsets: np.ndarray | None = None,
) -> np.ndarray | None:
    """Object rows whose data lie in rows ``a:b`` of array ``name``.

    Args:
        name: array name.
        a: first row.
        b: one past the last row.
        offsets: ``"grasps"``, ``"views"``, ``"examples"``: the ``objects/*_offsets`` arrays.
        positive_offsets: ``examples/grasp_offsets`` (needed for ``examples/grasps`` only).

    Returns:
        Sorted object rows, or None when the needed offsets are not known.
    """
    group = name.split("/")[0]
    if group == "objects":
        if name.endswith("_offsets"):  # entry j ends object j - 1 and starts object j
            a, b = max(a - 1, 0), b
        n = len(offsets["grasps"]) - 1
        return np.arange(a, min(b, n), dtype=np.int64)
    if group in ("grasps", "views"):
        return _spans(offsets[group], a, b)
    if name == "examples/grasps":
        if positive_offsets is None:
            return None
        ex = _spans(positive_offsets, a, b)
        if len(ex) == 0:
            return ex
        return _spans(offsets["examples"], int(ex.min()), int(ex.max()) + 1)
    if name == "examples/grasp_offsets":
        a = max(a - 1, 0)
    e = offsets["examples"]
    return _spans(e, a, min(b, int(e[-1])))


def is_store(path: str | Path) -> bool:
    """Whether ``path`` holds a CONG store's marker (its root ``zarr.json`` names the format,
    any version)."""
    meta = Path(path) / "zarr.json"
    try:
        return json.loads(meta.read_text()).get("attributes", {}).get("format") == FORMAT_NAME
    except (OSError, ValueError, AttributeError):
        return False


def describe_folder(path: Path) -> str:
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
            f"{p}: expected a CONG store ({FORMAT_NAME} v{FORMAT_VERSION}), but {describe_folder(p)}"
        ) from None
    fmt, ver = attrs.get("format"), attrs.get("format_version")
    if fmt != FORMAT_NAME:
        raise StoreFormatError(
            f"{p}: expected a CONG store ({FORMAT_NAME} v{FORMAT_VERSION}), but {describe_folder(p)}"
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
