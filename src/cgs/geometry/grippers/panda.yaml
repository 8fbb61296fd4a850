# Franka Emika Panda hand in the ACRONYM / 6-DOF GraspNet grasp frame (metres).
# Boxes are measured from ACRONYM's franka_gripper_collision_mesh.stl, fingers fully open.
name: panda
max_opening: 0.08
hand_mass: 0.73
finger_mass: 0.015
# Mean of (+-0.041, 0, 0.066) and (+-0.041, 0, 0.11217): the paper's center grasp point.
center_point: [0.0, 0.0, 0.089085]
control_points:
  - [0.0, 0.0, 0.0]
  - [0.0, 0.0, 0.0]
  - [0.05268743, -5.9955e-05, 0.07527314]
  - [-0.05268743, 5.9955e-05, 0.07527314]
  - [0.05268743, -5.9955e-05, 0.10527314]
  - [-0.05268743, 5.9955e-05, 0.10527314]
boxes:
  - {name: palm, link: hand, min: [-0.1004, -0.0316, -0.0259], max: [0.1040, 0.0316, 0.0660]}
  - {name: finger_pos, link: finger_pos, min: [0.0399, -0.0105, 0.0585], max: [0.0664, 0.0105, 0.1122]}
  - {name: finger_neg, link: finger_neg, min: [-0.0664, -0.0105, 0.0585], max: [-0.0399, 0.0105, 0.1122]}
# The real finger is not a box (sections of ACRONYM's collision mesh): its inner face slopes
# 2.5 mm back from the tip (x = 0.0399 at z 0.10-0.112) to the base (x = 0.0424 at z 0.06),
# and the finger narrows from 21 mm at its base to 18 mm near the tip. The sim's
# finger_shape=tapered uses these; the geometry module's collision tests keep the boxes.
finger_profile: {base_inset: 0.0025, tip_half_width: 0.009}
