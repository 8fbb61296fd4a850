"""Constrained-sampling benchmark (paper Tables II and III): ``python -m cgs.benchmark``.

``python -m cgs.benchmark -m budget=100,500,5000,10000`` runs the shipped VCGS (ranked by the
shipped evaluator) on the default benchmark set: held-out built-in objects generated on first
use into ``benchmark_set.path`` (``conf/benchmark.yaml``) and cached. For each target area:
sample ``budget`` grasps (timed: sampling + scoring), keep those whose center point lies within
``benchmark.on_target_d`` of the area (kept ratio), execute the ``top_k`` best in the MuJoCo
shake test (success rate); ``benchmark=table3`` runs the real-robot protocol instead
(:mod:`cgs.evaluation.protocol`). Each job writes ``metrics.json``, ``per_target.csv``,
``benchmark.png`` and ``executed.npz`` (Table II: the executed grasps and their outcomes) into
its folder; a job whose folder already holds the results of the same
configuration is skipped, and an interrupted job resumes from its finished objects.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
from pathlib import Path
from typing import Any, cast

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from cgs.evaluation.config import MODES, BenchmarkConfig
from cgs.schemas import register_all

OUTPUTS = ("metrics.json", "per_target.csv", "benchmark.png", "executed.npz")
"""The files a benchmark job writes into its folder."""

PARTIAL = "targets.partial.jsonl"
"""Rows of the objects an unfinished job has done (removed when the job finishes)."""


def check_run_args(cfg: DictConfig) -> tuple[int, int]:
    """The door check of the top-level keys, before any work starts.

    Returns:
        (budget, seed) as ints.

    Raises:
        ValueError: ``store`` left at ``???`` or empty (null means the default set),
            ``budget`` not a whole number >= 1 (``2.5``, ``abc``, 0, negative), ``seed`` not a
            whole number >= 0, ``mode`` not constrained|unconstrained, each naming the key.
    """
    from cgs.geometry._checks import check_count

    if OmegaConf.is_missing(cfg, "store") or cfg.get("store") == "":
        raise ValueError(
            "store: expected the path of a CONG store (store=PATH), or store=null for the "
            "default benchmark set, got none"
        )
    budget = check_count(_plain(cfg, "budget"), "budget", 1)
    seed = check_count(_plain(cfg, "seed"), "seed", 0)
    mode = cfg.get("mode", "constrained")
    if mode not in MODES:
        raise ValueError(f"mode: expected one of {list(MODES)}, got {mode!r}")
    if cfg.get("out"):
        _check_out(Path(cfg.out))
    return budget, seed


def _check_out(out: Path) -> None:
    """Refuse an ``out`` whose files of our names are not a benchmark's (never overwrite them)."""
    if out.exists() and not out.is_dir():
        raise ValueError(f"out: expected a folder for the benchmark results, got a file: {out}")
    ours = False
    try:
        ours = "sampler" in json.loads((out / "metrics.json").read_text())
    except (OSError, ValueError, TypeError):
        pass
    clash = [n for n in OUTPUTS if (out / n).exists()]
    if clash and not ours:
        raise ValueError(
            f"out: {out} already holds {clash}, which are not a benchmark's results; choose "
            "another out= (nothing was written)"
        )


def _plain(cfg: DictConfig, key: str) -> Any:
    v = cfg.get(key)
    if isinstance(v, str):  # "abc" from the command line; "12" stays an error too: a typo
        raise ValueError(f"{key}: expected a whole number, got the string {v!r}")
    return v


def open_store(cfg: DictConfig) -> Any:
    """The :class:`cgs.data.CongStore` to evaluate: ``store=`` or the default benchmark set.

    The default set (``benchmark_set`` in ``conf/benchmark.yaml``) is generated on first use
    with a progress bar, the way the default training store is (resumable).
    """
    from cgs.data import CongStore

    if cfg.get("store") is not None:
        path = Path(str(cfg.store)).expanduser()
        if not path.exists():
            raise ValueError(
                f"store: expected the path of a CONG store, got {path}, which does not exist"
            )
        return CongStore(path)
    from cgs.train import ensure_store

    node = OmegaConf.to_container(cfg.benchmark_set, resolve=True)
    assert isinstance(node, dict)
    node["path"] = str(Path(str(node["path"])).expanduser())
    print(f"benchmark set: {node['path']} (generated on first use; resumable)", flush=True)
    return CongStore(ensure_store(node, command="python -m cgs.benchmark (its benchmark set)"))


def job_key(cfg: DictConfig, store: Any, budget: int, seed: int, sampler: Any = None) -> str:
    """A hash of everything that decides a job's results (store, sampler and its weights,
    protocol, sim)."""
    weights = getattr(sampler, "weights", None)
    parts = {
        "store": str(Path(store.path).resolve()),
        "store_config": store.attrs.get("config_hash"),
        "sampler": OmegaConf.to_container(cfg.sampler, resolve=True),
        "benchmark": OmegaConf.to_container(cfg.benchmark, resolve=True),
        "sim": OmegaConf.to_container(cfg.sim, resolve=True),
        "mode": str(cfg.mode),
        "budget": budget,
        "seed": seed,
    }
    if callable(weights):
        parts["weights"] = weights()
    return hashlib.sha256(json.dumps(parts, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _finished(out: Path, key: str) -> dict[str, Any] | None:
    try:
        m = json.loads((out / "metrics.json").read_text())
    except (OSError, ValueError):
        return None
    return m if isinstance(m, dict) and m.get("key") == key else None


def _load_partial(path: Path, key: str) -> dict[int, list[dict[str, Any]]]:
    """Rows of finished objects from an interrupted job of the same key (a cut last line is
    dropped)."""
    done: dict[int, list[dict[str, Any]]] = {}
    try:
        lines = path.read_text().splitlines()
    except OSError:
        return done
    if not lines or lines[0] != json.dumps({"key": key}):
        return done
    for line in lines[1:]:
        try:
            rec = json.loads(line)
        except ValueError:
            break
        done[int(rec["object"])] = rec["rows"]
    return done


def run(cfg: DictConfig) -> dict[str, Any]:
    """Run one benchmark job and return its metrics (see the module docstring)."""
    from cgs.evaluation.protocol import run_protocol, summarize
    from cgs.evaluation.samplers import prepare_sampler
    from cgs.evaluation.targets import select_targets

    budget, seed = check_run_args(cfg)
    mode = str(cfg.get("mode", "constrained"))
    bench = cast(BenchmarkConfig, OmegaConf.to_object(cfg.benchmark))
    sim_cfg: Any = OmegaConf.to_object(cfg.sim)
    # Door checks first: a given store and its split, then the sampler's weights; only then
    # may the default set be generated.
    store = open_store(cfg) if cfg.get("store") is not None else None
    if store is not None:
        targets = select_targets(store, bench.split, bench.num_areas, mode, bench.views, bench.pick)
    sampler = prepare_sampler(instantiate(cfg.sampler))
    if store is None:
        store = open_store(cfg)
        targets = select_targets(store, bench.split, bench.num_areas, mode, bench.views, bench.pick)
    out = Path(cfg.out) if cfg.get("out") else Path(HydraConfig.get().runtime.output_dir)
    key = job_key(cfg, store, budget, seed, sampler)
    if not cfg.get("force") and (old := _finished(out, key)) is not None:
        print(f"{out}: finished already (same configuration); skipped (force=true reruns it)")
        return {**old, "skipped": True}

    out.mkdir(parents=True, exist_ok=True)
    partial = out / PARTIAL
    done = _load_partial(partial, key)
    if not done:
        partial.write_text(json.dumps({"key": key}) + "\n")

    def keep(obj: int, rows: list[dict[str, Any]]) -> None:
        with partial.open("a") as f:
            f.write(json.dumps({"object": obj, "rows": rows}) + "\n")

    load_start = os.getloadavg()[0]
    rows = run_protocol(
        store, sampler, targets, sim_cfg, bench, budget, seed, mode, done, keep, cfg.progress
    )
    name = _model_name(cfg, sampler)
    metrics: dict[str, Any] = {
        "model": name,
        "sampler": name,
        "mode": mode,
        "protocol": bench.protocol,
        "budget": budget if bench.protocol == "table2" else bench.max_sampled,
        "top_k": bench.top_k,
        **summarize(rows, bench),
        "sim": str(cfg.sim.get("name", "?")),
        "store": str(store.path),
        "seed": seed,
        "key": key,
        "load_average": [load_start, os.getloadavg()[0]],
        "cpu_count": os.cpu_count(),
    }
    _write(out, metrics, rows)
    partial.unlink(missing_ok=True)
    return metrics


def _model_name(cfg: DictConfig, sampler: Any) -> str:
    """The sampler's name, with its ranking when it is not the shipped one: ``vcgs-paper``
    (``sampler.collision_check=false``: the evaluator's score alone), ``vcgs+snap`` (raw grasps
    snapped free, :mod:`cgs.sampling.snap`), ``vcgs+refine5``,
    ``vcgs+refine5+rerank`` (the re-ranker on), ``vcgs+refine5x1+rerank`` (1 round of
    refinement instead of the shipped :data:`cgs.sampling.api.SHIPPED_REFINE_ROUNDS`)."""
    from cgs.sampling.api import SHIPPED_REFINE_ROUNDS

    name = str(getattr(sampler, "name", type(sampler).__name__))
    if HydraConfig.initialized():
        choice = HydraConfig.get().runtime.choices.get("sampler")
        if choice and choice not in ("model",):
            name = str(choice)
    if getattr(sampler, "collision_check", True) is False:
        name += "-paper"
    elif getattr(sampler, "snap", False):
        name += "+snap"
    if getattr(sampler, "refine", 0):
        name += f"+refine{int(sampler.refine)}"
        rounds = int(getattr(sampler, "refine_rounds", SHIPPED_REFINE_ROUNDS))
        if rounds != SHIPPED_REFINE_ROUNDS:
            name += f"x{rounds}"
    if getattr(sampler, "rerank", False) and getattr(sampler, "collision_check", True):
        name += "+rerank"
    return name


def _write(out: Path, metrics: dict[str, Any], rows: list[dict[str, Any]]) -> None:
    import numpy as np

    from cgs.evaluation.protocol import EXECUTED_POSES, EXECUTED_SUCCESS

    out.mkdir(parents=True, exist_ok=True)
    executed = [(r["target"], r.pop(EXECUTED_POSES, []), r.pop(EXECUTED_SUCCESS, [])) for r in rows]
    # The executed grasps per target, object frame (float32: 0.1 um), what `cgs.report --picture` draws.
    np.savez_compressed(
        out / "executed.npz",
        target=np.asarray([t for t, p, _ in executed for _ in p], np.int64),
        poses=np.asarray([q for _, p, _ in executed for q in p], np.float32).reshape(-1, 4, 4),
        success=np.asarray([x for _, _, s in executed for x in s], bool),
    )
    with (out / "per_target.csv").open("w", newline="") as f:
        # Every column of any row (a job resumed across versions may have rows without some).
        fields = list(dict.fromkeys(k for r in rows for k in r))
        writer = csv.DictWriter(f, fieldnames=fields, restval="")
        writer.writeheader()
        writer.writerows(rows)
    _plot(out / "benchmark.png", metrics, rows)
    tmp = out / "metrics.json.tmp"  # written last: its presence means the job finished
    tmp.write_text(json.dumps(metrics, indent=2) + "\n")
    tmp.replace(out / "metrics.json")


def _plot(path: Path, metrics: dict[str, Any], rows: list[dict[str, Any]]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.2))
    kept = [r["kept"] / r["sampled"] for r in rows if r["sampled"]]
    shares = [r["share"] for r in rows if r["sampled"]]
    axes[0].scatter(shares, kept, s=6, color="tab:blue")
    axes[0].set(xlabel="area's share of the cloud", ylabel="kept ratio", xlim=(0, 1), ylim=(0, 1))
    bins = metrics["by_area_share"]
    axes[1].bar([b["share"] for b in bins], [b["success_rate"] for b in bins], color="tab:green")
    axes[1].set(xlabel="area's share of the cloud", ylabel="success rate", ylim=(0, 1))
    fig.suptitle(
        f"{metrics['model']} {metrics['mode']}, budget {metrics['budget']}: success "
        f"{metrics['success_rate']['value']:.2f}, kept {metrics['kept_ratio']['value']:.2f}, "
        f"{metrics['inference_time_s'] * 1000:.0f} ms/target"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


@hydra.main(config_path="pkg://cgs.conf", config_name="benchmark", version_base="1.3")
def main(cfg: DictConfig) -> float:
    """Hydra entry point; returns the success rate for sweepers."""
    m = run(cfg)
    s, k = m["success_rate"], m["kept_ratio"]
    print(
        f"{m['model']} {m['mode']} budget {m['budget']}: success {s['value']:.3f} "
        f"[{s['ci95'][0]:.3f}, {s['ci95'][1]:.3f}] of {m['n_executed']} executed grasps on "
        f"{m['n_targets']} targets ({m['n_objects']} objects), kept {k['value']:.3f}, coverage "
        f"{m['coverage']['value']:.3f}, {1000 * m['inference_time_s']:.0f} ms per target"
    )
    for key in ("by_view_kind", "by_family_split"):
        groups = m.get(key, {})
        if len(groups) > 1:  # say it apart only where the set has both kinds
            print(
                f"  {key[3:].replace('_', ' ')}: "
                + "; ".join(
                    f"{g} {v['success_rate']['value']:.3f} ({v['n_objects']} objects, "
                    f"{v['n_targets']} targets, kept {v['kept_ratio']['value']:.3f})"
                    for g, v in groups.items()
                )
            )
    print(json.dumps({k: v for k, v in m.items() if k != "by_area_share"}, sort_keys=True))
    return float(s["value"])


if __name__ == "__main__":
    register_all()
    main()
