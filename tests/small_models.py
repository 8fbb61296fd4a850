"""The narrow PointNet++ layout the tests build their networks with.

Every test module can import it (``from small_models import SMALL_LAYOUT``): pytest puts this
folder on ``sys.path`` when it loads ``tests/conftest.py``."""

from __future__ import annotations

from typing import Any

SMALL_LAYOUT: dict[str, Any] = {
    "sa_npoints": [32, 8],
    "sa_radii": [0.02, 0.04],
    "sa_nsamples": [16, 16],
    "sa_mlps": [[16, 16], [16, 32], [32, 32]],
    "fc_dims": [64, 64],
}
"""A layout under which every test runs in well under a second per step on 2 cores."""
