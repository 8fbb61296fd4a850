"""Native mesh steps in a child process with a time limit, and the decomposition fallbacks.

CoACD is C++ and dies with the process it runs in: two raw ShapeNetSem meshes segfault inside
``coacd.run_coacd``, which took ``cgs.simcheck`` and ``cgs.generate`` workers down with no message.
So every decomposition runs in a fresh interpreter (:func:`run_in_child`: ``subprocess``, not
``fork``, since the parent may hold torch or MuJoCo threads), given the (V, 3) float64 vertices
and (F, 3) faces in a temporary ``.npz`` and handing its parts back the same way. A signal
(exit status < 0, 139 from a shell), a time-out or a Python error in the child is a
:class:`ChildFailed` with the reason, never the parent's death.

The time limit counts the child's CPU seconds (``RLIMIT_CPU``), not the wall clock: on a loaded
machine a wall-clock limit cut CoACD short where an idle one let it finish, so the same store
got other hulls (and other labels) depending on what else ran. A wall-clock backstop of
:data:`WALL_BACKSTOP` times the limit still ends a child that waits without computing.

This file is also the child's entry: the parent runs it by path (``python -P decompose.py DIR``),
so the child imports numpy and the target only, not :mod:`cgs.sim` and MuJoCo (0.4 s, not 3 s).

Methods of :data:`METHODS`, tried in order until one gives hulls:

- ``coacd``: CoACD with the caller's options (``coacd-remesh`` when they ask for remeshing);
- ``coacd-remesh``: CoACD's manifold preprocessing (``preprocess_mode="on"``);
- ``coacd-coarse``: remeshing on a coarser grid with a looser concavity and fewer search steps;
- ``part-hulls``: the convex hulls of the mesh's connected parts (grouped in space to at most
  ``max_convex_hull``), each cut to ``max_ch_vertex`` vertices.
"""

from __future__ import annotations

import importlib
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "COARSE_OPTIONS",
    "DECOMPOSITION_TIMEOUT_S",
    "METHODS",
    "WALL_BACKSTOP",
    "ChildFailed",
    "coacd_parts",
    "decomposition_timeout_s",
    "part_hulls",
    "run_in_child",
]

METHODS = ("coacd", "coacd-remesh", "coacd-coarse", "part-hulls")
"""Decomposition methods, in the order a failure falls back through them."""

DECOMPOSITION_TIMEOUT_S = 300.0
"""Time limit, in CPU seconds of the child, of one decomposition method on a mesh of up to
:data:`TIMEOUT_FACES` faces: the mug takes about 10 s without remeshing and 140 s with it on the
shared 2-core machine (experiments/sim_calibration/holed_mesh.py); twice that is left."""

WALL_BACKSTOP = 10.0
"""A child is also killed after this many times its CPU limit in wall-clock seconds: one that
sleeps or waits (no CPU time) would otherwise never end; under a load average of 10 on 2 cores
a computing child gets about a fifth of a core, so the CPU limit still comes first."""

TIMEOUT_FACES = 100_000
"""Above this many faces the time limit grows in proportion."""

COARSE_OPTIONS: dict[str, Any] = {
    "preprocess_mode": "on",
    "preprocess_resolution": 30,
    "threshold": 0.1,
    "resolution": 500,
    "mcts_iterations": 60,
    "mcts_max_depth": 2,
}
"""CoACD options of ``coacd-coarse`` (over the caller's): a coarser remeshing grid, twice the
concavity allowed, half the surface samples and fewer tree-search steps."""

_CPU_LIMITS = sys.platform != "win32" and hasattr(signal, "SIGXCPU")
"""Whether a child's limit can count its CPU seconds (``resource.RLIMIT_CPU``, POSIX)."""

_SIGXCPU = int(getattr(signal, "SIGXCPU", 24))

COACD_TARGET = "cgs.sim.decompose:coacd_parts"
PART_HULLS_TARGET = "cgs.sim.decompose:part_hulls"

Parts = list[tuple[np.ndarray, np.ndarray]]
"""(V_i, 3) float64 vertices and (F_i, 3) int faces of each part."""


class ChildFailed(RuntimeError):
    """A native step did not return: ``reason`` is ``crashed (signal 11)``, ``timed out after
    300 CPU s`` or ``failed (ValueError: ...)``."""

    def __init__(self, target: str, reason: str) -> None:
        super().__init__(f"{target}: {reason}")
        self.target = target
        self.reason = reason


def decomposition_timeout_s(num_faces: int, base_s: float = DECOMPOSITION_TIMEOUT_S) -> float:
    """Time limit (s) of one method on a mesh of ``num_faces`` faces: ``base_s`` up to
    :data:`TIMEOUT_FACES` faces, in proportion above (a 500 k-triangle mesh gets 5 times)."""
    if not (np.isfinite(base_s) and base_s > 0):
        raise ValueError(f"decomposition time limit: expected seconds > 0, got {base_s!r}")
    return float(base_s) * max(1.0, num_faces / TIMEOUT_FACES)


def coacd_parts(vertices: np.ndarray, faces: np.ndarray, **options: Any) -> Parts:
    """``coacd.run_coacd`` on (V, 3) vertices and (F, 3) faces with ``options``: its parts as
    (vertices, faces) arrays. Run it through :func:`run_in_child`."""
    import coacd

    coacd.set_log_level("error")
    parts = coacd.run_coacd(coacd.Mesh(np.asarray(vertices), np.asarray(faces)), **options)
    return [(np.asarray(v, np.float64), np.asarray(f, np.int64)) for v, f in parts]


def part_hulls(
    vertices: np.ndarray, faces: np.ndarray, max_hulls: int = 24, max_vertices: int = 48
) -> Parts:
    """Convex hulls of the connected parts of a mesh (the last decomposition fallback).

    Parts are faces joined by shared edges once coincident vertices are merged. More parts than
    ``max_hulls`` (a triangle soup) are grouped by k-means on their centroids (seeded) and each
    group hulled. A hull over ``max_vertices`` vertices keeps its farthest-point subset. Flat
    groups (one triangle, a plane) give no hull; when none is left, the whole mesh's hull is used.

    Args:
        vertices: (V, 3) metres.
        faces: (F, 3) vertex indices.
        max_hulls: most hulls returned.
        max_vertices: most vertices per hull.

    Returns:
        (hull vertices, hull faces) per hull; empty when even the whole mesh is flat.
    """
    import trimesh
    from scipy.cluster.vq import kmeans2

    mesh = trimesh.Trimesh(np.asarray(vertices, float), np.asarray(faces), process=True)
    if len(mesh.faces) == 0:
        return []
    labels = trimesh.graph.connected_component_labels(
        mesh.face_adjacency, node_count=len(mesh.faces)
    )
    n = int(labels.max()) + 1
    if n > max_hulls:
        counts = np.bincount(labels, minlength=n)[:, None]
        cen = np.stack(
            [np.bincount(labels, mesh.triangles_center[:, k], n) for k in range(3)], 1
        ) / np.maximum(counts, 1)
        _, group = kmeans2(cen, max_hulls, minit="++", rng=np.random.default_rng(0))
        labels = group[labels]
    hulls = []
    for g in np.unique(labels):
        pts = mesh.vertices[np.unique(mesh.faces[labels == g])]
        h = _hull(pts, max_vertices)
        if h is not None:
            hulls.append(h)
    if not hulls:
        whole = _hull(np.asarray(mesh.vertices), max_vertices)
        hulls = [whole] if whole is not None else []
    return [(np.asarray(h.vertices, np.float64), np.asarray(h.faces, np.int64)) for h in hulls]


def _hull(points: np.ndarray, max_vertices: int) -> Any:
    """The convex hull of (N, 3) points with at most ``max_vertices`` vertices, or None if flat."""
    import trimesh

    if len(points) < 4:
        return None
    try:
        h = trimesh.convex.convex_hull(points)
        if len(h.vertices) > max_vertices:
            h = trimesh.convex.convex_hull(_farthest_points(np.asarray(h.vertices), max_vertices))
    except Exception:  # qhull refuses coplanar or collinear points: no solid there
        return None
    return h if abs(float(h.volume)) > 1e-12 else None


def _farthest_points(points: np.ndarray, k: int) -> np.ndarray:
    """``k`` of (N, 3) ``points`` picked by farthest-point sampling from the first."""
    chosen = [0]
    d = np.linalg.norm(points - points[0], axis=1)
    for _ in range(k - 1):
        i = int(np.argmax(d))
        chosen.append(i)
        d = np.minimum(d, np.linalg.norm(points - points[i], axis=1))
    return points[chosen]


# ----------------------------------------------------------------------------- the child


def run_in_child(
    target: str,
    vertices: np.ndarray,
    faces: np.ndarray,
    options: dict[str, Any],
    timeout_s: float,
) -> Parts:
    """``target(vertices, faces, **options)`` in a fresh interpreter, killed after ``timeout_s``
    CPU seconds (or :data:`WALL_BACKSTOP` times that in wall-clock seconds).

    Args:
        target: ``"module:function"`` returning a list of (vertices, faces) arrays; the child's
            ``sys.path`` is this process's, and functions of this module resolve without
            importing :mod:`cgs.sim`.
        vertices: (V, 3) float64.
        faces: (F, 3) integer.
        options: JSON-serialisable keyword arguments.
        timeout_s: CPU seconds of the child before it is killed (where the platform has
            ``resource.RLIMIT_CPU``; elsewhere wall-clock seconds).

    Raises:
        ChildFailed: the child died on a signal, ran past ``timeout_s``, raised, or returned
            nothing readable; ``reason`` says which.
    """
    if not (np.isfinite(timeout_s) and timeout_s > 0):
        raise ValueError(f"timeout_s: expected seconds > 0, got {timeout_s!r}")
    with tempfile.TemporaryDirectory(prefix="cgs-native-") as tmp:
        io = Path(tmp)
        np.savez(
            io / "in.npz",
            vertices=np.ascontiguousarray(vertices, np.float64),
            faces=np.ascontiguousarray(faces, np.int64),
        )
        cpu_limit = _CPU_LIMITS
        (io / "in.json").write_text(
            json.dumps(
                {
                    "target": target,
                    "options": options,
                    "sys_path": sys.path,
                    "cpu_limit_s": timeout_s if cpu_limit else None,
                }
            )
        )
        cmd = [sys.executable, "-P", str(Path(__file__).resolve()), str(io)]
        wall = timeout_s * WALL_BACKSTOP if cpu_limit else timeout_s
        try:
            proc = subprocess.run(cmd, capture_output=True, timeout=wall, check=False)
        except subprocess.TimeoutExpired:  # subprocess.run has killed the child
            what = f" wall-clock ({timeout_s:g} CPU s allowed)" if cpu_limit else ""
            raise ChildFailed(target, f"timed out after {wall:g} s{what}") from None
        rc = proc.returncode
        if cpu_limit and rc in (-_SIGXCPU, 128 + _SIGXCPU):  # past its RLIMIT_CPU
            raise ChildFailed(target, f"timed out after {timeout_s:g} CPU s")
        if rc < 0 or rc > 128:  # killed by a signal (a shell reports 128 + signal)
            raise ChildFailed(target, f"crashed (signal {-rc if rc < 0 else rc - 128})")
        error = io / "error.txt"
        if error.is_file():
            raise ChildFailed(target, f"failed ({error.read_text().strip()})")
        out = io / "out.npz"
        if rc != 0 or not out.is_file():
            tail = proc.stderr.decode(errors="replace").strip().splitlines()[-1:] or [""]
            raise ChildFailed(
                target, f"failed (exit status {rc}{': ' if tail[0] else ''}{tail[0]})"
            )
        with np.load(out) as z:
            return [(z[f"v{i}"], z[f"f{i}"]) for i in range(int(z["n"]))]


def _resolve(target: str) -> Callable[..., Parts]:
    module, _, name = target.partition(":")
    if module == "cgs.sim.decompose" and __name__ == "__main__":
        return globals()[name]  # this file runs as the child: no import of cgs.sim
    return getattr(importlib.import_module(module), name)


def _child_main(io: Path) -> int:
    """Entry of the child: read ``in.npz`` and ``in.json`` in ``io``, write ``out.npz`` (or
    ``error.txt`` with the exception, and exit status 1)."""
    spec = json.loads((io / "in.json").read_text())
    sys.path[:0] = [p for p in spec["sys_path"] if p not in sys.path]
    if spec.get("cpu_limit_s"):
        import resource

        soft = max(1, math.ceil(spec["cpu_limit_s"]))
        _, hard = resource.getrlimit(resource.RLIMIT_CPU)
        if hard != resource.RLIM_INFINITY:
            soft = min(soft, hard)
        # SIGXCPU at the soft limit ends the child (its default action; SIGKILL at the hard one).
        new_hard = soft + 5 if hard == resource.RLIM_INFINITY else hard
        resource.setrlimit(resource.RLIMIT_CPU, (soft, new_hard))
    try:
        with np.load(io / "in.npz") as z:
            vertices, faces = z["vertices"], z["faces"]
        parts = _resolve(spec["target"])(vertices, faces, **spec["options"])
        arrays: dict[str, Any] = {}
        for i, (v, f) in enumerate(parts):
            arrays[f"v{i}"] = np.asarray(v, np.float64)
            arrays[f"f{i}"] = np.asarray(f, np.int64)
        tmp = io / "out.tmp.npz"
        np.savez(tmp, n=np.array(len(parts)), **arrays)
        os.replace(tmp, io / "out.npz")
    except Exception as e:
        (io / "error.txt").write_text(f"{type(e).__name__}: {e}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(_child_main(Path(sys.argv[1])))
