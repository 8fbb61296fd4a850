"""The CONG data layer: objects -> grasps -> labels -> clouds -> target areas -> Zarr -> batches.

Writers (:mod:`cgs.data.pipeline`, :class:`CongStoreWriter`) are apart from the reader
(:class:`CongStore`, :class:`CongDataModule`). The store format is versioned
(:data:`FORMAT_VERSION`) and documented in ``docs/dataset_format.md``.
"""

from cgs.data.config import DataConfig, GenerateConfig
from cgs.data.datamodule import CongDataModule, CongDataset
from cgs.data.store import FORMAT_NAME, FORMAT_VERSION, CongStore, CongStoreWriter, StoreFormatError
from cgs.data.testing import build_tiny_store

__all__ = [
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "CongDataModule",
    "CongDataset",
    "CongStore",
    "CongStoreWriter",
    "DataConfig",
    "GenerateConfig",
    "StoreFormatError",
    "build_tiny_store",
]
