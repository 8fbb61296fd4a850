"""Gallery of the builtin families (docs/data_builtin.png) with one rendered partial cloud each.

.venv/bin/python experiments/data/plot_builtin.py
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from cgs.data.config import RenderConfig
from cgs.data.objects import FAMILIES, make_builtin
from cgs.data.render import render_views


def main() -> None:
    fams = sorted(FAMILIES)
    cols = 7
    rows = 2 * ((len(fams) + cols - 1) // cols)
    fig = plt.figure(figsize=(2.2 * cols, 2.2 * rows), dpi=80)
    for k, fam in enumerate(fams):
        a = make_builtin(fam, 0)
        r, c = 2 * (k // cols), k % cols
        ax = fig.add_subplot(rows, cols, r * cols + c + 1, projection="3d")
        v, f = a.mesh.vertices, a.mesh.faces
        ax.plot_trisurf(
            v[:, 0], v[:, 1], v[:, 2], triangles=f, color="#9ab", linewidth=0, shade=True
        )
        ax.set_title(f"{fam} ({len(a.parts)} parts)", fontsize=8)
        pts, _, _ = render_views(a.mesh, RenderConfig(views=1), np.random.default_rng(k))
        ax2 = fig.add_subplot(rows, cols, (r + 1) * cols + c + 1, projection="3d")
        p = pts[0]
        ax2.scatter(p[:, 0], p[:, 1], p[:, 2], s=0.5, c=p[:, 2], cmap="viridis")
        ax2.set_title("1024-point view", fontsize=7)
        for x in (ax, ax2):
            x.set_axis_off()
            lo, hi = (v.min(0), v.max(0)) if x is ax else (p.min(0), p.max(0))
            m, h = (lo + hi) / 2, (hi - lo).max() / 2
            x.set_xlim(m[0] - h, m[0] + h)
            x.set_ylim(m[1] - h, m[1] + h)
            x.set_zlim(m[2] - h, m[2] + h)
    fig.tight_layout()
    out = Path(__file__).resolve().parents[2] / "docs" / "data_builtin.png"
    fig.savefig(out)
    print(out)


if __name__ == "__main__":
    main()
