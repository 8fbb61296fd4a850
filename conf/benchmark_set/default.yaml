# The default benchmark set: 49 procedural objects (src/cgs/data/objects/procedural/) drawn
# from master seed 1000, never seen in training (the training store draws from seed 100: other
# shapes). Every one of the 38 families once, the 7 held-out families (no training object
# comes from them: cgs.data.objects.procedural.HELDOUT_FAMILIES) a second time, bucket and
# ladle a third and table and chair (large multi-part) a second. Objects no Panda grasp holds
# (blobs and pillows wider than the open hand everywhere) are skipped by the pipeline and listed
# in the store's stats.json. 400 shake-tested candidates each; 3 free views and
# 3 tabletop views (the object in a stable pose on a table, seen from 0.4-1.0 m, 20-70 degrees
# up; `benchmark.views=tabletop` scores those alone), 5 FPS target areas per view
# (r ~ U[0, R], R the bounding-box diagonal: the paper's recipe); every object in the test
# split. Generated on first use and cached; fields are those of `python -m cgs.generate`.
# The previous default, 14 built-in objects: benchmark_set=builtin14.
path: ~/.cache/cgs/stores/bench-procedural49-v2  # v2: canonical stable poses (v1: benchmark_set=procedural49_v1)
workers: 2
objects:
  kind: procedural
  count: 49
  seed: 1000
  families: [bottle, vase, cup, wine_glass, bowl, plate, rounded_box, pillow, ellipsoid,
    superellipsoid, prism, holed_plate, frame, sheet, bent_plate, curved_sheet, tray, mug, pot,
    jar, teapot, bucket, lidded_box, hammer, spatula, screwdriver, ladle, wrench, brush, blob,
    pebble, metaballs, table, stool, chair, shelf, boolean_union, boolean_difference,
    wine_glass, pillow, frame, bucket, ladle, pebble, stool, bucket, ladle, table, chair]
grasps: {num_candidates: 400, hard_negatives: 0}
render: {views: 3, tabletop_views: 3, stable_poses: canonical, flat_on_table: skip}  # v2 skips flat objects: keeps its hash
cong: {num_queries: 5}
split: {val_fraction: 0.0, test_fraction: 0.99}
