# The tuning set: where the shipped ranking's and refinement's settings are picked, never on
# the default benchmark set. 40 procedural objects from master seed 3000 (the training store
# draws from seed 100 and the default benchmark set from 1000: other shapes) of the 31 families
# the training store uses (none of HELDOUT_FAMILIES: held-out families stay unseen by every
# choice), 200 shake-tested candidates each, 2 free + 2 tabletop views, 4 target areas per view
# (the paper's recipe). experiments/grasp_quality/ labels every grasp the shipped samplers keep
# on these targets and picks settings on them. Generated on first use and cached.
path: ~/.cache/cgs/stores/tune-procedural40-v1
workers: 2
objects:
  kind: procedural
  count: 40
  seed: 3000
  families: [bottle, vase, cup, bowl, plate, rounded_box, ellipsoid, superellipsoid, prism,
    holed_plate, sheet, bent_plate, curved_sheet, tray, mug, pot, jar, teapot, lidded_box,
    hammer, spatula, screwdriver, wrench, brush, blob, metaballs, table, chair, shelf,
    boolean_union, boolean_difference]
grasps: {num_candidates: 200, hard_negatives: 0}
render: {views: 2, tabletop_views: 2, stable_poses: trimesh, flat_on_table: skip}  # made before canonical poses and flat objects kept: keeps its views and hash
cong: {num_queries: 4}
split: {val_fraction: 0.0, test_fraction: 0.99}
