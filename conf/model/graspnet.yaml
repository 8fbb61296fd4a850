# GraspNet baseline: the same CVAE on the whole cloud, no target flag (C = 0).
# Instantiate with hydra.utils.instantiate(cfg.model); input_mode tells the DataModule which
# batches to serve (data.mode: ${model.input_mode}).
_target_: cgs.models.GraspCVAEModule
input_mode: graspnet
in_features: 0
latent_size: 2
grasp_encoding: mat16   # mat16 = flattened 4x4 (released code); pose7 = [q wxyz, t] (paper)
latent_prior: normal    # normal = N(0, I) (VCGS); uniform = U[-2, 2]^L (6-DOF GraspNet TF)
kl_weight: 0.01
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
