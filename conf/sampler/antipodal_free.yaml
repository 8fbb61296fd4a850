# Geometric antipodal baseline that ignores the target area (like 6-DOF GraspNet, it sees the
# whole cloud; the benchmark then keeps only the on-target grasps).
defaults:
  - antipodal
  - _self_
use_target: false
