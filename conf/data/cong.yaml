# CongDataModule: one DataModule for every model; `mode` picks the model input.
#   vcgs: cloud + target flag + one positive on the area   graspnet: whole cloud, a positive of the object
#   tai: only the area's points (resampled to N)           evaluator: cloud + grasp + success label
defaults:
  - data_schema
  - _self_

_target_: cgs.data.datamodule.CongDataModule
path: ???
mode: vcgs
# B clouds x G grasps per step: one backbone pass per cloud serves its G grasps (model.arch=fast).
# The paper network copies the cloud per grasp: use small B x G with it (experiment=*_paper).
# 8 x 128 trains about 3x faster than 16 x 32 on 2 cores (the backbone is most of a step).
batch_size: 8
grasps_per_example: 128
num_workers: 2
center: true
train_split: train
val_split: val
test_split: test
evaluator_mix: [0.3, 0.4, 0.3]   # positives, hard negatives, simulated negatives[, on-policy]
# The samplers' own shake-tested grasps (python -m cgs.data.onpolicy): a 4th evaluator_mix share.
onpolicy_path: null
# M > 0: each example also carries M points of its object's whole surface (the union of the
# object's stored views, in the example's frame), for the CVAE's model.collision_weight.
object_points: 0
# A share in (0, 1): training draws that share of its examples from tabletop views (with
# replacement, weighted by view kind); null serves each example once an epoch (the store's share).
tabletop_share: null
in_memory: false
index_in_memory: false   # true: ~1.5x faster random reads, 20 B/example of RAM
shuffle: true
pin_memory: false
persistent_workers: true
drop_last: false
