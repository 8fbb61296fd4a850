# Any folder of .obj/.stl/.ply/.glb meshes; grasps are sampled and labelled by cgs.sim.
# e.g. objects=mesh_dir objects.path=/data/my_meshes objects.scale=0.001   (mm files)
defaults:
  - mesh_dir_schema
  - _self_

kind: mesh_dir
path: data/meshes
scale: 1.0
extensions: [.obj, .stl, .ply, .glb]
max_objects: 0
density: 150.0
friction: 1.0
