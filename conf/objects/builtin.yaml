# The project's procedural household-like shapes (src/cgs/data/objects/builtin.py): 14 families
# of primitive unions (box, cylinder, sphere, capsule, cone, bottle, mug, bowl, torus, L, T,
# hammer, dumbbell, spray can), seeded, sized for the Panda's 80 mm opening.
defaults:
  - builtin_schema
  - _self_

kind: builtin
count: 100
seed: 0
families: []   # empty: all families, cycled in order
density: 150.0
friction: 1.0
