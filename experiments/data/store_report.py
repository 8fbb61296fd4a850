"""What a CONG store holds, object family by family: the stats and pictures beside each store.

    python experiments/data/store_report.py STORE [--out experiments/data/stores/NAME]

Writes ``stats.json`` (the store's generation summary, as ``python -m cgs.generate`` printed
it, plus per-family counts: objects stored and skipped, labelled grasps, the share that held,
and target areas by kind of view) and ``areas.png`` (histograms of the target areas' share of
their view's cloud, free and tabletop views apart, over ``--max-areas`` areas spread evenly; the paper's recipe makes areas local when
objects are large against ``R``, the bounding-box diagonal), and prints a table.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "src"))


def main() -> None:
    from cgs.data.objects.procedural import HELDOUT_FAMILIES, family_of
    from cgs.data.store import CongStore, read_store_attrs

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("store")
    ap.add_argument("--out", default=None, help="default: experiments/data/stores/<store name>")
    ap.add_argument("--max-areas", type=int, default=3000, help="areas read for the histogram")
    args = ap.parse_args()
    path = Path(args.store).expanduser()
    out = Path(args.out) if args.out else REPO / "experiments" / "data" / "stores" / path.name
    out.mkdir(parents=True, exist_ok=True)
    store = CongStore(path)
    summary = read_store_attrs(path).get("summary", {})
    fam: dict[str, dict[str, float]] = defaultdict(lambda: defaultdict(float))
    for o, name in enumerate(store.object_names):
        f = fam[family_of(name)]
        g = store.object_grasps(o)
        f["objects"] += 1
        f["grasps"] += len(g["success"])
        f["held"] += float(np.sum(g["success"]))
    for sk in summary.get("skipped", []):
        fam[family_of(str(sk["name"]))]["skipped"] += 1
    shares: dict[str, list[float]] = {"free": [], "tabletop": []}
    n = len(store)
    read = set(
        np.unique(np.linspace(0, n - 1, min(n, args.max_areas)).round().astype(int)).tolist()
    )
    for i in range(n):
        e, o = store.global_index(i)
        v = int(store._scalar("examples/view", e))
        kind = "free" if store.view_plane(v) is None else "tabletop"
        fam[family_of(store.object_names[o])][f"areas_{kind}"] += 1
        if i in read:  # an even spread of the areas (reading every one is slow on big stores)
            shares[kind].append(float(np.mean(store[i]["target_mask"])))
    families = {
        k: {
            "objects": int(v["objects"]),
            "skipped": int(v["skipped"]),
            "grasps": int(v["grasps"]),
            "held_share": round(v["held"] / v["grasps"], 3) if v["grasps"] else None,
            "areas_free": int(v["areas_free"]),
            "areas_tabletop": int(v["areas_tabletop"]),
            "held_out_family": k in HELDOUT_FAMILIES,
        }
        for k, v in sorted(fam.items())
    }
    report = {
        "store": str(path).replace(str(Path.home()), "~"),
        "config_hash": store.attrs.get("config_hash"),
        "summary": {k: v for k, v in summary.items() if k not in ("out",)},
        "families": families,
        "area_share": {
            k: {
                "n": len(s),
                "median": float(np.median(s)) if s else None,
                "under_10pct": float(np.mean(np.asarray(s) < 0.1)) if s else None,
                "over_60pct": float(np.mean(np.asarray(s) >= 0.6)) if s else None,
            }
            for k, s in shares.items()
        },
    }
    (out / "stats.json").write_text(json.dumps(report, indent=1, default=str) + "\n")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.4), dpi=100)
    bins = np.linspace(0, 1, 21)
    for kind, color in (("free", "#3a6ea5"), ("tabletop", "#c0504d")):
        if shares[kind]:
            ax.hist(
                shares[kind],
                bins=bins,
                alpha=0.6,
                color=color,
                label=f"{kind} ({len(shares[kind])})",
            )
    ax.set(xlabel="target area's share of its view's cloud", ylabel="target areas")
    ax.set_title(f"{path.name}: {store.counts['objects']} objects, {len(store)} areas", fontsize=10)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "areas.png")
    plt.close(fig)

    print(f"{path}: {store.counts['objects']} objects, {len(store)} target areas -> {out}")
    print("| family | objects | skipped | grasps | held % | free areas | tabletop areas |")
    print("|---|---|---|---|---|---|---|")
    for k, v in families.items():
        held = "" if v["held_share"] is None else f"{100 * v['held_share']:.0f}"
        tag = " (held out)" if v["held_out_family"] else ""
        print(
            f"| {k}{tag} | {v['objects']} | {v['skipped']} | {v['grasps']} | {held} | "
            f"{v['areas_free']} | {v['areas_tabletop']} |"
        )
    for kind, a in report["area_share"].items():
        if a["n"]:
            print(
                f"{kind} areas: {a['n']}, median share {a['median']:.2f}, "
                f"{100 * a['under_10pct']:.0f} % under 10 %, {100 * a['over_60pct']:.0f} % at 60 % or more"
            )


if __name__ == "__main__":
    main()
