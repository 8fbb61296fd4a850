"""Fixtures of the data tests: small stores built by the real pipeline."""

from __future__ import annotations

from pathlib import Path

import pytest

from cgs.data.testing import build_tiny_store


@pytest.fixture(scope="session")
def geo_store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A tiny store labelled by the geometric stand-in (fast; not physics)."""
    return build_tiny_store(tmp_path_factory.mktemp("cong_geo") / "geo.zarr", label="geometric")
