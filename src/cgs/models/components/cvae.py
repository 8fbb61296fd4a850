"""The grasp CVAE of VCGS and of the 6-DOF GraspNet baselines (one class, configured).

- VCGS: ``in_features=1``, the per-point target flag (1 = point in the target area A).
- GraspNet: ``in_features=0`` on the whole cloud.
- GraspNet-TaI ("target as input"): ``in_features=0`` fed only the points of A.

Frames. Every method takes points and grasps in one caller frame F (e.g. the camera or object
frame) and returns grasps in F. With ``center_input=True`` (default) the network works internally
on the cloud minus its centroid and adds the centroid back to predicted translations, so
absolute positions in F do not matter. Grasps are ``(B, 4, 4)`` poses of the grasp frame of
:mod:`cgs.geometry.conventions`; quaternions are ``(w, x, y, z)``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import cast

import torch
import torch.nn.functional as F
from torch import nn

from cgs.geometry import (
    control_points,
    get_gripper,
    matrix_to_pose7,
    quaternion_to_matrix,
    rt_to_matrix,
)
from cgs.models.components.common import center_grasps, eval_mode, one_cloud, prepare_cloud
from cgs.models.components.pointnet2 import (
    DEFAULT_FC_DIMS,
    DEFAULT_SA_MLPS,
    DEFAULT_SA_NPOINTS,
    DEFAULT_SA_NSAMPLES,
    DEFAULT_SA_RADII,
    Grouping,
    PointNet2,
)

__all__ = [
    "GRASP_ENCODINGS",
    "LATENT_PRIORS",
    "CVAEBase",
    "GraspCVAE",
    "GraspDecoder",
    "control_point_l1",
    "elbo_terms",
    "encode_grasps",
    "gripper_penetration",
    "kl_divergence",
    "prior_latents",
    "reparameterize",
]

GRASP_ENCODINGS: dict[str, int] = {"mat16": 16, "pose7": 7}
"""Grasp encodings fed to the encoder and their widths: the flattened 4x4 pose (released code)
or ``[qw, qx, qy, qz, tx, ty, tz]`` (the paper)."""

LATENT_PRIORS: tuple[str, ...] = ("normal", "uniform")
"""Sampling priors: ``normal`` z ~ N(0, I) (VCGS), ``uniform`` z ~ U[-2, 2]^L (6-DOF GraspNet TF)."""

UNIFORM_PRIOR_BOUND = 2.0
"""Half width of the uniform latent prior."""


def encode_grasps(grasps: torch.Tensor, encoding: str) -> torch.Tensor:
    """Grasp poses as flat vectors for the encoder.

    Args:
        grasps: (B, 4, 4) grasp poses.
        encoding: ``"mat16"`` (flattened pose, 16 values) or ``"pose7"`` ([q wxyz, t], 7 values).

    Returns:
        (B, D) encodings, D = ``GRASP_ENCODINGS[encoding]``.
    """
    if encoding == "mat16":
        return grasps.reshape(grasps.shape[0], 16)
    if encoding == "pose7":
        return matrix_to_pose7(grasps)  # type: ignore[return-value]
    raise ValueError(f"grasp_encoding: expected one of {list(GRASP_ENCODINGS)}, got {encoding!r}")


def control_point_l1(
    pred: torch.Tensor, target: torch.Tensor, gripper: str = "panda"
) -> torch.Tensor:
    """Control-point reconstruction error of each grasp (the VCGS / 6-DOF GraspNet loss).

    For each grasp: the mean over the gripper's 6 control points of the L1 distance
    ``sum_xyz |h(pred) - h(target)|`` (metres).

    Args:
        pred: (B, 4, 4) predicted grasp poses, frame F.
        target: (B, 4, 4) target grasp poses, frame F.
        gripper: gripper name giving the control points.

    Returns:
        (B,) per-grasp errors.
    """
    if pred.shape != target.shape or pred.shape[-2:] != (4, 4):
        raise ValueError(
            f"pred, target: expected two (B, 4, 4) tensors of the same shape, got "
            f"{tuple(pred.shape)} and {tuple(target.shape)}"
        )
    diff = control_points(pred, gripper) - control_points(target.to(pred.dtype), gripper)
    return diff.abs().sum(-1).mean(-1)  # type: ignore[union-attr]


def kl_divergence(mu: torch.Tensor, logvar: torch.Tensor) -> torch.Tensor:
    """KL(N(mu, diag exp(logvar)) || N(0, I)) of each example.

    Args:
        mu: (B, L) means.
        logvar: (B, L) log variances.

    Returns:
        (B,) KL divergences (summed over the L latent dimensions).
    """
    return -0.5 * (1 + logvar - mu.pow(2) - logvar.exp()).sum(-1)


def reparameterize(
    mu: torch.Tensor,
    logvar: torch.Tensor,
    training: bool,
    generator: torch.Generator | None = None,
) -> torch.Tensor:
    """z = mu + eps * sigma while training, the mean otherwise.

    Args:
        mu: (..., L) posterior means.
        logvar: (..., L) posterior log variances.
        training: draw eps ~ N(0, I) when true.
        generator: optional RNG for eps.

    Returns:
        (..., L) latent codes.
    """
    if not training:
        return mu
    eps = torch.randn(mu.shape, generator=generator, device=mu.device, dtype=mu.dtype)
    return mu + eps * torch.exp(0.5 * logvar)


def elbo_terms(
    pred: torch.Tensor,
    target: torch.Tensor,
    mu: torch.Tensor,
    logvar: torch.Tensor,
    gripper: str,
    kl_weight: float,
) -> dict[str, torch.Tensor]:
    """ELBO terms in float32 (outside autocast): control-point L1 + ``kl_weight`` * KL.

    Args:
        pred: (..., 4, 4) reconstructed grasps, frame F.
        target: (..., 4, 4) target grasps, frame F.
        mu: (..., L) posterior means.
        logvar: (..., L) posterior log variances.
        gripper: gripper name for the control points.
        kl_weight: alpha.

    Returns:
        Scalars ``loss``, ``recon`` (mean of :func:`control_point_l1`), ``kl`` (mean of
        :func:`kl_divergence`), over every grasp.
    """
    with torch.autocast(pred.device.type, enabled=False):
        recon = control_point_l1(
            pred.float().reshape(-1, 4, 4), target.float().reshape(-1, 4, 4), gripper
        ).mean()
        latent = mu.shape[-1]
        kl = kl_divergence(
            mu.float().reshape(-1, latent), logvar.float().reshape(-1, latent)
        ).mean()
    return {"loss": recon + kl_weight * kl, "recon": recon, "kl": kl}


def gripper_penetration(
    grasps: torch.Tensor, points: torch.Tensor, gripper: str = "panda", margin: float = 0.0
) -> torch.Tensor:
    """How deep the cloud's points lie inside each open gripper's collision boxes.

    A point inside a box (grown by ``margin``) adds its distance to the box's nearest face, so
    the sum falls as the gripper moves out of the cloud and its gradient says which way; zero
    for a grasp whose boxes hold none of the points (the CVAE's ``val/collides``: the share of
    sampled grasps above zero).

    Args:
        grasps: (B, G, 4, 4) grasp poses, frame F.
        points: (B, N, 3) the clouds, frame F.
        gripper: gripper name (its boxes: :func:`cgs.geometry.get_gripper`).
        margin: clearance, metres.

    Returns:
        (B, G) sums of depths, metres.
    """
    if grasps.ndim != 4 or grasps.shape[-2:] != (4, 4):
        raise ValueError(f"grasps: expected (B, G, 4, 4), got {tuple(grasps.shape)}")
    if points.ndim != 3 or points.shape[0] != grasps.shape[0] or points.shape[-1] != 3:
        raise ValueError(
            f"points: expected ({grasps.shape[0]}, N, 3) for those grasps, got {tuple(points.shape)}"
        )
    spec = get_gripper(gripper)
    g = grasps.float()
    rot, t = g[..., :3, :3], g[..., :3, 3]
    # R^T (p - t) for every grasp and point: (B, G, N, 3).
    local = torch.einsum("bgji,bgnj->bgni", rot, points.float()[:, None] - t[:, :, None])
    total = local.new_zeros(local.shape[:2])
    for box in spec.boxes:
        lo = torch.as_tensor(box.min, dtype=local.dtype) - margin
        hi = torch.as_tensor(box.max, dtype=local.dtype) + margin
        depth = torch.minimum(local - lo, hi - local).amin(-1)  # > 0 inside
        total = total + depth.clamp_min(0).sum(-1)
    return total


def prior_latents(
    shape: tuple[int, ...],
    prior: str,
    like: torch.Tensor,
    generator: torch.Generator | None = None,
    scale: float = 1.0,
) -> torch.Tensor:
    """Latent codes of ``shape`` from the prior: N(0, I), or U[-2, 2]^L for ``"uniform"``.

    Args:
        shape: full shape, latent size last.
        prior: "normal" or "uniform".
        like: a tensor whose device and dtype the codes take (a weight of the model).
        generator: optional RNG.
        scale: the prior's temperature: the codes times ``scale`` (N(0, scale^2 I), or
            U[-2 scale, 2 scale]^L); below 1 draws closer to the prior's centre, where the
            decoder saw most training codes. 1 is the prior itself.
    """
    scale = check_latent_scale(scale)
    if prior == "normal":
        z = torch.randn(shape, generator=generator, device=like.device, dtype=like.dtype)
        return z if scale == 1.0 else z * scale
    u = torch.rand(shape, generator=generator, device=like.device, dtype=like.dtype)
    return (2 * u - 1) * (UNIFORM_PRIOR_BOUND * scale)


def check_latent_scale(scale: object, name: str = "latent_scale") -> float:
    """``scale`` as a float when it is a finite number > 0; else a ValueError naming ``name``."""
    if isinstance(scale, bool) or not isinstance(scale, int | float):
        raise ValueError(f"{name}: expected a number > 0, got {scale!r}")
    value = float(scale)
    if not math.isfinite(value) or value <= 0:
        raise ValueError(f"{name}: expected a finite number > 0, got {scale!r}")
    return value


class CVAEBase(nn.Module):
    """What the paper CVAE and the one-pass CVAE share: their checked settings, the way a cloud
    comes in (:meth:`_prepare`), the ELBO (:meth:`loss`) and where sampled latents come from.

    Subclasses build their networks after ``super().__init__(...)``; they must have a
    ``mu_head`` (its weight gives the dtype and device of inputs and latents).

    Args:
        in_features, latent_size, grasp_encoding, latent_prior, center_input, gripper: see
            :class:`GraspCVAE`.
    """

    mu_head: nn.Linear

    def __init__(
        self,
        in_features: int,
        latent_size: int,
        grasp_encoding: str,
        latent_prior: str,
        center_input: bool,
        gripper: str,
    ) -> None:
        super().__init__()
        if grasp_encoding not in GRASP_ENCODINGS:
            raise ValueError(
                f"grasp_encoding: expected one of {list(GRASP_ENCODINGS)}, got {grasp_encoding!r}"
            )
        if latent_prior not in LATENT_PRIORS:
            raise ValueError(
                f"latent_prior: expected one of {list(LATENT_PRIORS)}, got {latent_prior!r}"
            )
        if in_features < 0 or latent_size < 1:
            raise ValueError(
                f"in_features, latent_size: expected >= 0 and >= 1, got {in_features}, "
                f"{latent_size}"
            )
        self.in_features = int(in_features)
        self.latent_size = int(latent_size)
        self.grasp_encoding = grasp_encoding
        self.latent_prior = latent_prior
        self.center_input = bool(center_input)
        self.gripper = gripper

    def _prepare(
        self, points: torch.Tensor, features: torch.Tensor | None
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """(B, N, 3) points in the network frame, (B, N, C) features, (B, 1, 3) centroids."""
        return prepare_cloud(
            points, features, self.in_features, self.center_input, self.mu_head.weight.dtype
        )

    def _latents(
        self,
        num_samples: int,
        z: torch.Tensor | None,
        generator: torch.Generator | None,
        scale: float = 1.0,
    ) -> torch.Tensor:
        """The (S, L) latents of :meth:`sample`: ``z`` checked, or S drawn from the prior
        (times ``scale``, :func:`prior_latents`)."""
        if z is None:
            shape = (int(num_samples), self.latent_size)
            return prior_latents(shape, self.latent_prior, self.mu_head.weight, generator, scale)
        if z.shape != (num_samples, self.latent_size):
            raise ValueError(
                f"z: expected shape ({num_samples}, {self.latent_size}), got {tuple(z.shape)}"
            )
        return z

    def loss(
        self, out: dict[str, torch.Tensor], grasps: torch.Tensor, kl_weight: float = 0.01
    ) -> dict[str, torch.Tensor]:
        """ELBO terms over every grasp: control-point L1 reconstruction + ``kl_weight`` * KL.

        Args:
            out: the output of ``forward`` (``grasps``, ``mu``, ``logvar``).
            grasps: target grasp poses, frame F, shaped like ``out["grasps"]``.
            kl_weight: alpha, weight of the KL term.

        Returns:
            Scalars ``loss``, ``recon`` (mean of :func:`control_point_l1`), ``kl`` (mean of
            :func:`kl_divergence`) over every grasp.
        """
        return elbo_terms(out["grasps"], grasps, out["mu"], out["logvar"], self.gripper, kl_weight)


class GraspDecoder(nn.Module):
    """Q(G | O, A, z): PointNet++ on the cloud with per-point features ``[features, z]``.

    The backbone and the two heads are separate submodules so that a later version can inject
    z after the SA stack (``backbone.forward_sa`` once per cloud, then FC + heads per latent).

    Args:
        in_features: per-point input feature width C (0 for GraspNet / TaI).
        latent_size: L.
        backbone: keyword arguments of :class:`PointNet2` (radii, npoints, widths).
    """

    def __init__(self, in_features: int, latent_size: int, **backbone: object) -> None:
        super().__init__()
        self.in_features = int(in_features)
        self.latent_size = int(latent_size)
        self.backbone = PointNet2(self.in_features + self.latent_size, **backbone)  # type: ignore[arg-type]
        self.q_head = nn.Linear(self.backbone.out_features, 4)
        self.t_head = nn.Linear(self.backbone.out_features, 3)

    def forward(
        self,
        points: torch.Tensor,
        features: torch.Tensor,
        z: torch.Tensor,
        groupings: Sequence[Grouping | None] | None = None,
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Decode one grasp per (cloud, latent) pair.

        Args:
            points: (B, N, 3) points, network frame (centred by the caller if wanted).
            features: (B, N, C) per-point features.
            z: (B, L) latent codes.
            groupings: optional shared FPS / ball-query indices (see :meth:`PointNet2.group`).

        Returns:
            q: (B, 4) unit quaternions (w, x, y, z).
            t: (B, 3) translations, network frame, metres.
        """
        b, n, _ = points.shape
        if z.shape != (b, self.latent_size):
            raise ValueError(f"z: expected shape ({b}, {self.latent_size}), got {tuple(z.shape)}")
        per_point = torch.cat([features, z[:, None, :].expand(b, n, self.latent_size)], dim=-1)
        h = self.backbone(points, per_point, groupings)
        # Heads in the points' dtype, so bf16 autocast never reaches the pose arithmetic.
        q = F.normalize(self.q_head(h).to(points.dtype), dim=-1)
        return q, self.t_head(h).to(points.dtype)


class GraspCVAE(CVAEBase):
    """Conditional VAE over grasp poses given a point cloud with per-point features.

    Args:
        in_features: per-point input feature width C: 1 for VCGS (target flag), 0 for GraspNet
            and GraspNet-TaI.
        latent_size: latent size L (2 in the paper).
        grasp_encoding: how the encoder sees the grasp: ``"mat16"`` (released code, default)
            or ``"pose7"`` (the paper).
        latent_prior: sampling prior, ``"normal"`` (default) or ``"uniform"`` (U[-2, 2]^L).
        center_input: work on the cloud minus its centroid (translations are restored).
        gripper: gripper name for the control-point loss.
        sa_npoints, sa_radii, sa_nsamples, sa_mlps, fc_dims: PointNet++ layout, shared by the
            encoder and the decoder (see :class:`PointNet2`).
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
        fc_dims: Sequence[int] = DEFAULT_FC_DIMS,
    ) -> None:
        super().__init__(
            in_features, latent_size, grasp_encoding, latent_prior, center_input, gripper
        )
        backbone = dict(
            sa_npoints=sa_npoints,
            sa_radii=sa_radii,
            sa_nsamples=sa_nsamples,
            sa_mlps=sa_mlps,
            fc_dims=fc_dims,
        )
        self.encoder = PointNet2(self.in_features + GRASP_ENCODINGS[grasp_encoding], **backbone)  # type: ignore[arg-type]
        self.mu_head = nn.Linear(self.encoder.out_features, self.latent_size)
        self.logvar_head = nn.Linear(self.encoder.out_features, self.latent_size)
        self.decoder = GraspDecoder(self.in_features, self.latent_size, **backbone)

    # -- internals -----------------------------------------------------------------------------

    @staticmethod
    def _to_pose(q: torch.Tensor, t: torch.Tensor, centroid: torch.Tensor) -> torch.Tensor:
        rot = cast(torch.Tensor, quaternion_to_matrix(q))
        return cast(torch.Tensor, rt_to_matrix(rot, t + centroid[:, 0])).to(q.dtype)

    # -- public API ----------------------------------------------------------------------------

    def encode(
        self, points: torch.Tensor, features: torch.Tensor | None, grasps: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Posterior parameters of z given a cloud and a grasp.

        Args:
            points: (B, N, 3) points, frame F.
            features: (B, N, C) per-point features (None or (B, N, 0) when C = 0).
            grasps: (B, 4, 4) grasp poses, frame F.

        Returns:
            mu: (B, L) means; logvar: (B, L) log variances.
        """
        pc, feats, centroid = self._prepare(points, features)
        if grasps.shape != (points.shape[0], 4, 4):
            raise ValueError(
                f"grasps: expected shape ({points.shape[0]}, 4, 4), got {tuple(grasps.shape)}"
            )
        g = center_grasps(grasps, centroid)
        code = encode_grasps(g, self.grasp_encoding).to(pc.dtype)  # (B, D)
        b, n, _ = pc.shape
        per_point = torch.cat([feats, code[:, None, :].expand(b, n, code.shape[-1])], dim=-1)
        h = self.encoder(pc, per_point)
        return self.mu_head(h).to(pc.dtype), self.logvar_head(h).to(pc.dtype)

    def decode(
        self, points: torch.Tensor, features: torch.Tensor | None, z: torch.Tensor
    ) -> torch.Tensor:
        """One grasp per (cloud, latent) pair.

        Args:
            points: (B, N, 3) points, frame F.
            features: (B, N, C) per-point features (None or (B, N, 0) when C = 0).
            z: (B, L) latent codes.

        Returns:
            (B, 4, 4) grasp poses, frame F.
        """
        pc, feats, centroid = self._prepare(points, features)
        q, t = self.decoder(pc, feats, z)
        return self._to_pose(q, t, centroid)

    def forward(
        self,
        points: torch.Tensor,
        features: torch.Tensor | None,
        grasps: torch.Tensor,
        generator: torch.Generator | None = None,
    ) -> dict[str, torch.Tensor]:
        """Reconstruct grasps through the posterior.

        In training mode z = mu + sigma * eps (reparameterised); in eval mode z = mu, so the
        output is deterministic.

        Args:
            points: (B, N, 3) points, frame F.
            features: (B, N, C) per-point features (None or (B, N, 0) when C = 0).
            grasps: (B, 4, 4) target grasp poses, frame F.
            generator: optional RNG for eps.

        Returns:
            ``grasps`` (B, 4, 4) reconstructed poses in F, ``mu`` and ``logvar`` (B, L),
            ``z`` (B, L).
        """
        mu, logvar = self.encode(points, features, grasps)
        z = reparameterize(mu, logvar, self.training, generator)
        return {"grasps": self.decode(points, features, z), "mu": mu, "logvar": logvar, "z": z}

    def sample_latents(
        self, num_samples: int, generator: torch.Generator | None = None
    ) -> torch.Tensor:
        """Latent codes from the prior.

        Args:
            num_samples: S.
            generator: optional RNG.

        Returns:
            (S, L) codes, N(0, I) or U[-2, 2]^L per ``latent_prior``.
        """
        return self._latents(num_samples, None, generator)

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
        """Sample grasps on one cloud: one decoder pass per z on a copy of the cloud (the paper).

        Runs in eval mode (BatchNorm running statistics) and without gradients; the module's
        training flag is restored afterwards. FPS / ball-query indices are computed once and
        shared by every copy.

        Args:
            points: (N, 3) or (1, N, 3) points, frame F.
            features: (N, C) or (1, N, C) per-point features; None when C = 0.
            num_samples: S, grasps to draw.
            generator: optional RNG for the latents.
            chunk_size: copies decoded per pass (bounds memory: about 40 MB per copy).
            z: optional (S, L) latents to decode instead of drawing them.
            latent_scale: the prior's temperature for drawn latents (:func:`prior_latents`).

        Returns:
            (S, 4, 4) grasp poses, frame F.
        """
        points, features = one_cloud(points, features)
        if chunk_size < 1:
            raise ValueError(f"chunk_size: expected >= 1, got {chunk_size}")
        pc, feats, centroid = self._prepare(points, features)
        z = self._latents(num_samples, z, generator, latent_scale)
        out = []
        with eval_mode(self):
            groupings = self.decoder.backbone.group(pc)
            n = pc.shape[1]
            for zc in z.to(pc.dtype).split(chunk_size):
                s = zc.shape[0]
                q, t = self.decoder(
                    pc.expand(s, n, 3), feats.expand(s, n, self.in_features), zc, groupings
                )
                out.append(self._to_pose(q, t, centroid.expand(s, 1, 3)))
        if not out:
            return pc.new_zeros(0, 4, 4)
        return torch.cat(out)
