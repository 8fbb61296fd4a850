"""Grasp samplers: everything that turns a point cloud (and a target area) into ranked grasps.

Every sampler follows :class:`~cgs.sampling.base.Sampler`: ``sample(points, target_mask, num)``
returns ``num`` grasps in the cloud's frame with a score each (higher is better). The benchmark
ranks by that score, keeps the top-k and sends them to the shake test.
"""

from cgs.sampling.antipodal import AntipodalSampler
from cgs.sampling.base import Sampler, SampleResult
from cgs.sampling.model import ModelSampler

__all__ = ["AntipodalSampler", "ModelSampler", "SampleResult", "Sampler"]
