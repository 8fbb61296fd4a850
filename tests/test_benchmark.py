"""The benchmark end to end on the tiny store: sample, keep on-target, shake, report."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cgs.report import collect, report

FAST = ["benchmark.num_areas=4", "benchmark.top_k=2", "benchmark.workers=1", "progress=false"]


def _run(store: Path, out: Path, *overrides: str) -> dict:
    from hydra import compose

    from cgs.benchmark import run

    cfg = compose("benchmark", overrides=[f"store={store}", f"out={out}", *FAST, *overrides])
    return run(cfg)


def test_table2_job_metrics_and_skip_on_rerun(
    hydra_ctx: None, tiny_store: Path, tmp_path: Path
) -> None:
    out = tmp_path / "job"
    m = _run(tiny_store, out, "sampler=antipodal", "budget=20", "benchmark.split=all")
    assert (m["model"], m["mode"], m["budget"], m["protocol"]) == (
        "antipodal",
        "constrained",
        20,
        "table2",
    )
    assert m["n_targets"] == 4 and m["sim"] == "paper"
    assert m["n_executed"] <= 4 * 2
    for key in ("success_rate", "kept_ratio", "coverage", "precision"):
        v, (lo, hi) = m[key]["value"], m[key]["ci95"]
        assert 0 <= lo <= v <= hi <= 1, (key, m[key])
    assert m["inference_time_s"] > 0
    assert sum(b["n_targets"] for b in m["by_area_share"]) == 4
    rows = list(csv.DictReader((out / "per_target.csv").open()))
    assert len(rows) == 4 and all(int(r["sampled"]) == 20 for r in rows)
    assert sum(int(r["executed"]) for r in rows) == m["n_executed"]
    assert m["n_objects"] == len({r["object_id"] for r in rows})
    from cgs.data import CongStore
    from cgs.evaluation.targets import area_key

    store = CongStore(tiny_store)  # each row names its area as any rebuild of the set does
    assert [r["area"] for r in rows] == [area_key(store, int(r["target"])) for r in rows]
    # The executed grasps are kept, target by target, with their verdicts.
    ex = np.load(out / "executed.npz")
    assert ex["poses"].shape == (m["n_executed"], 4, 4) and len(ex["success"]) == m["n_executed"]
    for r in rows:
        sel = ex["target"] == int(r["target"])
        assert sel.sum() == int(r["executed"]) and ex["success"][sel].sum() == int(r["successes"])
    # What became of every executed grasp, and the sampler's own (random kept) success.
    counts = {k: v["count"] for k, v in m["outcomes"].items()}
    assert set(counts) == {
        "success",
        "dropped",
        "initial_collision",
        "empty",
        "unstable",
        "table_collision",
    }
    assert counts["table_collision"] == 0  # free views only: no table
    assert set(m["by_view_kind"]) == {"free"} and set(m["by_family_split"]) == {"seen"}
    assert m["by_view_kind"]["free"]["n_targets"] == 4
    assert sum(counts.values()) == m["n_executed"]
    assert counts["success"] == sum(int(r["successes"]) for r in rows)
    for r in rows:
        outcomes = sum(int(r[f"outcome_{k}"]) for k in counts)
        assert outcomes == int(r["executed"])
        assert int(r["executed_random"]) == min(10, int(r["kept"]))
        assert 0 <= int(r["successes_random"]) <= int(r["executed_random"])
    lo, hi = m["random_success_rate"]["ci95"]
    assert 0 <= lo <= m["random_success_rate"]["value"] <= hi <= 1
    assert json.loads((out / "metrics.json").read_text())["key"] == m["key"]
    assert not (out / "targets.partial.jsonl").exists()
    # The same job again is skipped; another budget is not.
    again = _run(tiny_store, out, "sampler=antipodal", "budget=20", "benchmark.split=all")
    assert again.get("skipped") and again["key"] == m["key"]
    other = _run(tiny_store, out, "sampler=antipodal", "budget=10", "benchmark.split=all")
    assert not other.get("skipped") and other["budget"] == 10


def test_few_areas_are_spread_over_every_object(hydra_ctx: None, tiny_store: Path) -> None:
    from cgs.data import CongStore
    from cgs.evaluation.targets import select_targets

    store = CongStore(tiny_store, split="all")
    every = select_targets(store, "all", 10**6, "constrained")
    few = select_targets(store, "all", 2 * len(every), "constrained")
    assert len(every) >= 2 and set(few) == set(every)


def test_keyed_targets_survive_an_area_more_or_less() -> None:
    """A rebuilt store with one area dropped (another stable pose, an empty area) keeps every
    other target under ``pick=keyed``; ``spread`` shifts most of them."""
    from cgs.evaluation.targets import pick_keyed

    keys = [f"obj{o:02d}/{v}/{a}" for o in range(40) for v in range(6) for a in range(5)]
    objects = [int(k[3:5]) for k in keys]
    picked = {keys[i] for i in pick_keyed(keys, objects, 500)}
    assert len(picked) == 500 and {k.split("/")[0] for k in picked} == {
        f"obj{o:02d}" for o in range(40)
    }
    drop = sorted(picked)[123]
    rest = [k for k in keys if k != drop]
    again = {rest[i] for i in pick_keyed(rest, [int(k[3:5]) for k in rest], 500)}
    assert len(again) == 500 and len(picked - again) == 1 and len(again - picked) == 1
    few = pick_keyed(keys, objects, 7)  # fewer than the objects: 7 of them, one area each
    assert len({objects[i] for i in few}) == 7
    spread = set(np.linspace(0, len(keys) - 1, 500).round().astype(int))
    spread_rest = {
        keys[i] if i < keys.index(drop) else keys[i + 1]
        for i in np.linspace(0, len(rest) - 1, 500).round().astype(int)
    }
    assert len({keys[i] for i in spread} - spread_rest) > 100


def _per_target(path: Path, rows: list[dict]) -> Path:
    path.mkdir(parents=True)
    with (path / "per_target.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return path


def test_paired_pairs_by_area_across_stores_that_number_it_otherwise(tmp_path: Path) -> None:
    """``paired.py`` pairs two jobs by area key, so that a rebuild of the set whose store
    indices differ (an area more before them) still pairs target for target; jobs without the
    column pair by index, and different targets are refused."""
    script = Path(__file__).parents[1] / "experiments" / "table2" / "paired.py"
    areas = [f"obj{i}/0/{i % 3}" for i in range(6)]
    held = [1, 1, 0, 1, 0, 1]

    def rows(offset: int, wins: list[int], with_area: bool = True) -> list[dict]:
        out = []
        for i, (area, w) in enumerate(zip(areas, wins, strict=True)):
            r = {"target": i + offset, "share_bin": "<10%", "successes": w, "executed": 1}
            r.update({"kept": 1, "sampled": 1})
            out.append({**r, "area": area} if with_area else r)
        return out

    def paired(a: Path, b: Path) -> subprocess.CompletedProcess:
        cmd = [sys.executable, str(script), str(a), str(b), "--resamples", "200"]
        return subprocess.run(cmd, capture_output=True, text=True)

    a = _per_target(tmp_path / "a", rows(0, held))
    b = _per_target(tmp_path / "b", rows(7, [0] * 6))  # the same areas, other store indices
    out = paired(a, b)
    assert out.returncode == 0, out.stderr
    assert "6 paired targets" in out.stdout and "A - B +66.7 points" in out.stdout
    c = _per_target(tmp_path / "c", rows(7, [0] * 6, with_area=False))  # no area column
    refused = paired(a, c)
    assert refused.returncode != 0 and "different targets" in refused.stderr
    other = rows(0, [0] * 6)
    other[2]["area"] = "obj9/1/0"  # one area another
    refused = paired(a, _per_target(tmp_path / "d", other))
    assert refused.returncode != 0 and "2 not shared" in refused.stderr


def test_unknown_pick_is_refused(hydra_ctx: None, tiny_store: Path) -> None:
    from cgs.data import CongStore
    from cgs.evaluation.targets import select_targets

    with pytest.raises(ValueError, match=r"benchmark\.pick: expected one of"):
        select_targets(CongStore(tiny_store, split="all"), "all", 3, "constrained", pick="first")


def test_report_picture_draws_what_each_sampler_executed(
    hydra_ctx: None, tiny_store: Path, tmp_path: Path
) -> None:
    from cgs.report import main

    for sampler in ("antipodal", "antipodal_free"):
        _run(
            tiny_store, tmp_path / sampler, f"sampler={sampler}", "budget=20", "benchmark.split=all"
        )
    png = tmp_path / "demo.png"
    main([str(tmp_path), "--picture", str(png)])
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


def test_report_puts_folders_side_by_side_and_refuses_twins(
    hydra_ctx: None, tiny_store: Path, tmp_path: Path
) -> None:
    """Several folders (e.g. one sweep per budget) make one table; two jobs of the same model,
    mode and budget are refused with both named, and several folders need ``--out``."""
    import shutil

    from cgs.report import main

    for budget in (10, 20):
        _run(tiny_store, tmp_path / f"b{budget}" / "job", "sampler=antipodal", f"budget={budget}")
    out = tmp_path / "both"
    text = report([tmp_path / "b10", tmp_path / "b20"], out)
    assert [int(j["budget"]) for j in collect([tmp_path / "b10", tmp_path / "b20"])] == [10, 20]
    assert "antipodal" in text and (out / "table.png").is_file()
    assert len(list(csv.DictReader((out / "table.csv").open()))) == 2
    with pytest.raises(SystemExit):
        main([str(tmp_path / "b10"), str(tmp_path / "b20")])  # no --out for two folders
    shutil.copytree(tmp_path / "b10" / "job", tmp_path / "b20" / "again")
    with pytest.raises(
        ValueError, match=r"two of antipodal constrained budget 10: .*job and .*again"
    ):
        report([tmp_path / "b10", tmp_path / "b20"], out)


def test_interrupted_job_resumes_from_finished_objects(
    hydra_ctx: None, tiny_store: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import cgs.evaluation.protocol as protocol

    args = ("sampler=antipodal_free", "budget=8", "benchmark.split=all", "benchmark.top_k=1")
    args += ("benchmark.num_areas=34",)  # spread over every object of the store
    full = _run(tiny_store, tmp_path / "full", *args)
    assert full["n_objects"] >= 2
    calls: list[int] = []
    real = protocol.load_target

    def cut_after_first_object(store, i, *a):
        t = real(store, i, *a)
        if calls and t.object_id != calls[0]:
            raise KeyboardInterrupt
        calls.append(t.object_id)
        return t

    monkeypatch.setattr(protocol, "load_target", cut_after_first_object)
    with pytest.raises(KeyboardInterrupt):
        _run(tiny_store, tmp_path / "cut", *args)
    assert not (tmp_path / "cut" / "metrics.json").exists()
    assert len((tmp_path / "cut" / "targets.partial.jsonl").read_text().splitlines()) == 2
    monkeypatch.setattr(protocol, "load_target", real)
    resumed = _run(tiny_store, tmp_path / "cut", *args)
    for key in ("n_targets", "n_executed", "success_rate", "kept_ratio", "coverage"):
        assert resumed[key] == full[key], key


def test_oracle_and_unconstrained_and_table3_report(
    hydra_ctx: None, tiny_store: Path, tmp_path: Path
) -> None:
    root = tmp_path / "sweep"
    oracle = _run(tiny_store, root / "o", "sampler=oracle", "budget=5", "benchmark.split=all")
    assert oracle["kept_ratio"]["value"] == 1.0  # the positives are on the area by construction
    assert oracle["precision"]["value"] == 1.0  # and each matches itself
    un = _run(
        tiny_store,
        root / "u",
        "sampler=antipodal",
        "mode=unconstrained",
        "budget=10",
        "benchmark.split=all",
        "benchmark.num_areas=1000",
        "benchmark.top_k=1",
    )
    assert un["mode"] == "unconstrained" and un["n_targets"] == 6  # one per view: 3 objects x 2
    for name in ("antipodal", "antipodal_free"):
        m = _run(
            tiny_store,
            root / f"t3_{name}",
            f"sampler={name}",
            "benchmark=table3",
            "benchmark.split=all",
            "benchmark.max_sampled=20",
        )
        assert m["protocol"] == "table3"
        assert m["lower_bound_sampled"] <= m["grasps_sampled"] <= 20 * m["n_targets"]
        assert m["n_executed"] >= m["success_rate"]["value"] * m["n_targets"] - 1e-9
    text = report(root, tmp_path / "tables")
    assert "| constrained success % |" in text and "| unconstrained success % |" in text
    # The oracle does not snap: none of its executed grasps was moved.
    assert "| constrained snapped % of executed |  | 0 |" in text  # antipodal 10 is unconstrained
    assert "Wilcoxon" in text and (tmp_path / "tables" / "wilcoxon.json").exists()
    assert (tmp_path / "tables" / "table.png").stat().st_size > 0
    assert len(list(csv.DictReader((tmp_path / "tables" / "table3.csv").open()))) == 2
    # What became of the executed grasps per family: the per-target rows summed, every grasp
    # in exactly one outcome, a table per (mode, budget) and the picture of the first.
    from cgs.report import FAILURES, family_outcomes

    for job in (j for j in collect(root) if j["protocol"] == "table2"):
        fam = family_outcomes(job)
        assert sum(c["executed"] for c in fam.values()) == job["n_executed"]
        assert sum(c["targets"] for c in fam.values()) == job["n_targets"]
        for c in fam.values():
            assert c["successes"] + sum(c[k] for k in FAILURES) == c["executed"]
    families = (tmp_path / "tables" / "families.md").read_text()
    assert "(constrained, budget 5)" in families and "(unconstrained, budget 10)" in families
    assert (tmp_path / "tables" / "families.png").stat().st_size > 0
    assert [r["model"] for r in collect(root) if r["protocol"] == "table2"] == [
        "antipodal",
        "oracle",
    ]


def test_missing_shipped_weights_stop_before_any_work(
    hydra_ctx: None, tiny_store: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import cgs.sampling.api as api

    monkeypatch.setitem(api.PRETRAINED, "vcgs", "no_such_vcgs.ckpt")
    with pytest.raises(
        FileNotFoundError,
        match=r"sampler=vcgs: the shipped weights are missing.*no_such_vcgs\.ckpt",
    ):
        _run(tiny_store, tmp_path / "o", "sampler=vcgs", "benchmark.split=all")
    with pytest.raises(
        FileNotFoundError, match=r"sampler.checkpoint: no checkpoint file at .*nope"
    ):
        _run(
            tiny_store,
            tmp_path / "o",
            "sampler=graspnet",
            f"sampler.checkpoint={tmp_path}/nope",
            "benchmark.split=all",
        )
    with pytest.raises(
        ValueError,
        match=r"^mode: expected one of \['constrained', 'unconstrained'\], got 'sideways'",
    ):
        _run(tiny_store, tmp_path / "o", "mode=sideways")
    assert not (tmp_path / "o").exists()


def test_checkpoint_sampler_runs_the_table(
    hydra_ctx: None, tiny_store: Path, tmp_path: Path, untrained_checkpoints: dict
) -> None:
    m = _run(
        tiny_store,
        tmp_path / "o",
        "sampler=vcgs",
        "budget=16",
        "benchmark.split=all",
        f"sampler.checkpoint={untrained_checkpoints['vcgs']}",
        f"sampler.evaluator={untrained_checkpoints['evaluator']}",
    )
    assert m["n_targets"] == 4 and 0 <= m["kept_ratio"]["value"] <= 1
    # as shipped: raw grasps snapped free, collision-aware ranking, 5 refinement steps, the
    # re-ranker
    assert m["model"] == "vcgs+snap+refine5+rerank"
    rows = list(csv.DictReader((tmp_path / "o" / "per_target.csv").open()))
    # The top-k are free whenever enough kept grasps are.
    for r in rows:
        free_executed = int(r["executed"]) - int(r["executed_flagged"])
        assert free_executed == min(int(r["executed"]), int(r["kept_free"]))
        # The snapped ones are counted among the executed, their successes among the successes.
        assert 0 <= int(r["executed_snapped"]) <= int(r["executed"])
        assert (
            0 <= int(r["successes_snapped"]) <= min(int(r["successes"]), int(r["executed_snapped"]))
        )
    top = m["snapped"]["top"]
    assert top["executed"] == m["n_executed"]
    assert top["snapped"] == sum(int(r["executed_snapped"]) for r in rows)
    # The paper's ranking (the evaluator alone) and refinement are config switches, named apart.
    paper = _run(
        tiny_store,
        tmp_path / "paper",
        "sampler=vcgs",
        "budget=16",
        "benchmark.split=all",
        f"sampler.checkpoint={untrained_checkpoints['vcgs']}",
        f"sampler.evaluator={untrained_checkpoints['evaluator']}",
        "sampler.collision_check=false",
        "sampler.refine=2",
    )
    assert paper["model"] == "vcgs-paper+refine2" and paper["executed_flagged"] == 0
    # A checkpoint without an evaluator samples unrefined, and the job says so by its name.
    raw = _run(
        tiny_store,
        tmp_path / "raw",
        "sampler=vcgs",
        "budget=16",
        "benchmark.split=all",
        f"sampler.checkpoint={untrained_checkpoints['vcgs']}",
    )
    assert raw["model"] == "vcgs+snap"  # snapped as configured, unrefined
    with pytest.raises(ValueError, match=r"expected a tai checkpoint for sampler=graspnet_tai"):
        _run(
            tiny_store,
            tmp_path / "p",
            "sampler=graspnet_tai",
            f"sampler.checkpoint={untrained_checkpoints['vcgs']}",
            "benchmark.split=all",
        )


def test_report_cli_errors_on_empty_folder(tmp_path: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "cgs.report", str(tmp_path)], capture_output=True, text=True
    )
    assert done.returncode == 2
    assert "no benchmark metrics.json" in done.stderr


@pytest.mark.slow
def test_benchmark_multirun_command_line(tiny_store: Path, tmp_path: Path) -> None:
    out = tmp_path / "bench"
    cmd = [
        sys.executable,
        "-m",
        "cgs.benchmark",
        "-m",
        f"store={tiny_store}",
        "sampler=antipodal,antipodal_free",
        "mode=constrained,unconstrained",
        "budget=20",
        "benchmark.split=all",
        *FAST,
        f"hydra.sweep.dir={out}",
    ]
    done = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    assert sorted(p.parent.name for p in out.rglob("metrics.json")) == [
        "antipodal_constrained_budget20",
        "antipodal_free_constrained_budget20",
        "antipodal_free_unconstrained_budget20",
        "antipodal_unconstrained_budget20",
    ]
    again = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert again.stdout.count("finished already") == 4


@pytest.mark.parametrize(
    ("launcher", "cls"), [("local", "JoblibLauncher"), ("slurm", "SlurmLauncher")]
)
def test_launcher_configs_compose(hydra_ctx: None, launcher: str, cls: str) -> None:
    from hydra import compose
    from hydra.utils import get_class

    cfg = compose("benchmark", overrides=[f"hydra/launcher={launcher}"], return_hydra_config=True)
    target = cfg.hydra.launcher._target_
    assert target.endswith(cls)
    if launcher == "local":
        assert cfg.hydra.launcher.n_jobs == 2
        assert get_class(target).__name__ == cls  # the plugin is installed (a dependency)


@pytest.fixture(scope="module")
def table_store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """3 builtin objects, 1 free + 2 tabletop views each, geometric labels."""
    import dataclasses

    from cgs.data.pipeline import generate
    from cgs.data.testing import tiny_config

    cfg = tiny_config(tmp_path_factory.mktemp("table") / "t.zarr", label="geometric", views=1)
    cfg = dataclasses.replace(cfg, render=dataclasses.replace(cfg.render, tabletop_views=2))
    generate(cfg)
    return Path(cfg.out)


def test_tabletop_views_are_scored_apart_and_grasps_below_the_table_fail(
    hydra_ctx: None, table_store: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """benchmark.views picks the kind of view; a tabletop view's plane reaches the sampler, and
    an executed grasp through the table fails as table_collision without being simulated."""
    from cgs.data import CongStore
    from cgs.evaluation import protocol
    from cgs.evaluation.targets import select_targets

    store = CongStore(table_store)
    planes: list = []
    real_sample = protocol._sample

    def spy(sampler, t, num, seed):  # the plane handed on; the table raised over the object
        planes.append(t.plane)
        if t.plane is not None:
            t.plane = np.asarray(t.plane, float) - [0.0, 0.0, 0.0, 1.0]  # 1 m up: all below it
        return real_sample(sampler, t, num, seed)

    monkeypatch.setattr(protocol, "_sample", spy)
    fast = ["budget=10", "benchmark.split=all", "benchmark.num_areas=1000"]
    table = _run(
        table_store, tmp_path / "t", "sampler=antipodal", "benchmark.views=tabletop", *fast
    )
    assert planes and all(p is not None for p in planes)
    assert set(table["by_view_kind"]) == {"tabletop"}
    picked = select_targets(store, "all", 1000, "constrained", "tabletop")
    n_table = sum(len(v) for v in picked.values())
    assert table["n_targets"] == n_table
    assert table["outcomes"]["table_collision"]["count"] == table["n_executed"] > 0
    assert table["success_rate"]["value"] == 0.0
    planes.clear()
    free = _run(table_store, tmp_path / "f", "sampler=antipodal", "benchmark.views=free", *fast)
    assert planes and all(p is None for p in planes)
    assert set(free["by_view_kind"]) == {"free"}
    assert free["outcomes"]["table_collision"]["count"] == 0
    both = _run(table_store, tmp_path / "a", "sampler=oracle", *fast)
    assert set(both["by_view_kind"]) == {"free", "tabletop"}
    assert both["n_targets"] == free["n_targets"] + table["n_targets"]
    with pytest.raises(ValueError, match=r"benchmark\.views"):
        _run(table_store, tmp_path / "x", "sampler=antipodal", "benchmark.views=side", *fast)


def test_a_set_without_tabletop_views_refuses_views_tabletop(
    hydra_ctx: None, tiny_store: Path, tmp_path: Path
) -> None:
    with pytest.raises(ValueError, match=r"benchmark.views: expected tabletop views"):
        _run(tiny_store, tmp_path / "j", "sampler=antipodal", "benchmark.views=tabletop")


def test_the_job_key_holds_the_weights(
    hydra_ctx: None, tiny_store: Path, tmp_path: Path, untrained_checkpoints: dict
) -> None:
    """A finished job is skipped on rerun only while the weights it ran are the same files."""
    from hydra import compose

    from cgs.benchmark import job_key
    from cgs.data import CongStore
    from cgs.evaluation.samplers import LearnedSampler

    store = CongStore(tiny_store)
    ckpt, ev = untrained_checkpoints["vcgs"], untrained_checkpoints["evaluator"]
    cfg = compose("benchmark", overrides=[f"store={tiny_store}", f"sampler.checkpoint={ckpt}"])
    a = LearnedSampler("vcgs", checkpoint=str(ckpt), evaluator=str(ev))
    assert set(a.weights()) == {"cvae", "evaluator"}
    changed = tmp_path / "changed.ckpt"
    changed.write_bytes(Path(ckpt).read_bytes() + b"\0")
    b = LearnedSampler("vcgs", checkpoint=str(changed), evaluator=str(ev))
    assert a.weights()["evaluator"] == b.weights()["evaluator"]
    assert a.weights()["cvae"] != b.weights()["cvae"]
    assert job_key(cfg, store, 100, 0, a) == job_key(cfg, store, 100, 0, a)
    assert job_key(cfg, store, 100, 0, a) != job_key(cfg, store, 100, 0, b)


def test_the_benchmark_gives_learned_samplers_the_camera(
    tiny_store: Path, untrained_checkpoints: dict, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Clouds are in the camera frame, so the camera (the origin) reaches samplers that take a
    ``viewpoint``; a learned sampler's scores are what it ranks by (the evaluator's probability
    less the occlusion cost), and without occlusion_depth they are the probability alone."""
    from cgs.data import CongStore
    from cgs.evaluation import protocol
    from cgs.evaluation.samplers import LearnedSampler
    from cgs.evaluation.targets import load_target
    from cgs.sampling.antipodal import AntipodalSampler

    store = CongStore(tiny_store)
    t = load_target(store, 0, "constrained", 0.02)
    ckpt, ev = untrained_checkpoints["vcgs"], untrained_checkpoints["evaluator"]
    aware = LearnedSampler(
        "vcgs", str(ckpt), str(ev), refine=0, occlusion_depth=0.05, occlusion_weight=8.0
    ).load()
    seen: list = []
    real = aware._sampler.sample

    def spy(*args, **kwargs):
        seen.append(kwargs.get("viewpoint"))
        g = real(*args, **kwargs)
        seen.append(g)
        return g

    monkeypatch.setattr(aware._sampler, "sample", spy)
    res, _ = protocol._sample(aware, t, 50, 0)
    np.testing.assert_array_equal(seen[0], np.zeros(3))
    g = seen[1]
    np.testing.assert_allclose(res.scores, g.scores - 8.0 * g.occluded_share)
    assert not protocol._takes(AntipodalSampler(), "viewpoint")
    blind = LearnedSampler("vcgs", str(ckpt), str(ev), refine=0).load()
    res0, _ = protocol._sample(blind, t, 50, 0)
    np.testing.assert_allclose(res0.scores, g.scores)  # same grasps, the probability alone
    with pytest.raises(ValueError, match=r"sampler\.occlusion_weight"):
        LearnedSampler("vcgs", occlusion_weight=-1.0)


def test_benchmark_sampler_passes_its_latent_scale(untrained_checkpoints) -> None:
    """sampler.latent_scale reaches the GraspSampler it loads; a bad value names the key."""
    from cgs.evaluation.samplers import LearnedSampler

    ckpt, ev = untrained_checkpoints["vcgs"], untrained_checkpoints["evaluator"]
    cooled = LearnedSampler("vcgs", str(ckpt), str(ev), refine=0, latent_scale=0.6).load()
    assert cooled._sampler.latent_scale == 0.6
    with pytest.raises(ValueError, match=r"sampler\.latent_scale: expected"):
        LearnedSampler("vcgs", latent_scale=0.0)
