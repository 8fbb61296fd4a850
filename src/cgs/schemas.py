"""Registers every typed config schema in Hydra's ConfigStore.

Each layer keeps its schemas beside its code (``cgs.sim.config``, ``cgs.data.config``, ...) and
exposes ``register_configs(cs)``; the YAML files under ``conf/`` name those schemas in their
defaults list, so Hydra type-checks every value. Entry points call :func:`register_all` first.
"""

from __future__ import annotations

import importlib

from hydra.core.config_store import ConfigStore

LAYERS = ("cgs.sim.config", "cgs.data.config", "cgs.evaluation.config", "cgs.scene.config")
"""Modules whose ``register_configs(cs)`` is called, in order."""

_done = False


def register_all() -> ConfigStore:
    """Register every layer's schemas once and return the ConfigStore."""
    global _done
    cs = ConfigStore.instance()
    if not _done:
        for name in LAYERS:
            importlib.import_module(name).register_configs(cs)
        _done = True
    return cs
