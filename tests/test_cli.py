"""The entry points work after install, from any folder."""

import os
import subprocess
import sys
from pathlib import Path

import pytest


@pytest.mark.parametrize("module", ["cgs.train", "cgs.benchmark", "cgs.generate", "cgs.simcheck"])
def test_help_from_another_folder(module: str, tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    out = subprocess.run(
        [sys.executable, "-m", module, "--help"],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert "== Config ==" in out.stdout or "Powered by Hydra" in out.stdout
