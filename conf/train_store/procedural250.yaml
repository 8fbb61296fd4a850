# @package store
# 250 procedural objects (master seed 100: its first 100 are procedural100's) of the 31
# families that are not held out (cgs.data.objects.procedural.HELDOUT_FAMILIES: the benchmark's
# held-out-families rows), with procedural100's recipe: 400 candidates + 50 perturbed hard
# negatives each labelled by the shake test (conf/sim/<store.sim>.yaml), 10 free views and 6
# tabletop views (the object in a stable pose on a table, table points removed; grasps through
# the table are negatives for those views), 50 target areas per view; 10 % of the objects held
# out for val, 5 % for test. Objects no Panda grasp holds are skipped with their reason. The
# shipped graspnet, graspnet_tai and evaluator were fine-tuned on it (third round,
# experiments/training/README.md; vcgs since on procedural650). Generated on first use when
# data.path is left at its default (resumable). Fields are those of `python -m cgs.generate`.
path: ~/.cache/cgs/stores/procedural250-v1
sim: paper            # conf/sim preset that labels the grasps (its settings are hashed)
workers: 2
objects:
  kind: procedural
  count: 250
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
