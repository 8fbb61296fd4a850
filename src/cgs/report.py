"""Table II from benchmark runs: ``python -m cgs.report DIR``.

Collects every ``metrics.json`` under DIR (one per benchmark run, e.g. a multirun sweep over
samplers and budgets), prints a markdown table (success %, kept %, sampling time per target
area) and writes ``table.md`` and ``table.png`` (success and kept % against the budget) to DIR.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

COLUMNS = (
    "sampler",
    "budget",
    "constrained",
    "success_pct",
    "kept_pct",
    "time_s",
    "areas",
    "executed",
)


def collect(root: str | Path) -> list[dict[str, Any]]:
    """Every benchmark ``metrics.json`` under ``root``, sorted by sampler then budget."""
    rows = []
    for path in sorted(Path(root).rglob("metrics.json")):
        m = json.loads(path.read_text())
        if {"sampler", "budget", "success_pct"} <= set(m):
            m["run"] = str(path.parent)
            rows.append(m)
    return sorted(rows, key=lambda r: (str(r["sampler"]), int(r["budget"])))


def markdown(rows: list[dict[str, Any]]) -> str:
    """The rows as a markdown table."""
    head = "| sampler | budget | constrained | success % | kept % | time (s) | areas | executed |"
    lines = [head, "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(
            f"| {r['sampler']} | {r['budget']} | {r['constrained']} | {r['success_pct']:.1f} | "
            f"{r['kept_pct']:.1f} | {r['time_s']:.3f} | {r['areas']} | {r['executed']} |"
        )
    return "\n".join(lines) + "\n"


def plot(rows: list[dict[str, Any]], path: Path) -> None:
    """Success and kept % against the budget, one line per sampler."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.2), sharex=True)
    for name in sorted({str(r["sampler"]) for r in rows}):
        mine = [r for r in rows if str(r["sampler"]) == name]
        budgets = [int(r["budget"]) for r in mine]
        axes[0].plot(budgets, [r["success_pct"] for r in mine], "o-", label=name)
        axes[1].plot(budgets, [r["kept_pct"] for r in mine], "o-", label=name)
    axes[0].set(xscale="log", xlabel="grasps sampled per area", ylabel="success % (top-k)")
    axes[1].set(xscale="log", xlabel="grasps sampled per area", ylabel="kept % (on target)")
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> None:
    """Command-line entry point."""
    parser = argparse.ArgumentParser(prog="python -m cgs.report", description=__doc__)
    parser.add_argument(
        "dir", type=Path, help="folder holding benchmark runs (searched recursively)"
    )
    args = parser.parse_args(argv)
    if not args.dir.is_dir():
        parser.error(f"dir: no such folder {args.dir}")
    rows = collect(args.dir)
    if not rows:
        parser.error(f"dir: no benchmark metrics.json under {args.dir}")
    table = markdown(rows)
    (args.dir / "table.md").write_text(table)
    plot(rows, args.dir / "table.png")
    print(table, end="")
    print(f"wrote {args.dir / 'table.md'} and {args.dir / 'table.png'}")


if __name__ == "__main__":
    main()
