# A trained CVAE (vcgs, graspnet or graspnet_tai), ranked by a trained evaluator:
#   sampler=model sampler.checkpoint=runs/.../last.ckpt sampler.evaluator=runs/.../last.ckpt
# ("???" must be given on the command line; the config test fills it with a real checkpoint.)
_target_: cgs.sampling.ModelSampler
checkpoint: ???
evaluator: null
chunk_size: 100
threads: 0
collision_check: true
