# GraspNet baseline: the same CVAE on the whole cloud, no target flag (C = 0).
# Instantiate with hydra.utils.instantiate(cfg.model); input_mode tells the DataModule which
# batches to serve (data.mode: ${model.input_mode}).
_target_: cgs.models.GraspCVAEModule
input_mode: graspnet
# fast: one PointNet++ pass per cloud serves all its grasps (default, what ships);
# paper: one pass per grasp, the paper's network (model.arch=paper, the faithful reference).
arch: fast
in_features: 0
latent_size: 2
grasp_encoding: mat16   # mat16 = flattened 4x4 (released code); pose7 = [q wxyz, t] (paper)
latent_prior: normal    # normal = N(0, I) (VCGS); uniform = U[-2, 2]^L (6-DOF GraspNet TF)
kl_weight: 0.01
center_input: true
gripper: panda
# Adam as in the released VCGS code; decay_epochs: 0 keeps the LR constant.
lr: 1.0e-3
betas: [0.9, 0.999]
weight_decay: 0.0
constant_epochs: 100
decay_epochs: 0
# PointNet++ layout (REFERENCE section 2), shared by encoder and decoder.
sa_npoints: [128, 32]
sa_radii: [0.02, 0.04]
sa_nsamples: [64, 128]
sa_mlps: [[64, 64, 128], [128, 128, 256], [256, 256, 512]]
fc_dims: [1024, 1024]   # paper only
# fast only: MLP width; the decoder attends from its hidden state to the SA1/SA2 centres.
hidden: 256
attention: true
attention_dim: 64
attention_heads: 4
num_points: 1024
# Validation: sample val_samples grasps per cloud (all clouds, or val_sample_clouds of each
# batch) and log the shares on the target area (center within on_target_d) and on the object.
val_samples: 16
val_sample_clouds: 0
on_target_d: 0.02
on_object_d: 0.02   # the on-target rule with the whole cloud as the area
# Collision penalty (0: none, the paper's ELBO; see conf/model/vcgs.yaml): prior grasps' depth in
# the object's whole surface (data.object_points), and how far they land beyond on_object_d of
# the cloud (graspnet) or on_target_d of the area (graspnet_tai).
collision_weight: 0.0
collision_samples: 32
collision_margin: 0.0
landing_weight: 0.0
