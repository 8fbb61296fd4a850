# @package store
# procedural650_v2's objects, views and split with up to 400 sampling rounds for the candidates
# (grasps.max_rounds; 20 in v1 and v2): the 70 objects that v2 holds with fewer than 400
# candidates (wider than the open hand but at a handle, a neck or a board) get most of theirs
# (experiments/data/candidate_rounds.txt: 18 of 24 reach 400; the store has 19 objects under 400
# instead of 70), the others keep theirs. Their
# labels come from procedural-seed100-r400.npz (the v1 cache, grown with the new candidates'
# labels as they are simulated: after a partial build, `python -m cgs.data.labelcache
# ~/.cache/cgs/stores/procedural650-v3 src/cgs/data/labels/procedural-seed100-r400.npz`).
# `train_store=procedural650_v3`; not the default (no shipped weights learned from it).
defaults:
  - procedural650_v2
  - _self_
path: ~/.cache/cgs/stores/procedural650-v3
grasps: {num_candidates: 400, hard_negatives: 50, max_rounds: 400}
label: {cache: procedural-seed100-r400.npz}
