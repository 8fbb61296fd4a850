"""LightningModule training the grasp CVAE (VCGS, GraspNet, GraspNet-TaI).

Batches are dicts of tensors from the DataModule: ``points`` (B, N, 3), ``features`` (B, N, C)
(C = 1 target flag for ``vcgs``, C = 0 for ``graspnet`` and ``tai``), ``grasps`` (B, G, 4, 4)
G positive grasps per example in the frame of ``points`` ((B, 4, 4) is read as G = 1).
Validation also reads ``view_points`` (B, N, 3) and ``view_mask`` (B, N), the whole view and
its target area in the same frame (``points`` / ``target_mask`` when absent), to measure where
sampled grasps land.

Two architectures (``arch``): ``paper`` runs one PointNet++ per grasp
(:class:`~cgs.models.components.cvae.GraspCVAE`, the faithful reference); ``fast`` runs one
backbone pass per cloud for all its grasps (:class:`~cgs.models.components.onepass.OnePassCVAE`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, cast

import torch

from cgs.geometry import center_points
from cgs.models._base import ARCHS, FORMAT_VERSION, GraspModule, per_grasp_copies, plain_hparams
from cgs.models.components.cvae import GraspCVAE, gripper_penetration
from cgs.models.components.onepass import OnePassCVAE
from cgs.models.components.pointnet2 import (
    DEFAULT_FC_DIMS,
    DEFAULT_SA_MLPS,
    DEFAULT_SA_NPOINTS,
    DEFAULT_SA_NSAMPLES,
    DEFAULT_SA_RADII,
)

__all__ = ["ARCHS", "CVAE_INPUT_MODES", "GraspCVAEModule", "landing_shares"]

CVAE_INPUT_MODES: tuple[str, ...] = ("vcgs", "graspnet", "tai")
"""Data modes a CVAE trains on: the flagged cloud, the whole cloud, the target points only."""


def landing_shares(
    grasps: torch.Tensor,
    view_points: torch.Tensor,
    view_mask: torch.Tensor,
    d_target: float = 0.02,
    d_object: float = 0.01,
    gripper: str = "panda",
) -> tuple[torch.Tensor, torch.Tensor]:
    """Where sampled grasps land: on the target area, on the object.

    A grasp is on the target area when its center grasp point lies within ``d_target`` of a
    target point (the paper's rule), on the object when within ``d_object`` of any cloud point.

    Args:
        grasps: (B, S, 4, 4) sampled grasp poses, frame F.
        view_points: (B, N, 3) the clouds, frame F.
        view_mask: (B, N) bool target areas.
        d_target: metres.
        d_object: metres.
        gripper: gripper name giving the center point.

    Returns:
        on_target, on_object: (B, S) bool.
    """
    centres = center_points(grasps.float(), gripper)  # (B, S, 3)
    dist = torch.cdist(centres, view_points.float())  # (B, S, N)
    inf = torch.tensor(float("inf"), dtype=dist.dtype)
    to_target = torch.where(view_mask[:, None, :], dist, inf).amin(-1)
    return to_target <= d_target, dist.amin(-1) <= d_object


class GraspCVAEModule(GraspModule):
    """Loss, logging and optimiser around the grasp CVAE (``arch`` ``fast`` or ``paper``).

    Every argument is a plain type and is saved by ``save_hyperparameters()``, so
    ``GraspCVAEModule.load_from_checkpoint(path)`` rebuilds the network without Hydra.

    Args:
        input_mode: which data the DataModule must serve: ``"vcgs"``, ``"graspnet"``, ``"tai"``.
        arch: ``"fast"`` (one backbone pass per cloud) or ``"paper"`` (one per grasp).
        in_features: per-point feature width C (1 for vcgs, 0 for graspnet / tai).
        latent_size: L.
        grasp_encoding: ``"mat16"`` (released code, default) or ``"pose7"`` (paper).
        latent_prior: ``"normal"`` (default) or ``"uniform"`` (U[-2, 2]^L) for sampling.
        kl_weight: alpha, the KL weight (0.01 as in the released code).
        lr: Adam learning rate.
        betas: Adam betas.
        weight_decay: Adam weight decay.
        constant_epochs: epochs at the full learning rate before the linear decay.
        decay_epochs: epochs of linear decay to 0 after that; 0 disables the schedule.
        center_input: centre each cloud on its centroid inside the network.
        gripper: gripper name for the control points.
        sa_npoints, sa_radii, sa_nsamples, sa_mlps: PointNet++ SA layout.
        fc_dims: FC widths after the SA stack (``paper`` only).
        hidden: MLP width of the encoder and decoder (``fast`` only).
        attention: the decoder attends to the SA centres (``fast`` only).
        attention_dim: attention width (``fast`` only).
        attention_heads: attention heads (``fast`` only).
        num_points: N, points per cloud the network was trained on (samplers resample to it).
        val_samples: grasps sampled per validation cloud for the landing metrics (0: none).
        val_sample_clouds: clouds per validation batch sampled on (0: all of them).
        on_target_d: a sampled grasp is on the target area within this distance, metres.
        on_object_d: a sampled grasp is on the object within this distance, metres.
        collision_weight: weight of the collision penalty (``fast`` only; 0: none, the
            paper's ELBO): ``collision_samples`` grasps per cloud decoded from prior latents
            (what sampling gives), and the depth of the object's whole-surface points
            (``data.object_points``) inside their open gripper's boxes, summed per grasp
            (:func:`gripper_penetration`, per 1024 points) and averaged, is added to the loss.
            The unseen side of a view is in those points, so the network learns to keep its
            grasps out of what it cannot see. Logs ``*/penetration`` and
            ``*/collides_object`` (the share of those grasps holding any point).
        collision_samples: prior grasps per cloud for the penalty.
        collision_margin: the gripper boxes grown by this many metres for the penalty.
        landing_weight: with the collision penalty, the weight of a second one on the same
            prior grasps: how far (metres) each one's center point lies beyond ``on_target_d``
            of the target area (vcgs, tai; of the cloud within ``on_object_d`` for graspnet),
            averaged. Every positive lands there, so it costs them nothing; without it the
            collision penalty alone moves half the sampled grasps off the object within an
            epoch (``procedural650``, 2026-12-24: validation on-target share 0.92 -> 0.46).
            Logs ``*/off_target`` (the mean distance beyond).
        format_version: checkpoint format (set by the code, not by users).
    """

    def __init__(
        self,
        input_mode: str = "vcgs",
        arch: str = "fast",
        in_features: int = 1,
        latent_size: int = 2,
        grasp_encoding: str = "mat16",
        latent_prior: str = "normal",
        kl_weight: float = 0.01,
        lr: float = 2e-4,
        betas: Sequence[float] = (0.9, 0.999),
        weight_decay: float = 0.0,
        constant_epochs: int = 100,
        decay_epochs: int = 0,
        center_input: bool = True,
        gripper: str = "panda",
        sa_npoints: Sequence[int] = DEFAULT_SA_NPOINTS,
        sa_radii: Sequence[float] = DEFAULT_SA_RADII,
        sa_nsamples: Sequence[int] = DEFAULT_SA_NSAMPLES,
        sa_mlps: Sequence[Sequence[int]] = DEFAULT_SA_MLPS,
        fc_dims: Sequence[int] = DEFAULT_FC_DIMS,
        hidden: int = 256,
        attention: bool = True,
        attention_dim: int = 64,
        attention_heads: int = 4,
        num_points: int = 1024,
        val_samples: int = 16,
        val_sample_clouds: int = 0,
        on_target_d: float = 0.02,
        on_object_d: float = 0.02,
        collision_weight: float = 0.0,
        collision_samples: int = 32,
        collision_margin: float = 0.0,
        landing_weight: float = 0.0,
        format_version: int = FORMAT_VERSION,
    ) -> None:
        hp = plain_hparams(locals())
        super().__init__()
        if kl_weight < 0:
            raise ValueError(f"kl_weight: expected >= 0, got {kl_weight}")
        if (
            not collision_weight >= 0
            or not collision_margin >= 0
            or collision_samples < 1
            or not landing_weight >= 0
        ):
            raise ValueError(
                "collision_weight, collision_margin, collision_samples, landing_weight: expected "
                f">= 0, >= 0, >= 1, >= 0, got {collision_weight}, {collision_margin}, "
                f"{collision_samples}, {landing_weight}"
            )
        if collision_weight > 0 and arch != "fast":
            raise ValueError(
                f"collision_weight: the collision penalty needs arch 'fast' (one backbone pass "
                f"serves the prior grasps), got arch {arch!r} with collision_weight "
                f"{collision_weight}"
            )
        if val_samples < 0 or val_sample_clouds < 0 or num_points < 1:
            raise ValueError(
                "val_samples, val_sample_clouds, num_points: expected >= 0, >= 0, >= 1, got "
                f"{val_samples}, {val_sample_clouds}, {num_points}"
            )
        self._save_checked_hparams(hp, CVAE_INPUT_MODES, "a CVAE")
        nets = {"fast": OnePassCVAE, "paper": GraspCVAE}
        self.net = cast(OnePassCVAE | GraspCVAE, self._build_net(hp, nets))

    def forward(
        self, points: torch.Tensor, features: torch.Tensor | None, grasps: torch.Tensor
    ) -> dict[str, torch.Tensor]:
        """Reconstruct grasps through the posterior.

        Args:
            points: (B, N, 3) points, frame F.
            features: (B, N, C) features (None when C = 0).
            grasps: (B, G, 4, 4) target grasps, frame F, or (B, 4, 4) for G = 1.

        Returns:
            ``grasps``, ``mu``, ``logvar``, ``z`` shaped like the input grasps' leading dims.
        """
        single = grasps.ndim == 3
        g4 = grasps[:, None] if single else grasps
        b, gsz = g4.shape[:2]
        if isinstance(self.net, OnePassCVAE):
            out = self.net(points, features, g4)
        else:
            # One PointNet++ per grasp: every grasp gets its own copy of its cloud.
            pts = per_grasp_copies(points, gsz)
            feats = None if features is None else per_grasp_copies(features, gsz)
            flat = self.net(pts, feats, g4.reshape(b * gsz, 4, 4))
            out = {k: v.reshape(b, gsz, *v.shape[1:]) for k, v in flat.items()}
        if single:
            out = {k: v[:, 0] for k, v in out.items()}
        return out

    def _check_batch(self, batch: dict[str, Any]) -> None:
        for key in ("points", "features", "grasps"):
            if key not in batch:
                raise KeyError(
                    f"batch: expected keys points, features, grasps for input_mode "
                    f"{self.input_mode!r}, missing {key!r} (got {sorted(batch)})"
                )

    def _step(self, batch: dict[str, Any], stage: str) -> torch.Tensor:
        self._check_batch(batch)
        grasps = batch["grasps"]
        g4 = grasps[:, None] if grasps.ndim == 3 else grasps
        weight = float(self.hparams.get("collision_weight", 0.0))
        if weight > 0:
            if "object_points" not in batch:
                raise KeyError(
                    "batch: model.collision_weight > 0 needs 'object_points' (the object's "
                    "whole surface): set data.object_points, e.g. 1024"
                )
            assert isinstance(self.net, OnePassCVAE)
            out = self.net(
                batch["points"],
                batch["features"],
                g4,
                num_prior=int(self.hparams.get("collision_samples", 32)),
            )
            prior = out.pop("prior_grasps")
        else:
            out = self(batch["points"], batch["features"], g4)
        terms = self.net.loss(
            {k: v.reshape(-1, *v.shape[2:]) for k, v in out.items()},
            g4.reshape(-1, 4, 4),
            float(self.hparams["kl_weight"]),
        )
        if weight > 0:
            surface = batch["object_points"]
            depth = gripper_penetration(
                prior,
                surface,
                str(self.hparams["gripper"]),
                float(self.hparams.get("collision_margin", 0.0)),
            ) * (1024.0 / surface.shape[1])
            terms["penetration"] = depth.mean()
            terms["collides_object"] = (depth.detach() > 0).float().mean()
            terms["loss"] = terms["loss"] + weight * terms["penetration"]
            landing = float(self.hparams.get("landing_weight", 0.0))
            if landing > 0:
                terms["off_target"] = self._off_target(batch, prior)
                terms["loss"] = terms["loss"] + landing * terms["off_target"]
        b = int(g4.shape[0] * g4.shape[1])
        on_step = stage == "train"
        for name, value in terms.items():
            self.log(
                f"{stage}/{name}",
                value,
                batch_size=b,
                on_step=on_step,
                on_epoch=True,
                prog_bar=name == "loss",
                sync_dist=True,
            )
        return terms["loss"]

    def _off_target(self, batch: dict[str, Any], grasps: torch.Tensor) -> torch.Tensor:
        """Mean distance (metres) of the (B, S) grasps' center points beyond ``on_target_d``
        of the target area of the view (graspnet: beyond ``on_object_d`` of the view)."""
        view = batch["view_points"] if "view_points" in batch else batch["points"]
        if self.input_mode == "graspnet":
            area = torch.ones(view.shape[:2], dtype=torch.bool, device=view.device)
            d = float(self.hparams["on_object_d"])
        else:
            area = batch.get("view_mask", batch.get("target_mask"))
            if area is None:
                raise KeyError("batch: model.landing_weight needs 'view_mask' or 'target_mask'")
            area = area.bool()
            d = float(self.hparams["on_target_d"])
        centres = center_points(grasps, str(self.hparams["gripper"]))  # (B, S, 3)
        dist = torch.cdist(centres, view.to(centres.dtype))
        dist = dist.masked_fill(~area[:, None, :], float("inf")).amin(-1)
        return (dist - d).clamp_min(0).mean()

    def training_step(self, batch: dict[str, Any], batch_idx: int) -> torch.Tensor:
        """One optimisation step's loss; logs ``train/loss``, ``train/recon``, ``train/kl``."""
        return self._step(batch, "train")

    def validation_step(self, batch: dict[str, Any], batch_idx: int) -> torch.Tensor:
        """Validation loss (z = mu) and where sampled grasps land.

        Logs ``val/loss``, ``val/recon``, ``val/kl`` and, with ``val_samples > 0``, ``val/on_target`` (share of sampled grasps whose
        center is within ``on_target_d`` of the target area), ``val/on_object`` (within
        ``on_object_d`` of the cloud) and ``val/collides`` (their open gripper holds points of
        the view).
        """
        loss = self._step(batch, "val")
        s = int(self.hparams["val_samples"])
        if s > 0 and ("view_mask" in batch or "target_mask" in batch):
            on_t, on_o, hit = self.landing(batch, s, collides=True)
            for name, v in (("on_target", on_t), ("on_object", on_o), ("collides", hit)):
                self.log(
                    f"val/{name}",
                    v.float().mean(),
                    batch_size=v.numel(),
                    on_epoch=True,
                    prog_bar=name == "on_target",
                    sync_dist=True,
                )
        return loss

    @torch.no_grad()
    def landing(
        self, batch: dict[str, Any], num_samples: int, seed: int = 0, collides: bool = False
    ) -> tuple[torch.Tensor, ...]:
        """Sample ``num_samples`` grasps per cloud of a batch and say where they land.

        Returns:
            on_target, on_object: (B', S) bool, B' = the clouds sampled on
            (``val_sample_clouds``, or all); with ``collides``, a third (B', S) bool: the open
            gripper's boxes hold points of the view (:func:`gripper_penetration` > 0).
        """
        self._check_batch(batch)
        pts, feats = batch["points"], batch["features"]
        view = batch.get("view_points", pts)
        mask = batch.get("view_mask", batch.get("target_mask"))
        if mask is None:
            raise KeyError("batch: expected 'view_mask' or 'target_mask' for the landing metrics")
        cap = int(self.hparams["val_sample_clouds"]) or pts.shape[0]
        pts, feats, view, mask = pts[:cap], feats[:cap], view[:cap], mask[:cap]
        gen = torch.Generator(device=pts.device).manual_seed(seed)
        c = self.net.in_features
        if isinstance(self.net, OnePassCVAE):
            grasps = self.net.sample_batch(pts, feats if c else None, num_samples, gen)
        else:
            grasps = torch.stack(
                [
                    self.net.sample(p, f if c else None, num_samples, gen)
                    for p, f in zip(pts, feats, strict=True)
                ]
            )
        shares = landing_shares(
            grasps,
            view,
            mask.bool(),
            float(self.hparams["on_target_d"]),
            float(self.hparams["on_object_d"]),
            str(self.hparams["gripper"]),
        )
        if not collides:
            return shares
        hit = gripper_penetration(grasps, view, str(self.hparams["gripper"])) > 0
        return (*shares, hit)

    def sample(
        self,
        points: torch.Tensor,
        features: torch.Tensor | None = None,
        num_samples: int = 100,
        generator: torch.Generator | None = None,
        chunk_size: int = 100,
        latent_scale: float = 1.0,
    ) -> torch.Tensor:
        """Sample grasps on one cloud; see :meth:`GraspCVAE.sample` / :meth:`OnePassCVAE.sample`.

        Args:
            points: (N, 3) or (1, N, 3) points, frame F.
            features: (N, C) or (1, N, C) features; None when C = 0.
            num_samples: S.
            generator: optional RNG for the latents.
            chunk_size: copies decoded per pass (``paper`` only).
            latent_scale: the prior's temperature: latents drawn from N(0, latent_scale^2 I)
                (:func:`~cgs.models.components.cvae.prior_latents`); 1 is the prior.

        Returns:
            (S, 4, 4) grasp poses, frame F.
        """
        return self.net.sample(
            points, features, num_samples, generator, chunk_size, latent_scale=latent_scale
        )
