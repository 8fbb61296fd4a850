"""Rebuild the shipped models from nothing: ``make pretrained``.

1. The default training store (``conf/train_store/procedural650.yaml``: 650 procedural objects
   of the 31 families that are not held out, about 500 stored, free and tabletop views) is
   generated on first use by ``python -m cgs.train`` (resumable, cached in
   ``~/.cache/cgs/stores/``; its labels ship, so only what the cache lacks is simulated). Beside it, the
   48 built-in objects (``conf/train_store/builtin48.yaml``, :data:`BUILTIN_STORE`) and the
   ACRONYM sample (``--acronym``, default ``../shared/data/acronym``: the mug with its 2000
   FleX-labelled grasps, :data:`ACRONYM_STORE`) are served through ``data.extra_paths``;
   without the ACRONYM folder the models train on the generated stores alone (said in the log
   and the cards).
2. Each model trains with the command printed (and written into its model card), in a fixed run
   folder ``runs/pretrained/<model>``: rerunning after an interruption resumes from its
   ``last.ckpt``; a finished model is skipped.
3. Its last checkpoint is exported without optimiser state to ``src/cgs/pretrained/<name>.ckpt``
   with a model card ``<name>.md`` (command, config, data hash and size, code commit, training
   time, final validation metrics) and training curves ``experiments/training/<name>_curves.png``.
4. ``experiments/training/heldout.py`` then measures the shipped models on the store's held-out
   test objects.

``--steps`` and ``--epochs`` size the run (default: :data:`EPOCHS` epochs of 100 steps of
8 clouds x 128 grasps per model, 1.2-2.0 x 10^6 grasp examples each: what the shipped models
got). The trainings run one after the other. With ``--init`` (stage 2 alone) on ``procedural650``
(2026-12-24, the 2-core machine) they took vcgs 22 min, graspnet about 62 (beside other jobs),
graspnet_tai 15 and the evaluator 28, plus the on-policy labelling's convex decompositions of its
126 objects (40 min on a store rebuilt from its shipped labels; cached in the store after) and
the default store's build (about 25 min from its shipped labels, the built-in one about 10);
from nothing, stage 1 adds about an hour, so the whole command takes about 4 h, a loaded machine
proportionally longer.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "src"))

MODELS = {
    "vcgs": "vcgs",
    "graspnet": "graspnet",
    "graspnet_tai": "graspnet_tai",
    "evaluator": "evaluator",
}
"""Shipped name -> ``model=`` config, in training order: the evaluator comes last, since it
learns from the trained samplers' own grasps (:data:`ONPOLICY`)."""

ONPOLICY: dict[str, Any] = {
    "samplers": ["vcgs", "graspnet", "graspnet_tai"],
    "objects": None,
    "examples": 2,
    "grasps": 24,
    "snap": True,
}
"""The evaluator's on-policy data (``python -m cgs.data.onpolicy``): each shipped sampler's raw
grasps on ``examples`` target areas of ``objects`` objects of the store, evenly spaced over its
rows (None: every object), ``grasps`` per area, snapped free as the shipped samplers score them
(``snap``, :mod:`cgs.sampling.snap`), shake-tested; written to ``<runs>/onpolicy`` (resumable)
before the evaluator trains. The shake test needs each object's CoACD hulls, which a store
rebuilt from its shipped labels has not made (0.1 s to minutes per object on the 2 cores,
cached under ``<store>/cache``; :func:`cgs.data.onpolicy.prefetch_hulls` makes them two at a
time first): every one of procedural650's 502 objects since the eighth round (the fifth,
2026-12-24, labelled a quarter, 126; the seventh half, 251)."""

ONPOLICY_MIX = "[0.2,0.25,0.2,0.35]"
"""``data.evaluator_mix`` of the evaluator: positives, hard negatives, simulated negatives and
the samplers' own grasps."""

EPOCHS = {"vcgs": 20, "evaluator": 12, "graspnet": 16, "graspnet_tai": 12}
"""Epochs of ``--steps`` (100) steps of each stage of each model (``--epochs`` overrides them
all): what fits the 2-hour budget on a 2-core machine with the stores."""

SETTLE = {"vcgs": 8, "graspnet": 4, "graspnet_tai": 4, "evaluator": 3}
"""Epochs of a last stage per model (run folder ``<runs>/<model>_settle``), from the main
stage's last weights, with the learning rate decaying linearly from the model's ``lr`` towards
0 (``model.constant_epochs=0 model.decay_epochs=N``: epoch ``e`` at ``1 - (e + 1) / (N + 1)``
of it). At the main stage's constant 1e-3, vcgs's validation on-target share swung between
0.69 and 0.96 from one epoch to the next on ``procedural650`` (2026-12-24, recon still falling),
so its last checkpoint was a random point of that swing; the decay settles it. 0: no such stage;
``--epochs`` (a schedule of one's own) skips it.
The on-policy data of the evaluator (:data:`ONPOLICY`) comes from the samplers shipped when it
runs."""

COLLISION: dict[str, dict[str, float]] = {}
"""An optional third stage per model (run folder ``<runs>/<model>_collision``), from the settle
stage's last weights: the collision penalty (``model.collision_weight``: prior-sampled grasps'
depth in the object's whole surface, ``data.object_points`` points of the union of its stored
views; ``model.landing_weight``: how far their center points land beyond 2 cm of the target
area) at the model's ``lr`` for ``constant_epochs``, then decaying over the rest of ``epochs``.
Empty as shipped. Tried for vcgs on 2026-12-24 as ``{"epochs": 10, "constant_epochs": 3,
"weight": 0.5, "landing_weight": 10.0, "object_points": 1024}`` (12.2 min): the validation share
of sampled grasps holding points of the view fell from 0.84 to 0.41 and the on-target share rose
from 0.92 to 0.99, but on the tuning set the shake test held fewer of its grasps (top 10 and
random 10: ``experiments/grasp_quality/collision/``): they traded collisions for grasps that
close on nothing, so it was not shipped. ``--epochs`` skips it, as it skips ``SETTLE``."""

STAGE1 = ["train_store=builtin48"]
"""Stage 1 (skipped with ``--init``): each network first learns on the 48 built-in objects
and the mug alone. From scratch on the procedural store the CVAEs collapse onto the mean grasp
(KL ~ 0, 15 % of sampled grasps on the object after 900 steps), while on the built-in
primitives they learn to point at the cloud within 200 steps (97 % on target); stage 2 then
trains on all three stores from the stage-1 weights (``cgs.train init_weights=``)."""

MODEL_OVERRIDES = {
    "evaluator": ["data.grasps_per_example=512", f"data.evaluator_mix={ONPOLICY_MIX}"]
}
"""Per-model ``cgs.train`` overrides: the evaluator's per-grasp head is cheap beside its
backbone pass, so 512 grasps per cloud give it 3x the examples per second of 128."""

BUILTIN_STORE = "builtin48"
"""``conf/train_store/<name>.yaml`` of the store of built-in objects served beside the default."""

ACRONYM_STORE = "~/.cache/cgs/stores/acronym-mug-v3"
"""Where the ACRONYM sample's store is cached (``python -m cgs.generate objects=acronym ...``)."""


def acronym_store(root: Path, env: dict[str, str]) -> Path | None:
    """Build (or reuse) the store of the ACRONYM sample under ``root``; None when it is absent.

    Its grasps and FleX labels are imported, not simulated; views and target areas follow the
    default training store (16 views); the perturbed hard negatives are shake-tested.
    """
    if not any(root.glob("grasps/*.h5")):
        print(f"no ACRONYM sample under {root}: training on the built-in store only", flush=True)
        return None
    out = Path(ACRONYM_STORE).expanduser()
    cmd = [
        sys.executable,
        "-m",
        "cgs.generate",
        "objects=acronym",
        f"objects.root={root}",
        "render.views=16",
        "grasps.hard_negatives=100",
        "workers=1",
        f"out={out}",
    ]
    print("$", " ".join(["python", *cmd[1:]]), flush=True)
    subprocess.run(cmd, cwd=REPO, env=env, check=True)
    return out


def builtin_store(env: dict[str, str]) -> str:
    """Build (or reuse) the store of :data:`BUILTIN_STORE`; returns its path as configured."""
    from omegaconf import OmegaConf

    node = OmegaConf.load(REPO / "conf" / "train_store" / f"{BUILTIN_STORE}.yaml")
    code = (
        "import logging, sys; from omegaconf import OmegaConf; from cgs.train import ensure_store; "
        "logging.basicConfig(level=logging.INFO); "
        "ensure_store(OmegaConf.create(sys.argv[1]))"
    )
    cmd = [sys.executable, "-c", code, json.dumps(OmegaConf.to_container(node))]
    print(f"$ (the store of conf/train_store/{BUILTIN_STORE}.yaml at {node.path})", flush=True)
    subprocess.run(cmd, cwd=REPO, env=env, check=True)
    return str(node.path)


def main_store() -> Path:
    """The default training store's path (``train_store`` in ``conf/train.yaml``)."""
    from omegaconf import OmegaConf

    defaults = OmegaConf.to_container(OmegaConf.load(REPO / "conf" / "train.yaml").defaults)
    name = next(d["train_store"] for d in defaults if isinstance(d, dict) and "train_store" in d)
    node = OmegaConf.load(REPO / "conf" / "train_store" / f"{name}.yaml")
    return Path(str(node.path)).expanduser()


def onpolicy_grasps(out: Path, env: dict[str, str], args: argparse.Namespace) -> Path:
    """Label the trained samplers' own grasps on the default store (resumes; see ONPOLICY).
    The store must exist: the samplers' training built it."""
    cmd = [
        sys.executable,
        "-m",
        "cgs.data.onpolicy",
        str(main_store()),
        str(out),
        "--samplers",
        *ONPOLICY["samplers"],
        *(["--objects", str(ONPOLICY["objects"])] if ONPOLICY["objects"] else []),
        "--examples",
        str(ONPOLICY["examples"]),
        "--grasps",
        str(ONPOLICY["grasps"]),
        "--seed",
        str(args.seed),
        *(["--snap"] if ONPOLICY["snap"] else []),
    ]
    print("$", shlex.join(["python", *cmd[1:]]), flush=True)
    subprocess.run(cmd, cwd=REPO, env=env, check=True)
    return out


def git_commit() -> str:
    try:
        return subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=REPO, capture_output=True, text=True, timeout=10
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def train_command(
    model: str, run_dir: Path, args: argparse.Namespace, stage1: bool = False
) -> list[str]:
    """The ``cgs.train`` command of one model; stage 1 has no on-policy data yet, so the
    evaluator takes the store's three kinds of grasps (the default ``data.evaluator_mix``)."""
    overrides = MODEL_OVERRIDES.get(model, [])
    if stage1:
        overrides = [o for o in overrides if not o.startswith("data.evaluator_mix=")]
    return [
        "python",
        "-m",
        "cgs.train",
        f"model={MODELS[model]}",
        f"trainer.max_epochs={args.epochs or EPOCHS[model]}",
        f"+trainer.limit_train_batches={args.steps}",
        f"+trainer.limit_val_batches={args.val_batches}",
        "trainer.log_every_n_steps=5",
        "logger=csv",
        f"logger.save_dir={run_dir}",
        f"hydra.run.dir={run_dir}",
        f"seed={args.seed}",
        *overrides,
        *args.extra,
    ]


def plot_curves(run_dir: Path, out: Path, title: str) -> None:
    """Training and validation curves from the CSV logger's metrics.csv."""
    import csv

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = sorted(run_dir.glob("csv/version_*/metrics.csv"))
    rows = [r for f in files for r in csv.DictReader(f.open())]
    keys = sorted({k for r in rows for k, v in r.items() if v and k.startswith(("train/", "val/"))})
    keys = [k for k in keys if not k.endswith("_epoch") and k != "train/loss_step"]
    fig, axes = plt.subplots(1, len(keys), figsize=(3.2 * len(keys), 2.8), squeeze=False)
    for ax, k in zip(axes[0], keys, strict=True):
        pts = [(int(r["step"]), float(r[k])) for r in rows if r.get(k)]
        pts.sort()
        ax.plot(
            [p[0] for p in pts], [p[1] for p in pts], marker="." if k.startswith("val") else None
        )
        ax.set_title(k, fontsize=9)
        ax.set_xlabel("step", fontsize=8)
        ax.tick_params(labelsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=90)
    plt.close(fig)


def store_facts(store_path: Path) -> dict:
    from cgs.data.store import CongStore, read_store_attrs

    attrs = read_store_attrs(store_path)
    size = sum(p.stat().st_size for p in store_path.rglob("*") if p.is_file())
    summary = attrs.get("summary", {})
    return {
        "path": str(store_path),
        "config_hash": attrs.get("config_hash"),
        "bytes": size,
        "examples": summary.get("examples"),
        "objects": summary.get("objects") or CongStore(store_path).counts["objects"],
        "label_method": attrs.get("label_method"),
        "code_version": attrs.get("code_version"),
        "created": attrs.get("created"),
    }


def write_card(
    name: str,
    run_dir: Path,
    command: list[str],
    seconds: float,
    facts: dict,
    extra: list[dict] | None = None,
    load: str = "not recorded",
    init: Path | None = None,
    before: list[list[str]] | None = None,
) -> None:
    from omegaconf import OmegaConf

    from cgs.models import load_model

    extra = extra or []
    cfg = OmegaConf.load(run_dir / ".hydra" / "config.yaml")
    metrics = json.loads((run_dir / "metrics.json").read_text())
    model = load_model(REPO / "src" / "cgs" / "pretrained" / f"{name}.ckpt")
    params = sum(p.numel() for p in model.parameters())
    size = (REPO / "src" / "cgs" / "pretrained" / f"{name}.ckpt").stat().st_size
    val = {k: round(v, 4) for k, v in sorted(metrics.items()) if k.startswith("val/")}
    sim_note = f"\n  {SIM_NOTE}" if SIM_NOTE else ""
    if init is None:
        init_line = "nothing (random weights)"
    else:
        import hashlib

        digest = hashlib.sha256(Path(init).read_bytes()).hexdigest()[:16]
        init_line = (
            f"`{init}` (sha256 `{digest}`; `init_weights=`: stage 1 of `STAGE1` in "
            "`experiments/training/pretrained.py`, or the `--init` folder)"
        )
    extra_lines = "".join(
        f"\n- **Also trained on** `{e['path']}` (`data.extra_paths`), config hash "
        f"`{e['config_hash']}`, {e['bytes'] / 1e6:.1f} MB, {e['examples']} examples, "
        f"{e['objects']} object(s), labels `{e['label_method']}`."
        for e in extra
    )
    before_line = ""
    for k, earlier in enumerate(reversed(before or [])):
        stage = "the main stage" if k == len(before or []) - 1 else "the stage"
        before_line += (
            f"\n  {'after' if k == 0 else 'which ran after'} {stage} `{shlex.join(earlier)}` "
            "(its last weights are the `init_weights` of the command above it; `SETTLE` and "
            "`COLLISION` in `experiments/training/pretrained.py`)"
        )
    card = f"""# Model card: {name} (cgs pretrained model)

- **Model**: `{cfg.model._target_}` input_mode `{cfg.model.input_mode}`, arch `{cfg.model.arch}`,
  {params:,} parameters; file `{name}.ckpt`, {size / 1e6:.1f} MB (weights + hyperparameters only).
- **Command** (from the repository root; `make pretrained` runs it):
  `{shlex.join(command)}`{before_line}
- **Data**: `{facts["path"]}`, data hash (the store's config hash) `{facts["config_hash"]}`, {facts["bytes"] / 1e6:.1f} MB,
  {facts["examples"]} examples, labels `{facts["label_method"]}` (shake test `conf/sim/paper.yaml`
  as of {facts["code_version"]}; store created {facts["created"]}).{sim_note}{extra_lines}
- **Initialised from** {init_line}.
- **Commit** (the code when this card was written, after the run): `{git_commit()}`.
- **Training time**: {seconds / 60:.1f} min wall on a 2-core CPU (load average {load} while it ran), seed
  {cfg.seed}, {cfg.trainer.max_epochs} epochs x {cfg.trainer.limit_train_batches} steps of
  {cfg.data.batch_size} clouds x {cfg.data.grasps_per_example} grasps.
- **Final validation metrics** (val objects, {cfg.trainer.limit_val_batches} batches): `{json.dumps(val)}`
- **Curves**: `experiments/training/{name}_curves.png`. Held-out test objects:
  `experiments/training/README.md`.

Full config (`.hydra/config.yaml` of the run):

```yaml
{OmegaConf.to_yaml(cfg).strip()}
```
"""
    # Paths relative to the repository root and the home folder: the card reads the same on
    # every machine that rebuilds it.
    onpolicy = cfg.data.get("onpolicy_path")
    if onpolicy:
        z = np.load(Path(str(onpolicy)) / "onpolicy.npz")
        held = float(z["success"].mean())
        meta_file = Path(str(onpolicy)) / "meta.json"
        meta = json.loads(meta_file.read_text()) if meta_file.is_file() else {}
        kind = "snapped" if meta.get("snap") else "raw"
        where = (
            f"{meta['objects']} of the store's objects, evenly spaced"
            if meta.get("objects")
            else "the store's objects"
        )
        card = card.replace(
            "\n- **Commit**",
            f"\n- **And on the samplers' own grasps** (`data.onpolicy_path`, `cgs.data.onpolicy`): "
            f"{len(z['success'])} {kind} grasps of {', '.join(map(str, z['samplers']))} on "
            f"views of {where}, shake-tested ({100 * held:.1f} % held), the fourth share of "
            f"`data.evaluator_mix` {list(cfg.data.evaluator_mix)}."
            "\n- **Commit**",
            1,
        )
    card = card.replace(f"{REPO}/", "").replace(str(Path.home()), "~")
    (REPO / "src" / "cgs" / "pretrained" / f"{name}.md").write_text(card)


SIM_NOTE = ""


def fit(name: str, run_dir: Path, cmd: list[str], env: dict[str, str]) -> None:
    """Run one training command into ``run_dir`` unless it finished there (resumes from its
    ``last.ckpt``); records its wall time, load average and final metrics."""
    done = run_dir / "metrics.json"
    if done.is_file():
        return
    last = run_dir / "checkpoints" / "last.ckpt"
    full = [sys.executable, *cmd[1:]]
    if last.is_file():
        full.append(f"ckpt_path={last}")
    print("$", shlex.join(cmd), flush=True)
    t0, load0 = time.perf_counter(), os.getloadavg()[0]
    out = subprocess.run(
        full, cwd=REPO, env=env, capture_output=False, text=True, stdout=subprocess.PIPE
    )
    seconds = time.perf_counter() - t0
    if out.returncode != 0:
        raise SystemExit(f"training {name} failed (exit {out.returncode})")
    prev = 0.0
    tfile = run_dir / "train_seconds.txt"
    if tfile.is_file():
        prev = float(tfile.read_text())
    tfile.write_text(str(prev + seconds))
    (run_dir / "load_average.txt").write_text(f"{load0:.1f} - {os.getloadavg()[0]:.1f}")
    metrics = json.loads(out.stdout.strip().splitlines()[-1])
    done.write_text(json.dumps(metrics, indent=1, sort_keys=True))


def main() -> None:
    global SIM_NOTE
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", nargs="*", default=list(MODELS))
    ap.add_argument("--epochs", type=int, default=0, help="0: the shipped EPOCHS per model")
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--val-batches", type=int, default=8)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--runs", default=str(REPO / "runs" / "pretrained"))
    ap.add_argument("--sim-note", default="", help="a sentence about the labels, for the cards")
    ap.add_argument(
        "--acronym",
        default=str(REPO.parent / "shared" / "data" / "acronym"),
        help="ACRONYM folder (grasps/*.h5, meshes/) trained on beside the built-in store",
    )
    ap.add_argument(
        "--init",
        default=None,
        help="folder of <model>.ckpt to start stage 2 from (skips stage 1), e.g. earlier weights",
    )
    ap.add_argument(
        "--no-builtin",
        action="store_true",
        help="stage 2 without the built-in store (fine-tuning --init weights that learned it)",
    )
    ap.add_argument("extra", nargs="*", help="more cgs.train overrides")
    args = ap.parse_args()
    SIM_NOTE = args.sim_note
    from cgs.models import export_checkpoint, load_model

    env = dict(os.environ, PYTHONPATH=str(REPO / "src"))
    env.setdefault("MALLOC_MMAP_MAX_", "0")
    env.setdefault("MALLOC_TRIM_THRESHOLD_", "100000000000")
    env.setdefault("WANDB_MODE", "offline")
    mug = [ACRONYM_STORE] if acronym_store(Path(args.acronym), env) is not None else []
    extras = [*([] if args.no_builtin else [builtin_store(env)]), *mug]
    user_extra = list(args.extra)
    args.extra = [f"data.extra_paths={json.dumps(extras)}", *user_extra]
    for name in args.models:
        run_dir = Path(args.runs) / name
        init = Path(args.init) / f"{name}.ckpt" if args.init else None
        if init is None:  # stage 1: the built-in objects alone, from scratch (see STAGE1)
            stage1 = Path(args.runs) / "stage1" / name
            stage_args = argparse.Namespace(**vars(args))
            stage_args.extra = [f"data.extra_paths={json.dumps(mug)}", *user_extra, *STAGE1]
            fit(name, stage1, train_command(name, stage1, stage_args, stage1=True), env)
            init = stage1 / "checkpoints" / "last.ckpt"
        if name == "evaluator":
            onpolicy = onpolicy_grasps(Path(args.runs) / "onpolicy", env, args)
            args.extra = [f"data.onpolicy_path={onpolicy}", *args.extra]
        cmd = [*train_command(name, run_dir, args), f"init_weights={init}"]
        fit(name, run_dir, cmd, env)
        seconds = float((run_dir / "train_seconds.txt").read_text())
        before: list[list[str]] = []
        if SETTLE.get(name) and not args.epochs:
            # The last stage at a decaying learning rate (see SETTLE), from the main stage.
            settle = Path(args.runs) / f"{name}_settle"
            settle_args = argparse.Namespace(**vars(args))
            settle_args.epochs = SETTLE[name]
            main_last = run_dir / "checkpoints" / "last.ckpt"
            before, init = [cmd], main_last
            cmd = [
                *train_command(name, settle, settle_args),
                f"init_weights={main_last}",
                "model.constant_epochs=0",
                f"model.decay_epochs={SETTLE[name]}",
            ]
            fit(name, settle, cmd, env)
            seconds += float((settle / "train_seconds.txt").read_text())
            run_dir = settle
        if name in COLLISION and not args.epochs:
            # The collision penalty from the last weights so far (see COLLISION).
            c = COLLISION[name]
            stage_dir = Path(args.runs) / f"{name}_collision"
            stage_args = argparse.Namespace(**vars(args))
            stage_args.epochs = int(c["epochs"])
            last = run_dir / "checkpoints" / "last.ckpt"
            before, init = [*before, cmd], last
            cmd = [
                *train_command(name, stage_dir, stage_args),
                f"init_weights={last}",
                f"model.constant_epochs={int(c['constant_epochs'])}",
                f"model.decay_epochs={int(c['epochs'] - c['constant_epochs'])}",
                f"model.collision_weight={c['weight']}",
                f"model.landing_weight={c['landing_weight']}",
                f"data.object_points={c['object_points']}",
            ]
            fit(name, stage_dir, cmd, env)
            seconds += float((stage_dir / "train_seconds.txt").read_text())
            run_dir = stage_dir
        model = load_model(run_dir / "checkpoints" / "last.ckpt")
        export_checkpoint(model, REPO / "src" / "cgs" / "pretrained" / f"{name}.ckpt")
        from omegaconf import OmegaConf

        data_cfg = OmegaConf.load(run_dir / ".hydra" / "config.yaml").data
        data_path = Path(str(data_cfg.path)).expanduser()
        store_extras = [
            store_facts(Path(str(p)).expanduser()) for p in data_cfg.get("extra_paths", [])
        ]
        lfile = run_dir / "load_average.txt"
        load = lfile.read_text().strip() if lfile.is_file() else "not recorded"
        write_card(
            name, run_dir, cmd, seconds, store_facts(data_path), store_extras, load, init, before
        )
        plot_curves(run_dir, REPO / "experiments" / "training" / f"{name}_curves.png", name)
        print(f"{name}: exported, {seconds / 60:.1f} min", flush=True)


if __name__ == "__main__":
    main()
