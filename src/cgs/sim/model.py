"""Builds the MuJoCo scene of one shake test: a free object and a velocity-driven Panda hand.

World frame = the object's *body frame* at the start of a trial: the caller's object frame
translated so that the center of mass is the origin (:attr:`SceneModel.com_obj`). A mesh file's
origin can lie metres from the object (raw ShapeNetSem coordinates do); a free body whose frame
sits that far from its center of mass couples rotation and translation through a lever of metres
and turns every contact impulse into a spin. Grasps are shifted the same way (:func:`run_trial`),
and everything a trial reports is a displacement or a verdict, so no result depends on where the
mesh put its origin.

Contacts: the finger pads' stiffness ``K = closing_force / pad_penetration`` (N/m) becomes the
MuJoCo timeconst of the hand-object contacts of this object. MuJoCo's soft contacts are
mass-normalised: at rest a contact of impedance ``d`` carries ``f = k * d / ((1 - d) * A) * depth``
with ``k = 1 / (dmax * timeconst * dampratio)^2`` and ``A`` the contact's approximate inverse
inertia (the finger's plus the object's translational ``body_invweight0``, 1/kg). Solving
``f / depth = K`` for the timeconst gives the same pad stiffness on a 10 g and a 1 kg object
(the same timeconst would be about 8x stiffer on the heavy one); it is never set below
``2 * timestep``, where MuJoCo's contacts stop being stable. ``body_invweight0`` is recomputed
(``mj_setConst``) after the object's mass is set: the compiler sized it for the geometry at
MuJoCo's default density, which made light or thin objects' contacts hundreds of times softer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from cgs.geometry import GripperSpec
from cgs.sim.config import SimConfig
from cgs.sim.objects import Primitive, SimObject

__all__ = [
    "FINGER_NEG",
    "FINGER_POS",
    "HAND",
    "HAND_ROOT",
    "OBJECT",
    "SceneModel",
    "build_model",
    "contact_solref",
    "scene_xml",
]

OBJECT = "object"
HAND_ROOT = "hand_root"
HAND = "hand"
FINGER_POS = "finger_pos"
FINGER_NEG = "finger_neg"

# Collision bits: hand geoms collide with object geoms only.
_HAND_BITS = 'contype="1" conaffinity="2"'
_OBJ_BITS = 'contype="2" conaffinity="1"'


def _f(v: object) -> str:
    return " ".join(f"{float(x):.9g}" for x in np.asarray(v, float).reshape(-1))


def contact_solref(cfg: SimConfig, inv_weight: float) -> tuple[float, float]:
    """MuJoCo ``solref`` (timeconst s, dampratio) of the hand-object contacts.

    Args:
        cfg: the protocol; with ``cfg.pad_penetration`` > 0 the timeconst gives the pad
            stiffness :attr:`SimConfig.pad_stiffness` (module docstring), clamped to at least
            ``2 * cfg.timestep``; else ``cfg.solref`` is returned.
        inv_weight: 1/kg, the contact's approximate inverse inertia: the finger's plus the
            object's translational ``body_invweight0``.
    """
    K = cfg.pad_stiffness
    if K is None:
        return float(cfg.solref[0]), float(cfg.solref[1])
    dmin, dmax = cfg.solimp[0], cfg.solimp[1]
    zeta = cfg.solref[1]
    k = K * (1.0 - dmin) * inv_weight / dmin  # 1/s^2, the reference acceleration per metre
    timeconst = 1.0 / (math.sqrt(k) * dmax * zeta)
    return max(timeconst, 2.0 * cfg.timestep), zeta


def _contact_attrs(cfg: SimConfig, friction: float, solref: tuple[float, float]) -> str:
    return (
        f'condim="{cfg.condim}" friction="{_f([friction, cfg.torsional_friction, cfg.rolling_friction])}" '
        f'solref="{_f(solref)}" solimp="{_f(cfg.solimp)}" margin="{cfg.margin:.9g}"'
    )


def tapered_finger(gripper: GripperSpec, link: str) -> np.ndarray:
    """(8, 3) vertices of a finger whose inner face slopes back toward the palm and narrows
    toward the tip, grasp frame, fingers open.

    The gripper YAML's ``finger_profile`` gives ``base_inset`` (m the inner face lies behind the
    box's face at the finger's base; 0 at the tip) and ``tip_half_width`` (the half width in y
    at the tip; the box's at the base). Without it the finger is its box.
    """
    b = gripper.box(link)
    prof = gripper.extra.get("finger_profile", {})
    inset = float(prof.get("base_inset", 0.0))
    hw_base = float(b.half_size[1])
    hw_tip = float(prof.get("tip_half_width", hw_base))
    x_in = gripper.finger_inner_x(link)
    x_out = float(b.max[0] if x_in == b.min[0] else b.min[0])
    step = -inset if x_in == b.min[0] else inset  # back toward the outside at the base
    z0, z1 = float(b.min[2]), float(b.max[2])
    yc = float(b.center[1])
    verts = []
    for z, hw, xi in ((z0, hw_base, x_in - step), (z1, hw_tip, x_in)):
        for y in (yc - hw, yc + hw):
            verts += [(xi, y, z), (x_out, y, z)]
    return np.asarray(verts, np.float64)


def finger_face_inset(gripper: GripperSpec, z: float, shape: str) -> float:
    """m the ``shape`` finger's inner face lies behind the box's face at height ``z`` (grasp
    frame): 0 for ``box``; for ``tapered`` it grows linearly from 0 at the tip to
    ``finger_profile.base_inset`` at the base (:func:`tapered_finger`)."""
    if shape != "tapered":
        return 0.0
    b = gripper.box(FINGER_POS)
    inset = float(gripper.extra.get("finger_profile", {}).get("base_inset", 0.0))
    z0, z1 = float(b.min[2]), float(b.max[2])
    return inset * float(np.clip((z1 - z) / (z1 - z0), 0.0, 1.0))


def scene_xml(obj: SimObject, cfg: SimConfig, gripper: GripperSpec) -> str:
    """MJCF text of the scene (fingers open, hand at the identity pose), in the body frame:
    object geometry shifted by ``-obj.center``."""
    fr = obj.friction * cfg.finger_friction_scale
    cattr = _contact_attrs(cfg, fr, (cfg.solref[0], cfg.solref[1]))  # set in build_model
    com = obj.center
    assets, ogeoms = [], []
    for i, p in enumerate(obj.parts):
        if isinstance(p, Primitive):
            ogeoms.append(
                f'<geom name="obj_{i}" type="{p.kind}" size="{_f(p.size)}" '
                f'pos="{_f(np.asarray(p.pos) - com)}" quat="{_f(p.quat)}" {_OBJ_BITS} {cattr} '
                'rgba="0.8 0.5 0.2 1"/>'
            )
        else:
            assets.append(f'<mesh name="hull_{i}" vertex="{_f(np.asarray(p) - com)}"/>')
            ogeoms.append(
                f'<geom name="obj_{i}" type="mesh" mesh="hull_{i}" {_OBJ_BITS} {cattr} rgba="0.8 0.5 0.2 1"/>'
            )
    if obj.inertia is not None:
        inr = obj.inertia
        full = [inr[0, 0], inr[1, 1], inr[2, 2], inr[0, 1], inr[0, 2], inr[1, 2]]
        inertial = f'<inertial pos="0 0 0" mass="{obj.mass:.9g}" fullinertia="{_f(full)}"/>'
    else:
        inertial = ""  # from the geoms at uniform density, rescaled to obj.mass after compiling

    travel = gripper.max_opening / 2
    hand_boxes = [b for b in gripper.boxes if b.link == "hand"]
    hvol = np.array([np.prod(b.half_size * 2) for b in hand_boxes])
    hgeoms = [
        f'<geom name="hand_{b.name}" type="box" size="{_f(b.half_size)}" pos="{_f(b.center)}" '
        f'mass="{gripper.hand_mass * v / hvol.sum():.9g}" {_HAND_BITS} {cattr} rgba="0.3 0.3 0.35 1"/>'
        for b, v in zip(hand_boxes, hvol, strict=True)
    ]
    joints = []
    for k, ph in enumerate(cfg.shake):
        axis = np.asarray(ph.axis, float)
        axis = axis / np.linalg.norm(axis)
        if ph.kind == "linear":
            joints.append(
                f'<joint name="shake_{k}" type="slide" axis="{_f(axis)}" armature="{cfg.hand_armature:.9g}"/>'
            )
        else:
            joints.append(
                f'<joint name="shake_{k}" type="hinge" axis="{_f(axis)}" pos="{_f(cfg.pivot)}" '
                f'armature="{cfg.hand_armature:.9g}"/>'
            )
    if not joints:  # keep the hand a moving body so the scene layout never changes
        joints.append(
            f'<joint name="shake_none" type="slide" axis="0 0 1" armature="{cfg.hand_armature:.9g}"/>'
        )

    def finger(link: str, sign: float) -> str:
        b = gripper.box(link)
        if cfg.finger_shape == "tapered":
            assets.append(
                f'<mesh name="{link}_mesh" vertex="{_f(tapered_finger(gripper, link))}"/>'
            )
            shape = f'type="mesh" mesh="{link}_mesh"'
        else:
            shape = f'type="box" size="{_f(b.half_size)}" pos="{_f(b.center)}"'
        return (
            f'<body name="{link}">'
            f'<joint name="{link}" type="slide" axis="{_f([-sign, 0, 0])}" range="0 {travel:.9g}" '
            f'limited="true" armature="{cfg.finger_armature:.9g}" damping="0"/>'
            f'<geom name="{link}" {shape} '
            f'mass="{gripper.finger_mass:.9g}" {_HAND_BITS} {cattr} rgba="0.6 0.6 0.65 1"/>'
            f"</body>"
        )

    fingers = finger(FINGER_POS, 1.0) + finger(FINGER_NEG, -1.0)

    couple = (
        f'<equality><joint joint1="{FINGER_NEG}" joint2="{FINGER_POS}" polycoef="0 1 0 0 0" '
        f'solref="0.005 1"/></equality>'
        if cfg.couple_fingers
        else ""
    )
    actuators = "".join(
        f'<position name="{link}" joint="{link}" kp="{cfg.finger_kp:.9g}" kv="{cfg.finger_kv:.9g}" '
        f'ctrlrange="0 {travel + cfg.grip_overshoot:.9g}" forcerange="{-cfg.closing_force:.9g} {cfg.closing_force:.9g}" '
        f'forcelimited="true"/>'
        for link in (FINGER_POS, FINGER_NEG)
    )
    return f"""<mujoco model="cgs_shake">
  <compiler angle="radian" autolimits="true" boundmass="1e-6" boundinertia="1e-10"/>
  <option timestep="{cfg.timestep:.9g}" integrator="{cfg.integrator}" solver="{cfg.solver}"
          iterations="{cfg.iterations}" ls_iterations="{cfg.ls_iterations}" cone="{cfg.cone}"
          impratio="{cfg.impratio:.9g}" noslip_iterations="{cfg.noslip_iterations}" gravity="0 0 0"/>
  <asset>{"".join(assets)}</asset>
  <worldbody>
    <body name="{OBJECT}">
      <freejoint name="{OBJECT}"/>
      {inertial}
      {"".join(ogeoms)}
    </body>
    <body name="{HAND_ROOT}" mocap="true">
      <body name="{HAND}">
        {"".join(joints)}
        {"".join(hgeoms)}
        {fingers}
      </body>
    </body>
  </worldbody>
  {couple}
  <actuator>{actuators}</actuator>
</mujoco>"""


@dataclass
class SceneModel:
    """A compiled scene and the indices a trial needs.

    ``com_obj`` is the (3,) center of mass in the caller's object frame (the scene's origin);
    ``solref`` the hand-object contact solref used; ``center_point`` the gripper's (3,) center
    grasp point, hand frame.
    """

    model: mujoco.MjModel
    data: mujoco.MjData
    obj_body: int
    hand_body: int
    obj_qpos: int
    obj_qvel: int
    shake_qpos: np.ndarray
    shake_qvel: np.ndarray
    finger_qpos: np.ndarray
    finger_qvel: np.ndarray
    obj_geoms: np.ndarray
    is_obj_geom: np.ndarray
    hand_geoms: np.ndarray
    finger_geoms: tuple[int, int]
    travel: float
    max_opening: float
    com_obj: np.ndarray
    solref: tuple[float, float]
    center_point: np.ndarray
    gap_offset: float = 0.0
    """m added to the joints' gap (``max_opening`` minus both finger travels) to give the
    distance of the inner faces at the center point: the tapered finger's faces lie back there."""
    obj_geom_ids: frozenset[int] = field(init=False)
    """:attr:`obj_geoms` as a set (the per-check contact test's membership test)."""

    def __post_init__(self) -> None:
        self.obj_geom_ids = frozenset(int(g) for g in self.obj_geoms)


def build_model(obj: SimObject, cfg: SimConfig, gripper: GripperSpec) -> SceneModel:
    """Compile the scene of ``obj`` for ``cfg`` and ``gripper``."""
    xml = scene_xml(obj, cfg, gripper)
    try:
        m = mujoco.MjModel.from_xml_string(xml)
    except Exception as e:
        raise ValueError(
            f"build_model: MuJoCo could not compile the scene of {obj.name!r}: {e}"
        ) from e
    ob = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, OBJECT)
    if obj.inertia is None:  # scale the geometry-derived inertia to the requested mass
        k = obj.mass / float(m.body_mass[ob])
        m.body_mass[ob] *= k
        m.body_inertia[ob] *= k
        if obj.com is not None:  # a given com is the body's origin, whatever the geometry says
            m.body_ipos[ob] = 0.0
    # The compiler sized the constraint regularisation (body_invweight0, from which MuJoCo's
    # contact softness R is scaled) for the geometry's mass at its default density; recompute it
    # for the real mass, else a light or thin object (a 3 mm rod compiles to 0.8 g) gets contacts
    # hundreds of times softer than intended.
    d0 = mujoco.MjData(m)
    mujoco.mj_setConst(m, d0)
    fb = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, FINGER_POS)
    solref = contact_solref(cfg, float(m.body_invweight0[fb, 0] + m.body_invweight0[ob, 0]))
    m.geom_solref[:, 0] = solref[0]  # every hand and object geom: their contacts mix to this
    m.geom_solref[:, 1] = solref[1]
    if not cfg.multiccd:
        m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_MULTICCD)
    d = mujoco.MjData(m)
    hb = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, HAND)
    jn = [m.joint(j).name for j in range(m.njnt)]
    shake_j = [j for j, n in enumerate(jn) if n.startswith("shake_")]
    fj = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in (FINGER_POS, FINGER_NEG)]
    geom_body = np.asarray(m.geom_bodyid)
    fg = tuple(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n) for n in (FINGER_POS, FINGER_NEG))
    oj = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, OBJECT)
    return SceneModel(
        model=m,
        data=d,
        obj_body=ob,
        hand_body=hb,
        obj_qpos=int(m.jnt_qposadr[oj]),
        obj_qvel=int(m.jnt_dofadr[oj]),
        shake_qpos=np.array([m.jnt_qposadr[j] for j in shake_j], int),
        shake_qvel=np.array([m.jnt_dofadr[j] for j in shake_j], int),
        finger_qpos=np.array([m.jnt_qposadr[j] for j in fj], int),
        finger_qvel=np.array([m.jnt_dofadr[j] for j in fj], int),
        obj_geoms=np.flatnonzero(geom_body == ob),
        is_obj_geom=geom_body == ob,
        hand_geoms=np.flatnonzero(geom_body != ob),
        finger_geoms=(int(fg[0]), int(fg[1])),
        travel=gripper.max_opening / 2,
        max_opening=gripper.max_opening,
        com_obj=np.asarray(obj.center, float).copy(),
        solref=solref,
        center_point=np.asarray(gripper.center_point, float).copy(),
        gap_offset=2.0
        * finger_face_inset(gripper, float(gripper.center_point[2]), cfg.finger_shape),
    )
