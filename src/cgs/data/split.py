"""Object-level train/val/test split: no object appears in two splits."""

from __future__ import annotations

import hashlib

from cgs.data.config import SplitConfig

__all__ = ["assign_splits"]


def _key(name: str, seed: int) -> str:
    return hashlib.sha256(f"{seed}:{name}".encode()).hexdigest()


def assign_splits(names: list[str], cfg: SplitConfig) -> dict[str, str]:
    """Map every object name to "train", "val" or "test".

    Objects are ordered by a salted hash of their name (stable when the set changes); the first
    ``round(test_fraction * n)`` are test, the next ``round(val_fraction * n)`` val, the rest
    train. With at least 3 objects, a non-zero fraction gets at least one object.

    Args:
        names: unique object names.
        cfg: fractions and salt.

    Returns:
        name -> split.
    """
    if len(set(names)) != len(names):
        raise ValueError("names: expected unique object names, got duplicates")
    n = len(names)
    n_test = round(cfg.test_fraction * n)
    n_val = round(cfg.val_fraction * n)
    if n >= 3:
        n_test = max(n_test, 1 if cfg.test_fraction > 0 else 0)
        n_val = max(n_val, 1 if cfg.val_fraction > 0 else 0)
    n_test = min(n_test, n)
    n_val = min(n_val, n - n_test)
    order = sorted(names, key=lambda s: _key(s, cfg.seed))
    out = {}
    for i, name in enumerate(order):
        out[name] = "test" if i < n_test else "val" if i < n_test + n_val else "train"
    return out
