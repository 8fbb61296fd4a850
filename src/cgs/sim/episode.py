"""One shake-test trial: place, close, gravity, shake; classify what happened.

Phases (all times from :class:`cgs.sim.config.SimConfig`):

1. The open hand is placed at the grasp pose; a hand-object penetration deeper than
   ``initial_penetration`` ends the trial as ``INITIAL_COLLISION``.
2. Closing: each finger's servo target ramps from open to closed at ``closing_speed``; the servo
   force is capped at ``closing_force``, so the fingers stop on the object and squeeze it with that
   force. Fingers that meet (gap < ``min_gap``) or touch nothing end the trial as ``EMPTY``.
3. Gravity (``gravity`` > 0) in the object frame's ``gravity_dir_obj`` for ``gravity_duration``.
4. The shake phases in order (hand joints velocity-driven along the phase's profile).

Every ``check_every`` steps the success criterion is evaluated; more than ``grace_steps``
consecutive failed checks end the trial as ``DROPPED``. NaN, a bad-acceleration warning or an
object faster than ``max_speed`` ends it as ``UNSTABLE``.
"""

from __future__ import annotations

import math
from enum import IntEnum

import mujoco
import numpy as np

from cgs.sim.config import SimConfig, steps_for
from cgs.sim.model import SceneModel

__all__ = ["Outcome", "TrialFigures", "run_trial"]


class Outcome(IntEnum):
    """What a trial ended as."""

    SUCCESS = 0
    DROPPED = 1
    INITIAL_COLLISION = 2
    EMPTY = 3
    UNSTABLE = 4


TrialFigures = dict[str, float]
"""outcome, lin/ang displacement while closing and shaking, width after closing, steps."""

_NAN = float("nan")


def _end(out: TrialFigures, outcome: Outcome, steps: int) -> TrialFigures:
    """Record how the trial ended and after how many steps."""
    out["outcome"] = float(outcome)
    out["steps"] = steps
    return out


def _quat_angle(q1: np.ndarray, q2: np.ndarray) -> float:
    dot = abs(float(np.dot(q1, q2)) / (np.linalg.norm(q1) * np.linalg.norm(q2)))
    return 2.0 * math.acos(min(1.0, float(dot)))


def _contacts(sm: SceneModel, min_dist: float = math.inf) -> tuple[bool, bool, float]:
    """(touches finger_pos, touches finger_neg, deepest hand-object penetration >= 0).

    A plain loop over the few contacts: about 8x cheaper than the same test in numpy, and it
    runs at every check."""
    d = sm.data
    if d.ncon == 0:
        return False, False, 0.0
    obj = sm.obj_geom_ids
    fpos, fneg = sm.finger_geoms
    fp = fn = False
    deepest = 0.0
    for (a, b), dist in zip(d.contact.geom.tolist(), d.contact.dist.tolist(), strict=True):
        a_obj = a in obj
        if a_obj == (b in obj):  # not a hand-object pair
            continue
        deepest = max(deepest, -dist)
        if dist < min_dist:
            other = b if a_obj else a
            fp = fp or other == fpos
            fn = fn or other == fneg
    return fp, fn, deepest


_BADQACC = int(mujoco.mjtWarning.mjWARN_BADQACC)


def _as_slice(idx: np.ndarray) -> slice | np.ndarray:
    """``idx`` as a slice where it is a contiguous run (cheaper to index with), else itself."""
    i = np.asarray(idx, int)
    if len(i) and np.array_equal(i, np.arange(i[0], i[0] + len(i))):
        return slice(int(i[0]), int(i[0]) + len(i))
    return i


class _Views:
    """The arrays of ``sm.data`` that a trial reads at every control chunk and check.

    Each ``d.qpos``-style attribute access builds a fresh numpy view (about a microsecond, and
    ``d.warning.number`` several); a trial makes hundreds of checks, so the views are taken once
    per trial. They stay valid across ``mj_step`` and ``mj_resetData`` (MuJoCo never moves the
    buffers of an ``MjData``). Every figure is computed with the same floating-point operations,
    in the same order, as through the attributes: the results are bit-identical.
    """

    def __init__(self, sm: SceneModel) -> None:
        d = sm.data
        self.qpos = d.qpos
        self.qvel = d.qvel
        self.ctrl = d.ctrl
        self.actuator_force = d.actuator_force
        self.warnings = d.warning.number
        self.obj_v = d.qvel[sm.obj_qvel : sm.obj_qvel + 3]
        self.p_hand, self.q_hand = d.xpos[sm.hand_body], d.xquat[sm.hand_body]
        self.p_obj, self.q_obj = d.xpos[sm.obj_body], d.xquat[sm.obj_body]
        self.fq = tuple(int(i) for i in sm.finger_qpos)
        self.hand_q = [int(i) for i in sm.shake_qpos]
        self.hand_v = [int(i) for i in sm.shake_qvel]
        # scratch buffers of the relative pose
        self.qinv, self.dp = np.empty(4), np.empty(3)
        self.p, self.q = np.empty(3), np.empty(4)

    def gap(self, sm: SceneModel) -> float:
        """m between the fingers' inner faces at the center point."""
        q = self.qpos
        return float(sm.max_opening - q[self.fq[0]] - q[self.fq[1]] + sm.gap_offset)

    def unstable(self, cfg: SimConfig) -> bool:
        """NaN or inf in the state, a bad-acceleration warning, or an object over ``max_speed``."""
        # a sum is finite iff every term is (NaN or inf anywhere makes it NaN or inf)
        if not math.isfinite(float(self.qpos.sum() + self.qvel.sum())):
            return True
        if self.warnings[_BADQACC] > 0:
            return True
        v = self.obj_v
        return float(v @ v) > cfg.max_speed**2

    def rel_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Object pose in the hand frame: (3,) position and (4,) wxyz quaternion, written into
        scratch buffers (copy what must outlive the next call)."""
        mujoco.mju_negQuat(self.qinv, self.q_hand)
        np.subtract(self.p_obj, self.p_hand, out=self.dp)
        mujoco.mju_rotVecQuat(self.p, self.dp, self.qinv)
        mujoco.mju_mulQuat(self.q, self.qinv, self.q_obj)
        return self.p, self.q


def run_trial(
    sm: SceneModel, T_obj_grasp: np.ndarray, cfg: SimConfig, *, early_exit: bool = True
) -> TrialFigures:
    """Simulate one grasp and return its figures.

    Args:
        sm: the compiled scene (reset here; reusable across trials).
        T_obj_grasp: (4, 4) rigid grasp pose in the caller's object frame (metres); it is
            shifted into the scene's body frame (origin at the center of mass) here.
        cfg: the protocol.
        early_exit: stop as soon as the verdict is decided: closing ends when the fingers
            meet (``EMPTY``), and the trial when the object is ``DROPPED`` (a drop is never
            undone). False simulates every phase to its end, for checking that the verdict
            is the same (``tests/sim/test_early_exit.py``); only the figures of the trials
            that would have stopped early differ (``width_m`` of an empty grasp is then taken
            at the end of the full closing, the shaking displacements at the end of the
            trial instead of at the drop), and ``steps``.

    Returns:
        ``outcome`` (an :class:`Outcome` value), ``lin_disp_closing_m``,
        ``ang_disp_closing_rad`` (motion of the object's center of mass and rotation while
        closing; the same in any object frame),
        ``lin_disp_shaking_m``, ``ang_disp_shaking_rad`` (object motion relative to the hand
        from the end of closing to the end of the trial or the drop), ``max_disp_shaking_m``
        (the largest slide, seen at a check, of the object's point at the grasp center relative
        to the hand: slip at the pads, also where the shake undoes it by its end), ``width_m`` (finger gap
        after closing) and ``steps``.
    """
    m, d = sm.model, sm.data
    mujoco.mj_resetData(m, d)
    m.opt.gravity[:] = 0.0
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(T_obj_grasp[:3, :3]).reshape(-1))
    d.mocap_pos[0] = T_obj_grasp[:3, 3] - sm.com_obj  # the scene's origin is the com
    d.mocap_quat[0] = quat
    mujoco.mj_forward(m, d)
    out: TrialFigures = {
        "outcome": float(Outcome.SUCCESS),
        "lin_disp_closing_m": _NAN,
        "ang_disp_closing_rad": _NAN,
        "lin_disp_shaking_m": _NAN,
        "max_disp_shaking_m": _NAN,
        "ang_disp_shaking_rad": _NAN,
        "width_m": _NAN,
        "steps": 0.0,
    }
    _, _, depth = _contacts(sm)
    if depth > cfg.initial_penetration:
        out["outcome"] = float(Outcome.INITIAL_COLLISION)
        return out

    v = _Views(sm)
    qpos, qvel, ctrl = v.qpos, v.qvel, v.ctrl
    hand_qv = list(zip(v.hand_q, v.hand_v, strict=True))
    step = mujoco.mj_step
    dt = cfg.timestep
    steps = 0
    gdir = np.asarray(cfg.gravity_dir_obj, float)
    gvec = (
        cfg.gravity * gdir / max(float(np.linalg.norm(gdir)), 1e-12)
        if cfg.gravity > 0
        else np.zeros(3)
    )
    if cfg.gravity_during_closing:
        m.opt.gravity[:] = gvec
    p0 = qpos[sm.obj_qpos : sm.obj_qpos + 3].copy()
    q0 = qpos[sm.obj_qpos + 3 : sm.obj_qpos + 7].copy()
    fq0, fq1 = (int(i) for i in sm.finger_qvel)
    sub = cfg.control_every
    check = max(1, cfg.check_every // sub)  # control chunks between checks

    # Each control chunk moves the hand at the constant velocity that lands exactly on the
    # chunk's target (the large armature keeps it constant against contact forces):
    # qvel = (q_end - qpos) / (n dt), joint by joint, as plain floats (the same IEEE operations
    # as the numpy expression, without its temporaries).

    # --- closing
    n_close = min(steps_for(cfg.closing_duration(sm.travel), dt), cfg.max_steps)
    ramp = cfg.closing_speed * dt
    closed = sm.travel + cfg.grip_overshoot  # past fully closed: the servo pushes at the cap
    hold_steps = steps_for(cfg.closing_hold, dt) if cfg.closing_hold > 0 else 0
    cap = 0.999 * cfg.closing_force
    af = v.actuator_force
    held_for = 0
    c = 0
    while steps < n_close:
        n = min(sub, n_close - steps)
        ctrl.fill(min(closed, (steps + n) * ramp))
        ndt = n * dt
        for iq, iv in hand_qv:
            qvel[iv] = (0.0 - qpos[iq]) / ndt
        step(m, d, n)
        steps += n
        c += 1
        if c % check == 0:
            if v.unstable(cfg):
                return _end(out, Outcome.UNSTABLE, steps)
            if early_exit and v.gap(sm) < cfg.min_gap:
                break  # the fingers met: nothing can be between them any more
        if hold_steps:
            saturated = abs(af[0]) >= cap and abs(af[1]) >= cap
            still = abs(qvel[fq0]) < 1e-3 and abs(qvel[fq1]) < 1e-3
            held_for = held_for + n if (saturated and still) else 0
            if held_for >= hold_steps:
                break
    if v.unstable(cfg):
        return _end(out, Outcome.UNSTABLE, steps)
    p1 = qpos[sm.obj_qpos : sm.obj_qpos + 3]
    q1 = qpos[sm.obj_qpos + 3 : sm.obj_qpos + 7]
    out["lin_disp_closing_m"] = float(np.linalg.norm(p1 - p0))
    out["ang_disp_closing_rad"] = _quat_angle(q0, q1)
    out["width_m"] = v.gap(sm)
    fp, fn, _ = _contacts(sm)
    if out["width_m"] < cfg.min_gap or not (fp or fn):
        return _end(out, Outcome.EMPTY, steps)
    rp0, rq0 = (a.copy() for a in v.rel_pose())
    # The object's material point at the grasp center, in its body frame: its slide in the hand
    # measures slip at the pads (the com's motion would amplify a small turn by the lever).
    cp = sm.center_point
    R0 = np.empty(9)
    mujoco.mju_quat2Mat(R0, rq0)
    x_body = R0.reshape(3, 3).T @ (cp - rp0)
    Rt = np.empty(9)
    Rt33 = Rt.reshape(3, 3)

    def slide() -> float:
        p, q = v.rel_pose()
        mujoco.mju_quat2Mat(Rt, q)
        x = p + Rt33 @ x_body - cp
        return math.sqrt(x.dot(x))  # np.linalg.norm of a vector, without its dispatch

    peak = 0.0  # largest slide seen at a check
    both = cfg.criterion == "both_fingers"

    def held() -> bool:
        fp, fn, _ = _contacts(sm)
        if both:
            return fp and fn
        return (fp or fn) and v.gap(sm) >= cfg.min_gap

    # --- gravity hold and shake phases, as (phase index or -1, number of steps)
    schedule: list[tuple[int, int]] = []
    if cfg.gravity > 0:
        schedule.append((-1, steps_for(cfg.gravity_duration, dt)))
    for j, phase in enumerate(cfg.shake):
        schedule.append((j, steps_for(phase.duration, dt)))
    m.opt.gravity[:] = gvec
    fails = 0
    dropped = False  # once set, the verdict is DROPPED whatever the object does afterwards
    stop = False
    for j, n_phase in schedule:
        if stop:
            break
        ph = cfg.shake[j] if j >= 0 else None
        w = 2.0 * math.pi * ph.frequency if ph is not None else 0.0
        amp = 0.5 * ph.amplitude if ph is not None else 0.0
        done, c = 0, 0
        while done < n_phase and steps < cfg.max_steps:
            n = min(sub, n_phase - done, cfg.max_steps - steps)
            done += n
            ndt = n * dt
            for k, (iq, iv) in enumerate(hand_qv):
                target = amp * (1.0 - math.cos(w * done * dt)) if k == j else 0.0
                qvel[iv] = (target - qpos[iq]) / ndt
            step(m, d, n)
            steps += n
            c += 1
            if c % check == 0:
                if v.unstable(cfg):
                    if not dropped:
                        return _end(out, Outcome.UNSTABLE, steps)
                    stop = True  # a lost object (free fall) left max_speed: nothing to simulate
                    break
                peak = max(peak, slide())
                if dropped:
                    continue
                if held():
                    fails = 0
                else:
                    fails += 1
                    if fails > cfg.grace_steps:
                        dropped = True
                        if early_exit:
                            stop = True
                            break
    # (a dropped trial's state was checked at the drop, and a drop is final)
    if not dropped and v.unstable(cfg):
        return _end(out, Outcome.UNSTABLE, steps)
    if not dropped and not held():
        dropped = True
    rp1, rq1 = v.rel_pose()
    out["lin_disp_shaking_m"] = float(np.linalg.norm(rp1 - rp0))
    out["ang_disp_shaking_rad"] = _quat_angle(rq0, rq1)
    out["max_disp_shaking_m"] = max(peak, slide())  # overwrites rp1, rq1
    return _end(out, Outcome.DROPPED if dropped else Outcome.SUCCESS, steps)
