"""Typed configuration of the shake test (:class:`SimConfig`) and its Hydra registration.

Every physical and protocol parameter of :mod:`cgs.sim` lives here; the presets are YAML files
under ``conf/sim/`` (``paper``: the VCGS protocol, ``acronym``: ACRONYM's FleX-like test), each
starting with ``defaults: [sim_schema, _self_]`` so Hydra type-checks it against this schema.
Library users without Hydra call :func:`load_sim_config`.

Frames: axes and points below are in the grasp frame of :mod:`cgs.geometry.conventions`
(+z approach, fingers close along x), except ``gravity_dir_obj`` (object frame).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

__all__ = [
    "CONF_DIR",
    "ShakePhase",
    "SimConfig",
    "list_presets",
    "load_sim_config",
    "parse_overrides",
    "register_configs",
]

CONF_DIR = Path(__file__).resolve().parents[1] / "conf" / "sim"
"""Folder of the preset YAML files (``cgs/conf`` is the repository's ``conf/`` tree)."""

SHAKE_KINDS = ("linear", "angular")
CRITERIA = ("both_fingers", "between_fingers")
INTEGRATORS = ("Euler", "implicit", "implicitfast", "RK4")
SOLVERS = ("Newton", "CG", "PGS")
CONES = ("elliptic", "pyramidal")
FINGER_SHAPES = ("box", "tapered")
"""Finger collision geometry: the gripper's finger box, or that box with the inner face sloping
back toward the palm and narrowing toward the tip (``finger_profile`` of the gripper YAML)."""


def steps_for(duration: float, timestep: float) -> int:
    """Whole steps covering ``duration`` (robust to float noise: 1.2 s / 0.002 s is 600)."""
    return max(0, math.ceil(duration / timestep - 1e-6))


def _check_vec(name: str, value: Any, n: int) -> None:
    if len(value) != n or not all(math.isfinite(float(v)) for v in value):
        raise ValueError(f"SimConfig.{name}: expected {n} finite numbers, got {value!r}")


@dataclass
class ShakePhase:
    """One motion of the hand after closing (and gravity).

    The joint coordinate follows ``q(t) = amplitude * (1 - cos(2 pi f t)) / 2`` for ``cycles``
    whole periods: it starts and ends at rest, so the hand never jumps in velocity, and its peak
    acceleration is ``amplitude * (2 pi f)^2 / 2``.

    Attributes:
        kind: ``linear`` (translation along ``axis``, metres) or ``angular`` (rotation about
            ``axis`` through ``SimConfig.pivot``, radians).
        axis: (3,) direction in the grasp frame (normalised when the model is built).
        amplitude: peak displacement, metres or radians (sign gives the direction).
        frequency: Hz, > 0.
        cycles: number of whole periods, >= 1.
    """

    kind: str = "linear"
    axis: list[float] = field(default_factory=lambda: [0.0, 0.0, 1.0])
    amplitude: float = 0.05
    frequency: float = 2.0
    cycles: int = 2

    def __post_init__(self) -> None:
        if self.kind not in SHAKE_KINDS:
            raise ValueError(f"ShakePhase.kind: expected one of {SHAKE_KINDS}, got {self.kind!r}")
        _check_vec("shake.axis", self.axis, 3)
        if math.sqrt(sum(float(a) ** 2 for a in self.axis)) < 1e-9:
            raise ValueError(f"ShakePhase.axis: expected a non-zero vector, got {self.axis!r}")
        if not math.isfinite(self.amplitude):
            raise ValueError(
                f"ShakePhase.amplitude: expected a finite number, got {self.amplitude}"
            )
        if not (self.frequency > 0 and math.isfinite(self.frequency)):
            raise ValueError(f"ShakePhase.frequency: expected > 0 Hz, got {self.frequency}")
        if int(self.cycles) < 1:
            raise ValueError(f"ShakePhase.cycles: expected >= 1, got {self.cycles}")

    @property
    def duration(self) -> float:
        """Seconds the phase lasts."""
        return self.cycles / self.frequency


@dataclass
class SimConfig:
    """All parameters of one shake-test protocol.

    Attributes:
        name: preset name, for reports.
        timestep: physics step, seconds.
        integrator: MuJoCo integrator (``Euler``, ``implicit``, ``implicitfast``, ``RK4``).
        solver: constraint solver (``Newton``, ``CG``, ``PGS``).
        iterations: solver iterations per step.
        ls_iterations: line-search iterations per solver iteration.
        cone: friction cone, ``elliptic`` or ``pyramidal``.
        impratio: frictional-to-normal impedance ratio (> 1 makes friction stiffer / less slip).
        noslip_iterations: extra no-slip solver iterations (0 = off).
        condim: contact dimensionality between hand and object: 1 (frictionless), 3 (sliding
            friction), 4 (+ torsional), 6 (+ rolling).
        torsional_friction: torsional friction coefficient, metres (a contact-patch radius times
            the sliding coefficient); used when ``condim >= 4``.
        rolling_friction: rolling friction coefficient, metres; used when ``condim == 6``.
        solref: MuJoCo contact ``solref`` (timeconst s, dampratio). With ``pad_penetration`` > 0
            only the dampratio is used: the timeconst is derived per object (see below).
        solimp: MuJoCo contact ``solimp`` (dmin, dmax, width m, midpoint, power); with
            ``pad_penetration`` > 0 keep dmin = dmax (a constant impedance) so the derived
            stiffness holds at every depth.
        pad_penetration: m, how far the finger pads sink into the object at the grip force
            ``closing_force`` (a few mm of rubber on a Panda fingertip: 0.1-1 mm). It sets the
            pad stiffness ``K = closing_force / pad_penetration`` (N/m); the scene turns it into
            MuJoCo's mass-normalised ``solref`` timeconst for the object's effective contact mass,
            never below ``2 * timestep`` (MuJoCo's stability bound). 0: use ``solref`` as given.
        margin: contact margin, metres: contacts act from this distance on (a thicker object).
        multiccd: several contact points per convex pair (flat pad on a flat face).
        hand_armature: armature of the hand's motion joints; the hand is velocity-driven, and a
            large armature keeps contact forces from deflecting it within a step.
        control_every: physics steps per control update (finger ramp target and hand joint
            velocity); the hand moves at a constant velocity over each such chunk, landing on the
            motion profile at its end. Fewer Python calls per simulated second.
        finger_kp: N/m, stiffness of the finger position servo (finger compliance).
        finger_kv: N s/m, damping of the finger servo.
        finger_armature: kg, armature of the finger slide joints.
        finger_friction_scale: multiplies the object's friction on the finger pads.
        couple_fingers: tie the fingers' positions (the Panda's mechanical coupling) so they
            close symmetrically; False closes each finger on its own force cap.
        closing_speed: m/s, speed of each finger's position ramp.
        closing_force: N, each finger's grip force. The servo target runs past fully closed by
            ``closing_force / finger_kp`` so the servo pushes at this cap whatever the object's
            width (a real Panda grasps on a commanded force, not on a position error).
        closing_settle: s, extra time after the ramp reaches fully closed (the ramp lasts the
            gripper's per-finger travel over ``closing_speed``: 0.8 s for the Panda).
        closing_hold: s; when > 0, closing ends early once both finger servos have pushed at
            the force cap with the fingers still (< 1 mm/s) for this long: the grip cannot change
            any more, so the rest of the ramp is skipped. 0 always runs the full ramp.
        gravity: m/s^2 magnitude applied after closing (0 = no gravity, ACRONYM's FleX test).
        gravity_dir_obj: (3,) direction of gravity in the object frame (-z: objects stand z-up,
            as ACRONYM's ShapeNetSem meshes do).
        gravity_during_closing: apply gravity while closing too (False: the object floats).
        gravity_duration: s, hold with gravity on before the shake phases.
        pivot: (3,) grasp-frame point the angular phases rotate about.
        shake: the hand motions after closing, in order.
        criterion: ``both_fingers``: success iff the object touches both fingers (ACRONYM);
            ``between_fingers``: iff the fingers have not met and the object touches a finger.
        check_every: steps between success checks during the shake (the test is "throughout").
        grace_steps: consecutive failed checks tolerated before a trial counts as dropped
            (contacts flicker on curved parts).
        initial_penetration: m, a hand-object penetration deeper than this at the open start
            pose is an ``initial_collision``.
        min_gap: m, fingers closer than this after closing held nothing (``empty``).
        max_speed: m/s, an object faster than this (or any NaN) is ``unstable``.
        max_steps: hard cap on the steps of one trial.
        pose_noise_m: std of a Gaussian perturbation of each grasp's position (0 = exact);
            drawn from the seeded generator, for robustness studies.
        pose_noise_rad: std of a random rotation perturbation, radians.
    """

    name: str = "paper"
    timestep: float = 0.002
    integrator: str = "implicitfast"
    solver: str = "Newton"
    iterations: int = 100
    ls_iterations: int = 50
    cone: str = "elliptic"
    impratio: float = 1.0
    noslip_iterations: int = 0
    condim: int = 4
    torsional_friction: float = 0.005
    rolling_friction: float = 0.0001
    solref: list[float] = field(default_factory=lambda: [0.01, 1.0])
    solimp: list[float] = field(default_factory=lambda: [0.99, 0.99, 0.001, 0.5, 2.0])
    pad_penetration: float = 0.001
    margin: float = 0.0
    multiccd: bool = True
    hand_armature: float = 100.0
    control_every: int = 5
    finger_kp: float = 2000.0
    finger_kv: float = 20.0
    finger_armature: float = 0.01
    finger_friction_scale: float = 1.0
    finger_shape: str = "box"
    couple_fingers: bool = True
    closing_speed: float = 0.05
    closing_force: float = 20.0
    closing_settle: float = 0.4
    closing_hold: float = 0.0
    gravity: float = 9.81
    gravity_dir_obj: list[float] = field(default_factory=lambda: [0.0, 0.0, -1.0])
    gravity_during_closing: bool = False
    gravity_duration: float = 0.3
    pivot: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.089085])
    shake: list[ShakePhase] = field(
        default_factory=lambda: [
            ShakePhase("linear", [0.0, 0.0, 1.0], 0.05, 2.0, 2),
            ShakePhase("angular", [0.0, 1.0, 0.0], 0.5, 2.0, 2),
        ]
    )
    criterion: str = "between_fingers"
    check_every: int = 10
    grace_steps: int = 2
    initial_penetration: float = 0.001
    min_gap: float = 0.001
    max_speed: float = 20.0
    max_steps: int = 5000
    pose_noise_m: float = 0.0
    pose_noise_rad: float = 0.0

    def __post_init__(self) -> None:
        # Hydra/OmegaConf hand lists of dicts for nested dataclasses when built from a dict.
        self.shake = [p if isinstance(p, ShakePhase) else ShakePhase(**dict(p)) for p in self.shake]
        self.solref = [float(v) for v in self.solref]
        self.solimp = [float(v) for v in self.solimp]
        self.gravity_dir_obj = [float(v) for v in self.gravity_dir_obj]
        self.pivot = [float(v) for v in self.pivot]
        positive = (
            "timestep",
            "closing_speed",
            "closing_force",
            "finger_kp",
            "hand_armature",
            "impratio",
            "max_speed",
        )
        for k in positive:
            v = float(getattr(self, k))
            if not (v > 0 and math.isfinite(v)):
                raise ValueError(f"SimConfig.{k}: expected a finite number > 0, got {v}")
        non_negative = (
            "finger_kv",
            "finger_armature",
            "closing_settle",
            "closing_hold",
            "gravity",
            "gravity_duration",
            "torsional_friction",
            "rolling_friction",
            "margin",
            "pad_penetration",
            "initial_penetration",
            "min_gap",
            "pose_noise_m",
            "pose_noise_rad",
            "finger_friction_scale",
        )
        for k in non_negative:
            v = float(getattr(self, k))
            if not (v >= 0 and math.isfinite(v)):
                raise ValueError(f"SimConfig.{k}: expected a finite number >= 0, got {v}")
        if self.finger_shape not in FINGER_SHAPES:
            raise ValueError(
                f"SimConfig.finger_shape: expected one of {list(FINGER_SHAPES)}, "
                f"got {self.finger_shape!r}"
            )
        if self.timestep > 0.01:
            raise ValueError(
                f"SimConfig.timestep: expected <= 0.01 s for stable contacts, got {self.timestep}"
            )
        if self.integrator not in INTEGRATORS:
            raise ValueError(
                f"SimConfig.integrator: expected one of {INTEGRATORS}, got {self.integrator!r}"
            )
        if self.solver not in SOLVERS:
            raise ValueError(f"SimConfig.solver: expected one of {SOLVERS}, got {self.solver!r}")
        if self.cone not in CONES:
            raise ValueError(f"SimConfig.cone: expected one of {CONES}, got {self.cone!r}")
        if self.condim not in (1, 3, 4, 6):
            raise ValueError(f"SimConfig.condim: expected 1, 3, 4 or 6, got {self.condim}")
        if self.criterion not in CRITERIA:
            raise ValueError(
                f"SimConfig.criterion: expected one of {CRITERIA}, got {self.criterion!r}"
            )
        for k in ("iterations", "ls_iterations", "check_every", "max_steps", "control_every"):
            if int(getattr(self, k)) < 1:
                raise ValueError(f"SimConfig.{k}: expected an integer >= 1, got {getattr(self, k)}")
        for k in ("noslip_iterations", "grace_steps"):
            if int(getattr(self, k)) < 0:
                raise ValueError(f"SimConfig.{k}: expected an integer >= 0, got {getattr(self, k)}")
        _check_vec("solref", self.solref, 2)
        _check_vec("solimp", self.solimp, 5)
        if self.pad_penetration == 0 and self.solref[0] < 2 * self.timestep:
            raise ValueError(
                f"SimConfig.solref: timeconst {self.solref[0]} s is below 2 * timestep = "
                f"{2 * self.timestep} s, where MuJoCo contacts go unstable"
            )
        if self.solref[1] <= 0:
            raise ValueError(f"SimConfig.solref: expected a dampratio > 0, got {self.solref[1]}")
        dmin, dmax, width = self.solimp[:3]
        if not (0 < dmin <= dmax < 1 and width > 0):
            raise ValueError(
                f"SimConfig.solimp: expected 0 < dmin <= dmax < 1 and width > 0, got {self.solimp}"
            )
        if self.pad_penetration > 0.005:
            raise ValueError(
                f"SimConfig.pad_penetration: expected at most 0.005 m (a rubber pad sinks 0.1-1 mm "
                f"at the grip force), got {self.pad_penetration}"
            )
        _check_vec("gravity_dir_obj", self.gravity_dir_obj, 3)
        _check_vec("pivot", self.pivot, 3)
        if self.gravity > 0 and math.sqrt(sum(v * v for v in self.gravity_dir_obj)) < 1e-9:
            raise ValueError(
                "SimConfig.gravity_dir_obj: expected a non-zero direction when gravity > 0"
            )
        needed = self.episode_steps
        if needed > self.max_steps:
            raise ValueError(
                f"SimConfig.max_steps: the protocol needs {needed} steps at timestep "
                f"{self.timestep} s, more than max_steps={self.max_steps}"
            )

    MAX_TRAVEL_M = 0.05
    """Per-finger travel assumed when checking ``max_steps`` (the Panda's is 0.04 m)."""

    @property
    def grip_overshoot(self) -> float:
        """m past fully closed that the finger servo target ends at: ``closing_force / finger_kp``,
        so the servo force reaches the cap on any object (thin ones included)."""
        return self.closing_force / self.finger_kp

    @property
    def pad_stiffness(self) -> float | None:
        """N/m, finger-pad contact stiffness ``closing_force / pad_penetration`` (None: solref
        is used as given)."""
        return self.closing_force / self.pad_penetration if self.pad_penetration > 0 else None

    def closing_duration(self, travel: float | None = None) -> float:
        """Seconds of the closing phase: the ramp over ``travel`` (m per finger; default
        :attr:`MAX_TRAVEL_M`) and :attr:`grip_overshoot`, plus ``closing_settle``."""
        t = self.MAX_TRAVEL_M if travel is None else float(travel)
        return (t + self.grip_overshoot) / self.closing_speed + self.closing_settle

    @property
    def episode_steps(self) -> int:
        """Upper bound on the steps of a full trial (closing, gravity hold, every shake phase)."""
        t = self.closing_duration() + (self.gravity_duration if self.gravity > 0 else 0.0)
        t += sum(p.duration for p in self.shake)
        return steps_for(t, self.timestep) + 1

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> SimConfig:
        """Build from a plain mapping (e.g. a YAML file or an OmegaConf container)."""
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = set(d) - known - {"defaults"}
        if unknown:
            raise ValueError(
                f"SimConfig: unknown keys {sorted(unknown)}; valid keys are {sorted(known)}"
            )
        return cls(**{k: v for k, v in d.items() if k in known})

    def replace(self, **overrides: Any) -> SimConfig:
        """A copy with some fields changed (validated again)."""
        return self.from_dict({**dataclasses.asdict(self), **overrides})


def list_presets() -> list[str]:
    """Names of the preset YAML files in :data:`CONF_DIR`."""
    return sorted(p.stem for p in CONF_DIR.glob("*.yaml"))


def parse_overrides(pairs: list[str]) -> dict[str, Any]:
    """``FIELD=VALUE`` command-line items as :func:`load_sim_config` overrides, each value parsed
    as YAML (``pad_penetration=0.002``, ``"solref=[0.01, 1.5]"``)."""
    import yaml

    out: dict[str, Any] = {}
    for item in pairs:
        if "=" not in item:
            raise ValueError(f"override: expected FIELD=VALUE, got {item!r}")
        k, v = item.split("=", 1)
        out[k] = yaml.safe_load(v)
    return out


def load_sim_config(preset: str = "paper", **overrides: Any) -> SimConfig:
    """Read ``conf/sim/<preset>.yaml`` without Hydra and apply keyword overrides.

    Args:
        preset: a name from :func:`list_presets`, or a path to a YAML file.
        **overrides: field values replacing the preset's.
    """
    path = Path(preset)
    if not path.suffix:
        path = CONF_DIR / f"{preset}.yaml"
    if not path.is_file():
        raise ValueError(
            f"load_sim_config: unknown preset {preset!r}; presets are {list_presets()}"
        )
    with path.open() as f:
        data = yaml.safe_load(f) or {}
    if not isinstance(data, dict):
        raise ValueError(f"load_sim_config: {path} must hold a mapping, got {type(data).__name__}")
    data.pop("defaults", None)
    data.update(overrides)
    return SimConfig.from_dict(data)


def register_configs(cs: Any) -> None:
    """Store the :class:`SimConfig` schema in Hydra's ConfigStore as ``sim/sim_schema``."""
    cs.store(group="sim", name="sim_schema", node=SimConfig)
