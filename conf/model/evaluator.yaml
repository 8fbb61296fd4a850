# 6-DOF GraspNet grasp evaluator, BCE on success. input_mode tells the DataModule which
# batches to serve (data.mode: ${model.input_mode}).
_target_: cgs.models.GraspEvaluatorModule
input_mode: evaluator
# fast: the object is encoded once, each grasp scored from the global feature, its pose and the
# cloud points near its gripper moved into the gripper frame (default, what ships);
# paper: PointNet++ on object points + the 6 control points, one pass per grasp.
arch: fast
center_input: true
gripper: panda
lr: 1.0e-3
betas: [0.9, 0.999]
weight_decay: 0.0
constant_epochs: 100
decay_epochs: 0
sa_npoints: [128, 32]
sa_radii: [0.02, 0.04]
sa_nsamples: [64, 128]
sa_mlps: [[64, 64, 128], [128, 128, 256], [256, 256, 512]]
fc_dims: [1024, 1024]   # paper only
hidden: 128             # fast only
local: true             # fast only: PointNet over the points near the gripper, gripper frame
local_anchors: gripper  # fast only: near the center point, both finger pads and the palm (or: center)
local_points: 16        # fast only: points per anchor
occupancy: true         # fast only: cloud points per cell of a 6x3x5 grid over the gripper's swept volume
local_dim: 64
num_points: 1024
