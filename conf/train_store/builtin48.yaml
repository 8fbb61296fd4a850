# @package store
# The 48 built-in objects (14 families of primitive unions) the first shipped weights learned
# from: 600 candidates + 100 perturbed hard negatives each, labelled by the shake test
# (conf/sim/<sim>.yaml), 16 free views, 50 target areas per view; 10 % of the objects held
# out for val, 10 % for test. `make pretrained` serves it beside procedural100 (data.extra_paths).
# Fields are those of `python -m cgs.generate` (conf/generate.yaml).
path: ~/.cache/cgs/stores/builtin48-v3
sim: paper            # conf/sim preset that labels the grasps (its settings are hashed)
workers: 2
objects: {kind: builtin, count: 48, seed: 0}
grasps: {num_candidates: 600, hard_negatives: 100}
render: {views: 16}
split: {val_fraction: 0.1, test_fraction: 0.1}
