"""Plain ``nn.Module`` networks: PointNet++, the grasp CVAE and the grasp evaluator.

Each network comes as the paper's (``cvae.py``, ``evaluator.py``: one PointNet++ pass per grasp)
and as a one-pass network (``onepass.py``: one pass per cloud). What the two share has one
home: the cloud's checks, centring and eval-mode guard in ``common.py``, the CVAE settings, loss
and latents in :class:`~cgs.models.components.cvae.CVAEBase`, the evaluator loss in
:class:`~cgs.models.components.evaluator.EvaluatorBase`.
"""

from cgs.models.components.cvae import GraspCVAE, GraspDecoder
from cgs.models.components.evaluator import GraspEvaluator
from cgs.models.components.pointnet2 import PointNet2, SetAbstraction

__all__ = ["GraspCVAE", "GraspDecoder", "GraspEvaluator", "PointNet2", "SetAbstraction"]
