# 44 seeded procedural families at household scale (src/cgs/data/objects/procedural/): revolved
# spline profiles, superquadrics, extrusions with holes, sheets, bodies with handles and lids,
# tools, blobs, tabletop furniture, boolean unions/differences, everyday shapes; watertight, 3-40 cm, simulated
# from their meshes (CoACD hulls). docs/families.png shows them.
# e.g. objects=procedural objects.count=380 objects.seed=0 objects.families=[mug,hammer,table]
defaults:
  - procedural_schema
  - _self_

kind: procedural
count: 100
seed: 0
families: []      # empty: all families
order: cycle      # cycle: object i gets families[i % len]; random: drawn per object from the seed
density: 0.0      # kg/m^3 for every object; 0: each family's material (hollow: walls only)
friction: 1.0
