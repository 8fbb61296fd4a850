# @package store
# procedural650's 650 objects and labels (master seed 100, the 31 families that are not held
# out, 400 candidates + 50 perturbed hard negatives, 10 free + 6 tabletop views, 50 areas per
# view, 10 % val, 5 % test objects, the same split by name), built as a new store would be:
# tabletop views in canonical stable poses (independent of floating-point noise) and the 37
# sheets, holed plates and wrenches that lie flat in every pose kept with their free views
# (procedural650 skips them: `render.flat_on_table`). Every label comes from the shipped cache,
# so a build simulates nothing (about 10 min on 2 cores). `train_store=procedural650_v2`; the
# shipped weights learned from procedural650 (their model cards), so it is not the default yet.
defaults:
  - procedural650
  - _self_
path: ~/.cache/cgs/stores/procedural650-v2
render: {views: 10, tabletop_views: 6, stable_poses: canonical, flat_on_table: free_views}
