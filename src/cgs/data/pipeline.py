"""The generation pipeline: objects -> grasps -> labels -> clouds -> CONG -> shards -> Zarr.

:func:`generate` is what ``python -m cgs.generate`` runs. It is resumable at any point:

1. Every object is processed by one worker into a shard (:mod:`cgs.data.record`), written
   atomically with a checksum; objects that cannot be used get a skip file with the reason.
   Existing valid shards are kept; missing, foreign or corrupt ones are (re)generated.
2. Shards are merged into the Zarr store in object order, each merge committed atomically
   (:class:`cgs.data.store.CongStoreWriter`); merged shards are deleted unless ``keep_shards``.

Kill it at any moment and run it again: finished shards and committed objects are kept, partial
writes are discarded, and the result is identical to an uninterrupted run, because every object
draws its randomness from ``SeedSequence([seed, object_index])`` alone.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import multiprocessing as mp
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any

import numpy as np
from tqdm.auto import tqdm

from cgs.data.config import TABLETOP_FIELDS, GenerateConfig
from cgs.data.cong import target_areas
from cgs.data.grasps import (
    OUTCOME_COLLISION,
    SOURCE_CANDIDATE,
    SOURCE_IMPORTED,
    SOURCE_PERTURBED,
    LabelledGrasps,
    gripper_collides,
    label_grasps,
    perturb_grasps,
    sample_antipodal_grasps,
)
from cgs.data.objects import ObjectAsset, ObjectLoadError, ObjectSet, make_object_set
from cgs.data.record import (
    ObjectRecord,
    ShardError,
    read_shard,
    shard_paths,
    write_json_atomic,
    write_shard,
)
from cgs.data.render import render_views
from cgs.data.split import assign_splits
from cgs.data.store import SHARDS_MARKER, CongStoreWriter, prepare_out_folder
from cgs.data.tabletop import TabletopViewError, crosses_plane, render_tabletop_views
from cgs.data.verify import merge_problems, pending_repair, repair_store, scan_chunks
from cgs.geometry import center_points, check_cloud

__all__ = ["STAGES", "config_hash", "generate", "process_object", "sim_config_from"]

log = logging.getLogger(__name__)

STAGES = ("load", "sample", "label", "render", "cong", "write")
"""Timed stages, reported per object and in the summary."""


def config_hash(cfg: GenerateConfig) -> str:
    """Hash of everything that changes the generated data (not paths, workers or progress)."""
    d = dataclasses.asdict(cfg)
    for k in (
        "out",
        "workers",
        "overwrite",
        "keep_shards",
        "progress",
        "stats",
        "num_jobs",
        "job_index",
        "merge",
        "verify",
    ):
        d.pop(k, None)
    if cfg.label.method != "sim":
        d.pop("sim", None)
    if d.get("gripper") == "panda":  # stores made before the field existed keep their hash
        d.pop("gripper")
    if (d.get("sim") or {}).get("finger_shape") == "box":  # ditto: the default finger shape
        d["sim"].pop("finger_shape")
    d["label"].pop("workers", None)
    d["label"].pop("cache", None)  # labels from a cache are the labels it was made from
    if not cfg.render.tabletop_views:  # stores made before tabletop views keep their hash
        for k in TABLETOP_FIELDS:
            d["render"].pop(k, None)
    if d["render"].get("stable_poses") == "trimesh":  # stores made before 2026-12-25 keep theirs
        d["render"].pop("stable_poses")
    if d["render"].get("flat_on_table") == "skip":  # ditto: flat objects were skipped
        d["render"].pop("flat_on_table")
    if cfg.label.method == "sim" and d["objects"].get("kind") in ("mesh_dir", "procedural"):
        from cgs.sim.objects import MESH_DECOMPOSITION

        d["mesh_decomposition"] = MESH_DECOMPOSITION  # meshes are simulated as their hulls
    return hashlib.sha256(json.dumps(d, sort_keys=True, default=str).encode()).hexdigest()[:16]


def sim_config_from(node: Any) -> Any:
    """A :class:`cgs.sim.SimConfig` from a ``conf/sim`` mapping (or one already built)."""
    from cgs.sim import SimConfig, load_sim_config

    if isinstance(node, SimConfig):
        return node
    if node is None:
        return load_sim_config("paper")
    d = {str(k): v for k, v in dict(node).items() if not str(k).startswith("_")}
    return SimConfig(**d)


def _label_all(
    asset: ObjectAsset,
    cfg: GenerateConfig,
    sim_cfg: Any,
    rng: np.random.Generator,
    surface: np.ndarray,
    index: int,
    timings: dict[str, float],
    cache_dir: Path,
    served: dict[str, int],
) -> LabelledGrasps:
    t = time.perf_counter()
    if asset.grasps is not None and asset.labels is not None:
        imported = LabelledGrasps(
            asset.grasps.astype(np.float32),
            asset.labels.astype(bool),
            np.full(len(asset.grasps), -1, np.int8),
            np.full(len(asset.grasps), SOURCE_IMPORTED, np.int8),
        )
        parts = [imported]
        timings["sample"] += time.perf_counter() - t
        pos = asset.grasps[asset.labels]
        # Hard negatives for imported sets: perturbed positives that collide are sure negatives;
        # the others have no label without simulating, so they are not kept.
        pert = perturb_grasps(pos, cfg.grasps.hard_negatives, cfg.grasps, rng)
        col = gripper_collides(pert, surface, cfg.gripper) if len(pert) else np.zeros(0, bool)
        pert = pert[col]
        parts.append(
            LabelledGrasps(
                pert.astype(np.float32),
                np.zeros(len(pert), bool),
                np.full(len(pert), OUTCOME_COLLISION, np.int8),
                np.full(len(pert), SOURCE_PERTURBED, np.int8),
            )
        )
        timings["sample"] += time.perf_counter() - t
        return LabelledGrasps.concat(parts)
    cand = sample_antipodal_grasps(asset.mesh, cfg.grasps, rng, cfg.gripper, surface)
    timings["sample"] += time.perf_counter() - t
    t = time.perf_counter()
    seed = cfg.label.seed + index
    labels = _label_cache(cfg)
    cached = labels.candidates(asset.name, cand) if labels is not None else None
    if cached is not None:
        ok, outcome = cached
        served["grasps"] += len(cand)
    else:
        ok, outcome = label_grasps(asset, cand, cfg.label, sim_cfg, seed, cfg.gripper, cache_dir)
    timings["label"] += time.perf_counter() - t
    parts = [
        LabelledGrasps(
            cand.astype(np.float32), ok, outcome, np.full(len(cand), SOURCE_CANDIDATE, np.int8)
        )
    ]
    if cfg.grasps.hard_negatives and ok.any():
        t = time.perf_counter()
        pert = perturb_grasps(cand[ok], cfg.grasps.hard_negatives, cfg.grasps, rng)
        col = gripper_collides(pert, surface, cfg.gripper)
        timings["sample"] += time.perf_counter() - t
        t = time.perf_counter()
        p_cached = labels.perturbed(asset.name, pert) if cached is not None else None
        if p_cached is not None:
            p_ok, p_out = p_cached
            served["grasps"] += len(pert)
        else:
            free_ok, free_out = label_grasps(
                asset, pert[~col], cfg.label, sim_cfg, seed + 1_000_003, cfg.gripper, cache_dir
            )
            p_ok = np.zeros(len(pert), bool)
            p_out = np.full(len(pert), OUTCOME_COLLISION, np.int8)
            p_ok[~col], p_out[~col] = free_ok, free_out
        timings["label"] += time.perf_counter() - t
        parts.append(
            LabelledGrasps(
                pert.astype(np.float32), p_ok, p_out, np.full(len(pert), SOURCE_PERTURBED, np.int8)
            )
        )
    return LabelledGrasps.concat(parts)


def _labelled_skip(name: str, reason: str, grasps: LabelledGrasps) -> ObjectLoadError:
    """A skip that keeps the object's labels (``labels``, written into its skip file), so
    that a label cache exported from the store spares simulating it again."""
    from cgs.data.labelcache import simulated_entry

    err = ObjectLoadError(name, reason)
    g = grasps
    entry = simulated_entry(name, g.poses, g.success, g.outcome, g.source)
    if entry is not None:
        err.labels = entry.to_json()  # type: ignore[attr-defined]
    return err


def process_object(
    objects: ObjectSet, index: int, cfg: GenerateConfig, sim_cfg: Any, cache_dir: Path
) -> ObjectRecord:
    """Generate everything for object ``index`` (deterministic given the config and index).

    Raises:
        ObjectLoadError: the object is unusable (reason in the message): it cannot be loaded, the
            simulator refuses its mesh (:class:`cgs.sim.objects.MeshRefusedError`), or it has no
            positive grasp.
    """
    timings = dict.fromkeys(STAGES, 0.0)
    served = {"grasps": 0}  # grasps whose labels came from label.cache
    t = time.perf_counter()
    name = objects.names()[index]
    try:
        asset = objects.load(index)
    except ObjectLoadError:
        raise
    except Exception as e:  # any loader failure is a skip with its reason, never a crash
        raise ObjectLoadError(name, f"{type(e).__name__}: {e}") from None
    try:  # a mesh in millimetres (or broken) would give 50 m grasps: a skip with the reason
        check_cloud(asset.mesh.vertices, "mesh")
    except ValueError as e:
        raise ObjectLoadError(name, f"{e} (objects.scale converts a mesh_dir to metres)") from None
    timings["load"] = time.perf_counter() - t
    rng = np.random.default_rng(np.random.SeedSequence([cfg.seed, index]))
    surface = np.asarray(
        asset.mesh.sample(cfg.grasps.collision_points, seed=int(rng.integers(2**31)))
    )
    refused: tuple[type[Exception], ...] = ()
    if cfg.label.method == "sim":
        from cgs.sim.objects import MeshRefusedError

        refused = (MeshRefusedError,)
    try:
        grasps = _label_all(asset, cfg, sim_cfg, rng, surface, index, timings, cache_dir, served)
    except refused as e:  # a mesh the simulator cannot use: a skip with the reason
        where = asset.meta.get("file", name)
        reason = getattr(e, "reason", str(e))
        raise ObjectLoadError(name, f"refused by the simulator ({where}): {reason}") from None
    positives = np.flatnonzero(grasps.success)
    if len(positives) == 0:
        raise _labelled_skip(
            name, f"no positive grasp among {len(grasps)} (nothing to learn from)", grasps
        )
    t = time.perf_counter()
    points, T, hits = render_views(asset.mesh, cfg.render, rng)
    planes: np.ndarray | None = None
    without_table = False  # a tabletop store's object that no tabletop view keeps
    if cfg.render.tabletop_views:
        planes = np.full((cfg.render.views, 4), np.nan, np.float32)
        try:
            tp, tT, th, tplane = render_tabletop_views(asset.mesh, cfg.render, rng, asset.name)
        except TabletopViewError as e:  # flat on the table in every pose: never a crash
            if cfg.render.flat_on_table == "skip":
                raise _labelled_skip(name, str(e), grasps) from None
            log.warning("%s; %s keeps its %d free views alone", e, name, cfg.render.views)
            without_table = True
        else:
            points, T = np.concatenate([points, tp]), np.concatenate([T, tT])
            hits = np.concatenate([hits, th])
            planes = np.concatenate([planes, tplane.astype(np.float32)])
    timings["render"] = time.perf_counter() - t
    t = time.perf_counter()
    diag = asset.bbox_diagonal
    rmax = diag if cfg.cong.radius_ref == "diagonal" else diag / 2
    centres_obj = np.asarray(center_points(grasps.poses[positives].astype(np.float64), cfg.gripper))
    ex_view, ex_query, ex_radius, ex_mask, ex_lists = [], [], [], [], []
    dropped = 0
    table_pos = table_removed = 0
    for v in range(len(points)):
        view_pos, view_centres = positives, centres_obj
        if planes is not None and np.isfinite(planes[v]).all():
            # A tabletop view: grasps whose open gripper reaches below the table are no
            # positives of it (the object's labels stay as they are for its other views).
            poses_cam = T[v].astype(np.float64) @ grasps.poses[positives].astype(np.float64)
            above = ~crosses_plane(poses_cam, planes[v], cfg.gripper)
            view_pos, view_centres = positives[above], centres_obj[above]
            table_pos += len(positives)
            table_removed += int((~above).sum())
        centres_cam = view_centres @ T[v, :3, :3].T.astype(np.float64) + T[v, :3, 3]
        va = target_areas(
            points[v], centres_cam, cfg.cong.num_queries, rmax, cfg.cong.d, rng, cfg.cong.drop_empty
        )
        dropped += va.dropped
        ex_view.append(np.full(len(va.query), v, np.int32))
        ex_query.append(va.query.astype(np.int32))
        ex_radius.append(va.radius)
        ex_mask.append(np.packbits(va.mask, axis=1, bitorder="little"))
        ex_lists += [view_pos[g] for g in va.grasps]
    counts = np.array([len(x) for x in ex_lists], np.int64)
    nb = cfg.render.num_points // 8
    rec = ObjectRecord(
        index=index,
        name=asset.name,
        source=asset.source,
        bbox_diagonal=diag,
        grasp_pose=grasps.poses,
        grasp_success=grasps.success,
        grasp_outcome=grasps.outcome,
        grasp_source=grasps.source,
        view_points=points,
        view_T_cam_obj=T,
        view_hits=hits,
        ex_view=np.concatenate(ex_view) if ex_view else np.zeros(0, np.int32),
        ex_query=np.concatenate(ex_query) if ex_query else np.zeros(0, np.int32),
        ex_radius=np.concatenate(ex_radius).astype(np.float32)
        if ex_radius
        else np.zeros(0, np.float32),
        ex_mask=np.concatenate(ex_mask) if ex_mask else np.zeros((0, nb), np.uint8),
        ex_grasp_offsets=np.concatenate([[0], np.cumsum(counts)]).astype(np.int64),
        ex_grasps=np.concatenate(ex_lists).astype(np.int32) if ex_lists else np.zeros(0, np.int32),
        parts_json=json.dumps([dataclasses.asdict(p) for p in asset.parts]) if asset.parts else "",
        view_plane=planes,
    )
    timings["cong"] = time.perf_counter() - t
    rec.stats = {
        "timings": timings,
        "grasps": len(grasps),
        "positives": int(grasps.success.sum()),
        "candidates": int((grasps.source == SOURCE_CANDIDATE).sum()),
        "hard_negatives": int(((grasps.source == SOURCE_PERTURBED) & ~grasps.success).sum()),
        "views": len(points),
        "labels_from_cache": served["grasps"],
        "areas": rec.num_examples,
        "dropped_areas": dropped,
        "grasps_per_area": counts.tolist(),
    }
    if planes is not None:
        rec.stats |= {
            "tabletop_views": int(np.isfinite(planes).all(axis=1).sum()),
            "tabletop_positives": table_pos,
            "tabletop_positives_removed": table_removed,
            "without_tabletop_views": without_table,
        }
    rec.validate(cfg.render.num_points)
    return rec


_LABEL_CACHES: dict[tuple[str, str], Any] = {}


def _label_cache(cfg: GenerateConfig) -> Any:
    """The :class:`cgs.data.labelcache.LabelCache` of ``cfg.label.cache`` (read once per
    process), or None when there is none."""
    if not cfg.label.cache:
        return None
    from cgs.data.labelcache import LabelCache, labels_key

    key = labels_key(cfg)
    if (cfg.label.cache, key) not in _LABEL_CACHES:
        _LABEL_CACHES[(cfg.label.cache, key)] = LabelCache.load(cfg.label.cache, key)
    return _LABEL_CACHES[(cfg.label.cache, key)]


# ----------------------------------------------------------------------------- workers

_W: dict[str, Any] = {}


def _worker_init(cfg: GenerateConfig, sim_node: Any, cache_dir: Path) -> None:
    import torch

    torch.set_num_threads(1)
    _W["cfg"], _W["objects"] = cfg, make_object_set(cfg.objects)
    _W["sim"] = sim_config_from(sim_node) if cfg.label.method == "sim" else None
    _W["cache"] = cache_dir


def _worker_run(index: int, shard_dir: str, chash: str) -> dict[str, Any]:
    """Process one object and write its shard or skip file; returns a small status."""
    cfg: GenerateConfig = _W["cfg"]
    try:
        rec = process_object(_W["objects"], index, cfg, _W["sim"], _W["cache"])
    except ObjectLoadError as e:
        _, _, skip = shard_paths(Path(shard_dir), index)
        doc = {"index": index, "name": e.name, "reason": e.reason, "config_hash": chash}
        if getattr(e, "labels", None):
            doc["labels"] = e.labels  # type: ignore[attr-defined]
        write_json_atomic(skip, doc)
        return {"index": index, "skipped": e.reason, "name": e.name}
    write_shard(Path(shard_dir), rec, chash)
    return {"index": index, "name": rec.name, "stats": rec.stats}


def _shard_state(shard_dir: Path, index: int, chash: str, num_points: int) -> str:
    """ "done", "skipped" or "todo" (a corrupt or foreign shard is removed and is "todo")."""
    data, manifest, skip = shard_paths(shard_dir, index)
    if skip.is_file():
        try:
            if json.loads(skip.read_text()).get("config_hash") == chash:
                return "skipped"
        except ValueError:
            pass
        skip.unlink(missing_ok=True)
    if not manifest.is_file() and not data.is_file():
        return "todo"
    try:
        read_shard(shard_dir, index, chash, num_points)
        return "done"
    except ShardError as e:
        log.warning("regenerating: %s", e)
        data.unlink(missing_ok=True)
        manifest.unlink(missing_ok=True)
        return "corrupt"


def generate(
    cfg: GenerateConfig,
    code_version: str = "",
    command: str = "",
    on_shard: Callable[[int], None] | None = None,
    on_merge: Callable[[int], None] | None = None,
) -> dict[str, Any]:
    """Generate (or finish) the CONG store ``cfg.out``.

    Args:
        cfg: the validated generation config.
        code_version: recorded in the store (e.g. package version and git commit).
        command: the command line, recorded in the store.
        on_shard: called with the object index after each shard is written (tests use it to
            interrupt a run).
        on_merge: called with the object index after each object is merged.

    Returns:
        The summary (also stored as the root attribute ``summary`` and in ``stats.json``).
    """
    t_start = time.perf_counter()
    out = Path(cfg.out)
    objects = make_object_set(cfg.objects)
    names = objects.names()
    splits = assign_splits(names, cfg.split)
    chash = config_hash(cfg)
    attrs = {
        "config": dataclasses.asdict(cfg),
        "config_hash": chash,
        "code_version": code_version,
        "command": command,
        "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "label_method": _label_method(cfg),
        "gripper": cfg.gripper,
        "frames": "points and grasps in the camera frame of each view (OpenCV: +z forward); grasps/pose in the object frame",
        "object_set": {"kind": cfg.objects.kind, "count": len(names)},
    }
    shard_dir = out / "shards"
    cache_dir = out / "cache"
    prepare_out_folder(out, overwrite=cfg.overwrite)
    repaired: list[str] = []
    if cfg.merge:
        optional = ("views/plane",) if cfg.render.tabletop_views else ()
        w = CongStoreWriter(out, cfg.render.num_points, cfg.store, attrs, optional=optional)
        writer: CongStoreWriter | None = w
        first = w.next_object
        if cfg.verify and w.counts["objects"]:
            repaired = _repair(w, cfg, objects, splits, cache_dir)
    else:  # an array job: shards only; the store is opened by the final merging run
        writer, first = None, 0
    shard_dir.mkdir(parents=True, exist_ok=True)
    if not (out / SHARDS_MARKER).is_file():
        write_json_atomic(out / SHARDS_MARKER, {"format": "cgs-cong", "config_hash": chash})
    if not cfg.keep_shards:  # merged before a crash, not yet deleted
        for i in range(first):
            for p in shard_paths(shard_dir, i)[:2]:
                p.unlink(missing_ok=True)
    mine = [i for i in range(first, len(names)) if i % cfg.num_jobs == cfg.job_index]
    states = {i: _shard_state(shard_dir, i, chash, cfg.render.num_points) for i in mine}
    todo = [i for i, s in states.items() if s in ("todo", "corrupt")]
    corrupt = sum(s == "corrupt" for s in states.values())
    log.info(
        "%d objects: %d merged, %d shards ready, %d to generate (%d corrupt)",
        len(names),
        first,
        len(states) - len(todo),
        len(todo),
        corrupt,
    )

    t_gen = time.perf_counter()
    if todo:
        bar = tqdm(total=len(todo), desc="objects", unit="obj", disable=not cfg.progress)
        if cfg.workers == 1 or len(todo) == 1:
            _worker_init(cfg, cfg.sim, cache_dir)
            for i in todo:
                status = _worker_run(i, str(shard_dir), chash)
                bar.update(1)
                _report(status)
                if on_shard:
                    on_shard(i)
        else:
            ctx = mp.get_context("spawn")
            with ProcessPoolExecutor(
                min(cfg.workers, len(todo)),
                mp_context=ctx,
                initializer=_worker_init,
                initargs=(cfg, cfg.sim, cache_dir),
            ) as ex:
                pending: set[Future[dict[str, Any]]] = {
                    ex.submit(_worker_run, i, str(shard_dir), chash) for i in todo
                }
                try:
                    while pending:
                        done, pending = wait(pending, return_when=FIRST_COMPLETED)
                        for f in done:
                            status = f.result()
                            bar.update(1)
                            _report(status)
                            if on_shard:
                                on_shard(status["index"])
                except BaseException:
                    for f in pending:
                        f.cancel()
                    raise
        bar.close()
    gen_seconds = time.perf_counter() - t_gen
    if writer is None:
        return {
            "out": str(out),
            "job_index": cfg.job_index,
            "num_jobs": cfg.num_jobs,
            "objects_assigned": len(mine),
            "shards_generated_this_run": len(todo),
            "corrupt_shards_regenerated": corrupt,
            "generation_seconds_wall": gen_seconds,
        }

    # Merge in object order.
    t_merge = time.perf_counter()
    skipped: list[dict[str, Any]] = []
    for i in tqdm(
        range(first, len(names)),
        desc="merge",
        unit="obj",
        disable=not cfg.progress or first >= len(names),
    ):
        data, manifest, skip = shard_paths(shard_dir, i)
        if skip.is_file():
            skipped.append(json.loads(skip.read_text()))
            writer.skip_to(i + 1)
            continue
        rec = read_shard(shard_dir, i, chash, cfg.render.num_points)
        writer.append(rec, splits[rec.name])
        if not cfg.keep_shards:
            data.unlink(missing_ok=True)
            manifest.unlink(missing_ok=True)
        _append_stats(
            out,
            {
                "index": i,
                "name": rec.name,
                **{k: v for k, v in rec.stats.items() if k != "grasps_per_area"},
            },
        )
        if on_merge:
            on_merge(i)
    merge_seconds = time.perf_counter() - t_merge
    # Skips recorded in earlier runs, for the summary.
    for i in range(first):
        skip = shard_paths(shard_dir, i)[2]
        if skip.is_file():
            skipped.append(json.loads(skip.read_text()))
    skipped.sort(key=lambda d: int(d.get("index", 0)))
    all_stats = _read_stats(out)
    gpa = _grasps_per_area(writer)
    positives = _count_positives(writer)
    summary = _summary(
        cfg,
        names,
        writer.counts,
        positives,
        all_stats,
        gpa,
        skipped,
        corrupt,
        len(todo),
        gen_seconds,
        merge_seconds,
        time.perf_counter() - t_start,
    )
    summary["objects_repaired"] = repaired
    writer.finish({"summary": summary})
    if cfg.stats:
        from cgs.data.stats import write_stats

        write_stats(out, summary, gpa)
    return summary


def _repair(
    writer: CongStoreWriter,
    cfg: GenerateConfig,
    objects: ObjectSet,
    splits: dict[str, str],
    cache_dir: Path,
) -> list[str]:
    """Check every chunk of the committed part of the store; regenerate exactly the objects
    that broken chunks hold and write them back. Returns their names."""
    problems, _ = scan_chunks(writer.path, writer.counts, progress=cfg.progress)
    problems = merge_problems(problems, pending_repair(dict(writer.root.attrs)))
    if not problems:
        return []
    log.warning(
        "%s: %d broken chunks (%s): regenerating the objects they hold",
        writer.path,
        len(problems),
        ", ".join(sorted({f"{p.array} {p.kind}" for p in problems})),
    )
    stored = _stored_indices(writer, {p.array for p in problems})
    sim = sim_config_from(cfg.sim) if cfg.label.method == "sim" else None

    def record_of(row: int) -> ObjectRecord:
        return process_object(objects, stored[row], cfg, sim, cache_dir)

    rows = repair_store(writer, problems, record_of, lambda name: splits[name])
    again, _ = scan_chunks(writer.path, writer.counts, progress=False)
    if again:
        raise RuntimeError(f"{writer.path}: repair left {len(again)} broken chunks: {again[:3]}")
    names = objects.names()
    return [names[stored[k]] for k in rows]


def _stored_indices(writer: CongStoreWriter, broken: set[str]) -> list[int]:
    """Object-set index of every stored object row: ``objects/index``, or, where that array is
    among the ``broken`` ones, the objects before ``next_object`` that have no skip file."""
    o = writer.counts["objects"]
    if "objects/index" not in broken:
        index: Any = writer.root["objects/index"]
        return [int(i) for i in np.asarray(index[:o])]
    shard_dir = writer.path / "shards"
    stored = [i for i in range(writer.next_object) if not shard_paths(shard_dir, i)[2].is_file()]
    if len(stored) != o:
        raise RuntimeError(
            f"{writer.path}: objects/index is damaged and {len(stored)} objects without skip "
            f"files lie before object {writer.next_object}, but {o} are stored: the shards "
            "folder was edited; generate the store again with overwrite=true"
        )
    return stored


def _count_positives(writer: CongStoreWriter, block: int = 1 << 22) -> int:
    """Positive grasps in the store (read in blocks)."""
    arr: Any = writer.root["grasps/success"]
    n = writer.counts["grasps"]
    return int(sum(int(np.asarray(arr[s : min(s + block, n)]).sum()) for s in range(0, n, block)))


def _append_stats(out: Path, row: dict[str, Any]) -> None:
    with (out / "object_stats.jsonl").open("a") as f:
        f.write(json.dumps(row, default=str) + "\n")


def _read_stats(out: Path) -> list[dict[str, Any]]:
    """Per-object stats, one per object index (a line repeated by a resumed merge counts once)."""
    p = out / "object_stats.jsonl"
    rows: dict[int, dict[str, Any]] = {}
    if p.is_file():
        for line in p.read_text().splitlines():
            try:
                d = json.loads(line)
            except ValueError:  # a line cut by a kill
                continue
            rows[int(d["index"])] = d
    return [rows[k] for k in sorted(rows)]


def _grasps_per_area(writer: CongStoreWriter, block: int = 1 << 20) -> np.ndarray:
    """Positive grasps of every stored example, read from the offsets in blocks."""
    arr: Any = writer.root["examples/grasp_offsets"]
    n = writer.counts["examples"]
    out = []
    for s in range(0, n, block):
        off = np.asarray(arr[s : min(s + block, n) + 1])
        out.append(np.diff(off))
    return np.concatenate(out) if out else np.zeros(0, np.int64)


def _label_method(cfg: GenerateConfig) -> str:
    """What the labels of the store are: imported (ACRONYM's FleX) or made here."""
    return "imported (ACRONYM FleX)" if cfg.objects.kind == "acronym" else cfg.label.method


def _report(status: dict[str, Any]) -> None:
    if "skipped" in status:
        log.warning(
            "skipped object %d (%s): %s", status["index"], status["name"], status["skipped"]
        )


def _summary(
    cfg: GenerateConfig,
    names: list[str],
    counts: dict[str, int],
    positives: int,
    stats: list[dict[str, Any]],
    gpa: np.ndarray,
    skipped: list[dict[str, Any]],
    corrupt: int,
    generated: int,
    gen_seconds: float,
    merge_seconds: float,
    total_seconds: float,
) -> dict[str, Any]:
    stage = dict.fromkeys(STAGES, 0.0)
    for s in stats:
        for k, v in s.get("timings", {}).items():
            stage[k] = stage.get(k, 0.0) + float(v)
    stage["write"] += merge_seconds
    table_pos = sum(int(s.get("tabletop_positives", 0)) for s in stats)
    table_removed = sum(int(s.get("tabletop_positives_removed", 0)) for s in stats)
    tabletop = (
        {
            "tabletop_views": int(sum(int(s.get("tabletop_views", 0)) for s in stats)),
            "tabletop_positives_removed_share": table_removed / table_pos if table_pos else 0.0,
            # flat on the table in every pose, stored with their free views alone
            "objects_without_tabletop_views": sorted(
                str(s.get("name")) for s in stats if s.get("without_tabletop_views")
            ),
        }
        if cfg.render.tabletop_views
        else {}
    )
    return {
        "out": str(cfg.out),
        "objects_total": len(names),
        "objects_stored": counts["objects"],
        "objects_skipped": len(skipped),
        "skipped": [
            {"index": s.get("index"), "name": s.get("name"), "reason": s.get("reason")}
            for s in skipped
        ],
        "shards_generated_this_run": generated,
        "corrupt_shards_regenerated": corrupt,
        "views": counts["views"],
        "examples": counts["examples"],
        "grasps": counts["grasps"],
        "positive_grasps": positives,
        "grasps_labelled_from_cache": int(sum(s.get("labels_from_cache", 0) for s in stats)),
        "dropped_empty_areas": int(sum(s.get("dropped_areas", 0) for s in stats)),
        "grasps_per_area_mean": float(gpa.mean()) if len(gpa) else 0.0,
        "grasps_per_area_median": float(np.median(gpa)) if len(gpa) else 0.0,
        "stage_seconds": stage,
        "generation_seconds_wall": gen_seconds,
        "merge_seconds_wall": merge_seconds,
        "total_seconds_wall": total_seconds,
        "objects_per_minute_wall": 60.0 * generated / gen_seconds
        if gen_seconds > 0 and generated
        else 0.0,
        "label_method": _label_method(cfg),
        "workers": cfg.workers,
        **tabletop,
    }
