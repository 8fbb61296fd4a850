"""Where the executed grasps that start in collision collide, seen from the camera.

For a benchmark job's ``executed.npz`` (the top-10 grasps of every area, object frame), place
each grasp's open hand in the shake test's scene (``mj_forward``, as a trial's first step
does), keep the hand-object contacts deeper than the protocol's ``initial_penetration`` and
put each contact point, in the view's camera frame, in one of five places relative to what the
camera saw (:class:`cgs.sampling.scene.SeenSurface`, the view's whole cloud):

- ``no ray``: no observed point in its direction (the camera saw past the object there);
- ``in front``: more than 3 mm in front of the seen surface (seen free space: the cloud
  missed the surface, or a thin part lies between its points);
- ``at surface``: within 3 mm of the seen surface;
- ``behind <= D``: 3 mm to D behind it (D = the shipped ``occlusion_depth``, the space the
  ranking already counts as occupied);
- ``behind > D``: farther behind (the unseen side beyond the occlusion cost).

Each colliding grasp gets the place of its deepest contact, and the gripper part it belongs
to (a finger or the hand). Also: how many observed points of the cloud lie within 5 mm of the
deepest contact (0: the cloud has no point there), how far inside the true mesh the contact
point lies (the simulator collides with the object's convex hulls, which may stand out of the
mesh by their fit tolerance: a contact outside the mesh is the hulls'), and the collisions per
family. Last, every executed grasp is checked against the true mesh instead of the hulls: its
open gripper's collision boxes, shrunk by ``initial_penetration``, holding a point of the
mesh's surface (200,000 samples) or having a box centre inside the mesh; a grasp the
simulator starts in collision while the mesh is clear of its boxes collides with the hulls'
surplus (or the fingers' taper, which the boxes do not model).

    python experiments/grasp_quality/ic_anatomy.py \
        experiments/table2/procedural/shipped/vcgs_constrained_budget100 > OUT.txt
"""

from __future__ import annotations

import argparse
import collections
import json
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import trimesh
from omegaconf import OmegaConf
from scipy.spatial import cKDTree

from cgs.data import CongStore
from cgs.geometry import get_gripper
from cgs.sampling.scene import SeenSurface, box_bounds, grasp_frame_chunks, inside_boxes
from cgs.sim.config import SimConfig, load_sim_config
from cgs.sim.model import SceneModel, build_model

PLACES = ("no ray", "in front", "at surface", "behind <= D", "behind > D")


def place_of(seen: SeenSurface, p_cam: np.ndarray, depth: float, tol: float = 0.003) -> str:
    assert seen.tree is not None
    r = float(np.linalg.norm(p_cam - seen.eye))
    dist, idx = seen.tree.query(
        (p_cam - seen.eye) / max(r, 1e-12), distance_upper_bound=seen.radius
    )
    if not np.isfinite(dist):
        return "no ray"
    behind = r - float(seen.range[idx])
    if behind < -tol:
        return "in front"
    if behind <= tol:
        return "at surface"
    return "behind <= D" if behind <= depth else "behind > D"


@dataclass
class Job:
    """A benchmark job's executed grasps (object frame) and what it ran them on."""

    store: CongStore
    sim_cfg: SimConfig
    targets: np.ndarray
    poses: np.ndarray
    success: np.ndarray

    @classmethod
    def load(cls, job: Path) -> Job:
        cfg = OmegaConf.load(job / ".hydra" / "config.yaml")
        ex = np.load(job / "executed.npz")
        return cls(
            CongStore(str(Path(cfg.benchmark_set.path).expanduser())),
            load_sim_config(str(cfg.sim.name)),
            ex["target"],
            ex["poses"].astype(np.float64),
            ex["success"],
        )

    def by_object(self) -> dict[int, list[int]]:
        """The job's targets grouped by object row, objects in store order."""
        out: dict[int, list[int]] = collections.defaultdict(list)
        for t in np.unique(self.targets):
            out[int(self.store[int(t)]["object_id"])].append(int(t))
        return dict(sorted(out.items()))


def deepest_contact(sm: SceneModel, T: np.ndarray) -> tuple[float, np.ndarray | None, int]:
    """Place the open hand at ``T`` (object frame) as a trial's first step does; returns the
    deepest hand-object penetration (>= 0), its contact point (object frame; None without a
    contact) and the hand geom involved (-1 without)."""
    m, d = sm.model, sm.data
    mujoco.mj_resetData(m, d)
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(T[:3, :3]).reshape(-1))
    d.mocap_pos[0] = T[:3, 3] - sm.com_obj
    d.mocap_quat[0] = quat
    mujoco.mj_forward(m, d)
    deepest, where, other = 0.0, None, -1
    for i in range(d.ncon):
        a, b = int(d.contact.geom[i][0]), int(d.contact.geom[i][1])
        if sm.is_obj_geom[a] == sm.is_obj_geom[b]:
            continue
        if -float(d.contact.dist[i]) > deepest:
            deepest = -float(d.contact.dist[i])
            where = np.asarray(d.contact.pos[i], float) + sm.com_obj
            other = b if sm.is_obj_geom[a] else a
    return deepest, where, other


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("job", type=Path, help="a benchmark job folder (executed.npz, .hydra)")
    ap.add_argument("--depth", type=float, default=0.05, help="occlusion_depth D, metres")
    ap.add_argument("--families", nargs="+", default=None, help="only these families' objects")
    args = ap.parse_args()
    job = Job.load(args.job)
    store, sim_cfg, targets, poses, success = (
        job.store,
        job.sim_cfg,
        job.targets,
        job.poses,
        job.success,
    )
    spec = get_gripper("panda")
    counts: collections.Counter[tuple[str, str]] = collections.Counter()
    kinds: collections.Counter[str] = collections.Counter()
    near_pts: list[int] = []
    inside: list[float] = []  # signed distance of the deepest contact to the mesh (> 0: inside)
    fam_ic: collections.Counter[str] = collections.Counter()
    fam_n: collections.Counter[str] = collections.Counter()
    fam_mesh: collections.Counter[str] = collections.Counter()  # IC grasps clear of the true mesh
    both = collections.Counter()  # (simulator IC, true-mesh IC)
    lo, hi = box_bounds(spec, -sim_cfg.initial_penetration)
    centres = (lo + hi) / 2
    depths: list[float] = []
    n_ic = 0
    for obj, object_targets in job.by_object().items():
        family = store.object_names[obj].rsplit("_", 1)[0]
        if args.families and family not in args.families:
            continue
        sm = build_model(store.sim_object(obj), sim_cfg, spec)
        mesh = store.object_asset(obj).mesh
        surface = np.asarray(mesh.sample(200_000, seed=0), np.float64)
        fingers = set(sm.finger_geoms)
        for t in object_targets:
            e = store[t]
            T_cam_obj = e["T_cam_obj"].astype(np.float64)
            cloud = e["points"].astype(np.float64)
            seen = SeenSurface(cloud, np.zeros(3))
            tree = cKDTree(cloud)
            kind = "free" if store.view_plane(int(e["view_id"])) is None else "tabletop"
            for g in np.flatnonzero(targets == t):
                T = poses[g]
                deepest, where, other = deepest_contact(sm, T)
                part = "finger" if other in fingers else "hand"
                fam_n[family] += 1
                sim_ic = deepest > sim_cfg.initial_penetration and where is not None
                mesh_ic = bool(mesh.contains(centres @ T[:3, :3].T + T[:3, 3]).any())
                if not mesh_ic:
                    for _, x, y, z in grasp_frame_chunks(T[None], surface, lo, hi):
                        mesh_ic = bool(inside_boxes(x, y, z, lo, hi).any())
                both[(sim_ic, mesh_ic)] += 1
                if not sim_ic:
                    continue
                fam_mesh[family] += not mesh_ic
                n_ic += 1
                fam_ic[family] += 1
                inside.append(float(trimesh.proximity.signed_distance(mesh, where[None])[0]))
                assert not success[g]
                p_cam = T_cam_obj[:3, :3] @ where + T_cam_obj[:3, 3]
                counts[(place_of(seen, p_cam, args.depth), part)] += 1
                kinds[kind] += 1
                near_pts.append(len(tree.query_ball_point(p_cam, 0.005)))
                depths.append(deepest)
    n = sum(fam_n.values())
    print(f"job: {args.job}" + (f"; families {' '.join(args.families)}" if args.families else ""))
    print(
        f"executed grasps: {n}; starting in collision (penetration > "
        f"{1000 * sim_cfg.initial_penetration:g} mm at placing): {n_ic} ({100 * n_ic / n:.1f} %)"
    )
    print(f"  by view kind: {dict(kinds)}")
    print(
        f"  deepest penetration: median {1000 * np.median(depths):.1f} mm, "
        f"share <= 3 mm {np.mean(np.asarray(depths) <= 0.003):.2f}"
    )
    print(
        f"  observed points within 5 mm of the deepest contact: none for "
        f"{np.mean(np.asarray(near_pts) == 0):.2f} of them"
    )
    ins = np.asarray(inside)
    print(
        f"  deepest contact point against the true mesh: inside by > 1 mm {np.mean(ins > 0.001):.2f}, "
        f"within 1 mm of its surface {np.mean(np.abs(ins) <= 0.001):.2f}, outside by > 1 mm "
        f"(the hulls stand out there) {np.mean(ins < -0.001):.2f}"
    )
    print(
        f"\nplace of the deepest contact (D = {args.depth} m) x gripper part, share of the {n_ic}:"
    )
    print(f"{'place':<14}{'finger':>8}{'hand':>8}{'all':>8}")
    for p in PLACES:
        f, h = counts[(p, "finger")], counts[(p, "hand")]
        print(f"{p:<14}{f / n_ic:>8.2f}{h / n_ic:>8.2f}{(f + h) / n_ic:>8.2f}")
    print(
        "\nagainst the true mesh (boxes shrunk by the allowed penetration): of the grasps the "
        f"simulator starts in collision, {both[(True, False)]} of {n_ic} "
        f"({100 * both[(True, False)] / max(n_ic, 1):.1f} %) are clear of the mesh; of the others, "
        f"{both[(False, True)]} of {n - n_ic} collide with the mesh"
    )
    print("\ninitial collisions per family (executed grasps; clear of the true mesh):")
    for f in sorted(fam_n, key=lambda f: -fam_ic[f] / fam_n[f]):
        print(
            f"  {f:<16}{fam_ic[f]:>5} of {fam_n[f]:>4}  {100 * fam_ic[f] / fam_n[f]:5.1f} %"
            f"   clear of the mesh {fam_mesh[f]:>4}"
        )
    print(json.dumps({f"{p}|{q}": c for (p, q), c in sorted(counts.items())}))


if __name__ == "__main__":
    main()
