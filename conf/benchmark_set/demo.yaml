# make demo's set: 5 held-out built-in objects (master seed 1, as the default set: never in
# training) of the families with handles, necks and thin parts, the rest as the default set.
defaults:
  - builtin14
  - _self_
path: ~/.cache/cgs/stores/demo-builtin5-v3
objects: {kind: builtin, count: 5, seed: 1, families: [mug, bottle, hammer, spray_can, l_shape]}
