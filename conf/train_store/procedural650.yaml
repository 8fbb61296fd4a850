# @package store
# The default training store (conf/train.yaml). 650 procedural objects (master seed 100: its
# first 100 are procedural100's, its first 250 procedural250's) of the 31 families that are not
# held out, with procedural100's recipe (400 candidates + 50 perturbed hard negatives, 10 free +
# 6 tabletop views, 50 areas per view, 10 % val, 5 % test objects). 148 objects are skipped (no
# Panda grasp holds them, or nothing is left of a flat one on a table): 502 stored, 318,417
# examples. Labelling all of it took about 4-5 h on 2 cores over three sessions; the labels of
# all 650 ship in cgs/data/labels/procedural-seed100-v1.npz (label.cache below), so a build
# simulates nothing (if the recipe changes, grow the cache again with `python -m
# cgs.data.labelcache STORE src/cgs/data/labels/procedural-seed100-v1.npz` after a partial build;
# it reads unfinished stores). The shipped vcgs was fine-tuned on it (experiments/training/).
# Fields are those of `python -m cgs.generate` (conf/generate.yaml).
path: ~/.cache/cgs/stores/procedural650-v1
sim: paper            # conf/sim preset that labels the grasps (its settings are hashed)
workers: 2
objects:
  kind: procedural
  count: 650
  seed: 100
  families: [bottle, vase, cup, bowl, plate, rounded_box, ellipsoid, superellipsoid, prism,
    holed_plate, sheet, bent_plate, curved_sheet, tray, mug, pot, jar, teapot, lidded_box,
    hammer, spatula, screwdriver, wrench, brush, blob, metaballs, table, chair, shelf,
    boolean_union, boolean_difference]
grasps: {num_candidates: 400, hard_negatives: 50}
# The shake-test labels of this recipe's objects, shipped (cgs/data/labels/, cgs.data.labelcache):
# objects found there are not simulated again; the others are. Not part of the store's hash.
label: {cache: procedural-seed100-v1.npz}
render: {views: 10, tabletop_views: 6, stable_poses: trimesh, flat_on_table: skip}  # made before canonical poses and flat objects kept: keeps its views and hash
split: {val_fraction: 0.1, test_fraction: 0.05}
