"""The two benchmark protocols, object by object, and their summaries.

Table II (paper): per target, sample ``budget`` grasps (timed: sampling + scoring), keep the
on-target ones (constrained mode), execute the ``top_k`` best by score in the shake test.
Table III (the paper's real-robot protocol, simulated): per target, ``round_size`` grasps at a
time; the best on-target grasp of a round is executed; stop at the first success or after
``max_sampled`` grasps.

Each object's rows are handed to ``on_object`` as soon as its shake tests are done, so an
interrupted run resumes from the objects it finished (see :mod:`cgs.benchmark`).
"""

from __future__ import annotations

import inspect
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from tqdm.auto import tqdm

from cgs.data.objects.procedural import HELDOUT_FAMILIES
from cgs.data.tabletop import crosses_plane
from cgs.evaluation.config import BenchmarkConfig
from cgs.evaluation.metrics import (
    SHARE_BINS,
    match_grasps,
    mean_of,
    pooled,
    ratio_with_interval,
    share_bin,
    wilson_interval,
)
from cgs.evaluation.samplers import as_result
from cgs.evaluation.targets import Target, load_target
from cgs.geometry import on_target
from cgs.sampling.base import SampleResult
from cgs.sampling.scene import collision_aware_order
from cgs.sim.episode import Outcome

__all__ = ["TABLE_COLLISION", "run_protocol", "summarize"]

Rows = list[dict[str, Any]]

TABLE_COLLISION = "table_collision"
"""The outcome of an executed grasp of a tabletop view whose open gripper reaches below the
table: a failure, counted apart from the shake test's outcomes (the shake test simulates the
hand and the object, not the table, so such grasps are not simulated)."""


EXECUTED_POSES = "_executed_poses"
EXECUTED_SUCCESS = "_executed_success"
"""Table II rows carry the executed grasps (object frame, flattened 4 x 4) and their outcomes
under these keys; they are kept out of ``per_target.csv``."""


def _takes(sampler: Any, key: str) -> bool:
    """Whether ``sampler.sample`` accepts ``key=`` (the learned samplers take ``plane`` and
    ``viewpoint``)."""
    try:
        params = inspect.signature(sampler.sample).parameters
    except (TypeError, ValueError):
        return False
    return key in params or any(p.kind is p.VAR_KEYWORD for p in params.values())


def _sample(sampler: Any, t: Target, num: int, seed: int) -> tuple[SampleResult, float]:
    kwargs: dict[str, Any] = (
        {"positives": t.positives} if getattr(sampler, "needs_positives", False) else {}
    )
    if t.plane is not None and _takes(sampler, "plane"):
        kwargs["plane"] = t.plane  # a tabletop view: the sampler knows the table, as cgs.sample
    if _takes(sampler, "viewpoint"):
        kwargs["viewpoint"] = np.zeros(3)  # clouds are in the camera frame, as a depth image's
    start = time.perf_counter()
    res = as_result(sampler.sample(t.points, t.mask, num, seed=seed, **kwargs))
    return res, time.perf_counter() - start


def _row(t: Target, mode: str) -> dict[str, Any]:
    return {
        "target": t.index,
        "area": t.area,
        "object_id": t.object_id,
        "object_name": t.object_name,
        "view_id": t.view_id,
        "view_kind": t.view_kind,
        "family": t.family,
        "heldout_family": t.family in HELDOUT_FAMILIES,
        "share": t.share,
        "share_bin": share_bin(t.share) if mode == "constrained" else "whole view",
        "radius": t.radius,
        "positives": len(t.positives),
    }


def _match(row: dict[str, Any], considered: np.ndarray, t: Target, bench: BenchmarkConfig) -> None:
    near, covered = match_grasps(considered, t.positives, bench.match_d, bench.match_deg)
    row["considered"] = len(considered)
    row["near_positive"] = int(near.sum())
    row["covered"] = int(covered.sum())
    row["coverage"] = float(covered.mean()) if len(covered) else float("nan")


def _table2_target(
    sampler: Any, t: Target, budget: int, seed: int, mode: str, bench: BenchmarkConfig
) -> tuple[dict[str, Any], np.ndarray]:
    """Sample, keep, rank; returns the row and the grasps to execute: the ``top_k`` ranked ones
    followed by ``random_k`` kept ones drawn at random (``row["_n_top"]`` tells them apart)."""
    res, seconds = _sample(sampler, t, budget, seed)
    on = np.asarray(on_target(res.grasps, t.points[t.mask], d=bench.on_target_d), bool)
    pool = res.select(on) if mode == "constrained" else res
    chosen = pool.top(bench.top_k)
    rng = np.random.default_rng(seed)
    n_rand = min(bench.random_k, len(pool.grasps))
    pick = rng.choice(len(pool.grasps), n_rand, replace=False)
    rand = pool.grasps[pick]
    assert pool.collides is not None and chosen.collides is not None
    assert pool.snapped is not None and chosen.snapped is not None
    row = _row(t, mode)
    row.update(
        sampled=len(res.grasps),
        kept=int(on.sum()),
        kept_free=int((~pool.collides).sum()),
        executed=len(chosen.grasps),
        executed_flagged=int(chosen.collides.sum()),
        successes=0,
        executed_random=n_rand,
        successes_random=0,
        seconds=seconds,
    )
    row["_n_top"] = len(chosen.grasps)
    row["_snapped"] = np.concatenate([chosen.snapped, pool.snapped[pick]])
    _match(row, pool.grasps, t, bench)
    return row, np.concatenate([chosen.grasps, rand])


def _table3_target(
    sampler: Any, t: Target, seed: int, mode: str, bench: BenchmarkConfig
) -> tuple[dict[str, Any], np.ndarray, list[int]]:
    """Sample all rounds at once (the grasps are i.i.d., so this equals drawing them round by
    round) and pick each round's best on-target grasp; the shake test decides where to stop."""
    res, seconds = _sample(sampler, t, bench.max_sampled, seed)
    on = np.asarray(on_target(res.grasps, t.points[t.mask], d=bench.on_target_d), bool)
    picks, ends = [], []
    for a in range(0, len(res.grasps), bench.round_size):
        idx = np.arange(a, min(a + bench.round_size, len(res.grasps)))
        ok = idx[on[idx]]
        if len(ok):
            assert res.collides is not None
            picks.append(int(ok[collision_aware_order(res.scores[ok], res.collides[ok])[0]]))
            ends.append(int(idx[-1] + 1))
    row = _row(t, mode)
    row.update(sampled=len(res.grasps), kept=int(on.sum()), executed=0, successes=0)
    row["seconds"] = seconds
    row["_on"] = on
    row["_grasps"] = res.grasps
    return row, res.grasps[picks], ends


def _finish_table3(row: dict[str, Any], success: np.ndarray, ends: list[int]) -> None:
    """Walk the rounds: stop at the first held grasp."""
    on, grasps = row.pop("_on"), row.pop("_grasps")
    hit = np.flatnonzero(success)
    if len(hit):
        k = int(hit[0])
        row.update(sampled=ends[k], executed=k + 1, successes=1)
    else:
        row.update(sampled=len(grasps), executed=len(ends), successes=0)
    n = row["sampled"]
    row["kept"] = int(on[:n].sum())
    row["_considered"] = grasps[:n][on[:n]]


def run_protocol(
    store: Any,
    sampler: Any,
    targets: dict[int, list[int]],
    sim_cfg: Any,
    bench: BenchmarkConfig,
    budget: int,
    seed: int,
    mode: str,
    done: dict[int, Rows] | None = None,
    on_object: Callable[[int, Rows], None] | None = None,
    progress: bool = True,
) -> Rows:
    """Run ``bench.protocol`` on every target; returns one row per target (store order).

    Args:
        store: the :class:`cgs.data.CongStore`.
        sampler: a sampler (see :mod:`cgs.evaluation.samplers`), already loaded.
        targets: store indices grouped by object row (:func:`select_targets`).
        sim_cfg: the :class:`cgs.sim.SimConfig` of the shake test.
        bench: the protocol.
        budget: Table II grasps per target (Table III uses ``bench.max_sampled``).
        seed: target ``i`` is sampled with seed ``seed + i`` (order independent).
        mode: "constrained" or "unconstrained".
        done: rows of objects finished by an interrupted run (skipped).
        on_object: called with (object row, its rows) after each object's shake tests.
        progress: tqdm bars.
    """
    from cgs.sim import evaluate_grasps

    done = done or {}
    rows: Rows = []
    todo = [o for o in targets if o not in done]
    n_todo = sum(len(targets[o]) for o in todo)
    bar = tqdm(total=n_todo, desc=f"{bench.protocol} targets", disable=not progress)
    for obj in targets:
        if obj in done:
            rows.extend(done[obj])
            continue
        obj_rows: Rows = []
        executed: list[np.ndarray] = []
        on_table: list[np.ndarray] = []  # executed grasps reaching below a tabletop view's table
        ends: list[list[int]] = []
        for i in targets[obj]:
            t = load_target(store, i, mode, bench.on_target_d)
            if bench.protocol == "table2":
                row, chosen = _table2_target(sampler, t, budget, seed + i, mode, bench)
            else:
                row, chosen, e = _table3_target(sampler, t, seed + i, mode, bench)
                ends.append(e)
                row["_target"] = t
            obj_rows.append(row)
            chosen = chosen.reshape(-1, 4, 4)
            if t.plane is not None and len(chosen):
                on_table.append(crosses_plane(chosen, t.plane, store.gripper))
            else:
                on_table.append(np.zeros(len(chosen), bool))
            # Grasps come back in the cloud's (camera) frame; the simulator wants the object's.
            executed.append(np.linalg.inv(t.T_cam_obj) @ chosen)
            bar.update(1)
        flat = np.concatenate(executed) if executed else np.zeros((0, 4, 4))
        table = np.concatenate(on_table) if on_table else np.zeros(0, bool)
        success = np.zeros(len(flat), bool)
        outcome = np.full(len(flat), -1, np.int8)  # -1: reached below the table, not simulated
        sim = np.flatnonzero(~table)
        if len(sim):
            result = evaluate_grasps(
                store.sim_object(obj),
                flat[sim],
                sim_cfg,
                seed=seed,
                workers=bench.workers,
                progress=False,
            )
            success[sim] = np.asarray(result.success, bool)
            outcome[sim] = np.asarray(result.outcome, np.int8)
        offset = 0
        for k, (row, g) in enumerate(zip(obj_rows, executed, strict=True)):
            s = success[offset : offset + len(g)]
            o = outcome[offset : offset + len(g)]
            offset += len(g)
            if bench.protocol == "table2":
                n_top = row.pop("_n_top")
                snapped = row.pop("_snapped")
                row["successes"] = int(s[:n_top].sum())
                row["successes_random"] = int(s[n_top:].sum())
                row["executed_snapped"] = int(snapped[:n_top].sum())
                row["executed_random_snapped"] = int(snapped[n_top:].sum())
                row["successes_snapped"] = int(s[:n_top][snapped[:n_top]].sum())
                row["successes_random_snapped"] = int(s[n_top:][snapped[n_top:]].sum())
                for out in Outcome:
                    row[f"outcome_{out.name.lower()}"] = int((o[:n_top] == out).sum())
                row[f"outcome_{TABLE_COLLISION}"] = int((o[:n_top] == -1).sum())
                # What was executed, object frame (the benchmark writes it to executed.npz).
                row[EXECUTED_POSES] = np.asarray(g[:n_top], np.float64).reshape(-1, 16).tolist()
                row[EXECUTED_SUCCESS] = [bool(x) for x in s[:n_top]]
            else:
                t = row.pop("_target")
                _finish_table3(row, s, ends[k])
                _match(row, row.pop("_considered"), t, bench)
        if on_object is not None:
            on_object(obj, obj_rows)
        rows.extend(obj_rows)
    bar.close()
    return rows


def _snapped(rows: Rows) -> dict[str, Any]:
    """The executed grasps the sampler's snap had moved (:mod:`cgs.sampling.snap`) against
    the others: counts and pooled success, top-k and random-k apart (None where there were
    none, so that ``metrics.json`` stays strict JSON)."""

    def rate(k: int, n: int) -> float | None:
        return k / n if n else None

    out: dict[str, Any] = {}
    for kind, suffix in (("top", ""), ("random", "_random")):
        n_all = int(sum(r.get(f"executed{suffix}", 0) for r in rows))
        k_all = int(sum(r.get(f"successes{suffix}", 0) for r in rows))
        n_s = int(sum(r.get(f"executed{suffix}_snapped", 0) for r in rows))
        k_s = int(sum(r.get(f"successes{suffix}_snapped", 0) for r in rows))
        out[kind] = {
            "executed": n_all,
            "snapped": n_s,
            "success_snapped": rate(k_s, n_s),
            "success_not_snapped": rate(k_all - k_s, n_all - n_s),
        }
    return out


def _outcomes(rows: Rows) -> dict[str, Any]:
    """What became of the executed (top-k) grasps: counts and shares of each outcome."""
    n = sum(r["executed"] for r in rows)
    out: dict[str, Any] = {}
    for name in [o.name.lower() for o in Outcome] + [TABLE_COLLISION]:
        c = int(sum(r.get(f"outcome_{name}", 0) for r in rows))
        out[name] = {"count": c, "share": c / n if n else float("nan")}
    return out


def _groups(rows: Rows, key: str, bench: BenchmarkConfig) -> dict[str, Any]:
    """Success and kept ratio of the targets grouped by ``row[key]`` (view kind, family split)."""
    out: dict[str, Any] = {}
    for value in sorted({str(r.get(key)) for r in rows}):
        r = [x for x in rows if str(x.get(key)) == value]
        if bench.protocol == "table2":
            success = ratio_with_interval(r, "successes", "executed", bench.bootstrap)
        else:  # Table III: the share of targets with a success
            k = int(sum(x["successes"] for x in r))
            success = {"value": k / len(r), "ci95": list(wilson_interval(k, len(r)))}
        out[value] = {
            "n_objects": len({x["object_id"] for x in r}),
            "n_targets": len(r),
            "success_rate": success,
            "kept_ratio": ratio_with_interval(r, "kept", "sampled", bench.bootstrap, seed=1),
        }
    return out


def _bins(rows: Rows, bench: BenchmarkConfig) -> list[dict[str, Any]]:
    out = []
    for label, _, _ in SHARE_BINS:
        r = [x for x in rows if x["share_bin"] == label]
        out.append(
            {
                "share": label,
                "n_targets": len(r),
                "kept_ratio": pooled(r, "kept", "sampled") if r else float("nan"),
                "success_rate": pooled(r, "successes", "executed") if r else float("nan"),
                "coverage": mean_of(r, "coverage", lambda x: x["positives"] > 0),
            }
        )
    return out


def summarize(rows: Rows, bench: BenchmarkConfig) -> dict[str, Any]:
    """The job's figures from its per-target rows (fractions 0-1, 95 % intervals).

    success_rate, kept_ratio and precision are pooled over grasps (successes / executed, kept /
    sampled, near a positive / considered); their intervals are percentile bootstraps over the
    targets, so correlated grasps of one target move together. coverage is the mean over
    targets with positives of the share of positives matched. Table III adds the share of
    targets with a success (Wilson interval: one trial per target) and grasps sampled.
    """
    b, n = bench.bootstrap, len(rows)
    m: dict[str, Any] = {
        "n_objects": len({r["object_id"] for r in rows}),
        "n_targets": n,
        "n_executed": int(sum(r["executed"] for r in rows)),
        "inference_time_s": mean_of(rows, "seconds"),
    }
    if bench.protocol == "table2":
        m["success_rate"] = ratio_with_interval(rows, "successes", "executed", b)
        m["outcomes"] = _outcomes(rows)
        if sum(r.get("executed_random", 0) for r in rows):
            m["random_success_rate"] = ratio_with_interval(
                rows, "successes_random", "executed_random", b, seed=4
            )
        m["executed_flagged"] = int(sum(r.get("executed_flagged", 0) for r in rows))
        m["snapped"] = _snapped(rows)
    else:
        k = int(sum(r["successes"] for r in rows))
        m["success_rate"] = {
            "value": k / n if n else float("nan"),
            "ci95": list(wilson_interval(k, n)),
        }
        m["grasps_sampled"] = int(sum(r["sampled"] for r in rows))
        m["grasps_sampled_per_target"] = mean_of(rows, "sampled")
        m["lower_bound_sampled"] = bench.round_size * n
    m["kept_ratio"] = ratio_with_interval(rows, "kept", "sampled", b, seed=1)
    m["precision"] = ratio_with_interval(rows, "near_positive", "considered", b, seed=2)
    has_pos = [r for r in rows if r["positives"] > 0]
    lo_hi = [float("nan"), float("nan")]
    if has_pos:
        vals = np.array([r["coverage"] for r in has_pos])
        idx = np.random.default_rng(3).integers(0, len(vals), size=(b, len(vals)))
        lo_hi = [float(x) for x in np.percentile(vals[idx].mean(1), [2.5, 97.5])]
    m["coverage"] = {"value": mean_of(has_pos, "coverage"), "ci95": lo_hi}
    m["targets_with_no_kept_grasp"] = int(sum(r["kept"] == 0 for r in rows))
    m["by_area_share"] = _bins(rows, bench)
    m["by_view_kind"] = _groups(rows, "view_kind", bench)
    split = [dict(r, family_split="held-out" if r.get("heldout_family") else "seen") for r in rows]
    m["by_family_split"] = _groups(split, "family_split", bench)
    m["intervals"] = f"95 % percentile bootstrap over targets ({b} resamples)" + (
        "; Table III success: Wilson score" if bench.protocol == "table3" else ""
    )
    return m
