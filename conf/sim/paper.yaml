# VCGS protocol (paper, Isaac Gym test re-created in MuJoCo): free-floating Panda hand and object;
# close slowly until held or the fingers meet; gravity on; a linear acceleration motion along
# the approach axis; then an angular motion; success iff the object stays between the fingers.
defaults:
  - sim_schema
  - _self_

name: paper
timestep: 0.002
integrator: implicitfast
solver: Newton
iterations: 100  # Newton converges on stiff multi-contact steps (30 stopped short: energy in)
ls_iterations: 50
cone: elliptic
impratio: 1.0
noslip_iterations: 3  # no creep under static friction (soft friction slides slowly under any load)
condim: 4
torsional_friction: 0.005
rolling_friction: 0.0001
solref: [0.01, 1.5]  # with pad_penetration > 0 only the dampratio is used: 1.5, overdamped pads (experiments/sim_calibration: the seesaw of thin heavy plates)
solimp: [0.99, 0.99, 0.001, 0.5, 2.0]  # constant impedance: the pad stiffness holds at every depth
pad_penetration: 0.001  # m per contact point at the 20 N grip: a few mm of rubber (K = 2e4 N/m)
margin: 0.0
multiccd: true
hand_armature: 100.0
control_every: 5
finger_kp: 2000.0
finger_kv: 20.0
finger_armature: 0.01
finger_friction_scale: 1.0
finger_shape: box  # or tapered: the Panda finger's sloped, narrowing inner face (experiments/sim_calibration)
couple_fingers: true
closing_speed: 0.05
closing_force: 20.0
closing_settle: 0.4  # after the 0.8 s ramp of the Panda (0.04 m per finger at closing_speed)
closing_hold: 0.1  # closing ends once both pads push at the cap, still, for 0.1 s: the grip cannot change
gravity: 9.81
gravity_dir_obj: [0.0, 0.0, -1.0]
gravity_during_closing: false
gravity_duration: 0.3
pivot: [0.0, 0.0, 0.089085]
shake:
  # linear acceleration motion along the approach axis: 5 cm, peak 7.9 m/s^2
  - {kind: linear, axis: [0.0, 0.0, 1.0], amplitude: 0.05, frequency: 2.0, cycles: 2}
  # angular motion about the grasp-frame y axis through the center point: 0.5 rad
  - {kind: angular, axis: [0.0, 1.0, 0.0], amplitude: 0.5, frequency: 2.0, cycles: 2}
criterion: between_fingers
check_every: 10
grace_steps: 2
initial_penetration: 0.001
min_gap: 0.001
max_speed: 20.0
max_steps: 5000
pose_noise_m: 0.0
pose_noise_rad: 0.0
