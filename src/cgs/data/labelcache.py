"""Shake-test labels kept apart from their store, so a store can be rebuilt without simulating.

Labelling is most of a store's generation time (the shake test and the convex decomposition it
needs: about 40 CPU seconds per procedural object), while everything else the pipeline makes
(candidates, views, target areas) is cheap and deterministic given the config. A label cache
holds, per object, only what the simulator decided: each grasp's success flag and outcome
code, and a hash of the grasp poses they belong to (about 180 bytes per object compressed). With
``label.cache=FILE`` the pipeline takes an object's labels from the cache where its candidates
(and then its perturbed hard negatives) hash to the same poses, and simulates them otherwise,
so the rebuilt store is the store the labels came from, and a store that grows (more objects of
the same recipe) or resumes on a fresh machine simulates only its new objects.

A cache is valid for one labelling recipe, :func:`labels_key`: the shake test's settings, the
label seed, the gripper, the object set (all but its count), the candidate recipe and the mesh
decomposition. A cache of another recipe is refused with both keys named.

Command line::

    python -m cgs.data.labelcache STORE OUT.npz     # export a store's labels (complete or not)
    python -m cgs.generate ... label.cache=OUT.npz  # rebuild or grow a store from them

A bare file name (``procedural250-v1.npz``) is looked up among the caches shipped in
``cgs/data/labels/`` when it is not a file in the working folder.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import time
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from cgs.data.config import GenerateConfig, to_generate_config
from cgs.data.grasps import SOURCE_CANDIDATE, SOURCE_PERTURBED

__all__ = [
    "FORMAT",
    "LabelCache",
    "export_labels",
    "labels_key",
    "pose_digest",
    "resolve_cache_path",
    "simulated_entry",
]

FORMAT = "cgs-labels-1"
"""Format tag of a label cache file."""


def labels_key(cfg: GenerateConfig) -> str:
    """Hash of everything besides the poses that decides a grasp's label in ``cfg``'s store."""
    d = dataclasses.asdict(cfg)
    objects = {k: v for k, v in d["objects"].items() if k != "count"}
    label = {k: v for k, v in d["label"].items() if k not in ("workers", "cache")}
    # The sampling rounds decide which candidates are found, not how a found one's shake test
    # ends, and every entry is checked against its candidates' digest: keys are made as at
    # the 20 rounds of the caches written before (so those caches serve more rounds too).
    grasps = {**d["grasps"], "max_rounds": 20}
    key: dict[str, Any] = {
        "objects": objects,
        "label": label,
        "grasps": grasps,
        "gripper": d.get("gripper", "panda"),
        "sim": d.get("sim") if cfg.label.method == "sim" else None,
    }
    if cfg.label.method == "sim" and objects.get("kind") in ("mesh_dir", "procedural"):
        from cgs.sim.objects import MESH_DECOMPOSITION

        key["mesh_decomposition"] = MESH_DECOMPOSITION
    blob = json.dumps(key, sort_keys=True, default=str).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


def pose_digest(poses: np.ndarray) -> str:
    """Hash of (G, 4, 4) poses as the store keeps them (float32, C order)."""
    a = np.ascontiguousarray(np.asarray(poses, np.float32).reshape(-1, 4, 4))
    return hashlib.sha256(a.tobytes()).hexdigest()[:24]


@dataclass(frozen=True)
class _Entry:
    cand_digest: str
    pert_digest: str
    success: np.ndarray  # (n_cand + n_pert,) bool
    outcome: np.ndarray  # (n_cand + n_pert,) int8
    n_cand: int

    def to_json(self) -> dict[str, Any]:
        return {
            "n_cand": self.n_cand,
            "cand_digest": self.cand_digest,
            "pert_digest": self.pert_digest,
            "success": self.success.astype(int).tolist(),
            "outcome": self.outcome.astype(int).tolist(),
        }

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> _Entry:
        return cls(
            str(d["cand_digest"]),
            str(d["pert_digest"]),
            np.asarray(d["success"], bool),
            np.asarray(d["outcome"], np.int8),
            int(d["n_cand"]),
        )


def simulated_entry(
    name: str, pose: np.ndarray, success: np.ndarray, outcome: np.ndarray, source: np.ndarray
) -> _Entry | None:
    """The cache entry of an object's grasps in the pipeline's order (simulated candidates,
    then perturbed ones); None for imported labels (ACRONYM), which nothing simulated.

    Raises:
        ValueError: candidates and perturbed grasps are interleaved.
    """
    src = np.asarray(source)
    cand, pert = src == SOURCE_CANDIDATE, src == SOURCE_PERTURBED
    if not (cand | pert).all():
        return None
    n = int(cand.sum())
    if not cand[:n].all():
        raise ValueError(f"labels of {name}: candidates do not come first")
    return _Entry(
        pose_digest(pose[:n]),
        pose_digest(pose[n:]),
        np.asarray(success, bool).copy(),
        np.asarray(outcome, np.int8).copy(),
        n,
    )


def resolve_cache_path(value: str | Path) -> Path:
    """``value`` as a file, or a bare name among the shipped caches (``cgs/data/labels/``).

    Raises:
        FileNotFoundError: neither exists (both places are named).
    """
    p = Path(value).expanduser()
    if p.is_file():
        return p
    shipped = Path(str(resources.files("cgs") / "data" / "labels" / p.name))
    if len(p.parts) == 1 and shipped.is_file():
        return shipped
    raise FileNotFoundError(
        f"label.cache {str(value)!r}: no such file (looked at {p.resolve()}"
        + (f" and {shipped}" if len(p.parts) == 1 else "")
        + ")"
    )


class LabelCache:
    """Labels of objects by name, for one labelling recipe (:func:`labels_key`).

    Args:
        key: the recipe's :func:`labels_key`.
        entries: object name -> its labels (use :meth:`add`).
    """

    def __init__(self, key: str, entries: dict[str, _Entry] | None = None) -> None:
        self.key = key
        self.entries: dict[str, _Entry] = dict(entries or {})

    def __len__(self) -> int:
        return len(self.entries)

    def add(
        self,
        name: str,
        candidates: np.ndarray,
        perturbed: np.ndarray,
        success: np.ndarray,
        outcome: np.ndarray,
    ) -> None:
        """Keep the labels of ``name``: its (C, 4, 4) candidates and (P, 4, 4) perturbed grasps,
        and the (C + P,) success flags and outcome codes of both, candidates first."""
        n = len(candidates) + len(perturbed)
        if len(success) != n or len(outcome) != n:
            raise ValueError(
                f"labels of {name}: expected {n} success flags and outcomes for "
                f"{len(candidates)} + {len(perturbed)} grasps, got {len(success)} and "
                f"{len(outcome)}"
            )
        self.entries[name] = _Entry(
            pose_digest(candidates),
            pose_digest(perturbed),
            np.asarray(success, bool).copy(),
            np.asarray(outcome, np.int8).copy(),
            len(candidates),
        )

    def candidates(self, name: str, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """(success, outcome) of ``name``'s candidates when they are these ``poses``, else None."""
        e = self.entries.get(name)
        if e is None or e.n_cand != len(poses) or e.cand_digest != pose_digest(poses):
            return None
        return e.success[: e.n_cand].copy(), e.outcome[: e.n_cand].copy()

    def perturbed(self, name: str, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """(success, outcome) of ``name``'s perturbed grasps when they are these ``poses``."""
        e = self.entries.get(name)
        if e is None or len(e.success) - e.n_cand != len(poses):
            return None
        if e.pert_digest != pose_digest(poses):
            return None
        return e.success[e.n_cand :].copy(), e.outcome[e.n_cand :].copy()

    def save(self, path: str | Path, meta: dict[str, Any] | None = None) -> Path:
        """Write the cache as a compressed ``.npz`` (atomically: a temporary file renamed)."""
        names = sorted(self.entries)
        es = [self.entries[n] for n in names]
        sizes = [len(e.success) for e in es]
        out = Path(path)
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = out.with_name(out.name + ".tmp.npz")
        np.savez_compressed(
            tmp,
            format=np.array(FORMAT),
            key=np.array(self.key),
            meta=np.array(json.dumps(meta or {}, sort_keys=True, default=str)),
            names=np.array(names, dtype=str),
            cand_digest=np.array([e.cand_digest for e in es], dtype=str),
            pert_digest=np.array([e.pert_digest for e in es], dtype=str),
            n_cand=np.array([e.n_cand for e in es], np.int32),
            offsets=np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64),
            success=np.concatenate([e.success for e in es]) if es else np.zeros(0, bool),
            outcome=np.concatenate([e.outcome for e in es]) if es else np.zeros(0, np.int8),
        )
        tmp.replace(out)
        return out

    @classmethod
    def load(cls, path: str | Path, expected_key: str | None = None) -> LabelCache:
        """Read a cache written by :meth:`save`.

        Raises:
            ValueError: not a label cache, or one of another recipe than ``expected_key``.
        """
        p = resolve_cache_path(path)
        try:
            with np.load(p, allow_pickle=False) as z:
                fmt = str(z["format"])
                key = str(z["key"])
                names = [str(n) for n in z["names"]]
                cd, pd = z["cand_digest"], z["pert_digest"]
                n_cand, off = z["n_cand"], z["offsets"]
                success, outcome = z["success"], z["outcome"]
        except (OSError, ValueError, KeyError) as e:
            raise ValueError(f"label.cache {p}: not a cgs label cache ({e})") from None
        if fmt != FORMAT:
            raise ValueError(f"label.cache {p}: expected format {FORMAT!r}, got {fmt!r}")
        if expected_key is not None and key != expected_key:
            raise ValueError(
                f"label.cache {p}: its labels come from another labelling recipe (key {key}, "
                f"this config's is {expected_key}: another shake test, gripper, object set, "
                "candidate recipe or label seed); drop label.cache or export one from a store "
                "of this config"
            )
        entries = {
            n: _Entry(
                str(cd[i]),
                str(pd[i]),
                success[off[i] : off[i + 1]].astype(bool),
                outcome[off[i] : off[i + 1]].astype(np.int8),
                int(n_cand[i]),
            )
            for i, n in enumerate(names)
        }
        return cls(key, entries)


def export_labels(store: str | Path, out: str | Path, merge: bool = True) -> LabelCache:
    """The labels of every object of ``store`` (finished or still being generated), and of the
    objects it skipped after labelling them (their skip files keep the labels), written to
    ``out``; an existing ``out`` of the same recipe keeps its other objects (``merge``)."""
    from cgs.data.store import CongStore

    s = CongStore(store, allow_incomplete=True)
    cfg = to_generate_config(s.attrs["config"])
    key = labels_key(cfg)
    cache = (
        LabelCache.load(out, expected_key=key) if merge and Path(out).is_file() else LabelCache(key)
    )

    def add(name: str, pose: np.ndarray, success: np.ndarray, outcome: np.ndarray, src: Any):
        entry = simulated_entry(name, pose, success, outcome, src)
        if entry is not None:  # None: imported labels (ACRONYM), nothing simulated to keep
            cache.entries[name] = entry

    for i, name in enumerate(s.object_names):
        g = s.object_grasps(i)
        add(name, g["pose"], g["success"], g["outcome"], g["source"])
    # Objects of a build still running (or killed) wait in shards until the final merge.
    from cgs.data.record import ShardError, read_shard

    chash = str(s.attrs.get("config_hash"))
    for f in sorted((Path(store) / "shards").glob("[0-9]*.npz")):
        try:
            rec = read_shard(f.parent, int(f.stem), chash, s.num_points)
        except (ShardError, ValueError, OSError):
            continue  # being written, foreign or damaged: not labels to keep
        add(rec.name, rec.grasp_pose, rec.grasp_success, rec.grasp_outcome, rec.grasp_source)
    skipped = 0
    for f in sorted((Path(store) / "shards").glob("*.skip.json")):
        try:  # objects labelled, then skipped (no grasp held, flat on the table)
            doc = json.loads(f.read_text())
        except (OSError, ValueError):
            continue
        lab = doc.get("labels")
        if doc.get("config_hash") != s.attrs.get("config_hash") or not lab:
            continue
        cache.entries[str(doc["name"])] = _Entry.from_json(lab)
        skipped += 1
    meta = {
        "store": str(store),
        "store_config_hash": s.attrs.get("config_hash"),
        "objects": len(cache),
        "skipped_objects_this_export": skipped,
        "written": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    cache.save(out, meta)
    return cache


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description="Export a CONG store's shake-test labels.")
    ap.add_argument("store", help="a store folder (finished or still being generated)")
    ap.add_argument("out", help="the label cache to write (.npz); merged into when it exists")
    ap.add_argument("--replace", action="store_true", help="overwrite out instead of merging")
    a = ap.parse_args(argv)
    cache = export_labels(a.store, a.out, merge=not a.replace)
    size = Path(a.out).stat().st_size
    print(f"{a.out}: labels of {len(cache)} objects, key {cache.key}, {size / 1e3:.0f} kB")


if __name__ == "__main__":
    main()
