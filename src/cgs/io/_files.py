"""The check every reader makes first: the input file is there (and, for most, not empty)."""

from __future__ import annotations

from pathlib import Path

__all__ = ["input_file"]


def input_file(path: str | Path, what: str, nonempty: bool = False) -> tuple[Path, str]:
    """An input file that exists, and the label its errors name it by.

    Args:
        path: the file.
        what: what the file is, for the errors (e.g. ``"depth image"``).
        nonempty: refuse a file of 0 bytes too.

    Returns:
        ``Path(path)`` and the label ``"<what> <path>"``.

    Raises:
        ValueError: no file at ``path``, or (``nonempty``) an empty one.
    """
    p = Path(path)
    label = f"{what} {p}"
    if not p.is_file():
        raise ValueError(f"{label}: no such file")
    if nonempty and p.stat().st_size == 0:
        raise ValueError(f"{label}: the file is empty")
    return p, label
