# GraspNet TaI: the CVAE fed only the target area's points, ranked by the evaluator.
# checkpoint: null takes the shipped weights (cgs.GraspSampler.from_pretrained("graspnet_tai") and the
# shipped evaluator); or give your own: sampler.checkpoint=CVAE.ckpt sampler.evaluator=EVAL.ckpt
_target_: cgs.evaluation.samplers.LearnedSampler
name: graspnet_tai
checkpoint: null
evaluator: null
# The shipped ranking: grasps whose open gripper encloses the target's observed points go last;
# sampler.collision_check=false is the paper's protocol (the evaluator's score alone).
collision_check: true
# Evaluator-guided refinement steps before ranking, as shipped (0: the sampler's own grasps; it
# needs an evaluator: a checkpoint given without one samples unrefined).
refine: 5
# While fewer than 10 grasps on the area are free after refining the best 100, the next 100 are
# refined too, for at most refine_rounds rounds (1: the best 100 only). 5 as shipped: picked on
# benchmark_set=tune at budget 1000 (experiments/grasp_quality/tune_rounds/); at a budget of 100
# one round refines every grasp, so nothing changes there.
refine_rounds: 5
# With the camera known (the benchmark's clouds are in its frame; cgs.sample's depth images),
# the unseen space up to occlusion_depth metres behind the seen surface counts as occupied: a
# grasp's share of its gripper's volume there costs occlusion_weight times that share in the
# ranking and in refinement (picked on benchmark_set=tune: experiments/grasp_quality/);
# occlusion_depth=0 turns it off.
occlusion_depth: 0.05
occlusion_weight: 8.0
# Refinement climbs the score less the occlusion cost too (true), or the score alone (false).
occlusion_in_refinement: true
# The best 20 grasps on the target area re-ordered by the shipped re-ranker: the evaluator's
# score and the grasp's geometry against the cloud, fitted on the samplers' own shake-tested
# grasps of benchmark_set=tune (cgs.sampling.rerank, experiments/grasp_quality/); false: the
# ranking before it. Fitted on the shipped evaluator's scores: refit it for your own.
rerank: true
# Each raw grasp moves, before it is scored, to the nearest of 35 small shifts along its closing
# and approach axes whose open gripper (grown by 3 mm) holds none of the observed points and
# closes on at least 3 (cgs.sampling.snap; picked on the validation objects of the default
# training store: experiments/grasp_quality/snap/); false: the grasps as sampled. Needs
# collision_check.
snap: true
# The prior's temperature: latents are drawn from N(0, latent_scale^2 I) (1: the prior the network
# was trained against; below 1 draws nearer the decoder's well-trained centre, fewer distinct
# grasps). 1 as shipped: 0.75 gained nothing on benchmark_set=tune (experiments/grasp_quality/latent/).
latent_scale: 1.0
