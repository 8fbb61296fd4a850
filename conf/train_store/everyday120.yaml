# @package store
# 120 objects of the six everyday families added after procedural650 (animal figures, loaves,
# bananas and other produce, drills, spray bottles, rolls of tape:
# cgs.data.objects.procedural.ADDED_FAMILIES), 20 of each, master seed 200 (other shapes than
# any store or benchmark set), with procedural650_v3's recipe: 400 candidates (up to 400
# sampling rounds) + 50 perturbed hard negatives, 10 free + 6 tabletop views in canonical stable
# poses, 50 areas per view, 10 % val and 5 % test objects. Trained on beside procedural650 so the
# networks meet limbs, bent tubes, rings and pistol grips. Its labels ship
# (cgs/data/labels/everyday-seed200.npz), so a build simulates nothing.
path: ~/.cache/cgs/stores/everyday120-v1
sim: paper
workers: 2
objects:
  kind: procedural
  count: 120
  seed: 200
  families: [animal, loaf, banana, drill, spray_bottle, tape_roll]
grasps: {num_candidates: 400, hard_negatives: 50, max_rounds: 400}
label: {cache: everyday-seed200.npz}
render: {views: 10, tabletop_views: 6, stable_poses: canonical, flat_on_table: free_views}
split: {val_fraction: 0.1, test_fraction: 0.05}
