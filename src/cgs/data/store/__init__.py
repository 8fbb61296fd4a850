"""The CONG Zarr store: :class:`CongStoreWriter` appends objects, :class:`CongStore` reads them.

The layout is documented in ``docs/dataset_format.md`` (format ``cgs-cong``, version
:data:`FORMAT_VERSION`). Ragged data are flat arrays plus offsets; every array is chunked,
Blosc/zstd compressed and checksummed (CRC-32C per chunk), with every chunk written (empty ones
too), so a missing, truncated or garbled chunk is found: :class:`CongStore` checks that every
chunk file is there when it opens and names the store, array and objects of a chunk that fails
its checksum when it is read (:mod:`cgs.data.verify` checks a whole store). Objects are appended
one at a time and committed by rewriting the root attributes (``counts``, ``next_object``) after
their arrays are written; Zarr's local store writes each file atomically, so after a crash the
committed counts are the truth and longer arrays are cut back to them when the writer reopens
the store.

The reader never loads the store: it keeps only per-object offsets in memory (a few bytes per
object) and reads each example's rows on demand, with small LRU caches of decoded chunks.

Three modules, as LeRobot keeps its dataset writer apart from its reader:

- :mod:`~cgs.data.store.layout`: what writer and reader agree on: the format name and version,
  the arrays and their rows, the root attributes, and the checks that find broken chunks.
- :mod:`~cgs.data.store.writer`: safe output folders and :class:`CongStoreWriter`.
- :mod:`~cgs.data.store.reader`: :class:`CongStore`.
"""

from cgs.data.store.layout import (
    FORMAT_NAME,
    FORMAT_VERSION,
    OPTIONAL_ARRAYS,
    REPAIR_PENDING,
    SPLIT_CODES,
    STORE_ENTRIES,
    ChunkProblem,
    StoreCorruptError,
    StoreFormatError,
    _rows,  # noqa: F401  (cgs.data.verify imports it from here)
    array_names,
    chunk_problem_error,
    describe_folder,
    is_store,
    missing_chunks,
    objects_of_rows,
    optional_arrays,
    read_store_attrs,
)
from cgs.data.store.reader import CongStore, read_all_arrays
from cgs.data.store.writer import (
    SHARDS_MARKER,
    CongStoreWriter,
    prepare_out_folder,
    remove_partial_files,
    remove_store,
)

__all__ = [
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "OPTIONAL_ARRAYS",
    "REPAIR_PENDING",
    "SHARDS_MARKER",
    "SPLIT_CODES",
    "STORE_ENTRIES",
    "ChunkProblem",
    "CongStore",
    "CongStoreWriter",
    "StoreCorruptError",
    "StoreFormatError",
    "array_names",
    "chunk_problem_error",
    "describe_folder",
    "is_store",
    "missing_chunks",
    "objects_of_rows",
    "optional_arrays",
    "prepare_out_folder",
    "read_all_arrays",
    "read_store_attrs",
    "remove_partial_files",
    "remove_store",
]
