"""One-pass networks: one PointNet++ pass per cloud serves every grasp of that cloud.

The paper's networks (:mod:`cgs.models.components.cvae`, :mod:`~.evaluator`) run a whole
PointNet++ per grasp: the latent code (CVAE) or the gripper's points (evaluator) are per-point
inputs, so 100 grasps cost 100 backbone passes. Here the cloud is encoded once and grasps are
read out of that encoding by small per-grasp heads:

- :class:`OnePassCVAE`: the SA stack runs once on the cloud (with the target flag for VCGS); the
  encoder q(z | O, G) is an MLP on [global feature, grasp code]; the decoder p(G | O, z) is an
  MLP on [global feature, z] that (``attention=True``) also attends from its hidden state to
  the SA1 and SA2 centres, so a grasp can use local detail of the area it lands on.
- :class:`OnePassEvaluator`: the SA stack runs once on the object; each grasp is scored from
  the global feature, its pose, and (``local=True``) the cloud points nearest the gripper's
  anchors (``local_anchors="gripper"``: the center grasp point, the middle of each finger pad
  and the middle of the palm's face; ``"center"``: the center point only), ``local_points``
  per anchor, moved into the gripper frame and carrying the SA1 feature of their nearest SA1
  centre: a PointNet over what lies between the fingers, under each pad and at the palm, which
  is where a collision, an empty close or a slip is decided.

Frames are those of the paper networks: one caller frame F for points and grasps; with
``center_input=True`` the network works on the cloud minus its centroid. Grasps are (4, 4)
poses of the grasp frame of :mod:`cgs.geometry.conventions`. Training batches are B clouds x G
grasps: ``grasps`` (B, G, 4, 4).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise
from typing import cast

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from cgs.geometry import get_gripper, quaternion_to_matrix, rt_to_matrix
from cgs.models.components.common import (
    center_cloud,
    center_grasps,
    eval_mode,
    one_cloud,
    one_cloud_and_grasps,
)
from cgs.models.components.cvae import (
    GRASP_ENCODINGS,
    CVAEBase,
    encode_grasps,
    prior_latents,
    reparameterize,
)
from cgs.models.components.evaluator import EvaluatorBase
from cgs.models.components.pointnet2 import (
    DEFAULT_SA_MLPS,
    DEFAULT_SA_NPOINTS,
    DEFAULT_SA_NSAMPLES,
    DEFAULT_SA_RADII,
    PointNet2,
    SetAbstraction,
)

__all__ = ["CloudCode", "OnePassCVAE", "OnePassEvaluator", "encode_cloud", "gripper_anchors"]

LOCAL_ANCHORS = ("gripper", "center")
"""Where the evaluator's local PointNet looks: see :func:`gripper_anchors`."""


OCCUPANCY_GRID = (6, 3, 5)
"""Cells of the evaluator's occupancy grid along the closing (x), pad-width (y) and approach (z)
axes of the gripper frame."""


def gripper_region(gripper: str) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) corners, grasp frame, of the box the evaluator's occupancy grid covers: both
    fingers out to their outer faces, the palm's width, and from 2 cm below the palm's face to
    the fingertips (what the closing fingers sweep and what the palm can hit)."""
    spec = get_gripper(gripper)
    fingers = [spec.box(link) for link in ("finger_pos", "finger_neg")]
    fx = max(abs(float(v)) for b in fingers for v in (b.min[0], b.max[0]))
    hy = max(abs(float(v)) for b in spec.boxes if b.link == "hand" for v in (b.min[1], b.max[1]))
    z0, z1 = spec.palm_z - 0.02, spec.finger_z_range[1]
    return np.array([-fx, -hy, z0], np.float32), np.array([fx, hy, z1], np.float32)


def gripper_anchors(gripper: str, kind: str = "gripper") -> np.ndarray:
    """Points of the open gripper, grasp frame, whose neighbourhoods decide a grasp's outcome.

    Args:
        gripper: registered gripper name.
        kind: ``"gripper"``: the center grasp point, the middle of each finger pad's inner
            face and the middle of the palm's face; ``"center"``: the center point only.

    Returns:
        (A, 3) float32 anchors, metres.
    """
    spec = get_gripper(gripper)
    centre = np.asarray(spec.center_point, np.float64)
    if kind == "center":
        return centre[None].astype(np.float32)
    pads = [
        (spec.finger_inner_x(link), spec.box(link).center[1], spec.box(link).center[2])
        for link in ("finger_pos", "finger_neg")
    ]
    palm = (centre[0], centre[1], spec.palm_z)
    return np.asarray([centre, *pads, palm], np.float32)


LOCAL_SCALE = 10.0
"""Metres -> decimetres for coordinates fed to per-grasp MLPs (keeps them near unit scale)."""


@dataclass
class CloudCode:
    """What one backbone pass leaves for the per-grasp heads.

    Attributes:
        global_feat: (B, C) global features (the group-all SA layer).
        centres: per grouped SA layer, (B, M_l, 3) centre xyz in the network frame.
        centre_feats: per grouped SA layer, (B, M_l, C_l) pooled centre features.
    """

    global_feat: torch.Tensor
    centres: list[torch.Tensor]
    centre_feats: list[torch.Tensor]


def encode_cloud(backbone: PointNet2, xyz: torch.Tensor, feats: torch.Tensor) -> CloudCode:
    """Run the SA stack of ``backbone`` once and keep every level's centres.

    Args:
        backbone: a :class:`PointNet2` (its FC layers are not used).
        xyz: (B, N, 3) points, network frame.
        feats: (B, N, C) per-point features.

    Returns:
        The :class:`CloudCode`.
    """
    if xyz.shape[1] < backbone.min_points:
        raise ValueError(
            f"points: expected at least {backbone.min_points} points per cloud, got "
            f"N = {xyz.shape[1]}"
        )
    centres, centre_feats = [], []
    for layer in backbone.sa:
        xyz, feats = cast(SetAbstraction, layer)(xyz, feats)
        if not cast(SetAbstraction, layer).group_all:
            centres.append(xyz)
            centre_feats.append(feats)
    return CloudCode(feats[:, 0], centres, centre_feats)


def _mlp(dims: Sequence[int], last_relu: bool = True) -> nn.Sequential:
    layers: list[nn.Module] = []
    for i, (a, b) in enumerate(pairwise(dims)):
        layers.append(nn.Linear(a, b))
        if last_relu or i < len(dims) - 2:
            layers.append(nn.ReLU(inplace=True))
    return nn.Sequential(*layers)


def _backbone(
    in_features: int,
    sa_npoints: Sequence[int],
    sa_radii: Sequence[float],
    sa_nsamples: Sequence[int],
    sa_mlps: Sequence[Sequence[int]],
) -> PointNet2:
    return PointNet2(
        in_features,
        sa_npoints=sa_npoints,
        sa_radii=sa_radii,
        sa_nsamples=sa_nsamples,
        sa_mlps=sa_mlps,
        fc_dims=(),
    )


class CentreAttention(nn.Module):
    """Multi-head attention from per-grasp queries to a cloud's SA centres.

    Keys and values are computed once per cloud; queries are (B, G, D), so the G grasps of a
    cloud share them without copies.

    Args:
        query_dim: D, width of the queries.
        centre_dims: feature width of each SA level's centres.
        dim: attention width (split over ``heads``).
        heads: number of heads.
    """

    def __init__(self, query_dim: int, centre_dims: Sequence[int], dim: int, heads: int) -> None:
        super().__init__()
        if dim % heads:
            raise ValueError(f"attention_dim: expected a multiple of heads={heads}, got {dim}")
        self.heads, self.dim = int(heads), int(dim)
        self.q = nn.Linear(query_dim, dim)
        self.kv = nn.ModuleList(nn.Linear(c + 3, 2 * dim) for c in centre_dims)
        self.out = nn.Linear(dim, dim)

    def keys_values(self, code: CloudCode) -> tuple[torch.Tensor, torch.Tensor]:
        """(B, H, T, D/H) keys and values of every centre of every level (T centres in all)."""
        kv = torch.cat(
            [
                lin(torch.cat([f, c * LOCAL_SCALE], dim=-1))
                for lin, f, c in zip(self.kv, code.centre_feats, code.centres, strict=True)
            ],
            dim=1,
        )  # (B, T, 2D)
        b, t, _ = kv.shape
        kv = kv.view(b, t, 2, self.heads, self.dim // self.heads).permute(2, 0, 3, 1, 4)
        return kv[0], kv[1]

    def forward(
        self, query: torch.Tensor, keys: torch.Tensor, values: torch.Tensor
    ) -> torch.Tensor:
        """Attend.

        Args:
            query: (B, G, query_dim).
            keys, values: (B, H, T, D/H) from :meth:`keys_values`.

        Returns:
            (B, G, D) context vectors.
        """
        b, g, _ = query.shape
        q = self.q(query).view(b, g, self.heads, -1).transpose(1, 2)  # (B, H, G, D/H)
        ctx = F.scaled_dot_product_attention(q, keys, values)  # (B, H, G, D/H)
        return self.out(ctx.transpose(1, 2).reshape(b, g, self.dim))


class OnePassCVAE(CVAEBase):
    """The grasp CVAE with one backbone pass per cloud (VCGS, GraspNet, GraspNet-TaI).

    Args:
        in_features: per-point input features C (1 target flag for VCGS, 0 otherwise).
        latent_size: L.
        grasp_encoding: grasp code fed to the encoder, ``"mat16"`` or ``"pose7"``.
        latent_prior: ``"normal"`` or ``"uniform"`` (U[-2, 2]^L) for sampling.
        center_input: work on the cloud minus its centroid.
        gripper: gripper name giving the control points.
        sa_npoints, sa_radii, sa_nsamples, sa_mlps: the PointNet++ SA stack (no FC layers).
        hidden: width of the encoder and decoder MLPs.
        attention: the decoder attends to the SA centres (local detail); False reads out the
            global feature only.
        attention_dim: attention width.
        attention_heads: attention heads.
    """

    def __init__(
        self,
        in_features: int = 1,
        latent_size: int = 2,
        grasp_encoding: str = "mat16",
        latent_prior: str = "normal",
        center_input: bool = True,
        gripper: str = "panda",
        sa_npoints: Sequence[int] = DEFAULT_SA_NPOINTS,
        sa_radii: Sequence[float] = DEFAULT_SA_RADII,
        sa_nsamples: Sequence[int] = DEFAULT_SA_NSAMPLES,
        sa_mlps: Sequence[Sequence[int]] = DEFAULT_SA_MLPS,
        hidden: int = 256,
        attention: bool = True,
        attention_dim: int = 64,
        attention_heads: int = 4,
    ) -> None:
        super().__init__(
            in_features, latent_size, grasp_encoding, latent_prior, center_input, gripper
        )
        if hidden < 1:
            raise ValueError(f"hidden: expected >= 1, got {hidden}")
        self.backbone = _backbone(in_features, sa_npoints, sa_radii, sa_nsamples, sa_mlps)
        g = self.backbone.global_features
        # The cloud, the grasp and z each get an embedding of the same width before they are
        # joined, so a 2-d z or a 16-d grasp code is not drowned by the 512-d cloud feature.
        self.cloud_embed = nn.Sequential(nn.LayerNorm(g), nn.Linear(g, hidden), nn.ReLU(True))
        self.grasp_embed = _mlp([GRASP_ENCODINGS[grasp_encoding], hidden, hidden])
        self.z_embed = _mlp([self.latent_size, hidden, hidden])
        self.encoder = _mlp([2 * hidden, hidden, hidden])
        self.mu_head = nn.Linear(hidden, self.latent_size)
        self.logvar_head = nn.Linear(hidden, self.latent_size)
        self.decoder_in = _mlp([2 * hidden, hidden, hidden])
        self.attention: CentreAttention | None = None
        width = hidden
        if attention:
            centre_dims = [int(m[-1]) for m in sa_mlps[:-1]]
            self.attention = CentreAttention(hidden, centre_dims, attention_dim, attention_heads)
            width += attention_dim
        self.decoder_out = _mlp([width, hidden])
        self.q_head = nn.Linear(hidden, 4)
        self.t_head = nn.Linear(hidden, 3)
        # Where the grasp's center point lands: a soft pointer over the SA1 centres (a coarse
        # guess on the cloud) plus the offset of ``t_head``; the hand base follows from the
        # rotation. Grasps then start on the surface instead of at the centroid.
        c1 = int(sa_mlps[0][-1])
        self.pointer_q = nn.Linear(hidden, attention_dim)
        self.pointer_k = nn.Linear(c1 + 3, attention_dim)
        self.register_buffer(
            "center_local", torch.tensor(get_gripper(gripper).center_point, dtype=torch.float32)
        )

    @property
    def min_points(self) -> int:
        """Fewest points per cloud the backbone accepts."""
        return self.backbone.min_points

    def encode_cloud(
        self, points: torch.Tensor, features: torch.Tensor | None
    ) -> tuple[CloudCode, torch.Tensor]:
        """One backbone pass.

        Args:
            points: (B, N, 3) points, frame F.
            features: (B, N, C) per-point features (None when C = 0).

        Returns:
            The :class:`CloudCode` and the (B, 1, 3) centroids subtracted (zeros when
            ``center_input`` is false).
        """
        pc, feats, centroid = self._prepare(points, features)
        return encode_cloud(self.backbone, pc, feats), centroid

    def encode(
        self, code: CloudCode, centroid: torch.Tensor, grasps: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Posterior parameters of z for G grasps per cloud.

        Args:
            code, centroid: from :meth:`encode_cloud` (B clouds).
            grasps: (B, G, 4, 4) grasp poses, frame F.

        Returns:
            mu, logvar: (B, G, L).
        """
        b = code.global_feat.shape[0]
        if grasps.ndim != 4 or grasps.shape[0] != b or grasps.shape[-2:] != (4, 4):
            raise ValueError(f"grasps: expected shape ({b}, G, 4, 4), got {tuple(grasps.shape)}")
        gsz = grasps.shape[1]
        g = center_grasps(grasps, centroid)
        enc = encode_grasps(g.reshape(b * gsz, 4, 4), self.grasp_encoding).reshape(b, gsz, -1)
        enc = enc.to(centroid.dtype)
        if self.grasp_encoding == "mat16":
            enc = enc.clone()
            enc[..., [3, 7, 11]] = enc[..., [3, 7, 11]] * LOCAL_SCALE
        else:
            enc = torch.cat([enc[..., :4], enc[..., 4:] * LOCAL_SCALE], dim=-1)
        gf = self.cloud_embed(code.global_feat)[:, None].expand(b, gsz, -1)
        h = self.encoder(torch.cat([gf, self.grasp_embed(enc)], dim=-1))
        return self.mu_head(h), self.logvar_head(h)

    def decode(self, code: CloudCode, centroid: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
        """One grasp per latent.

        Args:
            code, centroid: from :meth:`encode_cloud` (B clouds).
            z: (B, G, L) latents.

        Returns:
            (B, G, 4, 4) grasp poses, frame F.
        """
        b = code.global_feat.shape[0]
        if z.ndim != 3 or z.shape[0] != b or z.shape[-1] != self.latent_size:
            raise ValueError(
                f"z: expected shape ({b}, G, {self.latent_size}), got {tuple(z.shape)}"
            )
        gsz = z.shape[1]
        gf = self.cloud_embed(code.global_feat)[:, None].expand(b, gsz, -1)
        h = self.decoder_in(torch.cat([gf, self.z_embed(z.to(gf.dtype))], dim=-1))
        if self.attention is not None:
            k, v = self.attention.keys_values(code)
            h = torch.cat([h, self.attention(h, k, v)], dim=-1)
        h = self.decoder_out(h)
        q = F.normalize(self.q_head(h).to(centroid.dtype), dim=-1)
        rot = cast(torch.Tensor, quaternion_to_matrix(q))
        keys = self.pointer_k(
            torch.cat([code.centre_feats[0], code.centres[0] * LOCAL_SCALE], dim=-1)
        )  # (B, M1, D)
        logits = torch.einsum("bgd,bmd->bgm", self.pointer_q(h), keys) / keys.shape[-1] ** 0.5
        anchor = torch.einsum("bgm,bmc->bgc", logits.softmax(-1), code.centres[0])
        centre = anchor.to(centroid.dtype) + self.t_head(h).to(centroid.dtype) / LOCAL_SCALE
        t = centre - torch.einsum("bgij,j->bgi", rot, self.center_local.to(rot.dtype)) + centroid
        return cast(torch.Tensor, rt_to_matrix(rot, t)).to(centroid.dtype)

    def forward(
        self,
        points: torch.Tensor,
        features: torch.Tensor | None,
        grasps: torch.Tensor,
        generator: torch.Generator | None = None,
        num_prior: int = 0,
    ) -> dict[str, torch.Tensor]:
        """Reconstruct G grasps per cloud through the posterior (z = mu in eval mode).

        Args:
            points: (B, N, 3) points, frame F.
            features: (B, N, C) per-point features (None when C = 0).
            grasps: (B, G, 4, 4) target grasps, frame F.
            generator: optional RNG for the reparameterisation noise and the prior draws.
            num_prior: S > 0 also decodes S latents per cloud drawn from the prior, with
                gradients, on the same backbone pass (``prior_grasps``: what sampling gives,
                for a penalty on it).

        Returns:
            ``grasps`` (B, G, 4, 4) reconstructions in F, ``mu``, ``logvar``, ``z`` (B, G, L);
            with ``num_prior``, ``prior_grasps`` (B, S, 4, 4).
        """
        code, centroid = self.encode_cloud(points, features)
        mu, logvar = self.encode(code, centroid, grasps)
        z = reparameterize(mu, logvar, self.training, generator)
        out = {"grasps": self.decode(code, centroid, z), "mu": mu, "logvar": logvar, "z": z}
        if num_prior > 0:
            zp = self.sample_latents((points.shape[0], int(num_prior)), generator)
            out["prior_grasps"] = self.decode(code, centroid, zp)
        return out

    def sample_latents(
        self, shape: tuple[int, ...], generator: torch.Generator | None = None
    ) -> torch.Tensor:
        """Latents of ``shape + (L,)`` from the prior (N(0, I) or U[-2, 2]^L)."""
        full = (*shape, self.latent_size)
        return prior_latents(full, self.latent_prior, self.mu_head.weight, generator)

    @torch.no_grad()
    def sample_batch(
        self,
        points: torch.Tensor,
        features: torch.Tensor | None,
        num_samples: int,
        generator: torch.Generator | None = None,
    ) -> torch.Tensor:
        """``num_samples`` grasps on each of B clouds (eval mode, no gradients).

        Args:
            points: (B, N, 3) points, frame F.
            features: (B, N, C) per-point features (None when C = 0).
            num_samples: S per cloud.
            generator: optional RNG for the latents.

        Returns:
            (B, S, 4, 4) grasp poses, frame F.
        """
        with eval_mode(self):
            code, centroid = self.encode_cloud(points, features)
            z = self.sample_latents((points.shape[0], int(num_samples)), generator)
            return self.decode(code, centroid, z)

    @torch.no_grad()
    def sample(
        self,
        points: torch.Tensor,
        features: torch.Tensor | None = None,
        num_samples: int = 100,
        generator: torch.Generator | None = None,
        chunk_size: int = 100,
        z: torch.Tensor | None = None,
        latent_scale: float = 1.0,
    ) -> torch.Tensor:
        """Sample grasps on one cloud: one backbone pass, then one small decoder pass per z.

        Args:
            points: (N, 3) or (1, N, 3) points, frame F.
            features: (N, C) or (1, N, C) per-point features; None when C = 0.
            num_samples: S.
            generator: optional RNG for the latents.
            chunk_size: unused (kept for the paper network's signature; all latents are
                decoded in one pass).
            z: optional (S, L) latents to decode instead of drawing them.
            latent_scale: the prior's temperature for drawn latents
                (:func:`~cgs.models.components.cvae.prior_latents`).

        Returns:
            (S, 4, 4) grasp poses, frame F.
        """
        points, features = one_cloud(points, features)
        with eval_mode(self):
            code, centroid = self.encode_cloud(points, features)
            z = self._latents(num_samples, z, generator, latent_scale)
            return self.decode(code, centroid, z[None])[0]


class OnePassEvaluator(EvaluatorBase):
    """Grasp success classifier with one backbone pass per object cloud.

    Args:
        center_input: work on the cloud minus its centroid.
        gripper: gripper name (center point, control points).
        sa_npoints, sa_radii, sa_nsamples, sa_mlps: the PointNet++ SA stack (no FC layers).
        hidden: width of the scoring MLP.
        local: score from the cloud points near the grasp in the gripper frame too; False uses
            the global feature and the pose only.
        local_points: k, points nearest each anchor that the local PointNet sees.
        local_dim: width of the local PointNet.
        local_anchors: ``"gripper"`` (center point, both finger pads, the palm's face) or
            ``"center"`` (the center grasp point only: the default, which checkpoints written
            before the option load as; ``conf/model/evaluator.yaml`` sets ``"gripper"``).
        occupancy: also score from how many cloud points fall in each cell of a coarse grid
            (:data:`OCCUPANCY_GRID`) over the gripper's swept volume
            (:func:`gripper_region`), gripper frame: points between the pads, inside a finger
            or at the palm say empty, collision or a hold directly (off by default, as in
            checkpoints written before the option; on in ``conf/model/evaluator.yaml``).
    """

    def __init__(
        self,
        center_input: bool = True,
        gripper: str = "panda",
        sa_npoints: Sequence[int] = DEFAULT_SA_NPOINTS,
        sa_radii: Sequence[float] = DEFAULT_SA_RADII,
        sa_nsamples: Sequence[int] = DEFAULT_SA_NSAMPLES,
        sa_mlps: Sequence[Sequence[int]] = DEFAULT_SA_MLPS,
        hidden: int = 128,
        local: bool = True,
        local_points: int = 32,
        local_dim: int = 64,
        local_anchors: str = "center",
        occupancy: bool = False,
    ) -> None:
        super().__init__(center_input, gripper)
        if local_anchors not in LOCAL_ANCHORS:
            raise ValueError(
                f"local_anchors: expected one of {list(LOCAL_ANCHORS)}, got {local_anchors!r}"
            )
        if hidden < 1 or local_points < 1 or local_dim < 1:
            raise ValueError(
                "hidden, local_points, local_dim: expected >= 1, got "
                f"{hidden}, {local_points}, {local_dim}"
            )
        get_gripper(gripper)  # unknown names fail here, not at the first forward
        self.backbone = _backbone(0, sa_npoints, sa_radii, sa_nsamples, sa_mlps)
        g = self.backbone.global_features
        self.global_proj = _mlp([g, hidden])
        self.local = bool(local)
        self.local_points = int(local_points)
        self.local_anchors = local_anchors
        self.register_buffer(
            "anchors", torch.as_tensor(gripper_anchors(gripper, local_anchors)), persistent=False
        )
        width = hidden + 12  # rotation (9) and translation (3) of the grasp
        self.occupancy = bool(occupancy)
        if self.occupancy:
            lo, hi = gripper_region(gripper)
            self.register_buffer("region_lo", torch.as_tensor(lo), persistent=False)
            self.register_buffer("region_hi", torch.as_tensor(hi), persistent=False)
            cells = int(np.prod(OCCUPANCY_GRID))
            self.occupancy_mlp = _mlp([cells, hidden])
            width += hidden
        if self.local:
            c1 = int(sa_mlps[0][-1])
            self.point_feat = nn.Linear(c1, local_dim)
            self.point_xyz = nn.Linear(3, local_dim, bias=False)
            self.local_mlp = _mlp([local_dim, local_dim, local_dim])
            width += local_dim
        self.score_mlp = _mlp([width, hidden, hidden])
        self.head = nn.Linear(hidden, 1)

    @property
    def min_points(self) -> int:
        """Fewest points per cloud the backbone accepts."""
        return self.backbone.min_points

    def encode_cloud(self, points: torch.Tensor) -> tuple[dict[str, torch.Tensor], torch.Tensor]:
        """One backbone pass per cloud.

        Args:
            points: (B, N, 3) object points, frame F.

        Returns:
            The per-cloud encoding (``global`` (B, hidden); with ``local``, ``points`` (B, N, 3)
            in the network frame and ``point_feat`` (B, N, local_dim)) and the (B, 1, 3)
            centroids subtracted.
        """
        if points.ndim != 3 or points.shape[-1] != 3:
            raise ValueError(f"points: expected shape (B, N, 3), got {tuple(points.shape)}")
        pc, centroid = center_cloud(points.to(self.head.weight.dtype), self.center_input)
        code = encode_cloud(self.backbone, pc, pc.new_zeros(*pc.shape[:2], 0))
        out = {"global": self.global_proj(code.global_feat), "points": pc}
        if self.local:
            # Each point carries the SA1 feature of its nearest SA1 centre.
            nearest = torch.cdist(pc, code.centres[0]).argmin(-1)  # (B, N)
            f1 = torch.gather(
                code.centre_feats[0],
                1,
                nearest[..., None].expand(-1, -1, code.centre_feats[0].shape[-1]),
            )
            out["points"] = pc
            out["point_feat"] = self.point_feat(f1)
        return out, centroid

    def score_encoded(
        self, enc: dict[str, torch.Tensor], centroid: torch.Tensor, grasps: torch.Tensor
    ) -> torch.Tensor:
        """Success logits of G grasps per encoded cloud.

        Args:
            enc, centroid: from :meth:`encode_cloud` (B clouds).
            grasps: (B, G, 4, 4) grasp poses, frame F.

        Returns:
            (B, G) logits.
        """
        b = enc["global"].shape[0]
        if grasps.ndim != 4 or grasps.shape[0] != b or grasps.shape[-2:] != (4, 4):
            raise ValueError(f"grasps: expected shape ({b}, G, 4, 4), got {tuple(grasps.shape)}")
        gsz = grasps.shape[1]
        dtype = enc["global"].dtype
        rot = grasps[..., :3, :3].to(dtype)
        t = grasps[..., :3, 3].to(dtype) - centroid.to(dtype)  # (B, G, 3) network frame
        parts = [
            enc["global"][:, None].expand(b, gsz, -1),
            rot.reshape(b, gsz, 9),
            t * LOCAL_SCALE,
        ]
        if self.local:
            parts.append(self._local(enc, rot, t))
        if self.occupancy:
            parts.append(self.occupancy_mlp(self._occupancy(enc["points"], rot, t)))
        h = self.score_mlp(torch.cat(parts, dim=-1))
        return self.head(h)[..., 0]

    def _occupancy(self, pc: torch.Tensor, rot: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        """(B, G, cells) log(1 + points per cell) of the gripper-frame grid."""
        b, gsz = t.shape[:2]
        n = pc.shape[1]
        nx, ny, nz = OCCUPANCY_GRID
        cells = nx * ny * nz
        lo, hi = self.region_lo.to(pc.dtype), self.region_hi.to(pc.dtype)
        scale = torch.tensor(OCCUPANCY_GRID, dtype=pc.dtype, device=pc.device) / (hi - lo)
        out = []
        step = max(1, 2**21 // max(1, n))  # bounded memory: 2 M points at a time
        for s in range(0, gsz, step):
            r, tt = rot[:, s : s + step], t[:, s : s + step]
            g = r.shape[1]
            # R^T p for every grasp and point in one matrix product: (B, 3g, 3) @ (B, 3, N).
            local = (r.transpose(-1, -2).reshape(b, g * 3, 3) @ pc.transpose(1, 2)).view(b, g, 3, n)
            off = torch.einsum("bgji,bgj->bgi", r, tt) + lo  # R^T t, then the region's corner
            cell = ((local - off[..., None]) * scale[:, None]).floor()  # (B, g, 3, N)
            cx, cy, cz = cell[:, :, 0], cell[:, :, 1], cell[:, :, 2]
            inside = (cx >= 0) & (cx < nx) & (cy >= 0) & (cy < ny) & (cz >= 0) & (cz < nz)
            idx = torch.where(inside, (cx * ny + cy) * nz + cz, torch.full_like(cx, cells))
            base = torch.arange(b * g, device=pc.device).view(b, g, 1) * (cells + 1)
            counts = torch.bincount((idx.long() + base).flatten(), minlength=b * g * (cells + 1))
            counts = counts.view(b, g, cells + 1)[..., :cells]  # the spare bin: outside
            out.append(torch.log1p(counts.to(pc.dtype)))
        return torch.cat(out, dim=1)

    def _local(
        self, enc: dict[str, torch.Tensor], rot: torch.Tensor, t: torch.Tensor
    ) -> torch.Tensor:
        """(B, G, local_dim) PointNet features of the k points nearest each gripper anchor."""
        pc, pf = enc["points"], enc["point_feat"]
        b, gsz = t.shape[:2]
        k = min(self.local_points, pc.shape[1])
        anchors = self.anchors.to(rot.dtype)  # (A, 3) gripper frame
        na = anchors.shape[0]
        # Anchors in the network frame: R a + t, (B, G, A, 3).
        placed = torch.einsum("bgij,aj->bgai", rot, anchors) + t[:, :, None]
        out = []
        step = max(1, 2048 // na)  # bounded memory: 2048 x N distances per cloud at a time
        for s in range(0, gsz, step):
            r, tt = rot[:, s : s + step], t[:, s : s + step]
            a = placed[:, s : s + step]
            g = a.shape[1]
            d = torch.cdist(a.reshape(b, g * na, 3), pc)  # (B, g A, N)
            idx = d.topk(k, dim=-1, largest=False).indices.view(b, g, na * k)
            flat = idx.reshape(b, -1)
            near = torch.gather(pc, 1, flat[..., None].expand(-1, -1, 3)).view(*idx.shape, 3)
            feat = torch.gather(pf, 1, flat[..., None].expand(-1, -1, pf.shape[-1]))
            feat = feat.view(*idx.shape, -1)
            # Gripper-frame coordinates: R^T (p - t).
            local = torch.einsum("bgji,bgkj->bgki", r, near - tt[:, :, None])
            h = (feat + self.point_xyz(local * LOCAL_SCALE)).relu()
            out.append(self.local_mlp(h).amax(dim=2))
        return torch.cat(out, dim=1)

    def forward(self, points: torch.Tensor, grasps: torch.Tensor) -> torch.Tensor:
        """Success logits.

        Args:
            points: (B, N, 3) object points, frame F.
            grasps: (B, G, 4, 4) grasp poses, frame F (or (B, 4, 4): one per cloud).

        Returns:
            (B, G) logits ((B,) for (B, 4, 4) grasps).
        """
        single = grasps.ndim == 3
        enc, centroid = self.encode_cloud(points)
        logits = self.score_encoded(enc, centroid, grasps[:, None] if single else grasps)
        return logits[:, 0] if single else logits

    @torch.no_grad()
    def score(
        self, points: torch.Tensor, grasps: torch.Tensor, chunk_size: int = 100
    ) -> torch.Tensor:
        """Success probabilities of many grasps on one cloud: one backbone pass in all.

        Args:
            points: (N, 3) or (1, N, 3) object points, frame F.
            grasps: (G, 4, 4) grasp poses, frame F.
            chunk_size: unused (the paper network's signature).

        Returns:
            (G,) probabilities in [0, 1].
        """
        points = one_cloud_and_grasps(points, grasps)
        with eval_mode(self):
            enc, centroid = self.encode_cloud(points)
            return torch.sigmoid(self.score_encoded(enc, centroid, grasps[None]))[0]
