"""``python -m cgs.train`` end to end: train one epoch, resume, load, sample or score (issue 7).

Each model kind trains on the real tiny store through the Hydra config tree (the same
``run(cfg)`` the command line calls), writes ``last.ckpt``, resumes from it for one more epoch,
and the checkpoint loads with :func:`cgs.models.load_model` and is used for what it is for.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from hydra import compose

from cgs.models import CheckpointError, GraspCVAEModule, GraspEvaluatorModule, load_model
from cgs.train import run

pytestmark = pytest.mark.filterwarnings("ignore:`isinstance\\(treespec, LeafSpec\\)`")

LAYOUT = [
    "model.sa_npoints=[32,8]",
    "model.sa_nsamples=[16,16]",
    "model.sa_mlps=[[16,16],[16,32],[32,32]]",
    "model.fc_dims=[64,64]",
    "model.hidden=64",
]


def train_cfg(store: Path, out: Path, model: str, *extra: str):
    """The composed ``train`` config of a short CPU run writing into ``out``."""
    cvae_only = [] if model == "evaluator" else ["model.attention_dim=32", "model.val_samples=4"]
    return compose(
        "train",
        overrides=[
            f"model={model}",
            f"data.path={store}",
            "logger=csv",
            f"logger.save_dir={out}",
            "data.num_workers=0",
            "data.batch_size=2",
            "data.grasps_per_example=4",
            "trainer.max_epochs=1",
            "+trainer.limit_train_batches=2",
            "+trainer.limit_val_batches=1",
            "trainer.enable_progress_bar=false",
            "+trainer.enable_model_summary=false",
            f"trainer.default_root_dir={out}",
            f"trainer.callbacks.0.dirpath={out}/checkpoints",
            f"trainer.callbacks.1.dirpath={out}/checkpoints",
            f"trainer.callbacks.2.dirpath={out}/checkpoints",
            *LAYOUT,
            *cvae_only,
            *extra,
        ],
    )


def use(model: torch.nn.Module, points: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Sample 5 grasps (CVAE) or score 5 grasps (evaluator) on one cloud."""
    if isinstance(model, GraspEvaluatorModule):
        grasps = torch.eye(4).repeat(5, 1, 1)
        grasps[:, :3, 3] = points[:5]
        return model.score(points, grasps)
    feats = mask[:, None].float() if model.hparams["in_features"] else None
    return model.sample(points, feats, 5, generator=torch.Generator().manual_seed(0))


def round_trip(tiny_store: Path, tmp_path: Path, model: str, arch: str = "fast") -> None:
    metrics = run(train_cfg(tiny_store, tmp_path / "a", model, f"model.arch={arch}"))
    assert metrics["val/loss"] == metrics["val/loss"]  # finite, logged
    last = tmp_path / "a" / "checkpoints" / "last.ckpt"
    assert last.is_file()
    raw = torch.load(last, map_location="cpu", weights_only=True)  # plain types only
    assert raw["epoch"] == 0 and raw["hyper_parameters"]["arch"] == arch
    # Resume for a second epoch from last.ckpt.
    cfg = train_cfg(tiny_store, tmp_path / "b", model, f"model.arch={arch}", "trainer.max_epochs=2")
    cfg.ckpt_path = str(last)
    run(cfg)
    resumed = torch.load(tmp_path / "b" / "checkpoints" / "last.ckpt", weights_only=True)
    assert resumed["epoch"] == 1 and resumed["global_step"] == 2 * raw["global_step"]
    loaded = load_model(tmp_path / "b" / "checkpoints" / "last.ckpt")
    expected = GraspEvaluatorModule if model == "evaluator" else GraspCVAEModule
    assert type(loaded) is expected and not loaded.training
    ex = torch.load(last, weights_only=True)
    assert ex["hyper_parameters"]["input_mode"] == loaded.input_mode
    pts = torch.randn(64, 3) * 0.03
    out = use(loaded, pts, pts[:, 0] > 0)
    assert torch.isfinite(out).all()
    if model == "evaluator":
        assert out.shape == (5,) and ((out >= 0) & (out <= 1)).all()
    else:
        assert out.shape == (5, 4, 4)


@pytest.mark.parametrize("model", ["vcgs", "evaluator"])
def test_train_resume_load_use(model: str, tiny_store: Path, tmp_path: Path, hydra_ctx) -> None:
    round_trip(tiny_store, tmp_path, model)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("model", "arch"),
    [("graspnet", "fast"), ("graspnet_tai", "fast"), ("vcgs", "paper"), ("evaluator", "paper")],
)
def test_train_resume_load_use_slow(
    model: str, arch: str, tiny_store: Path, tmp_path: Path, hydra_ctx
) -> None:
    round_trip(tiny_store, tmp_path, model, arch)


def test_resume_refuses_wrong_kind_and_garbage(tiny_store: Path, tmp_path: Path, hydra_ctx) -> None:
    run(train_cfg(tiny_store, tmp_path / "ev", "evaluator"))
    ev = tmp_path / "ev" / "checkpoints" / "last.ckpt"
    cfg = train_cfg(tiny_store, tmp_path / "v", "vcgs")
    cfg.ckpt_path = str(ev)
    with pytest.raises(
        CheckpointError, match=r"expected a model of kind \['vcgs'\], got an evaluator"
    ):
        run(cfg)
    cfg = train_cfg(tiny_store, tmp_path / "p", "evaluator", "model.arch=paper")
    cfg.ckpt_path = str(ev)
    with pytest.raises(CheckpointError, match="expected a checkpoint of arch 'paper'"):
        run(cfg)
    garbage = tmp_path / "garbage.ckpt"
    garbage.write_bytes(b"not a checkpoint at all" * 10)
    cfg.ckpt_path = str(garbage)
    with pytest.raises(CheckpointError, match="expected a cgs model checkpoint"):
        run(cfg)


def test_init_weights_starts_from_a_checkpoint_and_refuses_misfits(
    tiny_store: Path, tmp_path: Path, hydra_ctx
) -> None:
    """init_weights= takes another run's weights (a fresh optimiser, epoch 0), so the model
    starts where that run ended; another kind, arch or layout is refused, naming the file."""
    import copy

    from cgs.train import init_weights

    run(train_cfg(tiny_store, tmp_path / "a", "vcgs"))
    first = tmp_path / "a" / "checkpoints" / "last.ckpt"
    cfg = train_cfg(tiny_store, tmp_path / "b", "vcgs", f"init_weights={first}")
    from hydra.utils import instantiate

    model = instantiate(cfg.model)
    before = copy.deepcopy(model.state_dict())
    init_weights(model, cfg)
    source = load_model(first).state_dict()
    assert all(torch.equal(model.state_dict()[k], source[k]) for k in source)
    assert any(not torch.equal(before[k], source[k]) for k in source)
    run(cfg)
    raw = torch.load(tmp_path / "b" / "checkpoints" / "last.ckpt", weights_only=True)
    assert raw["epoch"] == 0  # a new run, not a resumed one
    run(train_cfg(tiny_store, tmp_path / "ev", "evaluator"))
    ev = tmp_path / "ev" / "checkpoints" / "last.ckpt"
    for bad, match in [
        (train_cfg(tiny_store, tmp_path / "c", "vcgs", f"init_weights={ev}"), "kind"),
        (
            train_cfg(
                tiny_store, tmp_path / "d", "vcgs", f"init_weights={first}", "model.hidden=32"
            ),
            r"init_weights .*do not fit",
        ),
        (
            train_cfg(
                tiny_store, tmp_path / "e", "vcgs", f"init_weights={first}", "model.arch=paper"
            ),
            "expected a checkpoint of arch 'paper'",
        ),
    ]:
        with pytest.raises(CheckpointError, match=match):
            run(bad)


def test_last_ckpt_is_written_within_an_epoch_too(
    tiny_store: Path, tmp_path: Path, hydra_ctx, monkeypatch: pytest.MonkeyPatch
) -> None:
    # The run dies in its third step, before any epoch ends: the step-based callback has
    # written last.ckpt after step 2, and the epoch-based one has written nothing.
    original = GraspEvaluatorModule.training_step

    def dies_in_the_third_step(self, batch, batch_idx):
        if batch_idx == 2:
            raise RuntimeError("killed")
        return original(self, batch, batch_idx)

    monkeypatch.setattr(GraspEvaluatorModule, "training_step", dies_in_the_third_step)
    cfg = train_cfg(
        tiny_store,
        tmp_path / "a",
        "evaluator",
        "checkpoint_every_n_steps=2",
        "trainer.limit_train_batches=4",
    )
    with pytest.raises(RuntimeError, match="killed"):
        run(cfg)
    last = tmp_path / "a" / "checkpoints" / "last.ckpt"
    raw = torch.load(last, map_location="cpu", weights_only=True)
    assert raw["global_step"] == 2 and raw["epoch"] == 0
    for bad in (0, -5, 2.5, "often"):
        cfg = train_cfg(tiny_store, tmp_path / "b", "evaluator", f"checkpoint_every_n_steps={bad}")
        with pytest.raises(ValueError, match="checkpoint_every_n_steps: expected an integer >= 1"):
            run(cfg)
