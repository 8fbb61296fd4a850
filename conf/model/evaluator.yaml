# 6-DOF GraspNet grasp evaluator: PointNet++ on object points + the 6 gripper control points,
# with an object/gripper flag; BCE on success. input_mode tells the DataModule which batches
# to serve (data.mode: ${model.input_mode}).
_target_: cgs.models.GraspEvaluatorModule
input_mode: evaluator
center_input: true
gripper: panda
# Adam as in the released VCGS code; decay_epochs: 0 keeps the LR constant.
lr: 2.0e-4
betas: [0.9, 0.999]
weight_decay: 0.0
constant_epochs: 100
decay_epochs: 0
# PointNet++ layout (REFERENCE section 2), shared by encoder and decoder.
sa_npoints: [128, 32]
sa_radii: [0.02, 0.04]
sa_nsamples: [64, 128]
sa_mlps: [[64, 64, 128], [128, 128, 256], [256, 256, 512]]
fc_dims: [1024, 1024]
