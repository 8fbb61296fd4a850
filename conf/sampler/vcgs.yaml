# VCGS: the CVAE that sees the target area as a per-point flag, ranked by the evaluator.
# checkpoint: null takes the shipped weights (cgs.GraspSampler.from_pretrained("vcgs") and the
# shipped evaluator); or give your own: sampler.checkpoint=CVAE.ckpt sampler.evaluator=EVAL.ckpt
_target_: cgs.evaluation.samplers.LearnedSampler
name: vcgs
checkpoint: null
evaluator: null
# The shipped ranking: grasps whose open gripper encloses the target's observed points go last;
# sampler.collision_check=false is the paper's protocol (the evaluator's score alone).
collision_check: true
# Evaluator-guided refinement steps before ranking, as shipped (0: the sampler's own grasps; it
# needs an evaluator: a checkpoint given without one samples unrefined).
refine: 5
# Metres of unseen space behind the observed surface taken as occupied: the benchmark gives the
# camera (clouds are in its frame); 0 turns the occlusion check off.
occlusion_depth: 0.0
