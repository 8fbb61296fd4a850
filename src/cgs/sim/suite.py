"""Physics sanity suite: shake-test cases whose outcome follows from statics with a wide margin.

Every case is one object and one grasp (object frame, metres) with the outcome statics predicts:

- ``hold_centred`` / ``hold_off_centre``: plates 6-20 mm thick, boxes, rods and legs 3-30 mm
  across, cylinders, spheres and a table-like object (a thin top on legs), 10 g - 0.5 kg,
  friction 0.2-1.0. The grip's friction carries at least 3x the worst load (gravity plus the
  peak shake acceleration, and the torque about the closing axis). Expected: ``SUCCESS`` with
  the object sliding less than 5 mm in the hand during the shake.
- ``slip``: heavy low-friction objects whose friction carries at most half that load.
  Expected: the object slips (``DROPPED``, or it slides at least 1 mm in the hand).
- ``miss``: pads beside or beyond the object. Expected: not ``SUCCESS``.
- ``palm_inside``: the palm starts inside the object. Expected: ``INITIAL_COLLISION``.
- ``too_wide``: an object wider than the opening. Expected: not ``SUCCESS``.

:func:`statics_margin` computes the margin from a preset's own grip force, torsional friction,
gravity and shake profile, so a case is labelled by physics, never by what the simulator did.
:func:`transform_case` moves and turns a case (geometry, grasp, center of mass and gravity
together) for the frame-invariance check.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from cgs.geometry import get_gripper
from cgs.sim.config import SimConfig
from cgs.sim.episode import Outcome
from cgs.sim.evaluate import evaluate_grasps
from cgs.sim.objects import Primitive, SimObject, primitive_mesh
from cgs.sim.scenes import grasp_at

__all__ = [
    "EXPECTATIONS",
    "FAMILIES",
    "SuiteCase",
    "case_passes",
    "physics_cases",
    "run_suite",
    "statics_margin",
    "table_object",
    "transform_case",
]

FAMILIES = ("hold_centred", "hold_off_centre", "slip", "miss", "palm_inside", "too_wide")
EXPECTATIONS = ("hold", "slip", "not_success", "initial_collision")

HOLD_MARGIN = 3.0
"""A hold case's grip must carry at least this many times its worst load."""
SLIP_MARGIN = 0.5
"""A slip case's grip carries at most this share of its load."""
HELD_MOTION_M = 0.005
"""An object held with a wide margin slides less than this in the hand during the shake."""
SLIP_MOTION_M = 0.001
"""A slip case slides at least this far in the hand (or drops)."""


@dataclass(frozen=True)
class SuiteCase:
    """One object, one grasp and the outcome statics predicts.

    Attributes:
        name: unique, e.g. ``plate_t6mm_m0.5_mu1``.
        family: one of :data:`FAMILIES`.
        obj: the object (object frame, metres).
        grasp: (4, 4) grasp pose, object frame.
        expect: one of :data:`EXPECTATIONS`.
        thickness_m: the part's extent along the closing axis (for reports).
    """

    name: str
    family: str
    obj: SimObject
    grasp: np.ndarray
    expect: str
    thickness_m: float


def _peak_loads(cfg: SimConfig) -> tuple[float, float]:
    """(worst linear acceleration m/s^2, worst angular acceleration rad/s^2) of a preset."""
    lin = max(
        (
            abs(p.amplitude) * (2 * math.pi * p.frequency) ** 2 / 2
            for p in cfg.shake
            if p.kind == "linear"
        ),
        default=0.0,
    )
    ang = max(
        (
            abs(p.amplitude) * (2 * math.pi * p.frequency) ** 2 / 2
            for p in cfg.shake
            if p.kind == "angular"
        ),
        default=0.0,
    )
    return cfg.gravity + lin, ang


def statics_margin(case: SuiteCase, cfg: SimConfig) -> float:
    """Grip capacity over worst load: min of force and torque ratios (conservative).

    Force: two pads of friction ``mu`` at ``closing_force`` against ``mass * (gravity + peak
    linear shake acceleration)``. Torque about the closing axis: the pads' torsional friction
    ``2 * mu * torsional_friction * closing_force`` against gravity's torque about that axis
    plus ``(mass r^2 + I_max) * peak angular acceleration`` (``r``: the center of mass's
    distance from the closing axis, ``I_max``: the largest principal inertia), as if every
    angular phase turned about the closing axis. Torque on the pads from a center of mass that lies on the closing axis is
    taken by the normal forces and counts as zero.
    """
    obj = case.obj
    spec = get_gripper("panda")
    a_lin, a_ang = _peak_loads(cfg)
    center = case.grasp[:3, :3] @ np.asarray(spec.center_point) + case.grasp[:3, 3]
    rel = obj.center - center
    x = case.grasp[:3, 0]
    r = float(np.linalg.norm(rel - np.dot(rel, x) * x))
    mu = obj.friction * cfg.finger_friction_scale
    f_cap = 2 * mu * cfg.closing_force
    f_load = obj.mass * a_lin
    i_max = _inertia_bound(obj, cfg)
    t_cap = 2 * mu * cfg.torsional_friction * cfg.closing_force if cfg.condim >= 4 else 0.0
    gdir = np.asarray(cfg.gravity_dir_obj, float)
    gdir = gdir / max(float(np.linalg.norm(gdir)), 1e-12)
    t_gravity = obj.mass * cfg.gravity * abs(float(np.dot(x, np.cross(rel, gdir))))
    t_load = t_gravity + (obj.mass * r * r + i_max) * a_ang
    ratios = [f_cap / max(f_load, 1e-12)]
    if t_load > 1e-9:
        ratios.append(t_cap / t_load)
    return float(min(ratios))


def _inertia_bound(obj: SimObject, cfg: SimConfig) -> float:
    """Largest principal inertia about the center of mass, kg m^2 (the compiled body's)."""
    if obj.inertia is not None:
        return float(np.linalg.eigvalsh(obj.inertia).max())
    from cgs.sim.model import build_model

    sm = build_model(obj, cfg, get_gripper("panda"))
    return float(sm.model.body_inertia[sm.obj_body].max())


def _case(
    name: str, family: str, obj: SimObject, grasp: np.ndarray, expect: str, t: float
) -> SuiteCase:
    return SuiteCase(name, family, obj, grasp, expect, t)


def table_object(
    mass: float = 0.1,
    top_thickness: float = 0.012,
    leg_diameter: float = 0.02,
    as_hulls: bool = False,
    friction: float = 1.0,
) -> SimObject:
    """A table-like object: a 30 x 20 cm top ``top_thickness`` thick on four 15 cm legs.

    Args:
        mass: kg.
        top_thickness: m (6-20 mm: the thin parts ACRONYM's furniture has).
        leg_diameter: m (3-30 mm).
        as_hulls: give the parts as convex hull vertex arrays (the mesh path) instead of
            primitives.
        friction: sliding friction.
    """

    parts: list[Any] = [Primitive("box", (0.15, 0.1, top_thickness / 2), pos=(0.0, 0.0, 0.15))]
    for sx in (-1, 1):
        for sy in (-1, 1):
            parts.append(
                Primitive(
                    "cylinder",
                    (leg_diameter / 2, 0.075 - top_thickness / 4),
                    pos=(sx * 0.13, sy * 0.08, 0.075 - top_thickness / 4),
                )
            )
    if as_hulls:
        hulls = [np.asarray(primitive_mesh(p).vertices) for p in parts]
        return SimObject(name="table_hulls", parts=hulls, mass=mass, friction=friction)
    return SimObject.from_primitives(parts, "table", mass=mass, friction=friction)


def physics_cases(fast: bool = False) -> list[SuiteCase]:
    """The suite's cases (object frame, metres); ``fast`` keeps one case per shape and family.

    Gravity is along the object's -z (the presets' ``gravity_dir_obj``).
    """
    cases: list[SuiteCase] = []
    side = (np.array([-1.0, 0, 0]), np.array([0, 0, 1.0]))  # approach along -x, close along z
    o = np.zeros(3)
    masses = (0.01, 0.2, 0.5) if not fast else (0.5,)
    frictions = (1.0, 0.5) if not fast else (1.0,)

    def hold(name: str, family: str, obj: SimObject, g: np.ndarray, t: float) -> None:
        cases.append(_case(name, family, obj, g, "hold", t))

    for mu in frictions:
        for m in masses:
            if (
                mu * 0.75 < m * 1.0 and m > 0.2
            ):  # keep the force margin >= 3 (2 mu 20 N / 13.8 m/s^2)
                continue
            tag = f"m{m:g}_mu{mu:g}"
            for t in (0.006, 0.01, 0.02) if not fast else (0.006,):
                plate = SimObject.from_primitives(
                    [Primitive("box", (0.02, 0.03, t / 2))], "plate", mass=m, friction=mu
                )
                hold(f"plate_t{t * 1000:g}mm_{tag}", "hold_centred", plate, grasp_at(o, *side), t)
            box = SimObject.from_primitives(
                [Primitive("box", (0.02, 0.03, 0.05))], "box", mass=m, friction=mu
            )
            hold(
                f"box_{tag}",
                "hold_centred",
                box,
                grasp_at(o, np.array([-1.0, 0, 0]), np.array([0, 1.0, 0])),
                0.06,
            )
            for dia in (0.003, 0.01, 0.03) if not fast else (0.003, 0.03):
                rod = SimObject.from_primitives(
                    [Primitive("cylinder", (dia / 2, 0.06))], "rod", mass=m, friction=mu
                )
                hold(
                    f"rod_d{dia * 1000:g}mm_{tag}",
                    "hold_centred",
                    rod,
                    grasp_at(o, np.array([0, -1.0, 0]), np.array([1.0, 0, 0])),
                    dia,
                )
            cyl = SimObject.from_primitives(
                [Primitive("cylinder", (0.025, 0.02))], "cylinder", mass=m, friction=mu
            )
            hold(
                f"cylinder_{tag}",
                "hold_centred",
                cyl,
                grasp_at(o, np.array([0, 0, -1.0]), np.array([1.0, 0, 0])),
                0.05,
            )
            sph = SimObject.from_primitives(
                [Primitive("sphere", (0.02,))], "sphere", mass=m, friction=mu
            )
            hold(
                f"sphere_{tag}",
                "hold_centred",
                sph,
                grasp_at(o, np.array([0, -1.0, 0]), np.array([1.0, 0, 0])),
                0.04,
            )
            # off-centre: top-down on a tall box 3.5 cm above its center (along the load)
            tall = SimObject.from_primitives(
                [Primitive("box", (0.02, 0.03, 0.05))], "tall_box", mass=m, friction=mu
            )
            hold(
                f"box_top_{tag}",
                "hold_off_centre",
                tall,
                grasp_at(np.array([0, 0, 0.035]), np.array([0, 0, -1.0]), np.array([0, 1.0, 0])),
                0.06,
            )
    # low friction, light: margin from friction 0.2
    for m in (0.01, 0.05) if not fast else (0.05,):
        box = SimObject.from_primitives(
            [Primitive("box", (0.02, 0.03, 0.05))], "box", mass=m, friction=0.2
        )
        hold(
            f"box_m{m:g}_mu0.2",
            "hold_centred",
            box,
            grasp_at(o, np.array([-1.0, 0, 0]), np.array([0, 1.0, 0])),
            0.06,
        )
    # off-centre along a leg and across a table top edge (light: the torque margin holds)
    for t, leg in ((0.006, 0.003), (0.012, 0.02), (0.02, 0.03)) if not fast else ((0.006, 0.003),):
        tab = table_object(mass=0.02, top_thickness=t, leg_diameter=leg)
        edge = grasp_at(
            np.array([0.15 - 0.012, 0.0, 0.15]), np.array([-1.0, 0, 0]), np.array([0, 0, 1.0])
        )
        hold(f"table_top_t{t * 1000:g}mm", "hold_off_centre", tab, edge, t)
        legg = grasp_at(np.array([0.13, 0.08, 0.1]), np.array([0, -1.0, 0]), np.array([1.0, 0, 0]))
        hold(f"table_leg_d{leg * 1000:g}mm", "hold_off_centre", tab, legg, leg)
    # must slip: 1 kg at friction 0.02 (grip 0.8 N against 4-14 N), also as a thin plate
    for m, shape in ((1.0, "box"), (1.0, "plate")) if not fast else ((1.0, "box"),):
        prim = (
            Primitive("box", (0.02, 0.03, 0.05))
            if shape == "box"
            else Primitive("box", (0.02, 0.03, 0.005))
        )
        obj = SimObject.from_primitives([prim], shape, mass=m, friction=0.02)
        g = (
            grasp_at(o, np.array([-1.0, 0, 0]), np.array([0, 1.0, 0]))
            if shape == "box"
            else grasp_at(o, *side)
        )
        cases.append(
            _case(
                f"slip_{shape}_m{m:g}_mu0.02",
                "slip",
                obj,
                g,
                "slip",
                0.06 if shape == "box" else 0.01,
            )
        )
    # pads that miss: beside the object (along the pads' width) and short of it (beyond the tips)
    box = SimObject.from_primitives([Primitive("box", (0.02, 0.03, 0.05))], "box", mass=0.1)
    cases.append(
        _case(
            "miss_beside",
            "miss",
            box,
            grasp_at(
                np.array([0.0, 0.0, 0.05 + 0.0105 + 0.01]),
                np.array([-1.0, 0, 0]),
                np.array([0, 1.0, 0]),
            ),
            "not_success",
            0.06,
        )
    )
    cases.append(
        _case(
            "miss_short",
            "miss",
            box,
            grasp_at(
                np.array([0.02 + 0.025 + 0.01, 0.0, 0.0]),
                np.array([-1.0, 0, 0]),
                np.array([0, 1.0, 0]),
            ),
            "not_success",
            0.0,
        )
    )
    if not fast:
        rod = SimObject.from_primitives([Primitive("cylinder", (0.005, 0.06))], "rod", mass=0.05)
        cases.append(
            _case(
                "miss_rod_beside",
                "miss",
                rod,
                grasp_at(
                    np.array([0.0, 0.0, 0.06 + 0.0105 + 0.01]),
                    np.array([0, -1.0, 0]),
                    np.array([1.0, 0, 0]),
                ),
                "not_success",
                0.01,
            )
        )
    # the palm starts inside: center point at the middle of a 10 cm box approached along its length
    cases.append(
        _case(
            "palm_inside_box",
            "palm_inside",
            box,
            grasp_at(o, np.array([0, 0, -1.0]), np.array([0, 1.0, 0])),
            "initial_collision",
            0.06,
        )
    )
    if not fast:
        cases.append(
            _case(
                "palm_inside_plate",
                "palm_inside",
                SimObject.from_primitives(
                    [Primitive("box", (0.06, 0.06, 0.005))], "plate", mass=0.2
                ),
                grasp_at(o, np.array([-1.0, 0, 0]), np.array([0, 0, 1.0])),
                "initial_collision",
                0.01,
            )
        )
    # wider than the 8 cm opening
    wide = SimObject.from_primitives([Primitive("box", (0.02, 0.05, 0.05))], "wide_box", mass=0.1)
    cases.append(
        _case(
            "too_wide_box",
            "too_wide",
            wide,
            grasp_at(o, np.array([-1.0, 0, 0]), np.array([0, 1.0, 0])),
            "not_success",
            0.1,
        )
    )
    if not fast:
        big = SimObject.from_primitives([Primitive("sphere", (0.045,))], "big_sphere", mass=0.1)
        cases.append(
            _case(
                "too_wide_sphere",
                "too_wide",
                big,
                grasp_at(np.array([0.02, 0, 0]), np.array([-1.0, 0, 0]), np.array([0, 1.0, 0])),
                "not_success",
                0.09,
            )
        )
    return cases


def case_passes(case: SuiteCase, outcome: int, max_disp_shaking_m: float) -> bool:
    """Whether a trial's result matches the case's expectation (``max_disp_shaking_m``: the
    largest slide of the object in the hand during the shake)."""
    if case.expect == "hold":
        return outcome == Outcome.SUCCESS and max_disp_shaking_m < HELD_MOTION_M
    if case.expect == "slip":
        return outcome == Outcome.DROPPED or (
            outcome == Outcome.SUCCESS and max_disp_shaking_m >= SLIP_MOTION_M
        )
    if case.expect == "initial_collision":
        return outcome == Outcome.INITIAL_COLLISION
    return outcome != Outcome.SUCCESS


def run_suite(
    cases: list[SuiteCase], cfg: SimConfig, progress: bool = False
) -> list[dict[str, Any]]:
    """Run every case under ``cfg``: one row per case with the outcome, the statics margin and
    whether it passed. Hold and slip cases whose margin under ``cfg`` is not wide enough raise
    (the case would not have a known answer)."""
    rows = []
    it: Any = cases
    if progress:
        from tqdm.auto import tqdm

        it = tqdm(cases, desc=f"physics suite ({cfg.name})", unit="case")
    for c in it:
        margin = statics_margin(c, cfg)
        if c.expect == "hold" and margin < HOLD_MARGIN:
            raise ValueError(
                f"suite case {c.name}: statics margin {margin:.2f} < {HOLD_MARGIN} under {cfg.name}"
            )
        if c.expect == "slip" and margin > SLIP_MARGIN:
            raise ValueError(
                f"suite case {c.name}: statics margin {margin:.2f} > {SLIP_MARGIN} under {cfg.name}"
            )
        r = evaluate_grasps(c.obj, c.grasp[None], cfg, workers=1, progress=False)
        out, disp = int(r.outcome[0]), float(r.max_disp_shaking_m[0])
        rows.append(
            {
                "case": c.name,
                "family": c.family,
                "preset": cfg.name,
                "expect": c.expect,
                "outcome": Outcome(out).name.lower(),
                "max_disp_shaking_m": disp,
                "width_m": float(r.width_m[0]),
                "margin": margin,
                "passed": case_passes(c, out, disp),
            }
        )
    return rows


def _quat_of(R: np.ndarray) -> np.ndarray:
    import mujoco

    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R).reshape(-1))
    return q


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )


def transform_case(
    case: SuiteCase, T_new_obj: np.ndarray, cfg: SimConfig
) -> tuple[SuiteCase, SimConfig]:
    """The same case in another object frame: geometry, grasp, center of mass, inertia and the
    preset's gravity direction all moved by the (4, 4) rigid ``T_new_obj``."""
    R, t = T_new_obj[:3, :3], T_new_obj[:3, 3]
    obj = case.obj
    qR = _quat_of(R)
    parts: list[Any] = []
    for p in obj.parts:
        if isinstance(p, Primitive):
            parts.append(
                Primitive(
                    p.kind,
                    p.size,
                    tuple(R @ np.asarray(p.pos) + t),
                    tuple(_quat_mul(qR, np.asarray(p.quat))),
                )
            )
        else:
            parts.append(np.asarray(p) @ R.T + t)
    moved = SimObject(
        name=obj.name,
        parts=parts,
        mass=obj.mass,
        friction=obj.friction,
        com=R @ obj.center + t,
        inertia=None if obj.inertia is None else R @ obj.inertia @ R.T,
    )
    g = T_new_obj @ case.grasp
    new_cfg = cfg.replace(gravity_dir_obj=(R @ np.asarray(cfg.gravity_dir_obj)).tolist())
    return replace(case, obj=moved, grasp=g), new_cfg
