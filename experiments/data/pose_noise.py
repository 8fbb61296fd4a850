"""Do the tabletop views' stable poses depend on floating-point noise?

    python experiments/data/pose_noise.py [--set default] [--seed 0]

For every object of a benchmark set, computes :func:`cgs.data.tabletop.stable_poses` on its
mesh and on a copy with last-bit noise on every vertex (``x (1 + N(0, 2e-16))``) and its
vertices and faces in another order (what another machine's arithmetic or a threaded mesh
boolean gives), by each method (``canonical``, ``trimesh``), and prints how many objects' poses
change (any pose more than 1e-6 apart, or the number of poses, or a probability by 1e-9) and
which. A view draws its pose by index, so a changed pose is a changed tabletop view.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import trimesh
from omegaconf import OmegaConf

from cgs.data.objects.registry import make_object_set
from cgs.data.tabletop import STABLE_POSE_METHODS, stable_poses


def jitter(mesh: trimesh.Trimesh, rng: np.random.Generator) -> trimesh.Trimesh:
    """The same surface with last-bit vertex noise and its vertices and faces reordered."""
    perm_v, perm_f = rng.permutation(len(mesh.vertices)), rng.permutation(len(mesh.faces))
    vertices = mesh.vertices * (1 + rng.normal(0.0, 2e-16, mesh.vertices.shape))
    return trimesh.Trimesh(vertices[perm_v], np.argsort(perm_v)[mesh.faces[perm_f]], process=False)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--set", default="default", help="conf/benchmark_set/<name>.yaml")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    node = OmegaConf.load(f"conf/benchmark_set/{args.set}.yaml")
    objects = make_object_set(node.objects)
    rng = np.random.default_rng(args.seed)
    changed: dict[str, list[str]] = {m: [] for m in STABLE_POSE_METHODS}
    start = time.time()
    for i in range(objects.count):
        asset = objects.load(i)
        noisy = jitter(asset.mesh, rng)
        for method in STABLE_POSE_METHODS:
            p1, q1 = stable_poses(asset.mesh, asset.name, method)
            p2, q2 = stable_poses(noisy, asset.name, method)
            same = (
                p1.shape == p2.shape
                and np.allclose(p1, p2, atol=1e-6)
                and np.allclose(q1, q2, atol=1e-9)
            )
            if not same:
                changed[method].append(asset.name)
    print(f"{objects.count} meshes of benchmark_set={args.set}, {time.time() - start:.0f} s")
    for method, names in changed.items():
        print(f"{method}: the poses of {len(names)} change: {', '.join(names) or '-'}")


if __name__ == "__main__":
    main()
