"""cgs: constrained generative grasp sampling.

Layers, one folder each:

- :mod:`cgs.geometry`: rotations, poses, grippers, target areas (numpy/torch only).
- :mod:`cgs.sim`: the MuJoCo shake test that labels data and judges samplers.
- :mod:`cgs.data`: objects, grasp labelling, rendered clouds, CONG target areas, the Zarr store.

Entry points: ``python -m cgs.generate``, ``python -m cgs.simcheck``, ``python -m cgs.train``,
``python -m cgs.benchmark``.
"""

__version__ = "0.1.0"
