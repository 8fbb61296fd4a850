"""Snap: each sampled grasp moved to the nearest free pose that closes on the observed points.

A CVAE's grasps are blurred versions of the grasps it learned from: on target, pointed at the
object, and off by a centimetre or so, which for a gripper whose open fingers clear a surface by
millimetres means that most of them start with a finger or the palm inside the object (84 % of
the shipped vcgs's raw grasps on the default benchmark set). :func:`snap_grasps` tries a small
grid of shifts of each grasp along its own closing axis (x) and back along its approach axis
(-z) and keeps the smallest shift (L1, metres) whose open gripper, grown by ``margin``, holds
none of the observed points and stays above the support plane, and whose closing region (the
space the fingers sweep) holds at least ``min_between`` of them; a grasp with no such shift is
left where it was (it is still flagged by the collision check and ranked last). Orientations
are not changed, so a grasp keeps the approach the sampler chose.

On the validation objects of the default training store a random 10 of the shipped vcgs's raw
grasps hold 12.2 % of the time in the shake test, and 37.4 % after the snap (margin 3 mm, the
shipped setting; 2-4 mm all within a point: ``experiments/grasp_quality/snap/``).

The points are brought into each grasp's frame once, where a shift is a subtraction; on the
shipped grid every point's blocked shifts form a rectangle of the grid, so all 35 shifts are
tested at about the cost of one (36 ms per 100 grasps of a 1024-point cloud and 0.28 s per
1000 on this project's 2-core host: ``experiments/models/latency_snap.txt``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cgs.geometry import GripperSpec, get_gripper
from cgs.sampling.scene import (
    Plane,
    box_bounds,
    check_margin,
    closing_region,
    grasp_frame_chunks,
    gripper_box_corners,
    inside_boxes,
)

__all__ = ["SNAP_SHIFTS", "SnapResult", "snap_grasps", "snap_shifts"]


def snap_shifts(
    closing: float = 0.012,
    closing_step: float = 0.004,
    back: float = 0.02,
    back_step: float = 0.005,
) -> np.ndarray:
    """(K, 3) shifts in the grasp frame: x from ``-closing`` to ``closing``, z from 0 back to
    ``-back``, on grids of the given steps (metres); the unshifted pose first."""
    xs = np.arange(-closing, closing + closing_step / 2, closing_step)
    zs = -np.arange(0.0, back + back_step / 2, back_step)
    grid = np.array([(x, 0.0, z) for z in zs for x in xs])
    order = np.argsort(np.abs(grid).sum(axis=1), kind="stable")
    return grid[order]


SNAP_SHIFTS = snap_shifts()
"""The shipped grid: 7 shifts along the closing axis (+-12 mm, 4 mm apart) times 5 back along the
approach (0-20 mm, 5 mm apart), 35 poses per grasp (picked on the validation objects of the
default training store: ``experiments/grasp_quality/snap/``)."""


@dataclass(frozen=True)
class SnapResult:
    """What :func:`snap_grasps` did.

    Attributes:
        poses: (G, 4, 4) the grasps, moved where a free pose was found.
        found: (G,) bool, a free pose that closes on the points was found (possibly unmoved).
        shift: (G, 3) the shift applied, grasp frame, metres (0 where none was found).
    """

    poses: np.ndarray
    found: np.ndarray
    shift: np.ndarray

    @property
    def moved(self) -> np.ndarray:
        """(G,) bool, the grasp was moved."""
        return np.abs(self.shift).sum(axis=1) > 0


def snap_grasps(
    grasps: np.ndarray,
    obstacles: np.ndarray,
    plane: Plane | None = None,
    gripper: str | GripperSpec = "panda",
    margin: float = 0.003,
    min_between: int = 3,
    shifts: np.ndarray = SNAP_SHIFTS,
) -> SnapResult:
    """Move each grasp to the nearest of ``shifts`` that is free and closes on the points.

    Args:
        grasps: (G, 4, 4) poses, the cloud's frame.
        obstacles: (M, 3) the observed points (the object's cloud, or the scene's without its
            plane), same frame.
        plane: the support plane, or None: the open gripper's box corners must stay ``margin``
            above it.
        gripper: gripper name or spec (its collision boxes, its closing region).
        margin: clearance the boxes are grown by, metres (>= 0).
        min_between: observed points the closing region must hold (>= 1).
        shifts: (K, 3) candidate shifts, grasp frame, tried smallest L1 first (ties: in order).

    Returns:
        The :class:`SnapResult`.

    Raises:
        ValueError: grasps not (G, 4, 4), obstacles not (M, 3), a negative or non-numeric
            margin, ``min_between`` not an integer >= 1, shifts not (K, 3) finite.
    """
    g = np.asarray(grasps, np.float64)
    if g.ndim != 3 or g.shape[1:] != (4, 4):
        raise ValueError(f"grasps: expected (G, 4, 4) poses, got {g.shape}")
    obs = np.asarray(obstacles, np.float64)
    if obs.ndim != 2 or obs.shape[1] != 3:
        raise ValueError(f"obstacles: expected (M, 3) points, got {obs.shape}")
    m = check_margin(margin, "snap_margin")
    if isinstance(min_between, bool) or int(min_between) != min_between or min_between < 1:
        raise ValueError(f"min_between: expected an integer >= 1, got {min_between!r}")
    sh = np.asarray(shifts, np.float64)
    if sh.ndim != 2 or sh.shape[1] != 3 or not len(sh) or not np.isfinite(sh).all():
        raise ValueError(f"shifts: expected (K, 3) finite shifts, K >= 1, got {sh.shape}")
    n = len(g)
    if not n or not len(obs):
        return SnapResult(g.copy(), np.zeros(n, bool), np.zeros((n, 3)))
    spec = get_gripper(gripper)
    inner, half_y, z0, z1 = closing_region(spec)  # the re-ranker's closing region too
    lo, hi = box_bounds(spec, m)
    sh = sh[np.argsort(np.abs(sh).sum(axis=1), kind="stable")]
    plane_ok = np.ones((n, len(sh)), bool)
    if plane is not None:
        # The box corners of every shifted pose: R (c + s) + t, the shift in the grasp frame.
        corners = gripper_box_corners(spec).reshape(-1, 3)
        cs = corners[None] + sh[:, None]  # (K, C, 3)
        world = np.einsum("gij,kcj->gkci", g[:, :3, :3], cs) + g[:, None, None, :3, 3]
        plane_ok = (plane.distance(world.reshape(-1, 3)).reshape(n, len(sh), -1) >= m).all(-1)
    first = np.full(n, -1)
    grid = _as_grid(sh)
    reach = float(np.abs(sh).max(axis=0).sum())  # how far a shift moves the boxes at most
    for a, x, y, z in grasp_frame_chunks(g, obs, lo, hi, reach=reach):
        # Shifting the pose by s (grasp frame) moves every point by -s in that frame, so the
        # points are transformed once per grasp and each shift is a subtraction; a grasp leaves
        # the loop at its first (smallest) valid shift.
        if grid is not None:
            ok = _grid_valid(x, y, z, lo, hi, (inner, half_y, z0, z1), grid, min_between)
            ok &= plane_ok[a : a + len(x)]
            first[a : a + len(x)] = np.where(ok.any(axis=1), ok.argmax(axis=1), -1)
            continue
        x, y, z = _near_points(x, y, z, lo, hi, sh)
        # A grasp whose closing region, swept over every shift, holds too few points can
        # never close on them: it is not tried.
        swept = (
            (np.abs(x) < inner + np.abs(sh[:, 0]).max())
            & (np.abs(y) < half_y)
            & (z > z0 + sh[:, 2].min())
            & (z < z1 + sh[:, 2].max())
        )
        todo = np.flatnonzero(swept.sum(axis=1) >= min_between)
        for k, (sx, _, sz) in enumerate(sh):
            rows = todo[plane_ok[a + todo, k]]
            if len(rows):
                xs, ys, zs = x[rows] - sx, y[rows], z[rows] - sz
                inside = inside_boxes(xs, ys, zs, lo, hi).any(axis=1)
                between = (np.abs(xs) < inner) & (np.abs(ys) < half_y) & (zs > z0) & (zs < z1)
                ok = rows[~inside & (between.sum(axis=1) >= min_between)]
                first[a + ok] = k
                todo = np.setdiff1d(todo, ok, assume_unique=True)
            if not len(todo):
                break
    found = first >= 0
    out = g.copy()
    rows = np.flatnonzero(found)
    shift = np.zeros((n, 3))
    shift[rows] = sh[first[rows]]
    out[rows, :3, 3] += np.einsum("gij,gj->gi", g[rows, :3, :3], shift[rows])
    return SnapResult(out, found, shift)


def _near_points(
    x: np.ndarray, y: np.ndarray, z: np.ndarray, lo: np.ndarray, hi: np.ndarray, sh: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each grasp's points (grasp frame, (g, n) per coordinate) cut to those inside the boxes'
    bounds swept over every shift, packed to the left of (g, p) arrays, p the most any grasp has;
    the padding lies far outside every box (a point outside the swept bounds is in no box and in
    no closing region at any shift)."""
    blo = lo.min(axis=0) + sh.min(axis=0)
    bhi = hi.max(axis=0) + sh.max(axis=0)
    near = (
        (x >= blo[0])
        & (x <= bhi[0])
        & (y >= blo[1])
        & (y <= bhi[1])
        & (z >= blo[2])
        & (z <= bhi[2])
    )
    p = int(near.sum(axis=1).max()) if near.size else 0
    order = np.argsort(~near, axis=1, kind="stable")[:, :p]
    keep = np.take_along_axis(near, order, axis=1)
    far = float(np.abs(bhi).max() + np.abs(blo).max() + 1.0)
    return tuple(np.where(keep, np.take_along_axis(c, order, axis=1), far) for c in (x, y, z))  # type: ignore[return-value]


def _as_grid(sh: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """``(xs, zs, ix, iz)`` when the shifts are every pair of some closing offsets ``xs`` and
    approach offsets ``zs`` (y = 0), shift k being ``(xs[ix[k]], 0, zs[iz[k]])``; else None."""
    xs, ix = np.unique(sh[:, 0], return_inverse=True)
    zs, iz = np.unique(sh[:, 2], return_inverse=True)
    pairs = len(np.unique(ix * len(zs) + iz))
    if np.any(sh[:, 1] != 0) or pairs != len(sh) or len(sh) != len(xs) * len(zs):
        return None
    return xs, zs, ix, iz


def _grid_valid(
    x: np.ndarray,
    y: np.ndarray,
    z: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    region: tuple[float, float, float, float],
    grid: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    min_between: int,
) -> np.ndarray:
    """(g, K) bool: shift k of each grasp leaves every point (grasp frame, (g, n) per
    coordinate) out of the boxes ``lo``-``hi`` and ``min_between`` of them in the closing
    ``region`` (inner x, half y, z0, z1), for shifts on a grid (:func:`_as_grid`).

    A point lies in box b at shift (sx, sz) when ``x - hi_x <= sx <= x - lo_x``, the same for z,
    and ``lo_y <= y <= hi_y``: a rectangle of grid cells, found by binary search. The rectangles
    of all points and boxes are summed on a 2-D difference array per grasp, so every shift is
    tested at the cost of one: each point is looked at once per box, not once per box and shift.
    """
    xs, zs, ix, iz = grid
    g = len(x)
    nx, nz = len(xs), len(zs)
    cells = (nx + 1) * (nz + 1)
    # Only points inside the boxes' bounds swept over the grid can count: flattened once.
    blo = lo.min(axis=0) + np.array([xs[0], 0.0, zs[0]])
    bhi = hi.max(axis=0) + np.array([xs[-1], 0.0, zs[-1]])
    near = (x >= blo[0]) & (x <= bhi[0]) & (y >= blo[1]) & (y <= bhi[1])
    near &= (z >= blo[2]) & (z <= bhi[2])
    r = np.nonzero(near)[0] * cells
    x, y, z = x[near], y[near], z[near]

    def cover(sel: np.ndarray, xlo: float, xhi: float, zlo: float, zhi: float, closed: bool):
        """(g, nx, nz): how many of the points ``sel`` have the cell's shift inside
        [x - xhi, x - xlo] x [z - zhi, z - zlo] (open intervals unless ``closed``)."""
        side = ("left", "right") if closed else ("right", "left")
        xv, zv, rv = x[sel], z[sel], r[sel]
        i0 = np.searchsorted(xs, xv - xhi, side[0])
        i1 = np.searchsorted(xs, xv - xlo, side[1])
        j0 = np.searchsorted(zs, zv - zhi, side[0])
        j1 = np.searchsorted(zs, zv - zlo, side[1])
        keep = (i0 < i1) & (j0 < j1)
        rv, i0, i1, j0, j1 = rv[keep], i0[keep], i1[keep], j0[keep], j1[keep]
        w = nz + 1
        idx = np.concatenate(
            [rv + i0 * w + j0, rv + i1 * w + j1, rv + i0 * w + j1, rv + i1 * w + j0]
        )
        wts = np.repeat([1.0, 1.0, -1.0, -1.0], len(rv))
        d = np.bincount(idx, wts, minlength=g * cells).reshape(g, nx + 1, nz + 1)
        return d.cumsum(axis=1).cumsum(axis=2)[:, :nx, :nz]

    blocked = np.zeros((g, nx, nz))
    for b in range(len(lo)):
        sel = (y >= lo[b, 1]) & (y <= hi[b, 1])
        blocked += cover(sel, lo[b, 0], hi[b, 0], lo[b, 2], hi[b, 2], True)
    inner, half_y, z0, z1 = region
    between = cover(np.abs(y) < half_y, -inner, inner, z0, z1, False)
    ok = (blocked < 0.5) & (between > min_between - 0.5)
    return ok[:, ix, iz]
