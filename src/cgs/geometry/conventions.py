"""The conventions every part of cgs follows. Read this once; it is the only place they live.

Units
    Metres, seconds, kilograms, radians.

Quaternions
    ``(..., 4)`` arrays ordered ``(w, x, y, z)``: real part first. Rotation matrices act on column
    vectors: ``p_world = R @ p_local + t``. Functions that take quaternions normalise them; a
    quaternion whose norm is below :data:`QUAT_NORM_EPS` or that holds NaN/inf raises
    ``ValueError``. Returned quaternions have ``w >= 0`` (``q`` and ``-q`` are the same rotation).

Poses
    ``(..., 4, 4)`` homogeneous transforms ``T_a_b`` mapping points in frame ``b`` to frame ``a``,
    or ``(..., 7)`` vectors ``[qw, qx, qy, qz, tx, ty, tz]`` (the paper's ``G = [q, p]``).
    A grasp ``grasps_obj`` is the pose of the grasp frame in the object frame.

Grasp frame (ACRONYM / 6-DOF GraspNet, Franka Panda)::

            +x <---- fingers close along x ----> -x
                 |  |                  |  |      z = 0.1122  finger tips
                 |  |      * center    |  |      z = 0.0891  center grasp point
                 |  |                  |  |      z = 0.0585  finger base
             +---+--+------------------+--+---+  z = 0.066   palm bottom
             |            hand             |
             +-------------o---------------+     z = 0 origin (hand base / flange)
                           |
                           v  -z         (+z is the approach direction, towards the object)

    Origin at the hand base; ``+z`` approaches the object; the fingers close along ``+-x``;
    ``y`` completes a right-handed frame (the finger pads are ~21 mm wide along ``y``).
    The franka_ros ``panda_hand`` frame is this frame rotated by +90 deg about ``z``.
"""

QUAT_ORDER = "wxyz"
"""Quaternion component order: real part first."""

QUAT_NORM_EPS = 1e-8
"""Quaternions with a norm below this are rejected instead of normalised."""

APPROACH_AXIS = 2
"""Index of the approach axis (+z) of the grasp frame."""

CLOSING_AXIS = 0
"""Index of the axis the fingers close along (x) in the grasp frame."""
