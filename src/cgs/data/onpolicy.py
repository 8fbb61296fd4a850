"""On-policy evaluator data: the samplers' own grasps on a store's views, shake-tested.

The evaluator learns from the dataset's candidates (antipodal grasps and their perturbations,
collision-free by construction) and then ranks CVAE grasps it never saw, many of which start
inside the object. Here each trained sampler is run on the store's views, its grasps are
labelled by the shake test (the simulator is the oracle), and the result is written beside the
store so that the evaluator trains on candidates and sampler grasps together
(``data.onpolicy_path``; NVIDIA's GraspGen trains its discriminator this way, "on-generator").

``python -m cgs.data.onpolicy STORE OUT [--samplers vcgs graspnet] [--examples 4] [--grasps 32]``

With ``--ranked BUDGET`` the grasps are not the raw ones but the best-ranked of each shipped
sampler as a user runs it at that budget (evaluator, snap, refinement, re-ranker, the camera and
the table known): where the ranking itself is wrong.

Layout of ``OUT``: ``shards/object_<row>.npz`` per finished object (an interrupted run resumes
from them) and ``onpolicy.npz`` once every object is done, with per grasp:

===========  ================  ===============================================================
key          shape, dtype      meaning
===========  ================  ===============================================================
``object``   (K,) int64        object row in the store
``example``  (K,) int64        the store example (split ``all``) whose view it was sampled on
``sampler``  (K,) int8         index into the ``samplers`` array
``pose``     (K, 4, 4) f32     the grasp, object frame
``success``  (K,) bool         the shake test held it
``outcome``  (K,) int8         :class:`cgs.sim.Outcome`
===========  ================  ===============================================================
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import json
import logging
import numbers
import os
import time
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from pathlib import Path
from typing import Any

import numpy as np
from tqdm.auto import tqdm

__all__ = [
    "ONPOLICY_FILE",
    "OnPolicyGrasps",
    "label_sampler_grasps",
    "load_onpolicy",
    "merge_onpolicy",
    "object_rows",
    "prefetch_hulls",
]

log = logging.getLogger("cgs.data.onpolicy")

ONPOLICY_FILE = "onpolicy.npz"
"""The merged file :func:`label_sampler_grasps` writes; :func:`load_onpolicy` reads."""

KEYS = ("object", "example", "sampler", "pose", "success", "outcome")


class OnPolicyGrasps:
    """The labelled sampler grasps of one store, grouped by object row.

    Attributes:
        samplers: names of the samplers, indexed by ``sampler``.
        arrays: the columns of :data:`KEYS` over all K grasps.
    """

    def __init__(self, arrays: dict[str, np.ndarray], samplers: list[str]) -> None:
        self.arrays = arrays
        self.samplers = samplers
        order = np.argsort(arrays["object"], kind="stable")
        self._order = order
        obj = arrays["object"][order]
        self._objects, starts = np.unique(obj, return_index=True)
        self._bounds = dict(
            zip(
                self._objects.tolist(),
                zip(starts.tolist(), [*starts[1:].tolist(), len(obj)], strict=True),
                strict=True,
            )
        )

    def __len__(self) -> int:
        return len(self.arrays["object"])

    def of_object(self, obj: int) -> np.ndarray:
        """Indices into :attr:`arrays` of object row ``obj`` (empty when it has none)."""
        span = self._bounds.get(int(obj))
        if span is None:
            return np.zeros(0, np.int64)
        return self._order[span[0] : span[1]]


def load_onpolicy(path: str | Path) -> OnPolicyGrasps:
    """Read ``onpolicy.npz`` (the file, or the folder holding it).

    Raises:
        FileNotFoundError: no such file (the message says how to make it).
        ValueError: a file without the expected columns.
    """
    p = Path(path).expanduser()
    if p.is_dir():
        p = p / ONPOLICY_FILE
    if not p.is_file():
        raise FileNotFoundError(
            f"data.onpolicy_path: no {ONPOLICY_FILE} at {p}; make it with "
            "`python -m cgs.data.onpolicy STORE OUT`"
        )
    with np.load(p, allow_pickle=False) as z:
        missing = [k for k in (*KEYS, "samplers") if k not in z.files]
        if missing:
            raise ValueError(f"data.onpolicy_path {p}: expected columns {missing} too")
        arrays = {k: np.asarray(z[k]) for k in KEYS}
        samplers = [str(s) for s in z["samplers"]]
    return OnPolicyGrasps(arrays, samplers)


def merge_onpolicy(out: str | Path, parts: list[str | Path]) -> Path:
    """One ``onpolicy.npz`` in ``out`` from the labelled grasps of several folders of the same
    store (say raw grasps and ranked ones), for ``data.onpolicy_path``.

    Sampler indices are renumbered over the parts; a part labelled with ``ranked`` names its
    samplers ``<name>+ranked``. ``out/meta.json`` lists the parts' meta.

    Raises:
        ValueError: fewer than two parts, or parts of different stores.
    """
    if len(parts) < 2:
        raise ValueError(f"parts: expected at least two on-policy folders, got {parts!r}")
    metas, loaded = [], []
    for part in parts:
        folder = Path(part).expanduser()
        meta_file = folder / "meta.json"
        metas.append(json.loads(meta_file.read_text()) if meta_file.is_file() else {})
        loaded.append(load_onpolicy(folder))
    hashes = {m.get("store_hash") for m in metas}
    if len(hashes) > 1:
        raise ValueError(
            f"parts: expected on-policy grasps of one store, got store hashes {sorted(map(str, hashes))}"
        )
    names: list[str] = []
    cols: dict[str, list[np.ndarray]] = {k: [] for k in KEYS}
    for meta, grasps in zip(metas, loaded, strict=True):
        suffix = "+ranked" if meta.get("ranked") else ""
        for k in KEYS:
            col = grasps.arrays[k]
            cols[k].append((col + len(names)).astype(np.int8) if k == "sampler" else col)
        names += [f"{n}{suffix}" for n in grasps.samplers]
    merged = {k: np.concatenate(v) for k, v in cols.items()}
    merged["samplers"] = np.asarray(names)
    out = Path(out).expanduser()
    out.mkdir(parents=True, exist_ok=True)
    final = _write_onpolicy(out, merged)
    meta_out = {
        "store_hash": metas[0].get("store_hash"),
        "parts": [{"path": str(p), **m} for p, m in zip(parts, metas, strict=True)],
    }
    (out / "meta.json").write_text(json.dumps(meta_out, indent=2))
    return final


def _write_onpolicy(out: Path, arrays: dict[str, np.ndarray]) -> Path:
    """Write ``out/onpolicy.npz`` atomically (a killed write leaves no half file); its path."""
    final = out / ONPOLICY_FILE
    tmp = out / (ONPOLICY_FILE + ".tmp.npz")
    np.savez(tmp, **arrays)  # type: ignore[arg-type]
    os.replace(tmp, final)
    return final


def object_rows(n_objects: int, objects: int | None = None) -> np.ndarray:
    """The object rows :func:`label_sampler_grasps` labels: all ``n_objects``, or ``objects``
    of them evenly spaced over the rows (so every split keeps its share).

    Raises:
        ValueError: ``objects`` not an integer >= 1.
    """
    if objects is not None and (
        isinstance(objects, bool) or int(objects) != objects or objects < 1
    ):
        raise ValueError(f"objects: expected an integer >= 1 or None, got {objects!r}")
    if objects is None or objects >= n_objects:
        return np.arange(n_objects, dtype=np.int64)
    return np.unique(np.linspace(0, n_objects - 1, int(objects)).round().astype(np.int64))


def _decompose_one(store_path: str, obj: int) -> tuple[int, float]:
    """(row, seconds): build object row ``obj``'s simulator object once, so that its CoACD
    hulls land in the store's cache (a worker of :func:`prefetch_hulls`)."""
    from cgs.data.store import CongStore

    t = time.perf_counter()
    CongStore(store_path).sim_object(obj)
    return obj, time.perf_counter() - t


def prefetch_hulls(
    store_path: str | Path, rows: list[int], workers: int = 2, progress: bool = True
) -> int:
    """Decompose the meshes of object ``rows`` into the store's hull cache, ``workers`` at a
    time, before the shake test needs them one object at a time.

    CoACD runs on one core and takes seconds to minutes per mesh, so done lazily inside the
    labelling loop it leaves the other cores idle. Each decomposition already runs in a child
    interpreter (:func:`cgs.sim.decompose.run_in_child`), so threads that wait on them keep
    ``workers`` cores busy. Objects made of primitives (builtin ones)
    need no hulls and are skipped; hulls already in the cache load in a moment. The cache
    (``<store>/cache``) keeps what finished, so an interrupted prefetch resumes.

    Returns:
        The number of mesh objects prepared.

    Raises:
        ValueError: ``workers`` is not an integer >= 1.
    """
    from cgs.data.store import CongStore

    if isinstance(workers, bool) or int(workers) != workers or workers < 1:
        raise ValueError(f"workers: expected an integer >= 1, got {workers!r}")
    store = CongStore(store_path)
    meshes = [int(o) for o in rows if store.object_asset(int(o)).parts is None]
    if not meshes:
        return 0
    bar = tqdm(total=len(meshes), desc="hulls", unit="obj", disable=not progress)
    if workers == 1 or len(meshes) == 1:
        for o in meshes:
            _decompose_one(str(store.path), o)
            bar.update(1)
    else:
        with ThreadPoolExecutor(min(int(workers), len(meshes))) as ex:
            pending: set[Future[tuple[int, float]]] = {
                ex.submit(_decompose_one, str(store.path), o) for o in meshes
            }
            try:
                while pending:
                    done, pending = wait(pending, return_when=FIRST_COMPLETED)
                    for f in done:
                        obj, seconds = f.result()
                        bar.update(1)
                        bar.set_postfix(row=obj, s=f"{seconds:.0f}")
            except BaseException:
                for f in pending:
                    f.cancel()
                raise
    bar.close()
    return len(meshes)


def _pick_examples(store: Any, obj: int, k: int, rng: np.random.Generator) -> np.ndarray:
    """``k`` example indices (split ``all``) of object row ``obj``, spread over its views."""
    a, b = int(store.example_offsets[obj]), int(store.example_offsets[obj + 1])
    n = b - a
    if n == 0:
        return np.zeros(0, np.int64)
    # Evenly spaced over the object's examples (ordered by view), each shifted at random.
    edges = np.linspace(0, n, min(k, n) + 1)
    picks = [
        int(rng.integers(int(lo), max(int(lo) + 1, int(hi))))
        for lo, hi in itertools.pairwise(edges)
    ]
    return a + np.asarray(picks, np.int64)


def _shipped_name(checkpoint: Path) -> str:
    """The shipped sampler a CVAE checkpoint stands in for (by its input mode)."""
    from cgs.models import read_checkpoint

    mode = read_checkpoint(checkpoint, ["vcgs", "graspnet", "tai"])["hyper_parameters"]
    return "graspnet_tai" if mode["input_mode"] == "tai" else str(mode["input_mode"])


def label_sampler_grasps(
    store_path: str | Path,
    out: str | Path,
    samplers: tuple[str, ...] = ("vcgs", "graspnet"),
    examples_per_object: int = 4,
    grasps_per_example: int = 32,
    sim: str = "paper",
    seed: int = 0,
    workers: int = 2,
    progress: bool = True,
    snap: bool = False,
    objects: int | None = None,
    splits: tuple[str, ...] | None = None,
    ranked: int | tuple[int, ...] | None = None,
) -> Path:
    """Sample each shipped (or given) sampler on the store's views and shake-test its grasps.

    Args:
        store_path: a CONG store (every split is labelled: the evaluator trains on ``train``,
            and the ``val`` / ``test`` objects measure it on the distribution it ranks).
        out: output folder (resumes from its shards).
        samplers: shipped names (``cgs.GraspSampler.from_pretrained``) or CVAE checkpoint
            paths; their raw grasps are used (no evaluator, no collision check, no refinement)
            unless ``ranked`` is given.
        examples_per_object: target areas per object, spread over its views.
        grasps_per_example: grasps each sampler draws per target area.
        sim: the shake test's preset (``conf/sim``).
        seed: randomness of the example choice and the samplers.
        workers: shake-test processes; with more than one, the CoACD hulls of the objects
            still to label are first decomposed in as many processes (:func:`prefetch_hulls`).
        progress: a progress bar over objects.
        snap: the raw grasps snapped free first, as the shipped samplers score them
            (:mod:`cgs.sampling.snap`; grasps it finds no free pose for stay raw), so the
            evaluator learns from the grasps it will rank.
        objects: label only this many objects, evenly spaced over the store's rows
            (:func:`object_rows`; None: all). The shake test needs each object's CoACD
            hulls, which a store rebuilt from its shipped labels has not made yet (seconds
            to minutes per object), so a subset bounds the time.
        splits: label only the objects of these splits ("train", "val", "test"; None: all),
            say ``("val", "test")`` to measure an evaluator on the distribution it ranks
            without labelling its training objects. An object's grasps depend only on
            ``seed`` and its row, so the shards are those a full run makes.
        ranked: instead of raw grasps, run each shipped sampler as a user gets it (the
            evaluator, the collision-aware ranking, the snap, refinement and the re-ranker,
            with the view's camera and, on tabletop views, its table) at this budget (or
            these budgets, one per target area in turn), and
            label the ``grasps_per_example`` best-ranked of its grasps on the target area:
            the grasps the benchmark and ``cgs.sample`` execute and the ones ranked just
            after them. Their failures are the ranking's own mistakes (hard negatives for the
            evaluator). A checkpoint among ``samplers`` samples in place of the shipped
            weights of its kind, everything else as shipped
            (``GraspSampler.from_pretrained(name, weights=...)``).

    Returns:
        The path of ``onpolicy.npz``.
    """
    from cgs.data.store import SPLIT_CODES, CongStore
    from cgs.sampling.api import GraspSampler
    from cgs.sim import evaluate_grasps, load_sim_config

    if splits is not None:
        if isinstance(splits, str) or not splits or any(s not in SPLIT_CODES for s in splits):
            raise ValueError(
                f"splits: expected a non-empty tuple of {list(SPLIT_CODES)} or None, got {splits!r}"
            )
        splits = tuple(sorted(set(splits), key=list(SPLIT_CODES).index))

    for name, v in (
        ("examples_per_object", examples_per_object),
        ("grasps_per_example", grasps_per_example),
        ("workers", workers),
    ):
        if isinstance(v, bool) or int(v) != v or v < 1:
            raise ValueError(f"{name}: expected an integer >= 1, got {v!r}")
    budgets: tuple[int, ...] | None = None
    if ranked is not None:
        given: tuple[Any, ...] = tuple(ranked) if isinstance(ranked, (tuple, list)) else (ranked,)
        if not given or any(
            isinstance(b, bool) or not isinstance(b, numbers.Integral) or b < 1 for b in given
        ):
            raise ValueError(
                f"ranked: expected an integer budget >= 1, a tuple of them or None, got {ranked!r}"
            )
        budgets = tuple(int(b) for b in given)
    from cgs.sampling.api import RERANKER_FILE, pretrained_file, pretrained_path

    store = CongStore(store_path)
    files = [Path(s) if str(s).endswith(".ckpt") else pretrained_path(str(s)) for s in samplers]
    out = Path(out).expanduser()
    shards = out / "shards"
    shards.mkdir(parents=True, exist_ok=True)
    meta = {
        "store": str(Path(store_path).expanduser()),
        "store_hash": store.attrs.get("config_hash"),
        "samplers": list(samplers),
        # Retrained weights make other grasps: their digests keep an old folder from resuming.
        "sampler_sha256": [hashlib.sha256(f.read_bytes()).hexdigest()[:16] for f in files],
        "examples_per_object": int(examples_per_object),
        "grasps_per_example": int(grasps_per_example),
        "sim": sim,
        "seed": int(seed),
    }
    if snap:  # only then: folders labelled before the option resume as they are
        meta["snap"] = True
    if ranked is not None:  # likewise; the grasps then depend on the evaluator and re-ranker
        assert budgets is not None
        meta["ranked"] = list(budgets)
        meta["ranking_sha256"] = {
            name: hashlib.sha256(f.read_bytes()).hexdigest()[:16]
            for name, f in (
                ("evaluator", pretrained_path("evaluator")),
                ("reranker", pretrained_file(RERANKER_FILE)),
            )
        }
    rows = object_rows(store.counts["objects"], objects)
    if len(rows) < store.counts["objects"]:  # likewise
        meta["objects"] = len(rows)
    if splits is not None:  # likewise
        codes = [SPLIT_CODES[s] for s in splits]
        rows = rows[np.isin(store.object_split[rows], codes)]
        if not len(rows):
            raise ValueError(f"splits {list(splits)}: store {store_path} has no object of them")
        meta["splits"] = list(splits)
    meta_path = out / "meta.json"
    if meta_path.is_file():
        old = json.loads(meta_path.read_text())
        if old != meta:
            raise ValueError(
                f"out {out}: holds on-policy grasps made with other settings ({old}); "
                "give another folder or delete it"
            )
    else:
        meta_path.write_text(json.dumps(meta, indent=2))
    built = []
    # The snap needs the collision check; with no evaluator nothing is refined or re-ranked,
    # and GraspSampler.sample returns its grasps in sampling order either way.
    on = bool(snap)
    for s in samplers:
        if ranked is not None:  # a checkpoint samples in place of the shipped weights
            weights = Path(s) if str(s).endswith(".ckpt") else None
            name = _shipped_name(weights) if weights is not None else str(s)
            built.append(GraspSampler.from_pretrained(name, weights=weights))
        elif str(s).endswith(".ckpt"):
            built.append(GraspSampler.from_checkpoint(s, collision_check=on, snap=on))
        else:
            built.append(
                GraspSampler.from_pretrained(str(s), evaluator=False, collision_check=on, snap=on)
            )
    cfg = load_sim_config(sim)
    todo = [o for o in rows.tolist() if not (shards / f"object_{o:05d}.npz").is_file()]
    if workers > 1 and len(todo) > 1:
        prefetch_hulls(store_path, todo, workers, progress)
    bar = tqdm(rows.tolist(), desc="on-policy objects", disable=not progress)
    for obj in bar:
        shard = shards / f"object_{obj:05d}.npz"
        if shard.is_file():
            continue
        rng = np.random.default_rng([seed, obj])
        cols: dict[str, list[np.ndarray]] = {k: [] for k in KEYS}
        for i, e in enumerate(_pick_examples(store, obj, examples_per_object, rng)):
            ex = store[int(e)]
            T_obj_cam = np.linalg.inv(ex["T_cam_obj"].astype(np.float64))
            for k, sampler in enumerate(built):
                # Ranked: the view's table and camera (store clouds are in the camera frame,
                # as a depth image's), then the best kept grasps of the budget.
                scene: dict[str, Any] = (
                    {}
                    if budgets is None
                    else {"plane": store.view_plane(int(ex["view_id"])), "viewpoint": np.zeros(3)}
                )
                g = sampler.sample(
                    ex["points"],
                    ex["target_mask"],
                    n=grasps_per_example if budgets is None else budgets[i % len(budgets)],
                    seed=int(rng.integers(2**31)),
                    **scene,
                )
                if budgets is not None:
                    g = g.kept().top(grasps_per_example)
                cols["pose"].append((T_obj_cam @ g.poses).astype(np.float32))
                cols["object"].append(np.full(len(g), obj, np.int64))
                cols["example"].append(np.full(len(g), int(e), np.int64))
                cols["sampler"].append(np.full(len(g), k, np.int8))
        # An object without examples (every area of its views was empty) gives an empty shard.
        pose = np.concatenate(cols["pose"]) if cols["pose"] else np.zeros((0, 4, 4), np.float32)
        arrays = {
            k: np.concatenate(cols[k]) if cols[k] else np.zeros(0, dtype)
            for k, dtype in (("object", np.int64), ("example", np.int64), ("sampler", np.int8))
        }
        success, outcome = np.zeros(0, bool), np.zeros(0, np.int8)
        if len(pose):
            result = evaluate_grasps(
                store.sim_object(obj),
                pose.astype(np.float64),
                cfg,
                seed=seed,
                workers=workers,
                progress=False,
            )
            success = np.asarray(result.success, bool)
            outcome = np.asarray(result.outcome, np.int8)
        arrays.update(pose=pose, success=success, outcome=outcome)
        tmp = shard.with_suffix(".tmp.npz")
        np.savez(tmp, **arrays)  # type: ignore[arg-type]
        os.replace(tmp, shard)
        if len(success):
            bar.set_postfix(held=f"{success.mean():.2f}")
    bar.close()
    parts = [dict(np.load(shards / f"object_{o:05d}.npz")) for o in rows.tolist()]
    merged = {k: np.concatenate([p[k] for p in parts]) for k in KEYS}
    merged["samplers"] = np.asarray([str(s) for s in samplers])
    final = _write_onpolicy(out, merged)
    log.info(
        "%d sampler grasps of %d objects, %.1f %% held -> %s",
        len(merged["object"]),
        len(rows),
        100 * merged["success"].mean(),
        final,
    )
    return final


def main(argv: list[str] | None = None) -> None:
    """Command line: ``python -m cgs.data.onpolicy STORE OUT [options]``, or
    ``python -m cgs.data.onpolicy merge OUT PART PART [...]`` (:func:`merge_onpolicy`)."""
    import sys

    from cgs.data.store import SPLIT_CODES

    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "merge":
        m = argparse.ArgumentParser(
            prog="python -m cgs.data.onpolicy merge",
            description="one onpolicy.npz from several on-policy folders of one store",
        )
        m.add_argument("out", help="output folder")
        m.add_argument("parts", nargs="+", help="on-policy folders")
        b = m.parse_args(argv[1:])
        print(merge_onpolicy(b.out, b.parts))
        return

    p = argparse.ArgumentParser(
        prog="python -m cgs.data.onpolicy", description=__doc__.split("\n\n")[0]
    )
    p.add_argument("store", help="CONG store folder")
    p.add_argument("out", help="output folder (resumable)")
    p.add_argument("--samplers", nargs="+", default=["vcgs", "graspnet"])
    p.add_argument("--examples", type=int, default=4, help="target areas per object")
    p.add_argument("--grasps", type=int, default=32, help="grasps per sampler and area")
    p.add_argument("--sim", default="paper")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument(
        "--objects", type=int, default=None, help="label this many objects, evenly spaced"
    )
    p.add_argument(
        "--snap", action="store_true", help="snap the raw grasps free first, as shipped samplers do"
    )
    p.add_argument(
        "--splits",
        nargs="+",
        choices=list(SPLIT_CODES),
        default=None,
        help="label only the objects of these splits (default: all)",
    )
    p.add_argument(
        "--ranked",
        type=int,
        nargs="+",
        default=None,
        metavar="BUDGET",
        help="label the best-ranked --grasps of the shipped pipeline at this budget (several: "
        "one per target area in turn) instead of raw grasps (the ranking's hard negatives)",
    )
    a = p.parse_args(argv)
    path = label_sampler_grasps(
        a.store,
        a.out,
        tuple(a.samplers),
        a.examples,
        a.grasps,
        a.sim,
        a.seed,
        a.workers,
        snap=a.snap,
        objects=a.objects,
        splits=tuple(a.splits) if a.splits else None,
        ranked=tuple(a.ranked) if a.ranked else None,
    )
    print(path)


if __name__ == "__main__":
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    main()
