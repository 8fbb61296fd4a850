"""Plain ``nn.Module`` networks: PointNet++, the grasp CVAE and the grasp evaluator."""

from cgs.models.components.cvae import GraspCVAE, GraspDecoder
from cgs.models.components.evaluator import GraspEvaluator
from cgs.models.components.pointnet2 import PointNet2, SetAbstraction

__all__ = ["GraspCVAE", "GraspDecoder", "GraspEvaluator", "PointNet2", "SetAbstraction"]
