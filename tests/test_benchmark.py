"""The benchmark end to end on the tiny store: sample, keep on-target, shake, report."""

import json
import os
import subprocess
import sys
from pathlib import Path

from cgs.report import collect, markdown


def test_benchmark_and_report_on_tiny_store(tiny_store: Path, tmp_path: Path) -> None:
    out = tmp_path / "bench"
    cmd = [
        sys.executable,
        "-m",
        "cgs.benchmark",
        "-m",
        f"store={tiny_store}",
        "sampler=antipodal,antipodal_free",
        "budget=20",
        "benchmark.num_areas=3",
        "benchmark.top_k=2",
        "benchmark.workers=1",
        "progress=false",
        f"hydra.sweep.dir={out}",
    ]
    env = {**os.environ, "WANDB_MODE": "offline"}
    done = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    rows = collect(out)
    assert [r["sampler"] for r in rows] == ["antipodal", "antipodal_free"]
    for r in rows:
        assert r["areas"] == 3 and r["budget"] == 20
        assert 0 <= r["success_pct"] <= 100 and 0 <= r["kept_pct"] <= 100
        assert r["executed"] <= 3 * 2
        assert (Path(r["run"]) / "per_area.csv").read_text().count("\n") == 4
        assert (Path(r["run"]) / "benchmark.png").stat().st_size > 0
    # The constrained sampler draws its contacts from the area, so it keeps at least as many.
    assert rows[0]["kept_pct"] >= rows[1]["kept_pct"] - 1e-9
    last = json.loads(done.stdout.strip().splitlines()[-1])
    assert last["sampler"] == "antipodal_free"
    assert "| antipodal | 20 |" in markdown(rows)


def test_report_cli_errors_on_empty_folder(tmp_path: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "cgs.report", str(tmp_path)], capture_output=True, text=True
    )
    assert done.returncode == 2
    assert "no benchmark metrics.json" in done.stderr
