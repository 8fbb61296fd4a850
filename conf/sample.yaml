# python -m cgs.sample input=PATH [target=sphere target.center=[x,y,z] target.radius=0.03]
#   [sampler=vcgs|graspnet|graspnet_tai|antipodal|antipodal_free|model sampler.checkpoint=PATH.ckpt]
#   [n=100] [plane=auto|none|ransac|given] [out=DIR]
# A depth image needs intrinsics: camera.intrinsics=FILE or camera.fx=.. camera.fy=.. camera.cx=.. camera.cy=..
# Every field is documented in cgs/scene/config.py (SampleConfig); `--cfg job` prints them.
defaults:
  - sample_schema
  - target: all
  - sampler: vcgs           # the shipped VCGS weights, ranked by the shipped evaluator
  - override hydra/job_logging: stdout  # no sample.log file: out= holds only the outputs
  - _self_

input: ???
object_mask: null
gripper: panda             # the geometric samplers' gripper (a checkpoint keeps its own)
n: 100                    # grasps in the first round
max_rounds: 5             # while fewer than top_k are kept, sample a round twice as large (n, 2n, 4n, ...), this many at most
seed: 0
num_points: 1024
min_points: 64
on_target_d: 0.02
plane: auto               # auto (the plane under the object, if any) | none | ransac | given (plane_coefficients=[a,b,c,d])
plane_coefficients: null
plane_threshold: 0.01
plane_iterations: 500
cloud_collisions: true
collision_margin: 0.0
collision_min_points: 1
viewpoint: null           # the camera in a cloud input's frame, [x,y,z] (a depth input's is its origin): learned samplers then rank grasps reaching behind what it saw lower
top_k: 10                 # kept grasps wanted (and drawn)
up: null
png: true
glb: true
html: true
out: null                 # null: runs/sample/<date_time>

hydra:
  output_subdir: null     # no .hydra/ folder, and no run folder (run.dir is where you are)
  run:
    dir: .
  sweep:
    dir: runs/sample/multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra:job.num}
