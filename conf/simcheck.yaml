# python -m cgs.simcheck acronym_h5=PATH mesh_root=DIR num_grasps=400 sim=acronym seed=0
# python -m cgs.simcheck suite=physics   (the physics sanity suite under every preset)
defaults:
  - sim: acronym
  - override hydra/job_logging: stdout
  - _self_

suite: null            # "physics": run the sanity suite instead of the FleX comparison
suite_fast: false      # with suite=physics: one case per shape and family
acronym_h5: null       # path of one ACRONYM .h5 file (grasps + FleX labels)
mesh_root: null        # the dataset root or its meshes/ folder (object/file is looked for there only)
num_grasps: 400        # balanced: half FleX positives, half negatives
seed: 0                # grasp sampling and simulation seed
workers: 2             # simulation processes
progress: true         # tqdm bar on stderr
out: null              # optional JSON file with the report and per-grasp outcomes
cache_dir: null        # CoACD cache; null: ~/.cache/cgs/coacd
mass: null             # kg; null: the h5's object/mass
friction: null         # null: the h5's object/friction
use_h5_com: true       # center of mass from the h5 (else the solid's centroid)
use_h5_inertia: true   # inertia from the h5 where it has one (with use_h5_com)
decomposition: {}      # CoACD options overriding cgs.sim.objects.COACD_DEFAULTS
decomposition_timeout_s: null  # s per decomposition method; null: 300 s, more above 100 k faces

hydra:
  output_subdir: null
  run:
    dir: .
