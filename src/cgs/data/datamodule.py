"""One LightningDataModule for every model: :class:`CongDataModule` over a CONG store.

Batches are dicts of tensors (B = batch size, N = points per cloud):

===============  ====================  =====================================================
key              shape, dtype          meaning
===============  ====================  =====================================================
``points``       (B, N, 3) float32     the model's cloud: the view (vcgs, graspnet,
                                       evaluator) or the target area's points resampled to
                                       N (tai)
``features``     (B, N, C) float32     per-point features: C = 1 target flag (vcgs), C = 0
``target_mask``  (B, N) bool           the target area on ``points`` (all True for tai)
``view_points``  (B, N, 3) float32     the whole view, same frame as ``points`` (for tai
                                       the full cloud the area was cut from)
``view_mask``    (B, N) bool           the target area on ``view_points``
``grasps``       (B, G, 4, 4) float32  G grasps of the example (``grasps_per_example``;
                                       (B, 4, 4) when G = 1): positives on the area (vcgs,
                                       tai), positives of the object (graspnet), or the
                                       grasps to score (evaluator)
``label``        (B, G) float32        evaluator only: 1 success, 0 failure ((B,) for G = 1;
                                       0 on a tabletop view where the open gripper reaches
                                       below the table)
``kind``         (B, G) int64          evaluator only: 0 positive, 1 hard negative, 2 sim
                                       negative, 3 a sampler's own grasp (on-policy,
                                       ``onpolicy_path``) ((B,) for G = 1)
``object_id``    (B,) int64            object row in the store
``example_id``   (B,) int64            example index within the split
``offset``       (B, 3) float32        what was subtracted (camera frame = points + offset)
``object_points`` (B, M, 3) float32    with ``object_points`` M > 0 only: the object's whole
                                       surface (the union of its stored views,
                                       :meth:`CongStore.object_points`), this view's frame
===============  ====================  =====================================================

The G grasps of an example come from one store read: the example's own positives (read with
it) or its object's grasp table (cached per object). They are drawn without replacement when
there are at least G, else with replacement.

Frame: the camera frame of the view (OpenCV, +z forward), translated by ``-offset`` so the cloud
is centred when ``center`` is true (the mean of ``points``); grasps are in the same frame.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import lightning as L
import numpy as np
import torch
from omegaconf import DictConfig, ListConfig, OmegaConf
from torch.utils.data import ConcatDataset, DataLoader, Dataset

from cgs.data.config import DataConfig
from cgs.data.grasps import SOURCE_PERTURBED
from cgs.data.store import CongStore
from cgs.data.tabletop import crosses_plane

__all__ = ["CongDataModule", "CongDataset"]


def _plain(value: Any) -> Any:
    """``value`` with OmegaConf containers and tuples turned into plain lists and dicts."""
    if isinstance(value, DictConfig | ListConfig):
        value = OmegaConf.to_container(value, resolve=True)
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


class CongDataset(Dataset[dict[str, torch.Tensor]]):
    """Examples of one split of a CONG store, shaped for one model input ``mode``.

    Randomness (which positive, which negative, TaI resampling) comes from torch's generator,
    so ``lightning.seed_everything(seed, workers=True)`` makes it reproducible.

    Args:
        path: store folder.
        split: "train", "val", "test" or "all".
        mode: "vcgs", "graspnet", "tai" or "evaluator".
        center: centre clouds (see the module docstring).
        evaluator_mix: shares of positives, hard negatives and simulated negatives.
        in_memory: load the store into memory.
        index_in_memory: keep only the per-example index in memory.
        grasps_per_example: G, grasps served per example (1 keeps the (4, 4) shape).
        onpolicy_path: labelled sampler grasps of this store (:mod:`cgs.data.onpolicy`),
            served as a fourth evaluator kind; ``evaluator_mix`` then has four shares.
        object_points: M > 0 adds ``object_points``: M points of the object's whole surface
            in the example's frame (for the CVAE's collision penalty); 0 leaves them out.
    """

    def __init__(
        self,
        path: str,
        split: str,
        mode: str,
        center: bool = True,
        evaluator_mix: tuple[float, ...] = (0.3, 0.4, 0.3),
        in_memory: bool = False,
        index_in_memory: bool = False,
        grasps_per_example: int = 1,
        onpolicy_path: str | None = None,
        object_points: int = 0,
    ) -> None:
        if int(object_points) < 0:
            raise ValueError(f"object_points: expected an integer >= 0, got {object_points}")
        self.object_points = int(object_points)
        if int(grasps_per_example) < 1:
            raise ValueError(f"grasps_per_example: expected >= 1, got {grasps_per_example}")
        self.grasps_per_example = int(grasps_per_example)
        self.path, self.split, self.mode, self.center = path, split, mode, center
        self.index_in_memory = index_in_memory
        mix = np.asarray(evaluator_mix, float)
        self.onpolicy = None
        if onpolicy_path:
            from cgs.data.onpolicy import load_onpolicy

            self.onpolicy = load_onpolicy(onpolicy_path)
        if len(mix) == 3:
            mix = np.append(mix, 0.0)
        self.mix = mix / mix.sum()
        self.in_memory = in_memory
        self._store: CongStore | None = self._open()
        self._len = len(self._store)
        self.num_points = self._store.num_points
        self._cats: dict[int, list[np.ndarray]] = {}

    @property
    def store(self) -> CongStore:
        """The store, opened lazily (each DataLoader worker gets its own after pickling)."""
        if self._store is None:
            self._store = self._open()
        return self._store

    def _open(self) -> CongStore:
        return CongStore(
            self.path,
            split=self.split,
            in_memory=self.in_memory,
            index_in_memory=self.index_in_memory,
        )

    def __getstate__(self) -> dict[str, Any]:
        d = dict(self.__dict__)
        if not self.in_memory:
            d["_store"] = None  # reopened in the worker; in-memory stores travel as they are
        return d

    def __len__(self) -> int:
        return self._len

    def _categories(self, obj: int) -> list[np.ndarray]:
        if obj not in self._cats:
            g = self.store.object_grasps(obj)
            pos = np.flatnonzero(g["success"])
            hard = np.flatnonzero(~g["success"] & (g["source"] == SOURCE_PERTURBED))
            sim = np.flatnonzero(~g["success"] & (g["source"] != SOURCE_PERTURBED))
            own = self.onpolicy.of_object(obj) if self.onpolicy is not None else np.zeros(0, int)
            if len(self._cats) > 64:
                self._cats.clear()
            self._cats[obj] = [pos, hard, sim, own]
        return self._cats[obj]

    def on_tabletop(self) -> np.ndarray:
        """(len(self),) bool: the example is on a tabletop view."""
        return self.store.example_on_tabletop()

    def _pick(self, gen: np.random.Generator, n: int) -> np.ndarray:
        """G indices into ``n`` items: without replacement when there are enough."""
        g = self.grasps_per_example
        return gen.choice(n, size=g, replace=n < g)

    def __getitem__(self, i: int) -> dict[str, torch.Tensor]:
        ex = self.store[i]
        gen = np.random.default_rng(int(torch.randint(0, 2**62, (1,)).item()))
        points, mask, T = ex["points"], ex["target_mask"], ex["T_cam_obj"]
        obj = ex["object_id"]
        out: dict[str, Any] = {}
        if self.mode in ("vcgs", "tai"):
            if len(ex["grasps"]) == 0:
                raise ValueError(
                    f"example {i} of {self.path} has no positive grasp on its target area; "
                    f"mode {self.mode!r} needs a store generated with cong.drop_empty=true"
                )
            grasps = ex["grasps"][self._pick(gen, len(ex["grasps"]))]
        elif self.mode == "graspnet":
            g = self.store.object_grasps(obj)
            valid = self.store.view_valid(ex["view_id"])  # tabletop views: above the table
            pos = np.flatnonzero(g["success"] if valid is None else g["success"] & valid)
            grasps = T @ g["pose"][pos[self._pick(gen, len(pos))]]
        else:
            cats = self._categories(obj)
            p = self.mix * np.array([len(c) > 0 for c in cats])
            kinds = gen.choice(4, size=self.grasps_per_example, p=p / p.sum())
            idx = np.array([cats[k][gen.integers(len(cats[k]))] for k in kinds], np.int64)
            g = self.store.object_grasps(obj)
            own = kinds == 3
            pose = np.empty((len(idx), 4, 4), np.float32)
            label = np.empty(len(idx), np.float32)
            pose[~own], label[~own] = g["pose"][idx[~own]], g["success"][idx[~own]]
            if own.any():
                assert self.onpolicy is not None
                a = self.onpolicy.arrays
                pose[own], label[own] = a["pose"][idx[own]], a["success"][idx[own]]
            grasps = T @ pose
            plane = self.store.view_plane(ex["view_id"])
            if plane is not None:  # a tabletop view: a grasp reaching below the table fails
                label[crosses_plane(grasps, plane, self.store.gripper)] = 0.0
            out["label"] = torch.from_numpy(label)
            out["kind"] = torch.from_numpy(kinds.astype(np.int64))
        view_points, view_mask = points, mask
        if self.mode == "tai":
            idx_t = np.flatnonzero(mask)
            sel = gen.choice(idx_t, self.num_points, replace=len(idx_t) < self.num_points)
            points, mask = points[sel], np.ones(self.num_points, bool)
        offset = points.mean(axis=0) if self.center else np.zeros(3, np.float32)
        grasps = np.array(grasps, np.float32)
        grasps[:, :3, 3] -= offset
        feats = (
            mask[:, None].astype(np.float32)
            if self.mode == "vcgs"
            else np.zeros((len(points), 0), np.float32)
        )
        if self.grasps_per_example == 1:
            grasps = grasps[0]
            for key in ("label", "kind"):
                if key in out:
                    out[key] = out[key][0]
        out.update(
            points=torch.from_numpy((points - offset).astype(np.float32)),
            features=torch.from_numpy(feats),
            target_mask=torch.from_numpy(mask.copy()),
            view_points=torch.from_numpy((view_points - offset).astype(np.float32)),
            view_mask=torch.from_numpy(view_mask.copy()),
            grasps=torch.from_numpy(grasps),
            object_id=torch.tensor(obj, dtype=torch.int64),
            example_id=torch.tensor(int(i), dtype=torch.int64),
            offset=torch.from_numpy(np.asarray(offset, np.float32)),
        )
        if self.object_points:
            surface = self.store.object_points(obj, self.object_points).astype(np.float64)
            cam = surface @ T[:3, :3].T.astype(np.float64) + T[:3, 3] - offset
            out["object_points"] = torch.from_numpy(cam.astype(np.float32))
        return out


class StoreUnion(ConcatDataset[dict[str, torch.Tensor]]):
    """One split of several stores served as one dataset (``data.extra_paths``).

    Object ids of the later stores are offset past those of the earlier ones, so ``object_id``
    stays unique across the union.
    """

    def __init__(self, parts: list[CongDataset]) -> None:
        first = parts[0]
        for ds in parts[1:]:
            if ds.num_points != first.num_points:
                raise ValueError(
                    f"data.extra_paths: {ds.path} has {ds.num_points} points per cloud, "
                    f"expected {first.num_points} as in {first.path}"
                )
        super().__init__(parts)
        self.parts = parts
        self.num_points = first.num_points
        self.path = " + ".join(ds.path for ds in parts)
        self._object_offsets = np.cumsum([0] + [ds.store.counts["objects"] for ds in parts[:-1]])

    @property
    def store(self) -> CongStore:
        """The first store (for its metadata)."""
        return self.parts[0].store

    def on_tabletop(self) -> np.ndarray:
        """(len(self),) bool over the union: the example is on a tabletop view."""
        return np.concatenate([ds.on_tabletop() for ds in self.parts])

    def __getitem__(self, i: int) -> dict[str, torch.Tensor]:
        if i < 0:
            i += len(self)
        part = int(np.searchsorted(self.cumulative_sizes, i, side="right"))
        out = super().__getitem__(i)
        if part:
            out["object_id"] = out["object_id"] + int(self._object_offsets[part])
        return out


class CongDataModule(L.LightningDataModule):
    """Serves VCGS, GraspNet, GraspNet-TaI and the evaluator from one CONG store.

    Keyword arguments are the fields of :class:`cgs.data.config.DataConfig` (Hydra instantiates
    it from ``conf/data/cong.yaml``); they are validated there. Batch keys, shapes and frames are
    documented in this module's docstring and in ``docs/dataset_format.md``:
    ``points`` (B, N, 3) float32, ``features`` (B, N, C) float32 (C = 1 target flag for vcgs,
    C = 0 for graspnet and tai), ``target_mask`` (B, N) bool, ``grasps`` (B, 4, 4) float32,
    ``view_points`` (B, N, 3), ``view_mask`` (B, N), ``object_id`` (B,) int64, ``offset``
    (B, 3); evaluator mode adds ``label`` (B,) float32 and ``kind`` (B,) int64. With
    ``grasps_per_example`` G > 1, ``grasps`` is (B, G, 4, 4) and ``label`` / ``kind`` (B, G).

    Example::

        dm = CongDataModule(path="data/cong", mode="vcgs", batch_size=64)
        dm.setup("fit")
        batch = next(iter(dm.train_dataloader()))
    """

    def __init__(self, path: str, **kwargs: Any) -> None:
        super().__init__()
        self.cfg = DataConfig(path=str(path), **kwargs)
        # Plain types only: checkpoints must load with torch.load(weights_only=True), and Hydra
        # hands lists in as omegaconf ListConfig.
        self.save_hyperparameters(
            {k: _plain(v) for k, v in vars(self.cfg).items() if k != "_target_"}
        )
        self.datasets: dict[str, CongDataset | StoreUnion] = {}

    def _dataset(self, split: str) -> CongDataset | StoreUnion:
        if split not in self.datasets:
            c = self.cfg
            mix = tuple(float(m) for m in c.evaluator_mix)
            onpolicy = str(Path(c.onpolicy_path).expanduser()) if c.onpolicy_path else None
            parts = [
                CongDataset(
                    str(Path(path).expanduser()),
                    split,
                    c.mode,
                    c.center,
                    mix,
                    c.in_memory,
                    c.index_in_memory,
                    c.grasps_per_example,
                    onpolicy if k == 0 and c.mode == "evaluator" else None,
                    c.object_points,
                )
                for k, path in enumerate([c.path, *c.extra_paths])
            ]
            self.datasets[split] = parts[0] if len(parts) == 1 else StoreUnion(parts)
        return self.datasets[split]

    @property
    def in_features(self) -> int:
        """C, the per-point feature count the model should expect."""
        return 1 if self.cfg.mode == "vcgs" else 0

    def setup(self, stage: str | None = None) -> None:
        if stage in (None, "fit"):
            self._dataset(self.cfg.train_split)
            self._dataset(self.cfg.val_split)
        if stage in (None, "validate"):
            self._dataset(self.cfg.val_split)
        if stage in (None, "test", "predict"):
            self._dataset(self.cfg.test_split)

    def _loader(self, split: str, train: bool) -> DataLoader[dict[str, torch.Tensor]]:
        c = self.cfg
        ds = self._dataset(split)
        if train and len(ds) == 0:
            raise ValueError(
                f"data.train_split: split {split!r} of {c.path} has no examples "
                f"(its objects: {len(ds.store.objects)}); choose another split or regenerate with "
                "other split fractions"
            )
        sampler = None
        if train and c.tabletop_share is not None:
            sampler = _tabletop_sampler(ds, float(c.tabletop_share), c.path)
        return DataLoader(
            ds,
            batch_size=c.batch_size,
            shuffle=train and c.shuffle and sampler is None,
            sampler=sampler,
            num_workers=c.num_workers,
            pin_memory=c.pin_memory,
            persistent_workers=c.persistent_workers and c.num_workers > 0,
            drop_last=train and c.drop_last,
        )

    def train_dataloader(self) -> DataLoader[dict[str, torch.Tensor]]:
        return self._loader(self.cfg.train_split, True)

    def val_dataloader(self) -> DataLoader[dict[str, torch.Tensor]]:
        return self._loader(self.cfg.val_split, False)

    def test_dataloader(self) -> DataLoader[dict[str, torch.Tensor]]:
        return self._loader(self.cfg.test_split, False)


def _tabletop_sampler(
    ds: CongDataset | StoreUnion, share: float, path: str
) -> torch.utils.data.WeightedRandomSampler:
    """``len(ds)`` examples an epoch, drawn with replacement so ``share`` of them are on
    tabletop views (torch's generator: ``seed_everything`` makes it reproducible)."""
    table = ds.on_tabletop()
    n_table = int(table.sum())
    if n_table == 0 or n_table == len(table):
        kind = "no" if n_table == 0 else "only"
        raise ValueError(
            f"data.tabletop_share: {share} asks for a mix of tabletop and free views, but the "
            f"training split of {path} has {kind} tabletop examples ({n_table} of {len(table)})"
        )
    weights = np.where(table, share / n_table, (1.0 - share) / (len(table) - n_table))
    return torch.utils.data.WeightedRandomSampler(
        weights.tolist(), num_samples=len(table), replacement=True
    )
