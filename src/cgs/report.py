"""Tables II and III from benchmark jobs: ``python -m cgs.report DIR [DIR ...] [--out DIR]``.

Collects every ``metrics.json`` under each DIR (one per job of a sweep over samplers, modes and
budgets; several DIRs put sweeps side by side, e.g. one per budget) and writes to ``--out``
(default: the one DIR). Two jobs of the same model, mode and budget are refused, naming both:
a table has one cell for them.

- Table II jobs: ``table.md`` in the paper's layout (success, kept and time per model and
  budget, constrained and unconstrained, plus coverage and precision, and kept / success by the
  area's share of the cloud), ``table.csv`` (one row per job, with the 95 % intervals) and
  ``table.png`` (success, kept ratio and time against the budget).
- Table II jobs with per-target rows: ``families.md`` and ``families.png``, what became of
  the executed grasps per object family (held, started in collision, closed on nothing,
  dropped, unstable, reached through the table), so a reader sees which shapes fail and why.
- Table III jobs: ``table3.md`` / ``table3.csv`` (success rate and grasps sampled per model) and
  a one-sided Wilcoxon signed-rank test on the grasps sampled per target (``--compare A B``:
  does A need fewer than B; default vcgs vs graspnet when both ran).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

ORDER = ("vcgs", "graspnet", "graspnet_tai", "antipodal", "antipodal_free", "oracle")
"""Models in the order the tables list them (others follow by name)."""


def _model_key(name: str) -> tuple[int, str]:
    """Sort key: the sampler's place in :data:`ORDER`, its ranking variants (``vcgs+refine5``,
    ``vcgs-paper``) beside it."""
    base = name.split("+")[0]
    base = base[: -len("-paper")] if base.endswith("-paper") else base
    return (ORDER.index(base) if base in ORDER else len(ORDER), name)


Roots = str | Path | Sequence[str | Path]
"""One folder of benchmark jobs, or several."""


def _roots(roots: Roots) -> list[Path]:
    return [Path(roots)] if isinstance(roots, str | Path) else [Path(r) for r in roots]


def collect(roots: Roots) -> list[dict[str, Any]]:
    """Every benchmark ``metrics.json`` under ``roots``, sorted by protocol, model, mode, budget."""
    rows = []
    for root in _roots(roots):
        for path in sorted(root.rglob("metrics.json")):
            m = json.loads(path.read_text())
            if {"model", "mode", "budget", "success_rate"} <= set(m):
                m["run"] = str(path.parent)
                rows.append(m)
    return sorted(
        rows,
        key=lambda r: (r["protocol"], _model_key(r["model"]), r["mode"], int(r["budget"])),
    )


def _refuse_twins(jobs: list[dict[str, Any]]) -> None:
    """A ValueError naming two jobs of the same protocol, model, mode and budget, if any."""
    seen: dict[tuple[str, str, str, int], str] = {}
    for j in jobs:
        key = (j["protocol"], j["model"], j["mode"], int(j["budget"]))
        if key in seen:
            raise ValueError(
                f"dir: expected one job per model, mode and budget, got two of {key[1]} "
                f"{key[2]} budget {key[3]}: {seen[key]} and {j['run']} (report them apart)"
            )
        seen[key] = j["run"]


def _v(m: dict[str, Any], key: str) -> float:
    x = m[key]
    return float(x["value"] if isinstance(x, dict) else x)


def _opt(m: dict[str, Any], key: str) -> float:
    """A figure that older metrics.json files lack (NaN then)."""
    return _v(m, key) if key in m else float("nan")


def _outcome(m: dict[str, Any], name: str) -> float:
    """The share of the executed grasps that ended as ``name`` (NaN for older files)."""
    return float(m["outcomes"][name]["share"]) if "outcomes" in m else float("nan")


def _snap(m: dict[str, Any], kind: str, key: str) -> float:
    """From ``metrics.json``'s ``snapped`` (:func:`cgs.evaluation.protocol.summarize`): the share
    of the ``kind`` ("top", "random") executed grasps the snap moved (``key`` "share") or
    their success ("success_snapped", "success_not_snapped"); NaN for older files."""
    s = m.get("snapped", {}).get(kind)
    if not s or not s["executed"]:
        return float("nan")
    if key == "share":
        return s["snapped"] / s["executed"]
    return float("nan") if s[key] is None else float(s[key])


def _pct(x: float) -> str:
    return "-" if math.isnan(x) else f"{100 * x:.0f}"


def flat(m: dict[str, Any]) -> dict[str, Any]:
    """One CSV row of a job: its figures and their 95 % intervals."""
    row: dict[str, Any] = {k: m[k] for k in ("model", "mode", "protocol", "budget")}
    for key in ("success_rate", "kept_ratio", "coverage", "precision"):
        row[key] = _v(m, key)
        row[f"{key}_lo"], row[f"{key}_hi"] = m[key]["ci95"]
    for key in ("inference_time_s", "n_objects", "n_targets", "n_executed", "sim"):
        row[key] = m[key]
    if "random_success_rate" in m:
        row["random_success_rate"] = _v(m, "random_success_rate")
        row["random_success_rate_lo"], row["random_success_rate_hi"] = m["random_success_rate"][
            "ci95"
        ]
    for name, o in m.get("outcomes", {}).items():
        row[f"executed_{name}"] = o["share"]
    if "snapped" in m:
        row["executed_snapped"] = _snap(m, "top", "share")
        row["success_snapped"] = _snap(m, "top", "success_snapped")
        row["success_not_snapped"] = _snap(m, "top", "success_not_snapped")
    if m["protocol"] == "table3":
        row["grasps_sampled"] = m["grasps_sampled"]
        row["lower_bound_sampled"] = m["lower_bound_sampled"]
    row["load_average"] = "/".join(f"{x:.1f}" for x in m.get("load_average", []))
    return row


def table2_markdown(jobs: list[dict[str, Any]]) -> str:
    """Table II's layout: one column per (model, budget); rows per figure and mode."""
    cols = sorted(
        {(j["model"], int(j["budget"])) for j in jobs}, key=lambda c: (_model_key(c[0]), c[1])
    )
    by = {(j["model"], int(j["budget"]), j["mode"]): j for j in jobs}
    head = "| | " + " | ".join(f"{m} {b}" for m, b in cols) + " |"
    lines = [head, "|---" * (len(cols) + 1) + "|"]
    spec = [
        ("unconstrained", "success %", lambda j: _pct(_v(j, "success_rate"))),
        ("constrained", "success %", lambda j: _pct(_v(j, "success_rate"))),
        ("constrained", "kept %", lambda j: _pct(_v(j, "kept_ratio"))),
        ("constrained", "random-10 success %", lambda j: _pct(_opt(j, "random_success_rate"))),
        ("constrained", "initial collision %", lambda j: _pct(_outcome(j, "initial_collision"))),
        ("constrained", "dropped %", lambda j: _pct(_outcome(j, "dropped"))),
        ("constrained", "empty %", lambda j: _pct(_outcome(j, "empty"))),
        ("constrained", "snapped % of executed", lambda j: _pct(_snap(j, "top", "share"))),
        (
            "constrained",
            "success % snapped / not",
            lambda j: (
                f"{_pct(_snap(j, 'top', 'success_snapped'))} / "
                f"{_pct(_snap(j, 'top', 'success_not_snapped'))}"
                if "snapped" in j
                else ""
            ),
        ),
        ("constrained", "time (s)", lambda j: f"{j['inference_time_s']:.3f}"),
        ("unconstrained", "time (s)", lambda j: f"{j['inference_time_s']:.3f}"),
        ("constrained", "coverage %", lambda j: _pct(_v(j, "coverage"))),
        ("constrained", "precision %", lambda j: _pct(_v(j, "precision"))),
        ("unconstrained", "coverage %", lambda j: _pct(_v(j, "coverage"))),
        ("unconstrained", "precision %", lambda j: _pct(_v(j, "precision"))),
    ]
    for mode, what, fmt in spec:
        cells = [fmt(by[(m, b, mode)]) if (m, b, mode) in by else "" for m, b in cols]
        if any(cells):
            lines.append(f"| {mode} {what} | " + " | ".join(cells) + " |")
    out = "\n".join(lines) + "\n"
    con = [j for j in jobs if j["mode"] == "constrained"]
    if con:
        bins = [b["share"] for b in con[0]["by_area_share"]]
        out += "\nConstrained, by the target area's share of the cloud (kept % / success %, targets):\n\n"
        out += "| model | budget | " + " | ".join(bins) + " |\n" + "|---" * (len(bins) + 2) + "|\n"
        for j in con:
            cells = [
                f"{_pct(b['kept_ratio'])} / {_pct(b['success_rate'])} ({b['n_targets']})"
                for b in j["by_area_share"]
            ]
            out += f"| {j['model']} | {j['budget']} | " + " | ".join(cells) + " |\n"
    out += "\n95 % intervals (bootstrap over targets) in table.csv.\n"
    return out


def plot_table2(jobs: list[dict[str, Any]], path: Path) -> None:
    """Success, kept ratio and time against the budget; solid constrained, dashed unconstrained."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    models = sorted({j["model"] for j in jobs}, key=_model_key)
    for k, name in enumerate(models):
        for mode, style in (("constrained", "-"), ("unconstrained", "--")):
            mine = sorted(
                (j for j in jobs if j["model"] == name and j["mode"] == mode),
                key=lambda j: int(j["budget"]),
            )
            if not mine:
                continue
            b = [int(j["budget"]) for j in mine]
            kw = {"color": f"C{k}", "linestyle": style, "marker": "o", "label": f"{name} {mode}"}
            for ax, key in zip(axes[:2], ("success_rate", "kept_ratio"), strict=True):
                lo = [j[key]["ci95"][0] for j in mine]
                hi = [j[key]["ci95"][1] for j in mine]
                ax.plot(b, [_v(j, key) for j in mine], **kw)
                ax.fill_between(b, lo, hi, color=f"C{k}", alpha=0.12)
            axes[2].plot(b, [j["inference_time_s"] for j in mine], **kw)
    axes[0].set(ylabel="success rate (top-k executed)", ylim=(0, 1))
    axes[1].set(ylabel="kept ratio (on target)", ylim=(0, 1.02))
    axes[2].set(ylabel="time per target (s)", yscale="log")
    for ax in axes:
        ax.set(xscale="log", xlabel="grasps sampled per target")
    axes[2].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


FAILURES = ("initial_collision", "empty", "dropped", "unstable", "table_collision")
"""The failure outcomes of ``per_target.csv``'s ``outcome_*`` columns, in the order drawn."""


def family_outcomes(job: dict[str, Any]) -> dict[str, dict[str, int]]:
    """Per object family of a Table II job's ``per_target.csv``: its targets, executed grasps,
    successes, the count of each of :data:`FAILURES`, and ``heldout`` (1: a family no training
    object came from); {} for a job whose rows lack them."""
    path = Path(job["run"]) / "per_target.csv"
    if not path.is_file():
        return {}
    with path.open() as f:
        rows = list(csv.DictReader(f))
    if not rows or "family" not in rows[0] or "outcome_empty" not in rows[0]:
        return {}
    out: dict[str, dict[str, int]] = {}
    for r in rows:
        c = out.setdefault(
            r["family"] or r["object_name"],
            {"targets": 0, "executed": 0, "successes": 0, **dict.fromkeys(FAILURES, 0)},
        )
        c["heldout"] = int(r.get("heldout_family") == "True")
        c["targets"] += 1
        c["executed"] += int(r["executed"])
        c["successes"] += int(r["successes"])
        for k in FAILURES:
            c[k] += int(r.get(f"outcome_{k}") or 0)
    return out


def _family_groups(
    jobs: list[dict[str, Any]],
) -> list[tuple[str, list[dict[str, Any]], list[dict[str, dict[str, int]]], list[str]]]:
    """(title, jobs, their :func:`family_outcomes`, family names worst first by the first job's
    success) per (mode, budget) with per-family rows, jobs in table order."""
    groups: dict[tuple[str, int], list[tuple[dict[str, Any], dict[str, dict[str, int]]]]] = {}
    for j in jobs:
        fam = family_outcomes(j)
        if fam:
            groups.setdefault((j["mode"], int(j["budget"])), []).append((j, fam))
    out = []
    for (mode, budget), pairs in sorted(groups.items()):
        first = pairs[0][1]

        def held(f: str, first: dict[str, dict[str, int]] = first) -> float:
            return first[f]["successes"] / max(first[f]["executed"], 1) if f in first else 2.0

        names = sorted({f for _, fam in pairs for f in fam}, key=lambda f: (held(f), f))
        out.append(
            (f"{mode}, budget {budget}", [j for j, _ in pairs], [fam for _, fam in pairs], names)
        )
    return out


def _starred(name: str, fams: list[dict[str, dict[str, int]]]) -> str:
    """The family's name, with a * where it is a held-out family."""
    return name + ("*" if any(fam.get(name, {}).get("heldout") for fam in fams) else "")


def families_markdown(jobs: list[dict[str, Any]]) -> str:
    """Success and the failures of the executed grasps per family, one table per (mode,
    budget), families worst first by the first model's success; "" without per-family rows."""
    text = ""
    for title, group, fams, names in _family_groups(jobs):
        text += f"\n### Executed grasps per family ({title})\n\n"
        text += (
            "Held %, then initial collision / empty / dropped % of the executed grasps "
            "(+t: through the table); * a held-out family.\n\n"
        )
        text += "| family | targets | " + " | ".join(j["model"] for j in group) + " |\n"
        text += "|---|---|" + "---|" * len(group) + "\n"
        for f in names:
            cells = []
            for fam in fams:
                c = fam.get(f)
                if not c or not c["executed"]:
                    cells.append("-")
                    continue
                e = c["executed"]
                cell = (
                    f"**{100 * c['successes'] / e:.0f}** ({100 * c['initial_collision'] / e:.0f} / "
                    f"{100 * c['empty'] / e:.0f} / {100 * c['dropped'] / e:.0f}"
                )
                if c["table_collision"]:
                    cell += f" +t {100 * c['table_collision'] / e:.0f}"
                cells.append(cell + ")")
            targets = next(fam[f]["targets"] for fam in fams if f in fam)
            text += f"| {_starred(f, fams)} | {targets} | " + " | ".join(cells) + " |\n"
    return text


def plot_families(jobs: list[dict[str, Any]], path: Path) -> bool:
    """Stacked bars of the executed grasps' outcomes per family (worst at the bottom), one panel
    per job of the first (mode, budget) group with per-family rows; False (nothing drawn)
    without any."""
    groups = _family_groups(jobs)
    if not groups:
        return False
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    title, group, fams, names = groups[0]
    parts = ("successes", *FAILURES)
    colors = ("#2a9d4b", "#d62728", "#9e9e9e", "#ff7f0e", "#8c564b", "#1f77b4")
    labels = ("held", "initial collision", "empty", "dropped", "unstable", "through the table")
    fig, axes = plt.subplots(
        1, len(group), figsize=(3.2 * len(group) + 1.2, 0.22 * len(names) + 1.4), sharey=True
    )
    axes = [axes] if len(group) == 1 else list(axes)
    y = range(len(names))
    for ax, job, fam in zip(axes, group, fams, strict=True):
        left = [0.0] * len(names)
        for part, color, label in zip(parts, colors, labels, strict=True):
            w = [
                fam[f][part] / fam[f]["executed"] if f in fam and fam[f]["executed"] else 0.0
                for f in names
            ]
            ax.barh(y, w, left=left, color=color, label=label, height=0.8)
            left = [a + b for a, b in zip(left, w, strict=True)]
        ax.set(xlim=(0, 1), title=job["model"], xlabel="share of executed grasps")
        ax.set_yticks(list(y), [_starred(f, fams) for f in names], fontsize=7)
    handles, legend = axes[0].get_legend_handles_labels()
    fig.legend(handles, legend, loc="lower center", ncol=len(parts), fontsize=7, frameon=False)
    fig.suptitle(
        f"What became of the executed grasps, per family ({title}; * held-out family)", fontsize=9
    )
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def _per_target(job: dict[str, Any]) -> dict[int, int]:
    with (Path(job["run"]) / "per_target.csv").open() as f:
        return {int(r["target"]): int(r["sampled"]) for r in csv.DictReader(f)}


def wilcoxon_fewer(a: dict[str, Any], b: dict[str, Any]) -> dict[str, Any]:
    """One-sided Wilcoxon signed-rank test: does ``a`` need fewer grasps than ``b``?

    Pairs the two Table III jobs' per-target grasps sampled by target (the targets both ran).
    """
    from scipy.stats import wilcoxon

    sa, sb = _per_target(a), _per_target(b)
    common = sorted(set(sa) & set(sb))
    x = [sa[t] for t in common]
    y = [sb[t] for t in common]
    res: dict[str, Any] = {"a": a["model"], "b": b["model"], "n_pairs": len(common)}
    res["sampled_a"], res["sampled_b"] = sum(x), sum(y)
    if not any(p != q for p, q in zip(x, y, strict=True)):
        res.update(statistic=float("nan"), p_value=float("nan"), note="no pair differs")
        return res
    w = wilcoxon(x, y, alternative="less")
    res.update(statistic=float(w.statistic), p_value=float(w.pvalue))
    return res


def table3_markdown(jobs: list[dict[str, Any]], test: dict[str, Any] | None) -> str:
    """Table III: success rate and grasps sampled per model, and the Wilcoxon test."""
    lines = [
        "| model | mode | success % [95 % CI] | grasps sampled (lower bound) | per target | "
        "coverage % | precision % | targets |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for j in jobs:
        s = j["success_rate"]
        lines.append(
            f"| {j['model']} | {j['mode']} | {_pct(s['value'])} [{_pct(s['ci95'][0])}, "
            f"{_pct(s['ci95'][1])}] | {j['grasps_sampled']} ({j['lower_bound_sampled']}) | "
            f"{j['grasps_sampled_per_target']:.1f} | {_pct(_v(j, 'coverage'))} | "
            f"{_pct(_v(j, 'precision'))} | {j['n_targets']} |"
        )
    out = "\n".join(lines) + "\n"
    if test is not None:
        out += (
            f"\nOne-sided Wilcoxon signed-rank test, {test['a']} needs fewer grasps than "
            f"{test['b']} ({test['n_pairs']} paired targets, {test['sampled_a']} vs "
            f"{test['sampled_b']} sampled): W = {test['statistic']:.1f}, p = {test['p_value']:.3g}"
            + (f" ({test['note']})" if "note" in test else "")
            + "\n"
        )
    return out


def _write_csv(path: Path, jobs: list[dict[str, Any]]) -> None:
    rows = [flat(j) for j in jobs]
    fields = list(dict.fromkeys(k for r in rows for k in r))  # older jobs lack newer columns
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, restval="")
        w.writeheader()
        w.writerows(rows)


def report(root: Roots, out: Path, compare: list[str] | None = None) -> str:
    """Write the tables of the jobs under ``root`` (one folder or several) to ``out``; returns
    the markdown."""
    jobs = collect(root)
    if not jobs:
        names = ", ".join(str(r) for r in _roots(root))
        raise ValueError(f"dir: no benchmark metrics.json under {names}")
    _refuse_twins(jobs)
    out.mkdir(parents=True, exist_ok=True)
    text = ""
    t2 = [j for j in jobs if j["protocol"] == "table2"]
    if t2:
        text += table2_markdown(t2)
        (out / "table.md").write_text(table2_markdown(t2))
        _write_csv(out / "table.csv", t2)
        plot_table2(t2, out / "table.png")
        fam = families_markdown(t2)
        if fam:
            (out / "families.md").write_text(fam.lstrip("\n"))
            plot_families(t2, out / "families.png")
    t3 = [j for j in jobs if j["protocol"] == "table3"]
    if t3:
        names = [j["model"] for j in t3 if j["mode"] == "constrained"]
        pair = compare or (
            ["vcgs", "graspnet"] if {"vcgs", "graspnet"} <= set(names) else names[:2]
        )
        test = None
        if len(pair) == 2 and set(pair) <= set(names):
            pick = {j["model"]: j for j in t3 if j["mode"] == "constrained"}
            test = wilcoxon_fewer(pick[pair[0]], pick[pair[1]])
            (out / "wilcoxon.json").write_text(json.dumps(test, indent=2) + "\n")
        elif compare:
            raise ValueError(f"--compare: expected two models among {names}, got {compare}")
        md = table3_markdown(t3, test)
        text += md
        (out / "table3.md").write_text(md)
        _write_csv(out / "table3.csv", t3)
    return text


def picture(root: Roots, path: Path) -> Path:
    """Draw the grasps the constrained Table II jobs under ``root`` executed on one target.

    The jobs of the smallest budget are compared on one target: among those every job executed
    grasps on with an area of 5-30 % of the cloud, the one of median success (the mean over the
    jobs of the share held), so the picture shows a typical small area
    (:func:`cgs.viz.compare.pick_target`).
    """
    import numpy as np

    from cgs.data import CongStore
    from cgs.evaluation.targets import load_target
    from cgs.viz.compare import Panel, draw_comparison_png, pick_target

    jobs = [
        j
        for j in collect(root)
        if j["protocol"] == "table2"
        and j["mode"] == "constrained"
        and (Path(j["run"]) / "executed.npz").is_file()
    ]
    if not jobs:
        names = ", ".join(str(r) for r in _roots(root))
        raise ValueError(f"--picture: no constrained Table II job with executed.npz under {names}")
    _refuse_twins(jobs)
    budget = min(int(j["budget"]) for j in jobs)
    jobs = [j for j in jobs if int(j["budget"]) == budget]
    done = {j["model"]: dict(np.load(Path(j["run"]) / "executed.npz")) for j in jobs}
    per_target = {
        j["model"]: list(csv.DictReader((Path(j["run"]) / "per_target.csv").open())) for j in jobs
    }
    shares = {int(r["target"]): float(r["share"]) for rows in per_target.values() for r in rows}
    held: dict[int, list[float]] = {}
    for d in done.values():
        for t_id in np.unique(d["target"]):
            held.setdefault(int(t_id), []).append(float(d["success"][d["target"] == t_id].mean()))
    success = {t_id: float(np.mean(v)) for t_id, v in held.items()}
    index = pick_target([d["target"] for d in done.values()], shares, success)
    store = CongStore(jobs[0]["store"], split="all")
    t = load_target(store, index, "constrained", 0.02)
    panels = []
    for j in jobs:
        d = done[j["model"]]
        sel = d["target"] == index
        row = next(r for r in per_target[j["model"]] if int(r["target"]) == index)
        held = int(d["success"][sel].sum())
        panels.append(
            Panel(
                f"{j['model']}: {held}/{int(sel.sum())} held, "
                f"{row['kept']}/{row['sampled']} on target",
                t.T_cam_obj @ d["poses"][sel].astype(np.float64),
                d["success"][sel],
            )
        )
    title = (
        f"{t.object_name}, target area {shares[index]:.0%} of the cloud: the top "
        f"{max(len(p.grasps) for p in panels)} of {budget} sampled grasps each, shake-tested"
    )
    return draw_comparison_png(path, t.points, t.mask, panels, title=title)


def main(argv: list[str] | None = None) -> None:
    """Command-line entry point."""
    parser = argparse.ArgumentParser(prog="python -m cgs.report", description=__doc__)
    parser.add_argument(
        "dir",
        type=Path,
        nargs="+",
        help="folder(s) holding benchmark jobs (searched recursively)",
    )
    parser.add_argument(
        "--out", type=Path, default=None, help="folder for the tables (default: the one dir)"
    )
    parser.add_argument("--compare", nargs=2, metavar=("A", "B"), help="Table III: test A < B")
    parser.add_argument(
        "--picture",
        type=Path,
        default=None,
        help="also draw the grasps each constrained job executed on one target to this PNG",
    )
    args = parser.parse_args(argv)
    for d in args.dir:
        if not d.is_dir():
            parser.error(f"dir: no such folder {d}")
    if args.out is None and len(args.dir) > 1:
        parser.error(f"--out: expected a folder for the tables of {len(args.dir)} dirs, got none")
    out = args.out or args.dir[0]
    try:
        text = report(args.dir, out, args.compare)
    except ValueError as err:
        parser.error(str(err))
    print(text, end="")
    print(f"wrote the tables to {out}")
    if args.picture is not None:
        try:
            print(f"wrote the picture {picture(args.dir, args.picture)}")
        except ValueError as err:
            parser.error(str(err))


if __name__ == "__main__":
    main()
