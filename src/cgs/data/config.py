"""Typed schemas of the data layer: object sets, generation stages and the DataModule.

Each dataclass is stored in Hydra's ConfigStore by :func:`register_configs`; the YAML files under
``conf/objects``, ``conf/data`` and ``conf/generate.yaml`` name these schemas first in their
defaults list, so Hydra type-checks every value, and ``__post_init__`` checks ranges when the
config is turned into an object (:func:`to_generate_config`, :class:`cgs.data.CongDataModule`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf

__all__ = [
    "FLAT_ON_TABLE",
    "MODES",
    "SPLITS",
    "STABLE_POSE_METHODS",
    "TABLETOP_FIELDS",
    "AcronymObjectsConfig",
    "BuiltinObjectsConfig",
    "CongConfig",
    "DataConfig",
    "GenerateConfig",
    "GraspConfig",
    "LabelConfig",
    "MeshDirObjectsConfig",
    "ProceduralObjectsConfig",
    "RenderConfig",
    "SplitConfig",
    "StoreConfig",
    "objects_config_from",
    "register_configs",
    "to_generate_config",
]

MODES = ("vcgs", "graspnet", "tai", "evaluator")
"""Model inputs the DataModule can serve (see :class:`cgs.data.CongDataModule`)."""

SPLITS = ("train", "val", "test", "all")
"""Object-level splits a store can be read as."""


def _positive(owner: str, **values: float) -> None:
    for k, v in values.items():
        if not v > 0:
            raise ValueError(f"{owner}.{k}: expected > 0, got {v}")


def _non_negative(owner: str, **values: float) -> None:
    for k, v in values.items():
        if not v >= 0:
            raise ValueError(f"{owner}.{k}: expected >= 0, got {v}")


def _choice(owner: str, name: str, value: str, allowed: tuple[str, ...]) -> None:
    if value not in allowed:
        raise ValueError(f"{owner}.{name}: expected one of {list(allowed)}, got {value!r}")


# --------------------------------------------------------------------------- object sets


@dataclass
class BuiltinObjectsConfig:
    """The procedural household-like shapes of :mod:`cgs.data.objects.builtin`.

    Attributes:
        kind: registry name, always "builtin".
        count: number of objects; object ``i`` has family ``families[i % len(families)]``.
        seed: master seed; object ``i`` is drawn from ``SeedSequence([seed, i])``, so any object
            can be rebuilt alone and the set is the same on every machine.
        families: family names to use, in order; empty means all of them.
        density: kg/m^3 for the simulator (ACRONYM's 150).
        friction: sliding friction coefficient for the simulator.
    """

    kind: str = "builtin"
    count: int = 100
    seed: int = 0
    families: list[str] = field(default_factory=list)
    density: float = 150.0
    friction: float = 1.0

    def __post_init__(self) -> None:
        _choice("objects", "kind", self.kind, ("builtin",))
        _positive("objects", count=self.count, density=self.density, friction=self.friction)
        _non_negative("objects", seed=self.seed)


@dataclass
class AcronymObjectsConfig:
    """ACRONYM HDF5 grasp files plus their meshes; grasps and FleX labels are imported.

    Attributes:
        kind: registry name, always "acronym".
        root: dataset root holding ``grasps/*.h5`` and the ``meshes/`` folder that
            ``object/file`` is relative to.
        grasps_glob: glob of the HDF5 files under ``root``.
        max_objects: keep only the first this many files (sorted by name); 0 keeps all.
        mesh_root: folder ``object/file`` is relative to; empty means ``root``.
    """

    kind: str = "acronym"
    root: str = MISSING
    grasps_glob: str = "grasps/*.h5"
    max_objects: int = 0
    mesh_root: str = ""

    def __post_init__(self) -> None:
        _choice("objects", "kind", self.kind, ("acronym",))
        _non_negative("objects", max_objects=self.max_objects)


@dataclass
class MeshDirObjectsConfig:
    """Any folder of meshes (.obj/.stl/.ply/.glb), labelled by the simulator.

    Attributes:
        kind: registry name, always "mesh_dir".
        path: the folder, searched recursively.
        scale: factor applied to the mesh coordinates to get metres (e.g. 0.001 for mm files).
        extensions: file suffixes to load.
        max_objects: keep only the first this many files (sorted by path); 0 keeps all.
        density: kg/m^3 for the simulator.
        friction: sliding friction coefficient for the simulator.
    """

    kind: str = "mesh_dir"
    path: str = MISSING
    scale: float = 1.0
    extensions: list[str] = field(default_factory=lambda: [".obj", ".stl", ".ply", ".glb"])
    max_objects: int = 0
    density: float = 150.0
    friction: float = 1.0

    def __post_init__(self) -> None:
        _choice("objects", "kind", self.kind, ("mesh_dir",))
        _positive("objects", scale=self.scale, density=self.density, friction=self.friction)
        _non_negative("objects", max_objects=self.max_objects)


@dataclass
class ProceduralObjectsConfig:
    """The procedural families of :mod:`cgs.data.objects.procedural` (44 families, 3-40 cm).

    Attributes:
        kind: registry name, always "procedural".
        count: number of objects.
        seed: master seed; object ``i`` is drawn from ``SeedSequence([seed, i, attempt])``
            (attempts after the first only when a draw fails the mesh checks).
        families: family names to use; empty means all of them.
        order: "cycle" (object ``i`` gets ``families[i % len(families)]``) or "random" (a
            family drawn per object from the seed).
        density: kg/m^3 for every object; 0 uses each family's material (hollow bodies weigh
            their walls only).
        friction: sliding friction coefficient for the simulator.
    """

    kind: str = "procedural"
    count: int = 100
    seed: int = 0
    families: list[str] = field(default_factory=list)
    order: str = "cycle"
    density: float = 0.0
    friction: float = 1.0

    def __post_init__(self) -> None:
        _choice("objects", "kind", self.kind, ("procedural",))
        _choice("objects", "order", self.order, ("cycle", "random"))
        _positive("objects", count=self.count, friction=self.friction)
        _non_negative("objects", seed=self.seed, density=self.density)


STABLE_POSE_METHODS = ("canonical", "trimesh")
"""``render.stable_poses``: how :func:`cgs.data.tabletop.stable_poses` orders and turns the
tabletop views' resting poses."""

FLAT_ON_TABLE = ("free_views", "skip")
"""``render.flat_on_table``: what becomes of an object that leaves no point on any tabletop view
once the table is removed (flatter than ``render.table_removal`` in every stable pose)."""

TABLETOP_FIELDS = (
    "tabletop_views",
    "tabletop_distance",
    "tabletop_elevation_deg",
    "table_size",
    "table_removal",
    "stable_poses",
    "flat_on_table",
)
"""The :class:`RenderConfig` fields of tabletop views: left out of the config hash when
``tabletop_views`` is 0, so stores made before they existed keep their hash."""

ObjectsConfig = (
    BuiltinObjectsConfig | AcronymObjectsConfig | MeshDirObjectsConfig | ProceduralObjectsConfig
)

_OBJECT_SCHEMAS: dict[str, type] = {
    "builtin": BuiltinObjectsConfig,
    "acronym": AcronymObjectsConfig,
    "mesh_dir": MeshDirObjectsConfig,
    "procedural": ProceduralObjectsConfig,
}


def objects_config_from(node: Any) -> ObjectsConfig:
    """The typed object-set config of a Hydra node, a mapping or a schema instance."""
    if isinstance(
        node,
        BuiltinObjectsConfig
        | AcronymObjectsConfig
        | MeshDirObjectsConfig
        | ProceduralObjectsConfig,
    ):
        return node
    d = OmegaConf.to_container(node, resolve=True) if isinstance(node, DictConfig) else dict(node)
    assert isinstance(d, dict)
    kind = d.get("kind")
    if kind not in _OBJECT_SCHEMAS:
        raise ValueError(
            f"objects.kind: expected one of {sorted(_OBJECT_SCHEMAS)}, got {kind!r} "
            f"(in objects config {d})"
        )
    out: ObjectsConfig = _OBJECT_SCHEMAS[str(kind)](**{str(k): v for k, v in d.items()})
    return out


# --------------------------------------------------------------------------- generation stages


@dataclass
class GraspConfig:
    """Collision-free antipodal candidate grasps (objects without imported labels).

    Attributes:
        num_candidates: candidates kept per object (ACRONYM: 2000).
        friction_coef: half-angle tangent of the cone the closing axis is drawn in around the
            inward surface normal; the opposite contact's normal must lie in the same cone.
        depth_range: (min, max) approach-axis height of the contact line in the grasp frame,
            metres; the Panda's pads span z 0.0585 .. 0.1122.
        width_margin: contacts must be at least this much narrower than the open gripper, metres.
        approaches_per_contact: random approach directions tried per antipodal contact pair.
        collision_points: object surface samples the gripper boxes are tested against.
        collision_margin: the gripper boxes are grown by this much in the collision test, metres.
        max_rounds: sampling rounds of ``2 * num_candidates`` surface points before giving up
            (the object keeps the candidates found so far, with a logged warning).
        hard_negatives: perturbed positives per object (6-DOF GraspNet's hard negatives), labelled
            like the candidates (collision, then the labeller); 0 disables.
        perturb_translation: perturbation bound per axis, metres (grasp frame).
        perturb_euler: perturbation bounds of the x, y, z Euler angles, radians (grasp frame).
    """

    num_candidates: int = 2000
    friction_coef: float = 0.4
    depth_range: list[float] = field(default_factory=lambda: [0.07, 0.105])
    width_margin: float = 0.002
    approaches_per_contact: int = 4
    collision_points: int = 3000
    collision_margin: float = 0.0
    max_rounds: int = 20
    hard_negatives: int = 200
    perturb_translation: float = 0.03
    perturb_euler: list[float] = field(default_factory=lambda: [0.6, 0.2, 0.6])

    def __post_init__(self) -> None:
        _positive(
            "grasps",
            num_candidates=self.num_candidates,
            friction_coef=self.friction_coef,
            collision_points=self.collision_points,
            max_rounds=self.max_rounds,
            approaches_per_contact=self.approaches_per_contact,
        )
        _non_negative(
            "grasps",
            width_margin=self.width_margin,
            collision_margin=self.collision_margin,
            hard_negatives=self.hard_negatives,
            perturb_translation=self.perturb_translation,
        )
        if len(self.depth_range) != 2 or not 0 < self.depth_range[0] <= self.depth_range[1]:
            raise ValueError(
                f"grasps.depth_range: expected [min, max] with 0 < min <= max, got {self.depth_range}"
            )
        if len(self.perturb_euler) != 3 or min(self.perturb_euler) < 0:
            raise ValueError(
                f"grasps.perturb_euler: expected 3 non-negative bounds, got {self.perturb_euler}"
            )


@dataclass
class LabelConfig:
    """Who decides whether a grasp holds.

    Attributes:
        method: "sim" runs :func:`cgs.sim.evaluate_grasps` (the default, what ACRONYM did with
            FleX); "geometric" is a cheap friction-cone and torque test for smoke tests only
            (not physics: the store records which was used). Objects with imported labels
            (ACRONYM) keep theirs either way.
        workers: processes the simulator may use per object (objects already run in parallel).
        seed: simulator seed offset (added to the object's index).
        geometric_friction: friction coefficient of the "geometric" test.
        geometric_max_com_dist: the "geometric" test fails grasps whose closing line passes
            farther than this from the object's centre of mass, metres.
        cache: a label cache (:mod:`cgs.data.labelcache`: a file, or the name of one shipped
            in ``cgs/data/labels/``) whose labels are taken where an object's grasps are the
            ones they were made for, instead of simulating them again; None simulates all.
            Not part of the store's hash: the data is the same either way.
    """

    method: str = "sim"
    workers: int = 1
    seed: int = 0
    geometric_friction: float = 0.4
    geometric_max_com_dist: float = 0.08
    cache: str | None = None

    def __post_init__(self) -> None:
        _choice("label", "method", self.method, ("sim", "geometric"))
        _non_negative("label", seed=self.seed)
        _positive("label", workers=self.workers, geometric_friction=self.geometric_friction)
        _positive("label", geometric_max_com_dist=self.geometric_max_com_dist)


@dataclass
class RenderConfig:
    """Partial point clouds as a depth camera sees them (trimesh ray casting, embree).

    Attributes:
        views: random object orientations rendered per object (paper: 100).
        num_points: points per cloud after downsampling (paper: 1024).
        width: image width, pixels.
        height: image height, pixels.
        fov_deg: vertical field of view, degrees.
        distance_factor: (min, max) camera distance as a multiple of the distance at which the
            object's bounding sphere exactly fills the vertical field of view.
        noise_std: standard deviation of Gaussian depth noise along each ray, metres (0: none).
        min_hits: views with fewer ray hits than this are redrawn (up to 10 times).
        tabletop_views: tabletop views rendered per object in addition to the ``views`` free
            ones (stored after them): the object rests in a stable pose on a table, the camera
            looks down at it and the table's points are removed (:mod:`cgs.data.tabletop`);
            positives whose open gripper reaches below the table are not positives of those
            views. 0 (the default) renders none and leaves the config hash as it was.
        tabletop_distance: (min, max) camera distance from the object's centre on tabletop
            views, metres (uniform).
        tabletop_elevation_deg: (min, max) angle of the camera's line of sight above the table
            plane on tabletop views, degrees (uniform).
        table_size: side of the square table patch rendered under the object, metres.
        table_removal: table points are removed as a user's pipeline does: every point less
            than this above the (known) table plane, or below it, is dropped, metres.
        stable_poses: how the tabletop views' resting poses are computed
            (:func:`cgs.data.tabletop.stable_poses`): ``canonical`` (the default: independent
            of floating-point noise, so a rebuilt store has the same views) or ``trimesh``
            (trimesh's own order and turn, as stores made before 2026-12-25; left out of the
            config hash, so those stores keep theirs).
        flat_on_table: an object that leaves no point on any tabletop view once the table is
            removed (a sheet, a plate or a wrench lying flat in every stable pose): ``free_views``
            (the default) stores it with its free views alone, logged and counted in the
            summary (``objects_without_tabletop_views``), so its shape and labels still teach;
            ``skip`` drops it, as stores made before 2026-12-25 did (left out of the config hash,
            so those stores keep theirs).
    """

    views: int = 100
    num_points: int = 1024
    width: int = 320
    height: int = 240
    fov_deg: float = 45.0
    distance_factor: list[float] = field(default_factory=lambda: [1.05, 1.4])
    noise_std: float = 0.0
    min_hits: int = 256
    tabletop_views: int = 0
    tabletop_distance: list[float] = field(default_factory=lambda: [0.4, 1.0])
    tabletop_elevation_deg: list[float] = field(default_factory=lambda: [20.0, 70.0])
    table_size: float = 0.6
    table_removal: float = 0.01
    stable_poses: str = "canonical"
    flat_on_table: str = "free_views"

    def __post_init__(self) -> None:
        if self.stable_poses not in STABLE_POSE_METHODS:
            names = " or ".join(repr(m) for m in STABLE_POSE_METHODS)
            raise ValueError(f"render.stable_poses: expected {names}, got {self.stable_poses!r}")
        if self.flat_on_table not in FLAT_ON_TABLE:
            names = " or ".join(repr(m) for m in FLAT_ON_TABLE)
            raise ValueError(f"render.flat_on_table: expected {names}, got {self.flat_on_table!r}")
        _non_negative("render", tabletop_views=self.tabletop_views)
        _positive("render", table_size=self.table_size)
        _positive("render", table_removal=self.table_removal)
        td = self.tabletop_distance
        if len(td) != 2 or not 0 < td[0] <= td[1]:
            raise ValueError(
                f"render.tabletop_distance: expected [min, max] metres with 0 < min <= max, got {td}"
            )
        el = self.tabletop_elevation_deg
        if len(el) != 2 or not 0 < el[0] <= el[1] < 90:
            raise ValueError(
                "render.tabletop_elevation_deg: expected [min, max] degrees with "
                f"0 < min <= max < 90, got {el}"
            )
        _positive(
            "render",
            views=self.views,
            num_points=self.num_points,
            width=self.width,
            height=self.height,
            fov_deg=self.fov_deg,
            min_hits=self.min_hits,
        )
        if self.num_points % 8:
            raise ValueError(
                f"render.num_points: expected a multiple of 8 (masks are bit-packed), got {self.num_points}"
            )
        _non_negative("render", noise_std=self.noise_std)
        if not self.fov_deg < 170:
            raise ValueError(f"render.fov_deg: expected < 170, got {self.fov_deg}")
        df = self.distance_factor
        if len(df) != 2 or not 1.0 <= df[0] <= df[1]:
            raise ValueError(
                f"render.distance_factor: expected [min, max] with 1 <= min <= max, got {df}"
            )


@dataclass
class CongConfig:
    """CONG target areas and the grasps on them.

    Attributes:
        num_queries: FPS query points per view (paper: 50).
        radius_ref: radius bound R of r ~ U[0, R]: "diagonal" of the object's bounding box
            (paper, the default) or "half_diagonal" (released CONG code).
        d: a grasp is on the area if its center point is within d of an area point, metres
            (paper: 0.02, the default; released code: 0.002).
        drop_empty: drop target areas with no positive grasp on them.
    """

    num_queries: int = 50
    radius_ref: str = "diagonal"
    d: float = 0.02
    drop_empty: bool = True

    def __post_init__(self) -> None:
        _positive("cong", num_queries=self.num_queries)
        _non_negative("cong", d=self.d)
        _choice("cong", "radius_ref", self.radius_ref, ("diagonal", "half_diagonal"))


@dataclass
class SplitConfig:
    """Object-level train/val/test split (the paper holds out 123 of 2889 objects).

    Objects are ordered by a seeded hash of their name, so an object keeps its split when others
    are added or removed; the first ``round(test_fraction * n)`` go to test, the next
    ``round(val_fraction * n)`` to val, the rest to train. With 3 or more objects each non-zero
    fraction gets at least one object.

    Attributes:
        val_fraction: share of objects in val.
        test_fraction: share of objects in test (paper: 123 / 2889 = 0.0426).
        seed: hash salt.
    """

    val_fraction: float = 0.05
    test_fraction: float = 0.0426
    seed: int = 0

    def __post_init__(self) -> None:
        _non_negative("split", val_fraction=self.val_fraction, test_fraction=self.test_fraction)
        _non_negative("split", seed=self.seed)
        if self.val_fraction + self.test_fraction >= 1:
            raise ValueError(
                f"split: expected val_fraction + test_fraction < 1, got {self.val_fraction} + {self.test_fraction}"
            )


@dataclass
class StoreConfig:
    """Zarr chunking and compression (see docs/dataset_format.md).

    Attributes:
        example_chunk: examples per chunk of the per-example arrays (masks, offsets).
        view_chunk: views per chunk of the clouds.
        grasp_chunk: grasps per chunk of the grasp arrays and of the flat positive indices.
        clevel: zstd level of the Blosc compressor (1-9).
    """

    example_chunk: int = 256
    view_chunk: int = 16
    grasp_chunk: int = 8192
    clevel: int = 5

    def __post_init__(self) -> None:
        _positive(
            "store",
            example_chunk=self.example_chunk,
            view_chunk=self.view_chunk,
            grasp_chunk=self.grasp_chunk,
        )
        if not 1 <= self.clevel <= 9:
            raise ValueError(f"store.clevel: expected 1..9, got {self.clevel}")


@dataclass
class GenerateConfig:
    """``python -m cgs.generate``: objects -> grasps -> labels -> clouds -> CONG -> Zarr.

    Attributes:
        out: the store folder (created; resumed when it exists with the same config).
        objects: the object set (a config of ``conf/objects``).
        sim: the simulator config (``conf/sim``), used when ``label.method`` is "sim".
        gripper: a registered gripper name (``panda``, ``robotiq_2f85``) or the path of a
            gripper YAML file (see ``cgs/geometry/grippers/``); set ``grasps.depth_range`` and
            ``sim.pivot`` to match its finger pads and center point.
        seed: master seed; every object draws from ``SeedSequence([seed, object_index])``.
        workers: processes over objects (each owns whole objects: one shard each).
        overwrite: delete an existing CONG store at ``out`` instead of resuming it (only a
            store: any other non-empty folder is refused, overwrite or not).
        keep_shards: keep the per-object shard files after they are merged into the store.
        progress: show tqdm progress bars.
        stats: write ``stats.json`` and ``grasps_per_area.png`` beside the store.
        grasps: candidate sampling.
        label: labelling.
        render: partial clouds.
        cong: target areas.
        split: object-level split.
        store: Zarr layout.
        num_jobs: split the objects over this many independent jobs (a cluster array);
            job ``j`` generates the shards of objects ``i % num_jobs == j``.
        job_index: this job's ``j`` in ``[0, num_jobs)``.
        merge: merge the shards into the store at the end; array jobs set it false and one
            last plain run merges (and generates whatever is still missing).
        verify: before resuming an existing store, decode every committed chunk (CRC-32C) and
            regenerate exactly the objects that missing or damaged chunks hold.
    """

    out: str = "data/cong"
    objects: Any = MISSING
    sim: Any = None
    gripper: str = "panda"
    seed: int = 0
    workers: int = 2
    overwrite: bool = False
    keep_shards: bool = False
    progress: bool = True
    stats: bool = True
    grasps: GraspConfig = field(default_factory=GraspConfig)
    label: LabelConfig = field(default_factory=LabelConfig)
    render: RenderConfig = field(default_factory=RenderConfig)
    cong: CongConfig = field(default_factory=CongConfig)
    split: SplitConfig = field(default_factory=SplitConfig)
    store: StoreConfig = field(default_factory=StoreConfig)
    num_jobs: int = 1
    job_index: int = 0
    merge: bool = True
    verify: bool = True

    def __post_init__(self) -> None:
        if not self.out:
            raise ValueError("out: expected a store path, got an empty string")
        _non_negative("generate", seed=self.seed)
        _positive("generate", workers=self.workers, num_jobs=self.num_jobs)
        from cgs.geometry import get_gripper

        get_gripper(self.gripper)  # an unknown name or a bad YAML fails here, not in a worker
        if not 0 <= self.job_index < self.num_jobs:
            raise ValueError(
                f"generate.job_index: expected 0 <= job_index < num_jobs = {self.num_jobs}, got {self.job_index}"
            )


def to_generate_config(cfg: Any) -> GenerateConfig:
    """Turn a composed Hydra config (or mapping) into a validated :class:`GenerateConfig`.

    The ``objects`` node becomes its typed schema; ``sim`` stays a plain dict (or None).
    """
    if isinstance(cfg, GenerateConfig):
        return cfg
    d = OmegaConf.to_container(cfg, resolve=True) if isinstance(cfg, DictConfig) else dict(cfg)
    assert isinstance(d, dict)
    d.pop("preset", None)
    d.pop("hydra", None)
    known = {
        "grasps": GraspConfig,
        "label": LabelConfig,
        "render": RenderConfig,
        "cong": CongConfig,
    }
    known |= {"split": SplitConfig, "store": StoreConfig}
    for k, cls in known.items():
        if isinstance(d.get(k), dict):
            d[k] = cls(**d[k])
    if "objects" not in d or d["objects"] is None:
        raise ValueError(
            "objects: expected an object set config (objects=builtin|acronym|mesh_dir|procedural), got none"
        )
    d["objects"] = objects_config_from(d["objects"])
    unknown = set(d) - set(GenerateConfig.__dataclass_fields__)
    if unknown:
        raise ValueError(f"generate config: unknown keys {sorted(map(str, unknown))}")
    return GenerateConfig(**{str(k): v for k, v in d.items()})


# --------------------------------------------------------------------------- DataModule


@dataclass
class DataConfig:
    """:class:`cgs.data.CongDataModule` (``conf/data/cong.yaml``).

    Attributes:
        _target_: the class Hydra instantiates.
        path: the CONG store (``python -m cgs.generate ... out=PATH``).
        mode: model input, one of :data:`MODES`: "vcgs" (cloud + target flag + one positive on
            the area), "graspnet" (whole cloud, no flag, a positive of the object), "tai" (only
            the area's points resampled to ``num_points``, a positive on the area) or
            "evaluator" (cloud + one grasp + success label, mixed as ``evaluator_mix``).
        batch_size: examples per batch.
        num_workers: DataLoader worker processes.
        center: subtract the cloud's mean from points and grasp positions (the ``offset`` key
            gives it back); otherwise both stay in the camera frame of the view.
        train_split: split served by ``train_dataloader``.
        val_split: split served by ``val_dataloader``.
        test_split: split served by ``test_dataloader``.
        evaluator_mix: shares of positives, hard negatives (perturbed positives that collide or
            fail) and simulated negatives in evaluator mode (6-DOF GraspNet: 0.3, 0.4, 0.3);
            a fourth share draws the samplers' own labelled grasps of ``onpolicy_path``.
        in_memory: read the whole store into memory first (fast; only for small stores).
        index_in_memory: keep the per-example index (20 bytes per example) in memory: about
            1.5x faster random reads; memory then grows with the store (0.29 GB at paper scale).
        shuffle: shuffle the training split every epoch.
        pin_memory: DataLoader pin_memory.
        persistent_workers: keep worker processes between epochs (when ``num_workers`` > 0).
        drop_last: drop the last incomplete training batch.
        grasps_per_example: G, grasps served per example from one store read (positives of
            the area, of the object, or mixed positives / negatives with labels); 1 keeps the
            single-grasp (B, 4, 4) batch shape.
        extra_paths: more stores served beside ``path`` (e.g. an ACRONYM store with FleX
            labels next to the built-in one); each split is the union of that split of every
            store, and every store must have the cloud size of ``path``.
        onpolicy_path: the samplers' own shake-tested grasps on ``path``'s objects
            (:mod:`cgs.data.onpolicy`), served in evaluator mode as the fourth
            ``evaluator_mix`` share; None serves the store's candidates only.
        object_points: M > 0 serves ``object_points``, M points of each example's whole
            object surface (the union of its stored views) in the example's frame, for the
            CVAE's ``model.collision_weight``; 0 (default) serves none.
        tabletop_share: the share of training examples drawn from tabletop views (examples
            drawn with replacement, weighted by view kind, one epoch still ``len`` examples);
            None (default) serves every example once per epoch, so the share is the store's
            (about 0.3 in ``procedural650``). Training only: validation and test are unchanged.
    """

    _target_: str = "cgs.data.datamodule.CongDataModule"
    path: str = MISSING
    mode: str = "vcgs"
    batch_size: int = 64
    num_workers: int = 2
    center: bool = True
    train_split: str = "train"
    val_split: str = "val"
    test_split: str = "test"
    evaluator_mix: list[float] = field(default_factory=lambda: [0.3, 0.4, 0.3])
    in_memory: bool = False
    index_in_memory: bool = False
    shuffle: bool = True
    pin_memory: bool = False
    persistent_workers: bool = True
    drop_last: bool = False
    grasps_per_example: int = 1
    extra_paths: list[str] = field(default_factory=list)
    onpolicy_path: str | None = None
    object_points: int = 0
    tabletop_share: float | None = None

    def __post_init__(self) -> None:
        _choice("data", "mode", self.mode, MODES)
        share = self.tabletop_share
        if share is not None and (
            isinstance(share, bool)
            or not isinstance(share, int | float)
            or not 0.0 < float(share) < 1.0
        ):
            raise ValueError(
                "data.tabletop_share: expected a share of training examples from tabletop "
                f"views strictly between 0 and 1, or null, got {share!r}"
            )
        _non_negative("data", object_points=self.object_points)
        if isinstance(self.extra_paths, str) or any(
            not isinstance(p, str) or not p for p in self.extra_paths
        ):
            raise ValueError(
                f"data.extra_paths: expected a list of store folders, got {self.extra_paths!r}"
            )
        _positive("data", grasps_per_example=self.grasps_per_example)
        for name in ("train_split", "val_split", "test_split"):
            _choice("data", name, getattr(self, name), SPLITS)
        _positive("data", batch_size=self.batch_size)
        _non_negative("data", num_workers=self.num_workers)
        mix = list(self.evaluator_mix)
        if len(mix) not in (3, 4) or min(mix) < 0 or sum(mix) <= 0:
            raise ValueError(
                "data.evaluator_mix: expected 3 (or 4, with data.onpolicy_path) non-negative "
                f"shares with a positive sum, got {mix}"
            )
        if len(mix) == 4 and mix[3] > 0 and not self.onpolicy_path:
            raise ValueError(
                f"data.evaluator_mix: a fourth share ({mix[3]}) draws on-policy grasps, but "
                "data.onpolicy_path is not set"
            )


def register_configs(cs: ConfigStore) -> None:
    """Store the data layer's schemas in ``cs`` (called by :func:`cgs.schemas.register_all`)."""
    cs.store(group="objects", name="builtin_schema", node=BuiltinObjectsConfig)
    cs.store(group="objects", name="acronym_schema", node=AcronymObjectsConfig)
    cs.store(group="objects", name="mesh_dir_schema", node=MeshDirObjectsConfig)
    cs.store(group="objects", name="procedural_schema", node=ProceduralObjectsConfig)
    cs.store(group="data", name="data_schema", node=DataConfig)
    cs.store(name="generate_schema", node=GenerateConfig)
