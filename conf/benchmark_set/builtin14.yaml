# The previous default benchmark set (`benchmark_set=builtin14`; figures up to 2026-12-18): 14 built-in objects (one per family) drawn from master seed 1,
# never seen in training (the training stores draw theirs from seed 0: other shapes), 600
# shake-tested candidate grasps each, 3 views x 10 FPS target areas (r ~ U[0, R], R the
# bounding-box diagonal: the paper's recipe); every object in the test split. Generated on
# first use and cached; fields are those of `python -m cgs.generate`.
path: ~/.cache/cgs/stores/bench-builtin14-v3  # v3: dampratio 1.5 (the shake test's settings are in its hash)
workers: 2
objects: {kind: builtin, count: 14, seed: 1}
grasps: {num_candidates: 600, hard_negatives: 0}
render: {views: 3}
cong: {num_queries: 10}
split: {val_fraction: 0.0, test_fraction: 0.99}
