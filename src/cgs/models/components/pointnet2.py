"""Pure-PyTorch PointNet++ (single-scale grouping) for the CVAE and the evaluator.

Layout follows the 6-DOF GraspNet lineage (REFERENCE section 2): two Set Abstraction (SA)
layers with farthest point sampling and ball query, one group-all SA layer, then fully connected
layers. No custom CUDA/C++ op is used: FPS and ball query come from :mod:`cgs.geometry`.

Tensors are channels-last: points ``(B, N, 3)``, per-point features ``(B, N, C)`` (``C`` may be
0), in whatever frame the caller uses (the networks built on this centre the cloud first).

CPU notes. Every shared MLP runs as one GEMM over the flattened ``(rows, channels)`` tensor with
``BatchNorm1d``, which is the same computation as a 1x1 ``Conv2d`` + ``BatchNorm2d`` over
``(B, C, M, K)`` but avoids layout changes. The first linear layer of each SA MLP is applied to
the N input points *before* grouping: ``W [x_j - c, f_j] = W [x_j, f_j] - W_xyz c``, so it costs
``N`` rows instead of ``M * K`` (exactly the same result; BatchNorm still sees grouped rows).
In eval mode each BatchNorm is folded into the linear layer before it (one fused ``addmm`` +
in-place ReLU per layer). FPS / ball-query indices depend only on xyz, so
:meth:`PointNet2.group` can be run once and the result shared by many clouds that have the same
points but different features (sampling many latents on one cloud). The time goes into the
per-neighbour MLPs (about 0.3 GMAC per 1024-point cloud), which are memory-bound on CPU.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise
from typing import cast

import torch
from torch import nn

from cgs.geometry import ball_query, farthest_point_sampling

__all__ = [
    "DEFAULT_FC_DIMS",
    "DEFAULT_SA_MLPS",
    "DEFAULT_SA_NPOINTS",
    "DEFAULT_SA_NSAMPLES",
    "DEFAULT_SA_RADII",
    "Grouping",
    "PointNet2",
    "SetAbstraction",
    "gather_points",
]

DEFAULT_SA_NPOINTS: tuple[int, ...] = (128, 32)
"""Centers picked by FPS in SA1, SA2."""
DEFAULT_SA_RADII: tuple[float, ...] = (0.02, 0.04)
"""Ball-query radii of SA1, SA2, metres."""
DEFAULT_SA_NSAMPLES: tuple[int, ...] = (64, 128)
"""Neighbours per center of SA1, SA2."""
DEFAULT_SA_MLPS: tuple[tuple[int, ...], ...] = ((64, 64, 128), (128, 128, 256), (256, 256, 512))
"""Shared-MLP widths of SA1, SA2 and the final group-all SA3."""
DEFAULT_FC_DIMS: tuple[int, ...] = (1024, 1024)
"""Fully connected widths after SA3 (BN + ReLU each)."""


def gather_points(x: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
    """Batched gather along the point axis without a Python loop.

    Args:
        x: (B, N, C) per-point values.
        idx: (B, ...) or (1, ...) int64 indices into N; a leading 1 shares the indices across
            the batch.

    Returns:
        (B, ..., C) gathered values.
    """
    b, n, c = x.shape
    if idx.shape[0] == 1 and b != 1:
        flat = idx.reshape(-1)
        return x.index_select(1, flat).reshape(b, *idx.shape[1:], c)
    if idx.shape[0] != b:
        raise ValueError(
            f"idx: expected a leading dimension of 1 or B = {b}, got shape {tuple(idx.shape)}"
        )
    offsets = (torch.arange(b, device=idx.device) * n).view(b, *([1] * (idx.ndim - 1)))
    flat = (idx + offsets).reshape(-1)
    return x.reshape(b * n, c).index_select(0, flat).reshape(*idx.shape, c)


@dataclass
class Grouping:
    """FPS and ball-query indices of one SA layer (they depend on xyz only).

    Attributes:
        centers_idx: (B, M) or (1, M) indices of the FPS centers into the layer's input points.
        neighbours_idx: (B, M, K) or (1, M, K) ball-query indices into the input points.
    """

    centers_idx: torch.Tensor
    neighbours_idx: torch.Tensor


class SetAbstraction(nn.Module):
    """One PointNet++ Set Abstraction layer (single-scale grouping, ``use_xyz``).

    Picks ``npoint`` centers by FPS, groups up to ``nsample`` neighbours within ``radius`` of
    each, expresses their xyz relative to the center, concatenates their features, runs a shared
    MLP and max-pools over the neighbours. With ``npoint=None`` it groups all points into one
    (xyz not centred, as in PointNet++'s group-all layer).

    Args:
        in_features: per-point input feature width C (xyz not counted; may be 0).
        mlp: widths of the shared MLP, e.g. ``(64, 64, 128)``.
        npoint: number of centers, or ``None`` for group-all.
        radius: ball radius, metres (ignored for group-all).
        nsample: neighbours per center (ignored for group-all).
    """

    def __init__(
        self,
        in_features: int,
        mlp: Sequence[int],
        npoint: int | None = None,
        radius: float | None = None,
        nsample: int | None = None,
    ) -> None:
        super().__init__()
        if in_features < 0:
            raise ValueError(f"in_features: expected >= 0, got {in_features}")
        if len(mlp) == 0 or any(int(w) < 1 for w in mlp):
            raise ValueError(f"mlp: expected a non-empty list of positive widths, got {list(mlp)}")
        if npoint is not None:
            if npoint < 1 or radius is None or radius <= 0 or nsample is None or nsample < 1:
                raise ValueError(
                    "npoint, radius, nsample: expected npoint >= 1, radius > 0, nsample >= 1 "
                    f"(or npoint=None for group-all), got {npoint}, {radius}, {nsample}"
                )
        self.in_features = int(in_features)
        self.npoint = None if npoint is None else int(npoint)
        self.radius = None if radius is None else float(radius)
        self.nsample = None if nsample is None else int(nsample)
        widths = [int(w) for w in mlp]
        self.out_features = widths[-1]
        # Layer 0 runs on the input points before grouping (see the module docstring); every
        # linear is bias-free because a BatchNorm follows it.
        self.first = nn.Linear(3 + self.in_features, widths[0], bias=False)
        self.linears = nn.ModuleList(
            nn.Linear(cin, cout, bias=False) for cin, cout in pairwise(widths)
        )
        self.norms = nn.ModuleList(nn.BatchNorm1d(w) for w in widths)

    @property
    def group_all(self) -> bool:
        """Whether this layer pools every point into one."""
        return self.npoint is None

    def group(self, xyz: torch.Tensor) -> Grouping | None:
        """FPS centers and ball-query neighbours of ``xyz`` (``None`` for group-all).

        Args:
            xyz: (B, N, 3) input points.

        Returns:
            The layer's :class:`Grouping`, or ``None`` when it groups all points.
        """
        if self.npoint is None:
            return None
        assert self.radius is not None and self.nsample is not None
        n = xyz.shape[1]
        if n < self.npoint:
            raise ValueError(
                f"points: SA layer with npoint={self.npoint} expected at least that many input "
                f"points, got N = {n}"
            )
        with torch.no_grad():
            centers_idx = cast(torch.Tensor, farthest_point_sampling(xyz.detach(), self.npoint))
            centers = gather_points(xyz.detach(), centers_idx)
            nbr, _ = ball_query(xyz.detach(), centers, self.radius, self.nsample)
        return Grouping(centers_idx, cast(torch.Tensor, nbr))

    def forward(
        self, xyz: torch.Tensor, features: torch.Tensor, grouping: Grouping | None = None
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Abstract a point set.

        Args:
            xyz: (B, N, 3) input points.
            features: (B, N, C) per-point features, C = ``in_features`` (may be 0).
            grouping: precomputed indices from :meth:`group` (batch 1 or B); computed if None.

        Returns:
            new_xyz: (B, M, 3) centers (M = npoint; M = 1 and all zeros for group-all).
            new_features: (B, M, mlp[-1]) pooled features.
        """
        b, n, _ = xyz.shape
        if features.shape[:2] != (b, n) or features.shape[-1] != self.in_features:
            raise ValueError(
                f"features: expected shape ({b}, {n}, {self.in_features}), "
                f"got {tuple(features.shape)}"
            )
        # In eval mode every BatchNorm is folded into the linear before it (exact up to
        # rounding), which saves one pass over the largest tensors.
        fold = not self.training
        w0 = self.first.weight
        bias0: torch.Tensor | None = None
        if fold:
            scale0, bias0 = self._bn_affine(0)
            w0 = w0 * scale0[:, None]
        per_point = torch.cat([xyz, features], dim=-1) @ w0.t()  # (B, N, W0)
        if self.group_all:
            h = self._mlp(per_point.reshape(b * n, -1), bias0)
            return xyz.new_zeros(b, 1, 3), _max_pool(h.reshape(b, n, -1)).unsqueeze(1)
        if grouping is None:
            grouping = self.group(xyz)
        assert grouping is not None
        new_xyz = gather_points(xyz, grouping.centers_idx)  # (B, M, 3)
        grouped = gather_points(per_point, grouping.neighbours_idx)  # (B, M, K, W0), fresh
        # Add -W_xyz @ center (the centred-xyz part of the first layer). Negating the small
        # (B, M, W0) term, not the grouped tensor, keeps the backward to one reduction.
        offset = new_xyz @ w0[:, :3].t().neg()  # (B, M, W0)
        if bias0 is not None:
            offset = offset + bias0
        grouped.add_(offset.unsqueeze(2))
        m, k, c = grouped.shape[1:]
        h = self._mlp(grouped.reshape(b * m * k, c), None if bias0 is None else 0.0)
        return new_xyz, _max_pool(h.reshape(b * m, k, -1)).reshape(b, m, -1)

    def _bn_affine(self, i: int) -> tuple[torch.Tensor, torch.Tensor]:
        """(scale, bias) of BatchNorm ``i`` with its running statistics."""
        bn = cast(nn.BatchNorm1d, self.norms[i])
        assert bn.running_var is not None and bn.running_mean is not None
        scale = bn.weight * torch.rsqrt(bn.running_var + bn.eps)
        return scale, bn.bias - bn.running_mean * scale

    def _mlp(self, h: torch.Tensor, bias0: torch.Tensor | float | None) -> torch.Tensor:
        """Rows after the first linear -> BN + ReLU, then the remaining Linear + BN + ReLU.

        ``bias0`` is None in training mode (BatchNorm layers run), else the folded bias of
        BatchNorm 0 still to add (0.0 when the caller already added it).
        """
        if bias0 is None:
            h = cast(nn.BatchNorm1d, self.norms[0])(h).relu_()
            for lin, bn in zip(self.linears, list(self.norms)[1:], strict=True):
                h = bn(lin(h)).relu_()
            return h
        h = (h + bias0 if isinstance(bias0, torch.Tensor) else h).relu_()
        for i, lin in enumerate(self.linears, start=1):
            scale, bias = self._bn_affine(i)
            weight = cast(nn.Linear, lin).weight * scale[:, None]
            h = torch.addmm(bias, h, weight.t()).relu_()
        return h


def _max_pool(h: torch.Tensor) -> torch.Tensor:
    """Max over dim 1 of (R, K, C). ``max`` when a gradient is needed (its backward is a scatter,
    much cheaper than ``amax``'s mask), ``amax`` otherwise (faster forward)."""
    if h.requires_grad:
        return h.max(dim=1).values
    return h.amax(dim=1)


class PointNet2(nn.Module):
    """PointNet++ feature extractor: SA layers, a group-all SA layer, then FC layers.

    The SA stack (:meth:`forward_sa`) and the FC stack (``self.fc``) are separate so that a
    caller can concatenate extra inputs (e.g. a latent code) to the global feature before FC.

    Args:
        in_features: per-point input feature width C (may be 0).
        sa_npoints: centers per SA layer (one entry per grouped SA layer).
        sa_radii: ball radii, metres, one per grouped SA layer.
        sa_nsamples: neighbours per center, one per grouped SA layer.
        sa_mlps: shared-MLP widths, one list per grouped SA layer plus one for group-all.
        fc_dims: widths of the fully connected layers (each Linear + BN + ReLU); may be empty.
    """

    def __init__(
        self,
        in_features: int,
        sa_npoints: Sequence[int] = DEFAULT_SA_NPOINTS,
        sa_radii: Sequence[float] = DEFAULT_SA_RADII,
        sa_nsamples: Sequence[int] = DEFAULT_SA_NSAMPLES,
        sa_mlps: Sequence[Sequence[int]] = DEFAULT_SA_MLPS,
        fc_dims: Sequence[int] = DEFAULT_FC_DIMS,
    ) -> None:
        super().__init__()
        n_grouped = len(sa_npoints)
        if len(sa_radii) != n_grouped or len(sa_nsamples) != n_grouped:
            raise ValueError(
                "sa_npoints, sa_radii, sa_nsamples: expected the same length, got "
                f"{len(sa_npoints)}, {len(sa_radii)}, {len(sa_nsamples)}"
            )
        if len(sa_mlps) != n_grouped + 1:
            raise ValueError(
                f"sa_mlps: expected {n_grouped + 1} MLPs (one per grouped SA layer plus "
                f"group-all), got {len(sa_mlps)}"
            )
        layers = []
        c = int(in_features)
        for npoint, radius, nsample, mlp in zip(
            sa_npoints, sa_radii, sa_nsamples, sa_mlps[:-1], strict=True
        ):
            layers.append(SetAbstraction(c, mlp, int(npoint), float(radius), int(nsample)))
            c = layers[-1].out_features
        layers.append(SetAbstraction(c, sa_mlps[-1]))
        self.sa = nn.ModuleList(layers)
        self.in_features = int(in_features)
        self.global_features = layers[-1].out_features
        fc: list[nn.Module] = []
        c = self.global_features
        for width in fc_dims:
            fc += [nn.Linear(c, int(width), bias=False), nn.BatchNorm1d(int(width)), nn.ReLU(True)]
            c = int(width)
        self.fc = nn.Sequential(*fc)
        self.out_features = c

    @property
    def min_points(self) -> int:
        """Smallest number of input points the SA stack accepts."""
        return cast(SetAbstraction, self.sa[0]).npoint or 1

    def group(self, xyz: torch.Tensor) -> list[Grouping | None]:
        """FPS / ball-query indices of every SA layer for the clouds ``xyz``.

        Args:
            xyz: (B, N, 3) input points (B is usually 1, to share across copies).

        Returns:
            One :class:`Grouping` (or ``None`` for group-all) per SA layer.
        """
        out: list[Grouping | None] = []
        for layer in self.sa:
            g = cast(SetAbstraction, layer).group(xyz)
            out.append(g)
            if g is not None:
                xyz = gather_points(xyz, g.centers_idx)
        return out

    def forward_sa(
        self,
        xyz: torch.Tensor,
        features: torch.Tensor,
        groupings: Sequence[Grouping | None] | None = None,
    ) -> torch.Tensor:
        """Global feature of each cloud from the SA stack (no FC layers).

        Args:
            xyz: (B, N, 3) points.
            features: (B, N, C) per-point features (C = ``in_features``, may be 0).
            groupings: indices from :meth:`group` for batch 1 or B, or None to compute them.

        Returns:
            (B, ``global_features``) global features.
        """
        if xyz.ndim != 3 or xyz.shape[-1] != 3:
            raise ValueError(f"points: expected shape (B, N, 3), got {tuple(xyz.shape)}")
        if xyz.shape[1] < self.min_points:
            raise ValueError(
                f"points: expected at least {self.min_points} points per cloud, got "
                f"N = {xyz.shape[1]}"
            )
        if groupings is not None and len(groupings) != len(self.sa):
            raise ValueError(f"groupings: expected {len(self.sa)} entries, got {len(groupings)}")
        for i, layer in enumerate(self.sa):
            xyz, features = layer(xyz, features, None if groupings is None else groupings[i])
        return features[:, 0]

    def forward(
        self,
        xyz: torch.Tensor,
        features: torch.Tensor,
        groupings: Sequence[Grouping | None] | None = None,
    ) -> torch.Tensor:
        """Feature vector of each cloud.

        Args:
            xyz: (B, N, 3) points.
            features: (B, N, C) per-point features (C = ``in_features``, may be 0).
            groupings: indices from :meth:`group` for batch 1 or B, or None to compute them.

        Returns:
            (B, ``out_features``) features.
        """
        return self.fc(self.forward_sa(xyz, features, groupings))
