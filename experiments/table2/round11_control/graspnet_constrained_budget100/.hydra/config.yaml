benchmark:
  protocol: table2
  split: test
  num_areas: 500
  pick: keyed
  top_k: 10
  random_k: 0
  on_target_d: 0.02
  match_d: 0.02
  match_deg: 30.0
  round_size: 10
  max_sampled: 50
  bootstrap: 2000
  workers: 2
  views: all
benchmark_set:
  path: ~/.cache/cgs/stores/bench-procedural49-v2
  workers: 2
  objects:
    kind: procedural
    count: 49
    seed: 1000
    families:
    - bottle
    - vase
    - cup
    - wine_glass
    - bowl
    - plate
    - rounded_box
    - pillow
    - ellipsoid
    - superellipsoid
    - prism
    - holed_plate
    - frame
    - sheet
    - bent_plate
    - curved_sheet
    - tray
    - mug
    - pot
    - jar
    - teapot
    - bucket
    - lidded_box
    - hammer
    - spatula
    - screwdriver
    - ladle
    - wrench
    - brush
    - blob
    - pebble
    - metaballs
    - table
    - stool
    - chair
    - shelf
    - boolean_union
    - boolean_difference
    - wine_glass
    - pillow
    - frame
    - bucket
    - ladle
    - pebble
    - stool
    - bucket
    - ladle
    - table
    - chair
  grasps:
    num_candidates: 400
    hard_negatives: 0
  render:
    views: 3
    tabletop_views: 3
    stable_poses: canonical
    flat_on_table: skip
  cong:
    num_queries: 5
  split:
    val_fraction: 0.0
    test_fraction: 0.99
sampler:
  _target_: cgs.evaluation.samplers.LearnedSampler
  name: graspnet
  checkpoint: runs/r11/r11c_graspnet/checkpoints/last.ckpt
  evaluator: src/cgs/pretrained/evaluator.ckpt
  collision_check: true
  refine: 5
  refine_rounds: 5
  occlusion_depth: 0.05
  occlusion_weight: 8.0
  occlusion_in_refinement: true
  rerank: true
  snap: true
  latent_scale: 1.0
sim:
  name: paper
  timestep: 0.002
  integrator: implicitfast
  solver: Newton
  iterations: 100
  ls_iterations: 50
  cone: elliptic
  impratio: 1.0
  noslip_iterations: 3
  condim: 4
  torsional_friction: 0.005
  rolling_friction: 0.0001
  solref:
  - 0.01
  - 1.5
  solimp:
  - 0.99
  - 0.99
  - 0.001
  - 0.5
  - 2.0
  pad_penetration: 0.001
  margin: 0.0
  multiccd: true
  hand_armature: 100.0
  control_every: 5
  finger_kp: 2000.0
  finger_kv: 20.0
  finger_armature: 0.01
  finger_friction_scale: 1.0
  finger_shape: box
  couple_fingers: true
  closing_speed: 0.05
  closing_force: 20.0
  closing_settle: 0.4
  closing_hold: 0.1
  gravity: 9.81
  gravity_dir_obj:
  - 0.0
  - 0.0
  - -1.0
  gravity_during_closing: false
  gravity_duration: 0.3
  pivot:
  - 0.0
  - 0.0
  - 0.089085
  shake:
  - kind: linear
    axis:
    - 0.0
    - 0.0
    - 1.0
    amplitude: 0.05
    frequency: 2.0
    cycles: 2
  - kind: angular
    axis:
    - 0.0
    - 1.0
    - 0.0
    amplitude: 0.5
    frequency: 2.0
    cycles: 2
  criterion: between_fingers
  check_every: 10
  grace_steps: 2
  initial_penetration: 0.001
  min_gap: 0.001
  max_speed: 20.0
  max_steps: 5000
  pose_noise_m: 0.0
  pose_noise_rad: 0.0
store: null
mode: constrained
budget: 100
seed: 0
out: null
force: false
progress: false
