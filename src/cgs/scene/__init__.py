"""The scene layer of ``python -m cgs.sample``: from a camera's files to ranked, flagged grasps.

- :mod:`cgs.scene.config`: the typed :class:`SampleConfig` (``conf/sample.yaml``).
- :mod:`cgs.scene.inputs`: the input (a cloud, or a depth image with intrinsics) as points.
- :mod:`cgs.scene.select`: the support plane (``auto``, ``ransac``, ``given``, ``none``) and the
  object cut out of the scene, subsampled for the sampler.
- :mod:`cgs.scene.samplers`: the sampler ``sampler=`` names, loaded and checked.
- :mod:`cgs.scene.flags`: sampling in rounds, on-target and collision flags, the ranking.
- :mod:`cgs.scene.writers`: ``grasps.npz/json/png/glb/html``, the ``out`` check, the summary.

Frames: the input's (a depth image's points are in the OpenCV camera frame); grasps are
``T_input_grasp`` in the grasp frame of :mod:`cgs.geometry.conventions`; metres.
"""

from cgs.scene.config import CameraConfig, SampleConfig, TargetConfig

__all__ = ["CameraConfig", "SampleConfig", "TargetConfig"]
