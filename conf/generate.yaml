# python -m cgs.generate objects=builtin out=PATH [preset=tiny] [workers=2] [objects.count=...]
# Resumable: run the same command again after an interruption. Inspect with `--cfg job`.
defaults:
  - generate_schema
  - objects: builtin
  - sim: paper
  - _self_
  - preset: null

out: data/cong
# gripper: a registered name (panda, robotiq_2f85) or a gripper YAML path; match grasps.depth_range
# and sim.pivot to its pads and center point (README, "Use it on your robot").
gripper: panda
seed: 0
workers: 2
overwrite: false
keep_shards: false
progress: true
stats: true
verify: true                  # check every chunk of an existing store and regenerate damaged objects

grasps:
  num_candidates: 2000        # ACRONYM: 2000 per object
  friction_coef: 0.4
  depth_range: [0.07, 0.105]
  width_margin: 0.002
  approaches_per_contact: 4
  collision_points: 3000
  collision_margin: 0.0
  max_rounds: 20
  hard_negatives: 200         # perturbed positives per object (evaluator's hard negatives)
  perturb_translation: 0.03
  perturb_euler: [0.6, 0.2, 0.6]

label:
  method: sim                 # sim | geometric (smoke tests only: not physics)
  workers: 1
  seed: 0
  cache: null                 # a label cache (python -m cgs.data.labelcache STORE OUT.npz): its labels instead of the shake test where the grasps match

render:
  views: 100                  # paper: 100
  num_points: 1024
  width: 320
  height: 240
  fov_deg: 45.0
  distance_factor: [1.05, 1.4]
  noise_std: 0.0
  min_hits: 256
  tabletop_views: 0           # tabletop views per object beside the free ones (object on a table, seen from above)
  tabletop_distance: [0.4, 1.0]       # camera distance, metres
  tabletop_elevation_deg: [20.0, 70.0]  # line of sight above the table, degrees
  table_size: 0.6             # square table patch rendered under the object, metres
  table_removal: 0.01         # points less than this above the table (or below it) are removed, metres
  stable_poses: canonical     # resting poses independent of float noise (trimesh: as stores before 2026-12-25)
  flat_on_table: free_views   # an object no tabletop view keeps (flat in every pose) keeps its free views (skip: as stores before 2026-12-25)

cong:
  num_queries: 50             # paper: K = 50
  radius_ref: diagonal        # paper; released code: half_diagonal
  d: 0.02                     # paper; released code: 0.002
  drop_empty: true

split:
  val_fraction: 0.05
  test_fraction: 0.0426       # paper: 123 of 2889 objects held out
  seed: 0

store:
  example_chunk: 256
  view_chunk: 16
  grasp_chunk: 8192
  clevel: 5

hydra:
  run:
    dir: runs/generate/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: runs/generate/multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra:job.num}
