# Geometric antipodal baseline; first contacts drawn from the target area (constrained).
_target_: cgs.sampling.AntipodalSampler
gripper: panda
use_target: true
tube_radius: 0.004
depth_range: [-0.015, 0.01]
normal_k: 12
