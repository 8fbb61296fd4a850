"""Gallery of the procedural families (docs/families.png): two seeds of every family.

.venv/bin/python experiments/data/families.py [--out docs/families.png] [--seeds 2]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from cgs.data.objects.procedural import FAMILIES, GROUPS, make_procedural


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(Path(__file__).parents[2] / "docs" / "families.png"))
    ap.add_argument("--seeds", type=int, default=2, help="instances drawn per family")
    args = ap.parse_args()
    group_of = {f: g for g, fams in GROUPS.items() for f in fams}
    cells = [(f, s) for f in FAMILIES for s in range(args.seeds)]
    cols = 2 * 6
    rows = (len(cells) + cols - 1) // cols
    fig = plt.figure(figsize=(1.6 * cols, 1.75 * rows), dpi=90)
    for k, (fam, seed) in enumerate(cells):
        a = make_procedural(fam, seed)
        ax = fig.add_subplot(rows, cols, k + 1, projection="3d")
        v, f = a.mesh.vertices, a.mesh.faces
        colour = "#d9a066" if a.meta["hollow"] else "#8fa8c8"
        ax.plot_trisurf(
            v[:, 0], v[:, 1], v[:, 2], triangles=f, color=colour, linewidth=0, shade=True
        )
        half = float(a.mesh.extents.max()) / 2
        for set_lim in (ax.set_xlim, ax.set_ylim, ax.set_zlim):
            set_lim(-half, half)
        ax.set_box_aspect((1, 1, 1))
        ax.view_init(elev=22, azim=-60 + 35 * seed)
        ax.set_axis_off()
        size = 100 * float(a.mesh.extents.max())
        ax.set_title(f"{fam}\n{group_of[fam]}, {size:.0f} cm, {1000 * a.mass:.0f} g", fontsize=6.5)
    fig.suptitle(
        f"objects=procedural: {len(FAMILIES)} families x {args.seeds} seeds "
        "(orange: hollow, mass of the walls; blue: solid)",
        fontsize=10,
    )
    fig.tight_layout(rect=(0, 0, 1, 0.98))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    print(f"wrote {out} ({len(cells)} objects)")


if __name__ == "__main__":
    main()
