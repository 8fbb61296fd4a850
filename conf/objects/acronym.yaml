# ACRONYM: grasps/*.h5 + meshes/ under root; grasps and FleX labels are imported, not simulated.
# e.g. objects=acronym objects.root=../shared/data/acronym
defaults:
  - acronym_schema
  - _self_

kind: acronym
root: data/acronym
grasps_glob: grasps/*.h5
max_objects: 0
mesh_root: ""
