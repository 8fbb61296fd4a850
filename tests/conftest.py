"""Shared fixtures: a tiny CONG store built once per session, and the ACRONYM sample."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

# Offline logging and headless rendering for every test, whatever the caller's shell says.
os.environ.setdefault("WANDB_MODE", "offline")
os.environ.setdefault("MUJOCO_GL", "egl")

REPO = Path(__file__).resolve().parents[1]
ACRONYM_DIR = REPO.parent / "shared" / "data" / "acronym"


@pytest.fixture(scope="session")
def tiny_store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A small CONG store (a couple of built-in objects) written by the real pipeline."""
    from cgs.data import build_tiny_store

    return build_tiny_store(tmp_path_factory.mktemp("cong") / "tiny.zarr")


@pytest.fixture(scope="session")
def acronym_dir() -> Path:
    """The one-object ACRONYM sample beside the repository; skips where it is absent."""
    if not ACRONYM_DIR.is_dir():
        pytest.skip(f"ACRONYM sample not found at {ACRONYM_DIR}")
    return ACRONYM_DIR
