"""Input validation shared by the geometry functions. Errors name the argument."""

from __future__ import annotations

from typing import Any

import numpy as np
import torch

Array = np.ndarray | torch.Tensor


def to_torch(x: Any, name: str, dtype: torch.dtype | None = None) -> torch.Tensor:
    """Return ``x`` as a tensor (numpy arrays are wrapped without copying where possible)."""
    if isinstance(x, torch.Tensor):
        t = x
    elif isinstance(x, np.ndarray | list | tuple | float | int):
        t = torch.as_tensor(np.asarray(x))
    else:
        raise TypeError(f"{name}: expected a numpy array or torch tensor, got {type(x).__name__}")
    if dtype is not None:
        t = t.to(dtype)
    elif not t.is_floating_point():
        t = t.to(torch.float64)
    return t


def like_input(t: torch.Tensor, ref: Any) -> Array:
    """Return ``t`` as numpy if ``ref`` was not a tensor, else as a tensor."""
    if isinstance(ref, torch.Tensor):
        return t
    return t.detach().cpu().numpy()


def check_last_dims(t: torch.Tensor, dims: tuple[int, ...], name: str, desc: str) -> None:
    """Raise ``ValueError`` unless ``t.shape`` ends with ``dims``."""
    if t.ndim < len(dims) or tuple(t.shape[t.ndim - len(dims) :]) != dims:
        raise ValueError(f"{name}: expected shape {desc}, got {tuple(t.shape)}")


def check_finite(t: torch.Tensor, name: str) -> None:
    """Raise ``ValueError`` if ``t`` holds NaN or inf."""
    # One reduction instead of an elementwise mask: NaN and inf propagate through a sum (an
    # overflow to inf would be reported too, which is fine for coordinates in metres).
    if t.numel() and not bool(torch.isfinite(t.detach().sum())):
        bad = int((~torch.isfinite(t)).sum())
        raise ValueError(f"{name}: expected finite values, got {bad} NaN/inf entries")
